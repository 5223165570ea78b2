"""The goal in the scene: the marker every viewer sees, and the presenters' gizmos.

Everyone sees a passive marker at ``/goal``; a presenter gets a client-scoped gizmo of the
same name that shadows it and drags the class's goal (clamped onto the reach, bounded by the
inbound gate). :class:`SceneGoal` is the part of :class:`~.draw.Scene` that builds the marker
and keeps the presenters' gizmos on the class goal; :func:`goal_gizmo` makes one gizmo (a
sandbox makes its own with it).
"""

from __future__ import annotations

import dataclasses
import functools
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import viser

import gyrodemo as gd
from gyrodemo.palette import STANDARD
from gyrodemo.rotations import wxyz_from_matrix

from ..live.snapshot import Snapshot
from ..wire.controls import Controls
from ..wire.inbound import Gate
from . import goal_keys
from .arm_surface import wrist_radius
from .framing import gizmo_size, goal_kind, goal_matters
from .obstacle import ObstacleView
from .trails import segments

GOAL_RGB = STANDARD.goal
"""The goal marker: near black, told apart from the ink, the path's orange and the links
under every colour-vision deficiency (:mod:`gyrodemo.palette`; tests/test_writing_view.py)."""

DRAG_HOLD_S = 0.5
"""A gizmo its presenter moved this recently is not moved to the class goal."""


@dataclasses.dataclass
class _Gizmo:
    handle: viser.TransformControlsHandle
    dragged_at: float = -1e9


def ring_radius(snap: Snapshot) -> float:
    """The goal ring's radius: wider than the wrist, so part of it shows at the goal [m]."""
    return max(0.6 * gizmo_size(snap), wrist_radius(snap.robot, snap.main) + 0.015)


def add_marker_parts(
    scene: viser.SceneApi, snap: Snapshot, color: tuple[int, int, int], ring_px: float
) -> list[Any]:
    """The goal marker's ball, axis (an axis goal) and ring under ``/goal``, in ``color``.

    The class scene adds them for everyone; a high-contrast browser its own, in its scope.
    """
    size = gizmo_size(snap)
    nodes: list[Any] = [scene.add_icosphere("/goal/ball", radius=0.11 * size, color=color)]
    if goal_kind(snap) == "axis":
        nodes.append(
            scene.add_arrows(
                "/goal/axis",
                np.array([[[0, 0, 0], [0, 0, 0.67 * size]]]),
                color,
                shaft_radius=0.022 * size,
                head_radius=0.067 * size,
                head_length=0.14 * size,
            )
        )
    a = np.linspace(0.0, 2.0 * np.pi, 49)
    circle = ring_radius(snap) * np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
    nodes.append(
        scene.add_line_segments(
            "/goal/ring", segments(circle), color, thickness=ring_px, thickness_units="screen"
        )
    )
    return nodes


def goal_gizmo(
    client: viser.ClientHandle,
    snap: Snapshot,
    on_goal: Callable[[np.ndarray, np.ndarray], None],
) -> viser.TransformControlsHandle:
    """A client-scoped goal gizmo at the snapshot's goal, shadowing the "/goal" marker.

    A drag beyond the arm's reach is clamped onto it (and the gizmo moved there, to show
    where the goal really is); ``on_goal`` gets the clamped position and the rotation.
    """
    planar = snap.robot.planar
    kind = goal_kind(snap)
    planar_pose = kind == "angle"
    rot = kind != "none"
    reach = snap.reach
    free = (-1000.0, 1000.0)  # rotations
    lim = [(float(c - 1.25 * reach.outer), float(c + 1.25 * reach.outer)) for c in reach.centre]
    # planar pose: the z ring turns θ; the z arrow is pinned to the arm's plane
    z_pin = (float(snap.goal[2]), float(snap.goal[2]))
    handle = client.scene.add_transform_controls(
        "/goal",
        scale=gizmo_size(snap),
        disable_rotations=not rot,
        active_axes=(True, True, planar_pose or not planar),
        depth_test=False,
        translation_limits=(lim[0], lim[1], z_pin if planar else lim[2]),
        rotation_limits=((0.0, 0.0), (0.0, 0.0), free) if planar_pose else (free, free, free),
        position=snap.goal,
        wxyz=wxyz_from_matrix(snap.goal_rotation),
    )

    @handle.on_update
    def _(event: viser.TransformControlsEvent) -> None:
        g = event.target
        dragged = np.array(g.position, dtype=float)
        goal = reach.clamp(dragged)
        if np.linalg.norm(goal - dragged) > 1e-4:
            g.position = goal
        on_goal(goal, gd.rotations.matrix_from_wxyz(g.wxyz))

    return handle


