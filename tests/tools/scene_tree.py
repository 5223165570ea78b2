"""The scene one browser shows, rebuilt from the messages it received (viser 1.1's rule).

Each scene-tree name holds at most one variant per scope: the broadcast scope (owner "",
``server.scene``) and the client's own (owner ``str(client_id)``, ``client.scene``). The
browser mounts the effective variant of each name, ranked real client > real broadcast >
virtual client > virtual broadcast (viser's ``SceneTreeState.ts``), and a node shows only
when its effective variant is visible and so is every ancestor's. Removal is per scope.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from .wire import decode_frame, with_arrays

NOT_DRAWN = {"FrameMessage"}
"""Node types that draw nothing of their own unless they show axes."""


@dataclasses.dataclass
class Variant:
    """One scope's version of a scene node."""

    type: str
    owner: str
    virtual: bool
    props: dict[str, Any]
    visible: bool = True

    def rank(self) -> int:
        return (0 if self.virtual else 2) + (1 if self.owner else 0)

    @property
    def drawn(self) -> bool:
        """It draws something itself (a frame with its axes, a mesh, a line, a label...)."""
        if self.type.endswith("LightMessage"):
            return False
        if self.type in NOT_DRAWN:
            return bool(self.props.get("show_axes", False))
        return True


class SceneTree:
    """The scene tree of one client, from its messages (with arrays, in the order received)."""

    def __init__(self, messages: list[dict[str, Any]] = ()):  # type: ignore[assignment]
        self.variants: dict[str, dict[str, Variant]] = {}
        self.feed(messages)

    def feed(self, messages: list[dict[str, Any]]) -> None:
        """Apply more messages, in the order received."""
        for m in messages:
            kind, name = m.get("type", ""), m.get("name")
            if not isinstance(name, str):
                continue
            owner = str(m.get("owner", ""))
            if "virtual" in m and "props" in m:  # a creation (every _CreateSceneNodeMessage)
                self.variants.setdefault(name, {})[owner] = Variant(
                    kind, owner, bool(m["virtual"]), dict(m["props"])
                )
                continue
            variant = self.variants.get(name, {}).get(owner)
            if kind == "RemoveSceneNodeMessage":
                self.variants.get(name, {}).pop(owner, None)
            elif variant is None:
                continue
            elif kind == "SetSceneNodeVisibilityMessage":
                variant.visible = bool(m["visible"])
            elif kind == "SceneNodeUpdateMessage":
                variant.props.update(m["updates"])
            elif kind == "SetPositionMessage":
                variant.props["position"] = m["position"]
            elif kind == "SetOrientationMessage":
                variant.props["wxyz"] = m["wxyz"]

    def effective(self, name: str) -> Variant | None:
        """The variant the browser mounts for ``name`` (None: no node of that name)."""
        found = self.variants.get(name)
        if not found:
            return None
        return max(found.values(), key=Variant.rank)

    def shown(self, name: str) -> bool:
        """The node and all its ancestors are visible (a missing ancestor does not hide)."""
        while name:
            variant = self.effective(name)
            if variant is not None and not variant.visible:
                return False
            name = name.rsplit("/", 1)[0]
        return True

    def visible(self) -> dict[str, Variant]:
        """Every node that draws something and shows, by name: what the browser draws."""
        out = {}
        for name in self.variants:
            variant = self.effective(name)
            if variant is not None and variant.drawn and self.shown(name):
                out[name] = variant
        return out

    def placed_by(self, name: str, owner: str) -> bool:
        """An ancestor's effective variant is ``owner``'s: that scope places the node."""
        while "/" in name.strip("/"):
            name = name.rsplit("/", 1)[0]
            variant = self.effective(name)
            if variant is not None and variant.owner == owner and not variant.virtual:
                return True
        return False

    def owned_by(self, owner: str) -> list[str]:
        """Names with a variant of ``owner``'s scope."""
        return [name for name, found in self.variants.items() if owner in found]

    def points(self, prefix: str, owner: str | None = None) -> np.ndarray:
        """End points of the shown line segments under ``prefix`` (n, 3) (of ``owner``).

        A zero-length segment draws nothing (an empty trail is sent as one), so it is left out.
        """
        found = []
        for name, v in self.visible().items():
            if (
                name.startswith(prefix)
                and v.type == "LineSegmentsMessage"
                and (owner is None or v.owner == owner)
            ):
                pairs = np.asarray(v.props["points"], dtype=float).reshape(-1, 2, 3)
                drawn = np.linalg.norm(pairs[:, 1] - pairs[:, 0], axis=1) > 0.0
                found.append(pairs[drawn].reshape(-1, 3))
        return np.vstack(found) if found else np.zeros((0, 3))


class Following:
    """The scene tree of a live :class:`~tools.wire.WireClient`, decoding only new frames.

    Rebuilding from every frame on each look costs more the longer a test runs; a test
    that times what a client receives must look often and cheaply.
    """

    def __init__(self, client: Any):
        self.client, self.tree, self._seen = client, SceneTree(), 0

    def now(self) -> SceneTree:
        """The tree with every frame received so far."""
        frames = list(self.client.frames)
        for raw in frames[self._seen :]:
            self.tree.feed(with_arrays(*decode_frame(raw)))
        self._seen = len(frames)
        return self.tree
