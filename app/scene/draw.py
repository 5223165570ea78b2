"""The 3-D scene: the arm and its ghost, trails, desired path, goal and arrows.

The arms are drawn from Pinocchio's joint placements (see :mod:`app.live.kinematics`): one
scene frame per geometry-carrying joint, meshes hung under it once; each frame only the
joint frames move, all inside one ``server.atomic()`` batch. The goal's marker and the
presenters' gizmos are :mod:`.goal`'s part of the scene, the viewers' cameras
:mod:`.cameras`'s; where the camera goes is :mod:`.framing`'s.
"""

from __future__ import annotations

import colorsys
import dataclasses
import threading
from collections.abc import Callable
from typing import Protocol

import numpy as np
import viser

import gyrodemo as gd
from gyrodemo.palette import STANDARD
from gyrodemo.rotations import wxyz_from_matrix

from ..live.catalog import ghost_of
from ..live.kinematics import LinkPoser
from ..live.snapshot import ArmView, Snapshot
from ..wire.inbound import Gate
from .cameras import SceneCameras
from .contrast import ContrastLayers
from .framing import (
    _poses_on_the_way,
    arm_on_the_way,
    cup_size,
    goal_kind,
    goal_matters,
    ground_height,
    view_direction,
)
from .goal import SceneGoal
from .meshes import Tool, VisualPart, inflated, tool, visual_parts
from .obstacle import ObstacleView
from .pose_deltas import SentPoses
from .trail_look import deviation_colors, off_path, trail_red_m
from .trails import ChunkedTrail

GHOST_RGB = STANDARD.ghost
GHOST_OPACITY = 0.4
GHOST_INFLATE_M = 0.002
"""The ghost's shell lies this far outside the arm's surface: where the two coincide the
ghost tints the arm instead of z-fighting it (viser has no depth offset or render order)."""
GHOST_SAME_M = 1e-3
"""The ghost duplicates the arm when no joint or trail point of the two is farther apart."""
PATH_RGB = STANDARD.path
"""The desired path (and its field arrows)."""
TOOL_RGB = STANDARD.tool
"""A held tool the robot description does not draw (the WAM's pen)."""
TOOL_RADIUS_M = 0.006
ARROW_RGB = {  # velocity, APE, damping, gyroscopic
    "velocity": STANDARD.velocity,
    "ape": STANDARD.ape,
    "damping": STANDARD.damping,
    "gyro": STANDARD.gyro,
}
ARROW_SCALE = {"velocity": 0.6, "ape": 0.04, "damping": 0.04, "gyro": 0.04}
"""World length per unit: m per (m/s) for velocity, m per N for forces."""
ARROW_MAX_M = 0.35


GROUND_RGB = STANDARD.ground
"""The ground plane's colour (drawn at 0.6 opacity over viser's white background)."""
GHOST_HUE_APART_DEG = 45.0
"""An arm colour within this hue of the ghost's, and not near grey, is drawn grey."""
NEAR_GREY = 0.12
"""Saturation (HSV) under which a colour reads as grey, whatever its hue."""


def apart_from_ghost(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
    """``rgb``, or a grey as light, when the ghost's translucent blue would look like it.

    An arm whose own colour is a bluish grey (the Unitree Z1's URDF) could not be told from
    its ghost; a grey of the same lightness can, and keeps the arm's light and dark parts.
    """
    h, s, _ = colorsys.rgb_to_hsv(*(c / 255 for c in rgb))
    ghost_h = colorsys.rgb_to_hsv(*(c / 255 for c in GHOST_RGB))[0]
    turn = abs((h - ghost_h + 0.5) % 1.0 - 0.5) * 360.0
    if s < NEAR_GREY or turn > GHOST_HUE_APART_DEG:
        return rgb
    grey = int(round(0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]))
    return (grey, grey, grey)


SKY_LIGHT = 1.5
"""Intensity of the hemisphere light (white from above, grey from the ground)."""
GROUND_GREY = 0.4
"""The hemisphere light's ground colour, a fraction of white."""
AMBIENT_LIGHT = 0.5


def light(scene: viser.SceneApi) -> None:
    """Light the arm with plain lights, no image-based lighting.

    viser's default environment map (an HDRI, pre-filtered on each client at load) costs a
    device without a GPU, such as a school laptop whose browser draws WebGL in software, about
    6 s before the first picture and half of every frame's time (this machine's Chromium: a
    page on the WAM drew its first picture in 5.5-6.5 s instead of 11-12 s, and a frame cost
    0.1 s of CPU instead of 0.2). A hemisphere light with an ambient fill and viser's
    directional lights (no shadows) look the same on the arms' materials.
    """
    scene.configure_environment_map(None)
    scene.configure_default_lights(cast_shadow=False)
    grey = int(round(255 * GROUND_GREY))
    scene.add_light_hemisphere(
        "/lights/sky",
        sky_color=(255, 255, 255),
        ground_color=(grey, grey, grey),
        intensity=SKY_LIGHT,
    )
    scene.add_light_ambient("/lights/fill", intensity=AMBIENT_LIGHT)


