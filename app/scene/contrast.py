"""A browser's own high-contrast look of the class scene, for a washed-out projector.

The class scene is drawn once for everyone. A browser that turns *High contrast* on in its
View folder gets, in its own scope, a black background, a dark ground and the lines redrawn
in :data:`gyrodemo.palette.HIGH_CONTRAST` at twice the width: the arm's and the ghost's
trails (under ``/contrast``, with the class's ``/trail`` hidden for that browser), the
desired path, the goal marker's ball, ring and axis, and the force arrows (each shadowing
the class node of the same name, as a presenter's gizmo shadows the goal marker). The
meshes, the quiz's candidates and a replay's recorded trail stay shared: their colours read
on either ground (``tests/test_palette.py``). Every other browser's view is untouched.

While its browser has a sandbox, a layer steps aside (the sandbox draws that browser's
scene); it comes back when the sandbox ends.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import viser

from gyrodemo.palette import HIGH_CONTRAST, Palette

from ..live.snapshot import Snapshot
from ..wire.viser_compat import remove_once, set_props_for
from .framing import ground_height
from .goal import add_marker_parts
from .trail_look import deviation_colors, key_html, off_path, trail_red_m
from .trails import ChunkedTrail, segments

ROOT = "/contrast"
"""Where a layer's own nodes without a class namesake (its trails) hang."""
THIN = 0.75
"""The ghost's trail, the path and the goal ring: this share of the arm trail's width."""
_BACKGROUND_PX = 8


class ContrastLayer:
    """One browser's high-contrast nodes, drawn from the class's snapshots.

    Args:
        client: The browser that asked for it.
        snap: The class run now (its arm, path, goal).
        look: The palette to draw with.

    """

    def __init__(
        self,
        client: viser.ClientHandle,
        snap: Snapshot,
        look: Palette = HIGH_CONTRAST,
        key: tuple[viser.ViserServer, viser.GuiHtmlHandle, Any] | None = None,
    ):
        self.client, self.look = client, look
        self._nodes: list[Any] = []
        self._class_key = key
        self._key: viser.GuiHtmlHandle | None = None
        self._drawn_path: np.ndarray | None = None
        self.frames = 0
        """Snapshots drawn (for tests)."""
        self._build(snap)

    def _build(self, snap: Snapshot) -> None:
        scene, look = self.client.scene, self.look
        thin = THIN * look.line_px
        image = np.zeros((_BACKGROUND_PX, _BACKGROUND_PX, 3), dtype=np.uint8)
        image[:] = look.background
        scene.set_background_image(image, format="png")
        self._nodes.append(scene.add_frame("/trail", show_axes=False, visible=False))
        self._nodes.append(
            scene.add_grid(
                "/ground",
                width=3.0,
                height=3.0,
                cell_size=0.1,
                section_size=0.5,
                position=(0.0, 0.0, ground_height(snap.robot)),
                cell_color=(70, 70, 70),
                section_color=(110, 110, 110),
                plane_color=look.ground,
                plane_opacity=1.0,
            )
        )
        self.trail = ChunkedTrail(
            scene,
            f"{ROOT}/trail/main",
            look.trail_on,
            look.line_px,
            deviation_colors(trail_red_m(snap), look),
            off_path(snap, look),
        )
        self.trail_ghost = ChunkedTrail(scene, f"{ROOT}/trail/ghost", look.ghost, thin)
        self._nodes.append(scene.add_frame(ROOT, show_axes=False))
        self.path = scene.add_line_segments(
            "/path", segments(snap.path), look.path, thickness=thin, thickness_units="screen"
        )
        self._drawn_path = snap.path.copy()
        self._nodes.append(self.path)
        self._nodes += add_marker_parts(scene, snap, look.goal, thin)  # rides the class's /goal
        self.arrows = scene.add_arrows(
            "/arrows/forces",
            np.zeros((4, 2, 3)),
            np.array([look.velocity, look.ape, look.damping, look.gyro], dtype=np.uint8),
            shaft_radius=0.008,
            head_radius=0.02,
            head_length=0.035,
        )
        self._nodes.append(self.arrows)
        if self._class_key is not None:  # the key in this look's colours, in its place
            server, key, place = self._class_key
            set_props_for(server, self.client.client_id, key, visible=False)
            with place:  # the browser's own copy, in the server's tab
                self._key = self.client.gui.add_html(key_html(snap, look), order=key.order + 1e-6)

    def draw(
        self, snap: Snapshot, shown: dict[str, bool], arrows: np.ndarray | None, trails: bool
    ) -> None:
        """Follow the class scene: its trails, path and arrows as shown to everyone.

        Args:
            snap: The class run's snapshot.
            shown: What the class scene shows now (``trails``, ``ghost``, ``path``).
            arrows: The force arrows' ends, when they are shown.
            trails: Whether the trails are due (the class sends them every third frame).

        """
        self.frames += 1
        self.trail.visible = shown["trails"]
        self.trail_ghost.visible = shown["trails"] and shown["ghost"]
        if shown["trails"] and trails:
            main, ghost = snap.main, snap.ghost
            self.trail.draw(main.trail, main.trail_count, main.trail_epoch)
            if shown["ghost"]:
                self.trail_ghost.draw(ghost.trail, ghost.trail_count, ghost.trail_epoch)
        if self._drawn_path is None or not np.array_equal(snap.path, self._drawn_path):
            self.path.points = segments(snap.path)
            self._drawn_path = snap.path.copy()
        if self.path.visible != shown["path"]:
            self.path.visible = shown["path"]
        if self.arrows.visible != (arrows is not None):
            self.arrows.visible = arrows is not None
        if arrows is not None:
            self.arrows.points = arrows

    def remove(self) -> None:
        """Give the browser the class's look back (its shadowed nodes show again)."""
        for node in self._nodes:
            node.remove()
        self._nodes = []
        self.client.scene.set_background_image(None)
        if self._key is not None and self._class_key is not None:
            remove_once(self._key)
            server, key, _ = self._class_key
            set_props_for(server, self.client.client_id, key, visible=True)


