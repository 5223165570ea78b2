"""The obstacle in the scene: a grey sphere for everyone, and a gizmo for each presenter.

A run with an obstacle (``Scenario.obstacle``) shows it as a translucent sphere (a flat disc
for a planar arm's circle). Each presenter gets a client-scoped translation gizmo at its
centre; a drag proposes the new centre (the radius stays), checked by the session like any
change. The gate bounds the gizmo's pose; viewers have none. The sphere and the presenters'
gizmos follow the class's obstacle, except a gizmo its presenter is dragging.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np
import viser

from gyrodemo.palette import STANDARD

from ..live.snapshot import Snapshot
from ..wire.inbound import Gate

OBSTACLE_RGB = STANDARD.obstacle
GIZMO_NAME = "/obstacle_gizmo"
DRAG_HOLD_S = 0.5
"""A gizmo its presenter moved this recently is not moved to the class's obstacle."""
BOUND_M = 3.0
"""Every coordinate of a dragged centre lies within this of the origin (the gate's check)."""


def sphere_of(snap: Snapshot) -> tuple[np.ndarray, float] | None:
    """(centre in the world (3,), radius) of the run's obstacle, or None."""
    obstacle = snap.scenario.obstacle
    if obstacle is None or snap.scenario.law == "joint":
        return None
    *center, radius = obstacle
    c = np.zeros(3)
    c[: len(center)] = center
    return c, float(radius)


class ObstacleView:
    """The sphere node and the presenters' obstacle gizmos.

    Args:
        server: The viser server.
        on_move: Called with the new centre (as many coordinates as the obstacle has) when
            a presenter drags the gizmo; it must not raise.
        gate: The inbound gate, told each gizmo's bound.

    """

    def __init__(
        self,
        server: viser.ViserServer,
        on_move: Callable[[tuple[float, ...]], None] | None,
        gate: Gate | None,
    ) -> None:
        self.server = server
        self.on_move = on_move
        self.gate = gate
        self.sphere: viser.IcosphereHandle | None = None
        self._shown: tuple[np.ndarray, float] | None = None
        self._planar = False
        self._gizmos: dict[int, tuple[viser.TransformControlsHandle, list[float]]] = {}
        self._lock = threading.Lock()
        self._adding = threading.RLock()  # one add at a time (remove inside it re-enters)

    def build(self, snap: Snapshot, presenters: list[viser.ClientHandle]) -> None:
        """(Re)create the sphere and the presenters' gizmos for a new scenario or robot."""
        self._planar = snap.robot.planar
        found = sphere_of(snap)
        self._shown = None
        self.sphere = None
        if found is not None:
            center, radius = found
            self.sphere = self.server.scene.add_icosphere(
                "/obstacle",
                radius=radius,
                color=OBSTACLE_RGB,
                opacity=0.55,
                scale=(1.0, 1.0, 0.05) if self._planar else 1.0,
                position=center,
            )
            self._shown = (center.copy(), radius)
        for client in presenters:
            self.add(client, snap)

    def add(self, client: viser.ClientHandle, snap: Snapshot) -> None:
        """Give a presenter a gizmo at the obstacle (none when the run has no obstacle).

        A presenter's arrival and a rebuild may both add one at once: they take turns, and
        a gizmo made again stays registered with the gate throughout, so a drag that
        arrives while it is remade still passes.
        """
        with self._adding:
            found = sphere_of(snap)
            on_move = self.on_move
            if found is None or on_move is None:
                self.remove(client.client_id)
                return
            with self._lock:
                old = self._gizmos.pop(client.client_id, None)
            if old is not None:
                _remove_handle(old[0])
            self._add(client, snap, found[0], on_move)

    def _add(
        self,
        client: viser.ClientHandle,
        snap: Snapshot,
        center: np.ndarray,
        on_move: Callable[[tuple[float, ...]], None],
    ) -> None:
        if self.gate is not None:  # (before the client is sent it: its first drag passes)
            self.gate.gizmo(GIZMO_NAME, BOUND_M, owner=client.client_id)
        handle = client.scene.add_transform_controls(
            GIZMO_NAME,
            scale=0.15,
            disable_rotations=True,
            active_axes=(True, True, not self._planar),
            depth_test=False,
            translation_limits=((-BOUND_M, BOUND_M),) * 3,
            position=center,
        )
        dragged_at = [-1e9]
        dims = len(snap.scenario.obstacle or ()) - 1

        @handle.on_update
        def _(event: viser.TransformControlsEvent) -> None:
            dragged_at[0] = time.monotonic()
            on_move(tuple(float(v) for v in np.asarray(event.target.position)[:dims]))

        with self._lock:
            self._gizmos[client.client_id] = (handle, dragged_at)

    def remove(self, client_id: int) -> None:
        """A presenter left or stopped presenting: drop its gizmo."""
        with self._adding, self._lock:
            found = self._gizmos.pop(client_id, None)
        if self.gate is not None:
            self.gate.unregister_gizmo(GIZMO_NAME, owner=client_id)
        if found is not None:
            _remove_handle(found[0])

    def draw(self, snap: Snapshot) -> None:
        """The sphere and the presenters' gizmos to the class's obstacle."""
        found = sphere_of(snap)
        if found is None or self.sphere is None or self._shown is None:
            return
        center, radius = found
        if np.allclose(center, self._shown[0], atol=1e-6) and radius == self._shown[1]:
            return
        self.sphere.position = center
        if radius != self._shown[1]:
            self.sphere.radius = radius
        self._shown = (center.copy(), radius)
        now = time.monotonic()
        with self._lock:
            gizmos = list(self._gizmos.items())
        for client_id, (handle, dragged_at) in gizmos:
            dragged = dragged_at[0]
            if self.gate is not None:
                dragged = max(dragged, self.gate.input_at(client_id, f"gizmo:{GIZMO_NAME}"))
            if now - dragged >= DRAG_HOLD_S and not np.allclose(handle.position, center, atol=1e-4):
                handle.position = center


def _remove_handle(handle: viser.TransformControlsHandle) -> None:
    try:
        handle.remove()
    except Exception:  # noqa: BLE001 - the client is gone with its scene
        pass