@dataclasses.dataclass
class Display:
    """What to show (read from the panel's toggles each frame)."""

    ghost: bool = True
    trails: bool = True
    path: bool = True
    field: bool = False
    forces: bool = True


class _Showable(Protocol):
    """A scene node, or a group of them, that can be shown and hidden."""

    visible: bool


def _set_visible(handle: _Showable, on: bool) -> None:
    """Show or hide a node, touching viser only on a change (its setters are not free)."""
    if handle.visible != on:
        handle.visible = on


def ghost_duplicates_arm(snap: Snapshot) -> bool:
    """True when the ghost shows nothing the arm does not: same run, same place, same trail.

    The scenario must equal its own k^g = 0 ghost (every gyroscopic gain zero, as in the
    ``-kg0`` twins); and the two arms must agree, because a gain set back to zero leaves the
    arm where the gyroscopic law took it until the run is reset.
    """
    if ghost_of(snap.scenario) != snap.scenario:
        return False
    a, b = snap.main, snap.ghost
    if a.joint_position.shape != b.joint_position.shape or a.trail.shape != b.trail.shape:
        return False
    return bool(
        np.allclose(a.joint_position, b.joint_position, rtol=0.0, atol=GHOST_SAME_M)
        and np.allclose(a.trail[:, :3], b.trail[:, :3], rtol=0.0, atol=GHOST_SAME_M)
    )


def arrow_ends(snap: Snapshot) -> np.ndarray:
    """The force arrows (velocity, APE, damping, gyroscopic) at the hand: (4, 2, 3) float32."""
    ends = []
    for kind in ARROW_RGB:
        vec = snap.forces[kind] * ARROW_SCALE[kind]
        n = float(np.linalg.norm(vec))
        if n > ARROW_MAX_M:
            vec = vec * (ARROW_MAX_M / n)
        ends.append([snap.main.ee, snap.main.ee + vec])
    return np.asarray(ends, dtype=np.float32)


def _segments(points: np.ndarray) -> np.ndarray:
    if len(points) < 2:
        return np.zeros((1, 2, 3), dtype=np.float32)
    return np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)