class SceneGoal:
    """The goal's part of :class:`~.draw.Scene`: the marker, and each presenter's gizmo.

    The scene's constructor sets what is declared below; :meth:`_add_goal` runs in each
    build, :meth:`_follow_goal` in each draw.
    """

    server: viser.ViserServer
    on_goal: Callable[[np.ndarray, np.ndarray], None]
    gate: Gate | None
    obstacle: ObstacleView
    goal_shown: bool
    _snap: Snapshot | None
    _gizmos: dict[int, _Gizmo]
    _presenting: dict[int, viser.ClientHandle]
    _gizmo_lock: threading.Lock
    _goal_keys: dict[int, list[viser.CommandHandle]]
    _turning: dict[int, bool]
    _kept_views: dict[int, tuple[tuple[np.ndarray, ...], float]]
    key_moves: int

    def _add_goal(self, snap: Snapshot) -> None:
        """The goal as everyone sees it: a passive marker at ``/goal``.

        A ball (and the goal axis), a ring wider than the wrist, so that part of it shows
        when the arm has arrived, and a "goal" tag drawn on top of everything. A presenter's
        own gizmo, also named ``/goal`` but in that client's scope, shadows the marker for
        that presenter only, and the marker's children ride on it. None under the joint law.
        """
        scene = self.server.scene
        self.marker = scene.add_frame(
            "/goal",
            show_axes=False,
            position=snap.goal,
            wxyz=wxyz_from_matrix(snap.goal_rotation),
            visible=self.goal_shown,
        )
        self._marker_goal = (snap.goal.copy(), snap.goal_rotation.copy())
        add_marker_parts(scene, snap, GOAL_RGB, 3.0)
        radius = self.ring_radius = ring_radius(snap)
        self.badge = scene.add_label(
            "/goal/badge",
            self._badge_text(snap),
            position=(0.0, 0.0, radius),
            anchor="bottom-center",
            font_screen_scale=0.9,
            depth_test=False,
        )

    @staticmethod
    def _badge_text(snap: Snapshot) -> str:
        return "goal" if snap.reachable else "goal: out of reach"

    # ----------------------------------------------------------- presenters' gizmos
    def add_gizmo(self, client: viser.ClientHandle) -> None:
        """Give a presenter a goal gizmo of its own; drags move the class's goal.

        Before the first :meth:`build` the gizmo is made by that build.
        """
        with self._gizmo_lock:
            self._presenting[client.client_id] = client
        if self._snap is not None:
            self._make_gizmo(client, self._snap)
            self.obstacle.add(client, self._snap)
        self._add_goal_keys(client)

    # ------------------------------------------------------------------ goal keys
    def _add_goal_keys(self, client: viser.ClientHandle) -> None:
        """The presenter's goal keys (see :mod:`.goal_keys`), gated as its own commands."""
        if self.gate is None or client.client_id in self._goal_keys:
            return
        controls = Controls(client.gui, self.gate, client.client_id)
        handles = []
        for key in goal_keys.KEYS:
            for shift in (False, True):
                step = "5 cm / 15°" if shift else "1 cm / 5°"
                handles.append(
                    controls.command(
                        f"Goal {goal_keys.KEYS[key]} ({step})",
                        key,  # type: ignore[arg-type]
                        functools.partial(self.key_moved, key=key, shift=shift),
                        "Moves (or, after T, turns) the goal",
                        modifier="shift" if shift else None,
                    )
                )
        handles.append(
            controls.command(
                "Goal keys: move / turn", "T", self._toggle_turning, "Arrows move or turn the goal"
            )
        )
        with self._gizmo_lock:
            self._goal_keys[client.client_id] = handles

    def _remove_goal_keys(self, client_id: int) -> None:
        with self._gizmo_lock:
            handles = self._goal_keys.pop(client_id, [])
            self._turning.pop(client_id, None)
            self._kept_views.pop(client_id, None)
        for handle in handles:
            if self.gate is not None:
                self.gate.unregister(handle)
            try:
                handle.remove()
            except Exception:  # noqa: BLE001 - the client is gone with its GUI
                pass

    def _toggle_turning(self, client: viser.ClientHandle) -> None:
        with self._gizmo_lock:
            turning = self._turning[client.client_id] = not self._turning.get(
                client.client_id, False
            )
        body = (
            "Arrows and PageUp/PageDown turn the goal 5° (Shift: 15°); T moves it again."
            if turning
            else "Arrows and PageUp/PageDown move the goal 1 cm (Shift: 5 cm); T turns it."
        )
        client.add_notification(
            "Keys turn the goal" if turning else "Keys move the goal", body, auto_close_seconds=5
        )

    def key_moved(self, client: viser.ClientHandle, key: str, shift: bool) -> None:
        """One press of a goal key: the goal moved (or turned), clamped as a drag is."""
        snap = self._snap
        with self._gizmo_lock:
            gizmo = self._gizmos.get(client.client_id)
            turning = self._turning.get(client.client_id, False)
        if gizmo is None or snap is None or not goal_matters(snap.scenario):
            return
        camera = client.camera
        view = goal_keys.View(np.array(camera.position), np.array(camera.look_at))
        self._keep_view(client)
        goal, rotation = goal_keys.moved(
            np.array(gizmo.handle.position),
            gd.rotations.matrix_from_wxyz(np.asarray(gizmo.handle.wxyz)),
            key,
            shift,
            turning,
            view,
            goal_kind(snap),
            snap.robot.planar,
        )
        goal = snap.reach.clamp(goal)
        gizmo.dragged_at = time.monotonic()
        gizmo.handle.position, gizmo.handle.wxyz = goal, wxyz_from_matrix(rotation)
        self.key_moves += 1
        self.on_goal(goal, rotation)

    def _keep_view(self, client: viser.ClientHandle) -> None:
        """Remember the presenter's view at a burst's first key; put it back after the last.

        viser turns the camera with the arrow keys too; the goal keys should not. One timer
        per burst (a flood of presses within the gate's budget starts no thread per press).
        """
        cid, camera = client.client_id, client.camera
        due = time.monotonic() + goal_keys.RESTORE_AFTER_S
        with self._gizmo_lock:
            kept = self._kept_views.get(cid)
            if kept is not None:  # the burst goes on: its timer waits longer
                self._kept_views[cid] = (kept[0], due)
                return
            pose = (
                np.array(camera.position),
                np.array(camera.look_at),
                np.array(camera.up_direction),
            )
            self._kept_views[cid] = (pose, due)
        self._restore_after(client, goal_keys.RESTORE_AFTER_S)

    def _restore_after(self, client: viser.ClientHandle, wait_s: float) -> None:
        timer = threading.Timer(wait_s + 0.02, self._restore_view, (client,))
        timer.daemon = True
        timer.start()

    def _restore_view(self, client: viser.ClientHandle) -> None:
        cid = client.client_id
        with self._gizmo_lock:
            kept = self._kept_views.get(cid)
            if kept is None:
                return
            left = kept[1] - time.monotonic()
            if left <= 0.0:
                del self._kept_views[cid]
        if left > 0.0:  # a press came since: wait for the burst's end
            self._restore_after(client, left)
            return
        position, look_at, up = kept[0]
        try:
            with client.atomic():
                client.camera.up_direction = up
                client.camera.position = position
                client.camera.look_at = look_at
        except Exception:  # noqa: BLE001 - the client left meanwhile
            pass

    def _make_gizmo(self, client: viser.ClientHandle, snap: Snapshot) -> None:
        with self._gizmo_lock:
            old = self._gizmos.pop(client.client_id, None)
        if old is not None:
            old.handle.remove()
        if not goal_matters(snap.scenario):  # the joint law has no goal to drag
            if self.gate is not None:
                self.gate.unregister_gizmo("/goal", owner=client.client_id)
            return
        gizmo: _Gizmo | None = None

        def dragged(goal: np.ndarray, rotation: np.ndarray) -> None:
            if gizmo is not None:
                gizmo.dragged_at = time.monotonic()
            self.on_goal(goal, rotation)

        if self.gate is not None:  # (before the client is sent it: its first drag passes)
            self.gate.gizmo("/goal", snap.reach.bound(), owner=client.client_id)
        handle = goal_gizmo(client, snap, dragged)
        gizmo = _Gizmo(handle)

        with self._gizmo_lock:
            if client.client_id in self._presenting:
                self._gizmos[client.client_id] = gizmo
                return
        handle.remove()  # it left while this was made

    def remove_gizmo(self, client_id: int) -> None:
        """A presenter left (or stopped presenting): drop its gizmo."""
        with self._gizmo_lock:
            self._presenting.pop(client_id, None)
            gizmo = self._gizmos.pop(client_id, None)
        if self.gate is not None:
            self.gate.unregister_gizmo("/goal", owner=client_id)
        self.obstacle.remove(client_id)
        self._remove_goal_keys(client_id)
        if gizmo is not None:
            try:
                gizmo.handle.remove()
            except Exception:  # noqa: BLE001 - the client is gone with its scene
                pass

    def gizmo_of(self, client_id: int) -> viser.TransformControlsHandle | None:
        """A presenter's goal gizmo (tests and the app read its pose)."""
        with self._gizmo_lock:
            gizmo = self._gizmos.get(client_id)
        return None if gizmo is None else gizmo.handle

    def _follow_goal(self, snap: Snapshot) -> None:
        """Marker and presenters' gizmos to the class goal (one presenter may have moved it)."""
        goal, rotation = snap.goal, snap.goal_rotation
        last_goal, last_rotation = self._marker_goal
        if np.allclose(goal, last_goal, atol=1e-6) and np.allclose(rotation, last_rotation):
            return
        self._marker_goal = (goal.copy(), rotation.copy())
        wxyz = wxyz_from_matrix(rotation)
        self.marker.position, self.marker.wxyz = goal, wxyz
        now = time.monotonic()
        with self._gizmo_lock:
            gizmos = list(self._gizmos.items())
        for client_id, gizmo in gizmos:
            # the gate's stamp comes first: viser applies a drag before the callback runs,
            # and moving the gizmo in between would make the callback read the old pose
            dragged = gizmo.dragged_at
            if self.gate is not None:
                dragged = max(dragged, self.gate.input_at(client_id, "gizmo:/goal"))
            if now - dragged < DRAG_HOLD_S:
                continue  # its presenter is dragging it: do not fight the hand
            if not np.allclose(gizmo.handle.position, goal, atol=1e-4):
                gizmo.handle.position = goal
            gizmo.handle.wxyz = wxyz