class ContrastLayers:
    """Every browser's high-contrast layer, by client id; drawn with the class scene."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self.key: tuple[viser.GuiHtmlHandle, Any] | None = None
        """The class's scene key and the tab that holds it: a layer redraws it in its
        colours there."""
        self._wanted: dict[int, viser.ClientHandle] = {}
        self._layers: dict[int, ContrastLayer] = {}
        self._aside: set[int] = set()
        self._lock = threading.Lock()

    def wants(self, client: viser.ClientHandle, on: bool) -> None:
        """Turn ``client``'s high contrast on or off (drawn from the next snapshot on)."""
        with self._lock:
            if on:
                self._wanted[client.client_id] = client
                return
            self._wanted.pop(client.client_id, None)
            layer = self._layers.pop(client.client_id, None)
        if layer is not None:
            layer.remove()

    def wanted(self, client_id: int) -> bool:
        """Whether ``client_id`` asked for high contrast."""
        with self._lock:
            return client_id in self._wanted

    def step_aside(self, client_id: int) -> None:
        """Remove ``client_id``'s layer while something else draws its scene (a sandbox)."""
        with self._lock:
            self._aside.add(client_id)
            layer = self._layers.pop(client_id, None)
        if layer is not None:
            layer.remove()

    def come_back(self, client_id: int) -> None:
        """Draw ``client_id``'s layer again, if it still wants one."""
        with self._lock:
            self._aside.discard(client_id)

    def forget(self, client_id: int) -> None:
        """A browser left: drop what it asked for (its scope went with it)."""
        with self._lock:
            self._wanted.pop(client_id, None)
            self._layers.pop(client_id, None)
            self._aside.discard(client_id)

    def rebuild(self) -> None:
        """The class scene was rebuilt (another arm or scenario): build every layer anew."""
        with self._lock:
            layers, self._layers = list(self._layers.values()), {}
        for layer in layers:
            layer.remove()

    def draw(
        self, snap: Snapshot, shown: dict[str, bool], arrows: np.ndarray | None, trails: bool
    ) -> int:
        """Draw every wanted layer (building the new ones); how many were drawn."""
        with self._lock:
            todo = [c for cid, c in self._wanted.items() if cid not in self._aside]
        for client in todo:
            layer = self._layers.get(client.client_id)
            try:
                if layer is None:
                    key = None if self.key is None else (self.server, *self.key)
                    layer = ContrastLayer(client, snap, key=key)
                    with self._lock:
                        if client.client_id not in self._wanted:  # turned off meanwhile
                            layer.remove()
                            continue
                        self._layers[client.client_id] = layer
                layer.draw(snap, shown, arrows, trails or layer.frames == 0)
            except RuntimeError:  # a removed handle: its tab closed, or it stepped aside
                with self._lock:
                    gone = self._layers.get(client.client_id) is layer
                if gone:
                    self.forget(client.client_id)
        return len(todo)

    @property
    def drawn(self) -> dict[int, ContrastLayer]:
        """The layers drawn now, by client id (for tests)."""
        with self._lock:
            return dict(self._layers)