class Scene(SceneGoal, SceneCameras):
    """Owns every scene node; :meth:`build` per robot, :meth:`draw` per frame.

    Args:
        server: The viser server.
        on_goal: Called with (position (3,), rotation (3, 3)) when a client drags the goal;
            the position is already clamped onto the robot's reach.
        gate: The inbound gate; it is told the goal gizmo's bound.
        on_obstacle: Called with the obstacle's new centre when a presenter drags it
            (None: the obstacle is drawn but not draggable).

    """

    def __init__(
        self,
        server: viser.ViserServer,
        on_goal: Callable[[np.ndarray, np.ndarray], None],
        gate: Gate | None = None,
        on_obstacle: Callable[[tuple[float, ...]], None] | None = None,
    ) -> None:
        self.server = server
        self.on_goal = on_goal
        self.gate = gate
        self.obstacle = ObstacleView(server, on_obstacle, gate)
        """The obstacle sphere and the presenters' gizmos that drag it."""
        self.contrast = ContrastLayers(server)
        """The browsers that asked for high contrast, each drawn in its own scope."""
        self._snap: Snapshot | None = None
        self._cup_offset = 0.0
        self._gizmos = {}
        self._presenting: dict[int, viser.ClientHandle] = {}
        self._gizmo_lock = threading.Lock()
        self._goal_keys: dict[int, list[viser.CommandHandle]] = {}
        self._turning: dict[int, bool] = {}
        self._kept_views: dict[int, tuple[tuple[np.ndarray, ...], float]] = {}
        self.key_moves = 0
        """Goal moves made by keys (for tests)."""
        self.version = -1
        self._frames: dict[str, list[viser.FrameHandle]] = {"arm": [], "ghost": []}
        self._sent = {"arm": SentPoses(0), "ghost": SentPoses(0)}
        """What each arm's link frames were last sent (poses are thinned; see pose_deltas)."""
        self._frame_count = 0
        self._view: np.ndarray | None = None
        self._way: np.ndarray | None = None
        """The arm's joints on its way to the goal (framed with the rest; see workspace)."""
        self._aspects: dict[int, float] = {}
        self._own_ghost: tuple[gd.Scenario | None, bool] = (None, False)
        self.ghost_shown = True
        """Whether the ghost (and its trail) is drawn: asked for, and not a duplicate."""
        self.goal_shown = True
        """Whether goal, path and gizmos are drawn (not under the joint-space law)."""
        server.scene.set_up_direction("+z")

        @server.on_client_disconnect
        def _(client: viser.ClientHandle) -> None:
            with self._gizmo_lock:
                self._aspects.pop(client.client_id, None)

    # ------------------------------------------------------------------ building
    def build(self, snap: Snapshot) -> None:
        """(Re)create every node for the snapshot's robot and scenario."""
        scene, robot = self.server.scene, snap.robot
        scene.reset()
        light(scene)  # the reset took the lights
        scene.world_axes.visible = False
        z0 = ground_height(robot)
        self.grid = scene.add_grid(
            "/ground",
            width=3.0,
            height=3.0,
            cell_size=0.1,
            section_size=0.5,
            position=(0.0, 0.0, z0),
            plane_color=GROUND_RGB,
            plane_opacity=0.6,
        )
        joint_ids = LinkPoser(robot).joint_ids
        parts = visual_parts(robot.visual_model)
        held = tool(robot)
        self._frames = {
            "arm": self._add_arm("/arm", joint_ids, parts, held, ghost=False),
            "ghost": self._add_arm("/ghost", joint_ids, parts, held, ghost=True),
        }
        self._sent = {key: SentPoses(len(frames)) for key, frames in self._frames.items()}
        self.trail = ChunkedTrail(
            scene,
            "/trail/main",
            STANDARD.trail_on,
            STANDARD.line_px,
            deviation_colors(trail_red_m(snap)),
            off_path(snap),
        )
        self.trail_ghost = ChunkedTrail(scene, "/trail/ghost", GHOST_RGB, 3.0)
        self.path = scene.add_line_segments(
            "/path", _segments(snap.path), PATH_RGB, thickness=3.0, thickness_units="screen"
        )
        self._path_drawn = snap.path.copy()
        self.goal_shown = goal_matters(snap.scenario)
        self._add_goal(snap)
        self.arrows = scene.add_arrows(
            "/arrows/forces",
            np.zeros((4, 2, 3)),
            np.array(list(ARROW_RGB.values()), dtype=np.uint8),
            shaft_radius=0.006,
            head_radius=0.016,
            head_length=0.03,
        )
        self.field = scene.add_arrows(
            "/arrows/field",
            np.zeros((1, 2, 3)),
            PATH_RGB,
            shaft_radius=0.002,
            head_radius=0.007,
            head_length=0.014,
            visible=False,
        )
        radius, height, self._cup_offset = cup_size(snap)
        self.cup = scene.add_cylinder(
            "/cup",
            radius=radius,
            height=height,
            color=STANDARD.cup,
            visible=goal_kind(snap) == "axis",
        )
        poses = _poses_on_the_way(snap) if goal_matters(snap.scenario) else []
        self._view = view_direction(snap, poses)
        self._way = arm_on_the_way(snap, poses) if poses else None
        self._snap = snap
        self._frame_camera(snap)
        with self._gizmo_lock:
            presenting = list(self._presenting.values())
        for client in presenting:  # the robot changed: new limits, size, rotations
            self._make_gizmo(client, snap)
        self.obstacle.build(snap, presenting)
        self.contrast.rebuild()  # each browser's layer anew, for this arm
        self.version = snap.version

    def _add_arm(
        self,
        root: str,
        joint_ids: list[int],
        parts: list[VisualPart],
        held: Tool | None,
        ghost: bool,
    ) -> list[viser.FrameHandle]:
        scene = self.server.scene
        frames = [scene.add_frame(f"{root}/j{j}", show_axes=False) for j in joint_ids]
        index = {j: k for k, j in enumerate(joint_ids)}
        for i, part in enumerate(parts):
            name = f"{root}/j{part.joint_id}/g{i}"
            wxyz, position = part.wxyz, part.position
            k = index[part.joint_id]
            if ghost:
                shell = inflated(part.mesh, GHOST_INFLATE_M)
                scene.add_mesh_simple(
                    name,
                    shell.vertices,
                    shell.faces,
                    color=GHOST_RGB,
                    opacity=GHOST_OPACITY,
                    cast_shadow=False,
                    wxyz=wxyz,
                    position=position,
                )
            elif part.textured:
                scene.add_mesh_trimesh(name, part.mesh, wxyz=wxyz, position=position)
            else:
                rgb = STANDARD.arm_light if k % 2 == 0 else STANDARD.arm_dark
                if part.rgba[:3] != (0.3499999940395355, 0.3499999940395355, 0.3799999952316284):
                    r, g, b = (int(255 * c) for c in part.rgba[:3])
                    rgb = (r, g, b)
                scene.add_mesh_simple(
                    name,
                    part.mesh.vertices,
                    part.mesh.faces,
                    color=apart_from_ghost(rgb),
                    wxyz=wxyz,
                    position=position,
                )
        if held is not None and not ghost:  # the pen the description does not draw
            # (not on the ghost: a translucent cylinder there washed out the whole view in
            # Chromium, seen in screenshots; the ghost's pen tip is its trail)
            scene.add_cylinder(
                f"{root}/j{held.joint_id}/tool",
                radius=TOOL_RADIUS_M,
                height=held.length_m,
                color=TOOL_RGB,
                wxyz=held.wxyz,
                position=held.position,
            )
        return frames

    # ------------------------------------------------------------------ drawing
    def draw(self, snap: Snapshot, show: Display) -> None:
        """Move every node to the snapshot, in one atomic batch."""
        self._frame_count += 1
        with self.server.atomic():
            self._pose_arm("arm", snap.main)
            self.ghost_shown = show.ghost and not self._ghost_duplicates(snap)
            for f in self._frames["ghost"]:
                _set_visible(f, self.ghost_shown)
            if self.ghost_shown:
                self._pose_arm("ghost", snap.ghost)
            _set_visible(self.trail_ghost, show.trails and self.ghost_shown)
            if self._frame_count % 3 == 0:  # 10 Hz: trails are the bulk of the bytes
                self._draw_trails(snap, show)
            if not np.array_equal(snap.path, self._path_drawn):
                self.path.points = _segments(snap.path)
                self._path_drawn = snap.path.copy()
            self.goal_shown = goal_matters(snap.scenario)
            _set_visible(self.path, show.path and self.goal_shown)
            _set_visible(self.marker, self.goal_shown)
            self._draw_arrows(snap, show)
            _set_visible(self.cup, goal_kind(snap) == "axis")
            if self.cup.visible:
                self.cup.position = snap.main.ee + snap.main.R[:, 2] * self._cup_offset
                self.cup.wxyz = wxyz_from_matrix(snap.main.R)
            text = self._badge_text(snap)
            if self.badge.text != text:
                self.badge.text = text
            self._follow_goal(snap)
            self.obstacle.draw(snap)
            shown = {
                "trails": show.trails,
                "ghost": self.ghost_shown,
                "path": show.path and self.goal_shown,
            }
            arrows = self.arrows.points if self.arrows.visible else None
            self.contrast.draw(snap, shown, arrows, self._frame_count % 3 == 0)
        self._snap = snap

    def _ghost_duplicates(self, snap: Snapshot) -> bool:
        """:func:`ghost_duplicates_arm`, with the scenario test remembered per scenario."""
        sc, own = self._own_ghost
        if sc is not snap.scenario:
            own = ghost_of(snap.scenario) == snap.scenario
            self._own_ghost = (snap.scenario, own)
        return own and ghost_duplicates_arm(snap)

    def link_frame_names(self, which: str = "arm") -> list[str]:
        """Scene names of the class arm's (or ghost's) link frames, in LinkPoser's order.

        A client-scoped frame of the same name shadows one for that client (a sandbox).
        """
        return [frame.name for frame in self._frames[which]]

    def _pose_arm(self, key: str, arm: ArmView) -> None:
        """Send the link frames that moved past the drawing's steps (pose_deltas)."""
        frames, wxyz, position = self._frames[key], arm.joint_wxyz, arm.joint_position
        for i in self._sent[key].due(wxyz, position):
            f = frames[i]
            f.wxyz, f.position = wxyz[i], position[i]

    def _draw_trails(self, snap: Snapshot, show: Display) -> None:
        """Send what is new of each trail (an arm at rest costs nothing; see ChunkedTrail)."""
        _set_visible(self.trail, show.trails)
        if not show.trails:
            return
        main, ghost = snap.main, snap.ghost
        self.trail.draw(main.trail, main.trail_count, main.trail_epoch)
        if self.ghost_shown:
            self.trail_ghost.draw(ghost.trail, ghost.trail_count, ghost.trail_epoch)

    def _draw_arrows(self, snap: Snapshot, show: Display) -> None:
        _set_visible(self.arrows, show.forces and bool(snap.forces))
        if self.arrows.visible:
            self.arrows.points = arrow_ends(snap)
        field = snap.field
        _set_visible(self.field, show.field and field is not None and len(field) > 0)
        if field is not None and self.field.visible and self._frame_count % 3 == 0:
            self.field.points = field.astype(np.float32)
