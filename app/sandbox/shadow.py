"""A sandbox drawn for its owner in place of the class run: its arm, trails, path, goal.

:class:`SandboxScene` is the drawing half of :class:`app.sandbox.views.Sandboxes` (which
inherits it): the client-scoped nodes that shadow the class's of the same names, moved at
the drawing rate from the frames the workers send (see that module's doc).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import threading
import time
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

import gyrodemo as gd
from gyrodemo.palette import STANDARD
from gyrodemo.rotations import wxyz_from_matrix

from ..live.kinematics import LinkPoser
from ..live.session import Session
from ..live.snapshot import Snapshot
from ..scene import GHOST_RGB, Scene, goal_gizmo, goal_kind, goal_matters
from ..scene.framing import cup_size
from ..scene.obstacle import OBSTACLE_RGB, sphere_of
from ..scene.pose_deltas import SentPoses
from ..scene.trail_look import deviation_colors, off_path, trail_red_m
from ..scene.trails import ChunkedTrail, segments
from ..wire.inbound import Gate
from ..wire.viser_compat import set_props_for
from .owned import CUP_RGB, HIDDEN_IN_SANDBOX, OWN_ROOT, PATH_RGB, STATUS_S, TRAIL_RGB, Owned
from .pool import SandboxPool


class SandboxScene:
    """Draws each sandbox for its owner; the state it reads is :class:`Sandboxes`'."""

    server: viser.ViserServer
    session: Session
    scene: Scene
    gate: Gate
    class_status: Any
    _pool: SandboxPool | None
    _owned: dict[int, Owned]
    _lock: threading.RLock
    _locked: bool
    _draws: int
    _robot: str
    _poser: LinkPoser | None

    if TYPE_CHECKING:  # Sandboxes' own

        def _end(self, owned: Owned) -> None: ...

        def _offer_button(self, owned: Owned) -> None: ...

    # ------------------------------------------------------------------ drawing
    def draw(self) -> None:
        """Move every sandbox's shadow arm to its latest frame (the render thread, 30 Hz)."""
        snap = self.session.latest()
        with self._lock:
            if snap.robot.name != self._robot:
                # another arm: its link frames, and so the shadows' names, are new
                self._robot = snap.robot.name
                self._poser = LinkPoser(snap.robot)
                for owned in self._owned.values():
                    if owned.sandbox is not None:
                        self._end(owned)
                        self._offer_button(owned)
                        owned.client.add_notification(
                            "Back to class", "The class switched to another arm.", color="blue"
                        )
            if self._pool is None or self._locked or self._poser is None:
                return
            self._draws += 1
            for owned in self._owned.values():
                if owned.sandbox is None or owned.sent is None:
                    continue
                with self.owner_may_leave(owned):
                    self._draw_sandbox(owned, owned.sandbox)

    @contextlib.contextmanager
    def owner_may_leave(self, owned: Owned) -> Iterator[None]:
        """Drawing for ``owned``, whose tab may close meanwhile: then stop quietly.

        viser removes a closed tab's handles (writing to one raises RuntimeError) before
        the disconnect reaches :meth:`Sandboxes.withdraw`; until then a pass may still meet
        them. The other sandboxes are drawn as ever; an error while the tab is open is
        raised.
        """
        try:
            yield
        except RuntimeError:
            if owned.client.client_id in self.server.get_clients():
                raise

    def _draw_sandbox(self, owned: Owned, sandbox: int) -> None:
        """One sandbox's new frame (and at 10 Hz its trails) for its owner."""
        assert self._pool is not None and owned.sent is not None
        if self._draws % 3 == 0:  # 10 Hz, as the class's trails
            self._draw_trails(owned, sandbox)
        frame = self._pool.latest(sandbox)
        if frame is None:
            return
        now = time.monotonic()
        if owned.status is not None and now - owned.status_at >= STATUS_S:
            owned.status_at = now  # checked on: the last frame before a pause shows
            rtf = "–" if math.isnan(frame.rtf) else f"{frame.rtf:.2f}"
            text = f"t = **{frame.t:.2f} s** · real-time factor {rtf}"
            if owned.status.content != text:
                owned.status.content = text
        if frame.t == owned.shown_t:
            return
        owned.shown_t = frame.t
        arms: list[tuple[np.ndarray, SentPoses, Any]] = [(frame.q, owned.sent, owned.links)]
        if frame.ghost_q is not None and owned.ghost_sent is not None:
            arms.append((frame.ghost_q, owned.ghost_sent, owned.ghost_links))
        assert self._poser is not None
        for q, sent, links in arms:
            wxyz, position = self._poser.poses(q)
            for i in sent.due(wxyz, position):
                links[i].wxyz, links[i].position = wxyz[i], position[i]
        if owned.cup is not None and owned.cup.visible:
            owned.cup.position = frame.ee + frame.R[:, 2] * owned.cup_offset
            owned.cup.wxyz = wxyz_from_matrix(frame.R)

    def _draw_trails(self, owned: Owned, sandbox: int) -> None:
        """Send what is new of the sandbox's trails, and its path if it moved."""
        assert self._pool is not None
        drawn = self._pool.trails(sandbox)
        if drawn is None or owned.trails is None:
            return
        main, ghost = owned.trails
        main.draw(drawn.main, drawn.main_count, drawn.epoch)
        ghost.draw(drawn.ghost, drawn.ghost_count, drawn.epoch)
        if owned.path is not None and (
            owned.path_drawn is None or not np.array_equal(drawn.path, owned.path_drawn)
        ):
            owned.path.points = segments(drawn.path)
            owned.path_drawn = drawn.path

    def _shadow(self, owned: Owned) -> None:
        """Draw the sandbox for its owner in place of the class run (see the module doc)."""
        scene, cid = owned.client.scene, owned.client.client_id
        snap = self.session.latest()
        sc = owned.scenario
        assert sc is not None and owned.sandbox is not None and self._pool is not None
        self.scene.contrast.step_aside(owned.client.client_id)  # this scene is the sandbox's
        owned.shadows = [
            scene.add_frame(name, show_axes=False, visible=False) for name in HIDDEN_IN_SANDBOX
        ]
        owned.shadows.append(scene.add_frame(OWN_ROOT, show_axes=False))
        owned.trails = (
            ChunkedTrail(
                scene,
                f"{OWN_ROOT}/trail/main",
                TRAIL_RGB,
                STANDARD.line_px,
                deviation_colors(trail_red_m(snap)),
                off_path(snap),
            ),
            ChunkedTrail(scene, f"{OWN_ROOT}/trail/ghost", GHOST_RGB, 3.0),
        )
        drawn = self._pool.trails(owned.sandbox)
        path = snap.path if drawn is None else drawn.path  # at the fork: the class's
        owned.path = scene.add_line_segments(
            "/path",
            segments(path),
            PATH_RGB,
            thickness=3.0,
            thickness_units="screen",
            visible=goal_matters(sc),
        )
        owned.path_drawn = path
        at = dataclasses.replace(snap, scenario=sc)
        radius, height, owned.cup_offset = cup_size(at)
        owned.cup = scene.add_cylinder(
            "/cup", radius=radius, height=height, color=CUP_RGB, visible=goal_kind(at) == "axis"
        )
        owned.shadows += [owned.path, owned.cup, self._obstacle(owned, at)]
        if drawn is not None:
            self._draw_trails(owned, owned.sandbox)
        names = self.scene.link_frame_names("arm")
        ghost_names = self.scene.link_frame_names("ghost")
        owned.links = [scene.add_frame(name, show_axes=False) for name in names]
        owned.ghost_links = [scene.add_frame(name, show_axes=False) for name in ghost_names]
        owned.sent = SentPoses(len(names))
        owned.ghost_sent = SentPoses(len(ghost_names))
        owned.shown_t = math.nan
        if self.class_status is not None:
            set_props_for(self.server, cid, self.class_status, visible=False)
        if goal_matters(sc):
            # its own goal gizmo: shadows the class's "/goal" marker, drives only this run;
            # the marker's ball and ring ride on it, its badge speaks of this goal
            if owned.goal is None:
                owned.goal = (snap.goal.copy(), snap.goal_rotation.copy())
            at = dataclasses.replace(at, goal=owned.goal[0], goal_rotation=owned.goal[1])
            self.gate.gizmo("/goal", snap.reach.bound(), owner=cid)  # (before it is sent)
            owned.shadows.append(goal_gizmo(owned.client, at, self._goal_mover(owned)))
            owned.badge = scene.add_label(
                "/goal/badge",
                self._badge_text(owned.goal[0]),
                position=(0.0, 0.0, self.scene.ring_radius),
                anchor="bottom-center",
                font_screen_scale=0.9,
                depth_test=False,
            )
        else:  # no goal in this run: none of the class's either
            owned.shadows.append(scene.add_frame("/goal", show_axes=False, visible=False))

    def _badge_text(self, goal: np.ndarray) -> str:
        """The goal badge's words for the sandbox's goal (as the class's: app.scene)."""
        reach = self.session.latest().reach
        far = np.linalg.norm(goal - reach.centre) > 0.98 * reach.outer
        return "goal: out of reach" if far else "goal"

    def _obstacle(self, owned: Owned, at: Snapshot) -> Any:
        """The sandbox's obstacle over the class's "/obstacle" (a hidden frame: none)."""
        scene, found = owned.client.scene, sphere_of(at)
        if found is None:
            return scene.add_frame("/obstacle", show_axes=False, visible=False)
        center, radius = found
        return scene.add_icosphere(
            "/obstacle",
            radius=radius,
            color=OBSTACLE_RGB,
            opacity=0.55,
            scale=(1.0, 1.0, 0.05) if at.robot.planar else 1.0,
            position=center,
        )

    def _goal_mover(self, owned: Owned) -> Any:
        def move(goal: np.ndarray, rotation: np.ndarray) -> None:
            with self._lock:
                sc, sid = owned.scenario, owned.sandbox
                if sc is None or sid is None or self._pool is None:
                    return
                owned.goal = (goal.copy(), rotation.copy())
                if owned.badge is not None:
                    text = self._badge_text(goal)
                    if owned.badge.text != text:
                        owned.badge.text = text
                frame = gd.orientation_mode(sc.orientation).from_frame(rotation)
                planar = self.session.latest().robot.planar
                position = goal[:2] if planar else goal
                self._pool.set_goal(sid, position, frame.rotation, frame.axis, frame.theta)

        return move

    def _unshadow(self, owned: Owned) -> None:
        if owned.links and self.class_status is not None:
            set_props_for(self.server, owned.client.client_id, self.class_status, visible=True)
        anchors = {link.name.rsplit("/", 1)[0] for link in owned.links + owned.ghost_links}
        for node in owned.shadows + owned.links + owned.ghost_links:
            node.remove()  # and what hangs below it in the client's scope (trails, badge)
        for name in anchors - {""}:  # the frames viser made above the link frames ("/arm")
            owned.client.scene.remove_by_name(name)
        if owned.shadows:
            self.gate.unregister_gizmo("/goal", owner=owned.client.client_id)
        owned.shadows, owned.links, owned.ghost_links = [], [], []
        owned.sent = owned.ghost_sent = None
        owned.trails = owned.path = owned.path_drawn = owned.cup = owned.badge = None
        self.scene.contrast.come_back(owned.client.client_id)  # the class's scene again
