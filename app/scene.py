"""The 3-D scene: the arm and its ghost, trails, desired path, goal gizmo and arrows.

The arms are drawn from Pinocchio's joint placements (see :mod:`app.kinematics`): one
scene frame per geometry-carrying joint, meshes hung under it once; each frame only the
joint frames move, all inside one ``server.atomic()`` batch.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable

import numpy as np
import viser

import gyrodemo as gd
from gyrodemo.rotations import wxyz_from_matrix

from .inbound import Gate
from .kinematics import LinkPoser
from .meshes import visual_parts
from .snapshot import ArmView, Snapshot

GHOST_RGB = (60, 120, 255)
GHOST_OPACITY = 0.4
ARROW_RGB = {  # velocity, APE, damping, gyroscopic
    "velocity": (30, 30, 30),
    "ape": (40, 160, 60),
    "damping": (150, 90, 200),
    "gyro": (230, 60, 40),
}
ARROW_SCALE = {"velocity": 0.6, "ape": 0.04, "damping": 0.04, "gyro": 0.04}
"""World length per unit: m per (m/s) for velocity, m per N for forces."""
ARROW_MAX_M = 0.35
VFOV_RAD = 1.309
"""viser's default vertical field of view (75 deg)."""
ASPECT = 0.83
"""Width / height of the 3-D view between the two docked panels at 1600 x 900."""
LINK_RADIUS_M = 0.1
FRAME_FILL = 0.62
"""Half the view the workspace fills (margin for the ghost's bow and the gizmo)."""
FRAME_MID_Y = -0.12
"""Where the workspace sits vertically (NDC): a little low, clear of the top-left toast."""
TRAIL_DEV_RED_M = 0.05
"""Path deviation drawn fully red."""


@dataclasses.dataclass
class Display:
    """What to show (read from the panel's toggles each frame)."""

    ghost: bool = True
    trails: bool = True
    path: bool = True
    field: bool = False
    forces: bool = True


def ground_height(robot: gd.Robot) -> float:
    """Z of the floor grid: the WAM's base plate lies 0.346 m below its shoulder frame."""
    if robot.name.startswith("wam"):
        return -0.346
    return -0.05 if robot.planar else 0.0


def _workspace_points(snap: Snapshot) -> np.ndarray:
    # links are bulky around their joint origins: pad each joint by a link radius
    pad = LINK_RADIUS_M * np.vstack([np.eye(3), -np.eye(3)])
    joints = (snap.main.joint_position[:, None, :] + pad[None]).reshape(-1, 3)
    return np.vstack([joints, snap.main.ee[None], snap.goal[None], snap.path.reshape(-1, 3)])


def workspace(snap: Snapshot) -> tuple[np.ndarray, float]:
    """Centre and radius [m] of what the class must see: the arm, start, goal and path."""
    pts = _workspace_points(snap)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return 0.5 * (lo + hi), max(0.2, 0.5 * float(np.linalg.norm(hi - lo)))


def gizmo_size(snap: Snapshot) -> float:
    """Goal gizmo handle length [m]: a quarter of the workspace radius, within 0.1-0.22."""
    return float(np.clip(0.25 * workspace(snap)[1], 0.1, 0.22))


def camera_view(
    snap: Snapshot, vfov_rad: float = VFOV_RAD, aspect: float = ASPECT
) -> tuple[np.ndarray, np.ndarray]:
    """(look_at, eye) that fit the workspace's projection in the view.

    Planar arms are seen from above at an angle; 3-D arms from the side of the desired
    line (broadside, so a bow off it shows), a little from above, from the side the line
    is on, so the arm does not hide it.
    """
    centre, radius = workspace(snap)
    if snap.robot.planar:
        view = np.array([0.0, -0.6, 1.0])
    else:
        view = np.array([1.0, -1.25, 0.0])
        if len(snap.path) >= 2:
            u = snap.path[-1] - snap.path[0]
            side = np.array([u[1], -u[0], 0.0])
            if np.linalg.norm(side) > 0.05:
                side /= np.linalg.norm(side)
                base = snap.main.joint_position[0]
                away = 0.5 * (snap.path[0] + snap.path[-1]) - base
                view = side if side @ away >= 0 else -side
        view = view / np.linalg.norm(view) + np.array([0.0, 0.0, 0.6])
    view = view / np.linalg.norm(view)
    pts = _workspace_points(snap)
    tan_v = math.tan(vfov_rad / 2)
    tan_h = tan_v * aspect
    look_at, distance = centre, radius / math.sin(min(vfov_rad / 2, math.atan(tan_h)))
    right = np.cross(-view, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, -view)
    for _ in range(6):  # perspective: near points spread, so fit the projection itself
        eye = look_at + view * distance
        rel = pts - eye
        depth = np.maximum(rel @ -view, 1e-3)
        x, y = (rel @ right) / depth / tan_h, (rel @ up) / depth / tan_v
        mid_x, mid_y = 0.5 * (x.max() + x.min()), 0.5 * (y.max() + y.min())
        look_at = (
            look_at
            + right * mid_x * distance * tan_h
            + up * (mid_y - FRAME_MID_Y) * distance * tan_v
        )
        extent = max(0.5 * (x.max() - x.min()), 0.5 * (y.max() - y.min()))
        distance *= float(np.clip(extent / FRAME_FILL, 0.5, 2.0))
    return look_at, look_at + view * distance


def _deviation_colors(dev: np.ndarray) -> np.ndarray:
    s = np.clip(dev / TRAIL_DEV_RED_M, 0.0, 1.0)[:, None]
    green, red = np.array([20, 170, 70]), np.array([220, 40, 30])
    return ((1 - s) * green + s * red).astype(np.uint8)


def _segments(points: np.ndarray) -> np.ndarray:
    if len(points) < 2:
        return np.zeros((1, 2, 3), dtype=np.float32)
    return np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)


DRAG_HOLD_S = 0.5
"""A gizmo its presenter moved this recently is not moved to the class goal."""


@dataclasses.dataclass
class _Gizmo:
    handle: viser.TransformControlsHandle
    dragged_at: float = -1e9


class Scene:
    """Owns every scene node; :meth:`build` per robot, :meth:`draw` per frame.

    Args:
        server: The viser server.
        on_goal: Called with (position (3,), rotation (3, 3)) when a client drags the goal;
            the position is already clamped onto the robot's reach.
        gate: The inbound gate; it is told the goal gizmo's bound.

    """

    def __init__(
        self,
        server: viser.ViserServer,
        on_goal: Callable[[np.ndarray, np.ndarray], None],
        gate: Gate | None = None,
    ) -> None:
        self.server = server
        self.on_goal = on_goal
        self.gate = gate
        self._snap: Snapshot | None = None
        self._gizmos: dict[int, _Gizmo] = {}
        self._presenting: dict[int, viser.ClientHandle] = {}
        self._gizmo_lock = threading.Lock()
        self.version = -1
        self._frames: dict[str, list[viser.FrameHandle]] = {"arm": [], "ghost": []}
        self._frame_count = 0
        server.scene.set_up_direction("+z")
        server.scene.configure_default_lights()

    # ------------------------------------------------------------------ building
    def build(self, snap: Snapshot) -> None:
        """(Re)create every node for the snapshot's robot and scenario."""
        scene, robot = self.server.scene, snap.robot
        scene.reset()
        scene.world_axes.visible = False
        z0 = ground_height(robot)
        self.grid = scene.add_grid(
            "/ground",
            width=3.0,
            height=3.0,
            cell_size=0.1,
            section_size=0.5,
            position=(0.0, 0.0, z0),
            plane_color=(245, 245, 240),
            plane_opacity=0.6,
        )
        joint_ids = LinkPoser(robot).joint_ids
        parts = visual_parts(robot.visual_model)
        self._frames = {
            "arm": self._add_arm("/arm", joint_ids, parts, ghost=False),
            "ghost": self._add_arm("/ghost", joint_ids, parts, ghost=True),
        }
        self.trail = scene.add_line_segments(
            "/trail/main",
            _segments(np.zeros((0, 3))),
            (20, 170, 70),
            thickness=4.0,
            thickness_units="screen",
        )
        self.trail_ghost = scene.add_line_segments(
            "/trail/ghost",
            _segments(np.zeros((0, 3))),
            GHOST_RGB,
            thickness=3.0,
            thickness_units="screen",
        )
        self.path = scene.add_line_segments(
            "/path", _segments(snap.path), (240, 160, 0), thickness=3.0, thickness_units="screen"
        )
        self._path_drawn = snap.path.copy()
        self._trails_drawn: dict[str, int] = {}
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
            (240, 160, 0),
            shaft_radius=0.002,
            head_radius=0.007,
            head_length=0.014,
            visible=False,
        )
        self.cup = scene.add_cylinder(
            "/cup",
            radius=0.035,
            height=0.08,
            color=(250, 250, 250),
            visible=snap.scenario.orientation == "axis",
        )
        self.badge = scene.add_label(
            "/goal/badge", "out of reach", position=(0.0, 0.0, 0.08), visible=not snap.reachable
        )
        self._frame_camera(snap)
        self._snap = snap
        with self._gizmo_lock:
            presenting = list(self._presenting.values())
        for client in presenting:  # the robot changed: new limits, size, rotations
            self._make_gizmo(client, snap)
        self.version = snap.version

    def _add_arm(self, root: str, joint_ids: list[int], parts, ghost: bool):
        scene = self.server.scene
        frames = [scene.add_frame(f"{root}/j{j}", show_axes=False) for j in joint_ids]
        index = {j: k for k, j in enumerate(joint_ids)}
        for i, part in enumerate(parts):
            name = f"{root}/j{part.joint_id}/g{i}"
            pose = {"wxyz": part.wxyz, "position": part.position}
            k = index[part.joint_id]
            if ghost:
                scene.add_mesh_simple(
                    name,
                    part.mesh.vertices,
                    part.mesh.faces,
                    color=GHOST_RGB,
                    opacity=GHOST_OPACITY,
                    cast_shadow=False,
                    **pose,
                )
            elif part.textured:
                scene.add_mesh_trimesh(name, part.mesh, **pose)
            else:
                rgb = (200, 205, 215) if k % 2 == 0 else (70, 80, 100)
                if part.rgba[:3] != (0.3499999940395355, 0.3499999940395355, 0.3799999952316284):
                    r, g, b = (int(255 * c) for c in part.rgba[:3])
                    rgb = (r, g, b)
                scene.add_mesh_simple(name, part.mesh.vertices, part.mesh.faces, color=rgb, **pose)
        return frames

    def _add_goal(self, snap: Snapshot) -> None:
        """The goal as everyone sees it: a passive marker (ball, axis, badge) at ``/goal``.

        A presenter's own gizmo, also named ``/goal`` but in that client's scope, shadows
        the marker for that presenter only, and the marker's children ride on it.
        """
        size = gizmo_size(snap)
        self.marker = self.server.scene.add_frame(
            "/goal",
            show_axes=False,
            position=snap.goal,
            wxyz=wxyz_from_matrix(snap.goal_rotation),
        )
        self._marker_goal = (snap.goal.copy(), snap.goal_rotation.copy())
        self.server.scene.add_icosphere("/goal/ball", radius=0.11 * size, color=(240, 160, 0))
        if snap.scenario.orientation == "axis":
            self.server.scene.add_arrows(
                "/goal/axis",
                np.array([[[0, 0, 0], [0, 0, 0.67 * size]]]),
                (240, 160, 0),
                shaft_radius=0.022 * size,
                head_radius=0.067 * size,
                head_length=0.14 * size,
            )

    # ----------------------------------------------------------- presenters' gizmos
    def add_gizmo(self, client: viser.ClientHandle) -> None:
        """Give a presenter a goal gizmo of its own; drags move the class's goal.

        Before the first :meth:`build` the gizmo is made by that build.
        """
        with self._gizmo_lock:
            self._presenting[client.client_id] = client
        if self._snap is not None:
            self._make_gizmo(client, self._snap)

    def _make_gizmo(self, client: viser.ClientHandle, snap: Snapshot) -> None:
        with self._gizmo_lock:
            old = self._gizmos.pop(client.client_id, None)
        if old is not None:
            old.handle.remove()
        planar = snap.robot.planar
        planar_pose = snap.scenario.orientation == "planar"
        rot = snap.scenario.orientation in ("full", "axis") or planar_pose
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
        gizmo = _Gizmo(handle)
        if self.gate is not None:
            self.gate.gizmo("/goal", reach.bound(), owner=client.client_id)

        @handle.on_update
        def _(event: viser.TransformControlsEvent) -> None:
            gizmo.dragged_at = time.monotonic()
            g = event.target
            dragged = np.array(g.position, dtype=float)
            goal = reach.clamp(dragged)
            if np.linalg.norm(goal - dragged) > 1e-4:
                g.position = goal  # show the presenter where the goal really is
            self.on_goal(goal, gd.rotations.matrix_from_wxyz(g.wxyz))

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
            gizmos = list(self._gizmos.values())
        for gizmo in gizmos:
            if now - gizmo.dragged_at < DRAG_HOLD_S:
                continue  # its presenter is dragging it: do not fight the hand
            if not np.allclose(gizmo.handle.position, goal, atol=1e-4):
                gizmo.handle.position = goal
            gizmo.handle.wxyz = wxyz

    def _frame_camera(self, snap: Snapshot) -> None:
        """Every viewer's camera onto the arm's workspace: start, goal, path and the arm."""
        centre, eye = camera_view(snap)
        cam = self.server.initial_camera
        cam.position, cam.look_at = eye, centre
        for client in self.server.get_clients().values():
            try:
                # position first: viser's position setter drags look_at along with it
                client.camera.position = eye
                client.camera.look_at = centre
            except AssertionError:  # a client that has not reported its camera yet
                pass

    # ------------------------------------------------------------------ drawing
    def draw(self, snap: Snapshot, show: Display) -> None:
        """Move every node to the snapshot, in one atomic batch."""
        self._frame_count += 1
        with self.server.atomic():
            self._pose_arm(self._frames["arm"], snap.main)
            for f in self._frames["ghost"]:
                f.visible = show.ghost
            if show.ghost:
                self._pose_arm(self._frames["ghost"], snap.ghost)
            if self._frame_count % 3 == 0:  # 10 Hz: trails are the bulk of the bytes
                self._draw_trails(snap, show)
            if not np.array_equal(snap.path, self._path_drawn):
                self.path.points = _segments(snap.path)
                self._path_drawn = snap.path.copy()
            self.path.visible = show.path
            self._draw_arrows(snap, show)
            self.cup.visible = snap.scenario.orientation == "axis"
            if self.cup.visible:
                self.cup.position = snap.main.ee + snap.main.R[:, 2] * 0.06
                self.cup.wxyz = wxyz_from_matrix(snap.main.R)
            self.badge.visible = not snap.reachable
            self._follow_goal(snap)
        self._snap = snap

    @staticmethod
    def _pose_arm(frames: list[viser.FrameHandle], arm: ArmView) -> None:
        for f, q, p in zip(frames, arm.joint_wxyz, arm.joint_position):
            f.wxyz, f.position = q, p

    def _draw_trails(self, snap: Snapshot, show: Display) -> None:
        """Send a trail only when it changed (an arm at rest costs nothing)."""
        self.trail.visible = show.trails
        self.trail_ghost.visible = show.trails and show.ghost
        drawn = self._trails_drawn
        if not show.trails:
            drawn.clear()
            return
        tr = snap.main.trail
        if drawn.get("main") != snap.main.trail_version:
            drawn["main"] = snap.main.trail_version
            seg_colors = _deviation_colors(tr[:, 3]) if len(tr) >= 2 else np.zeros((2, 3), np.uint8)
            self.trail.points = _segments(tr[:, :3])
            self.trail.colors = np.stack([seg_colors[:-1], seg_colors[1:]], axis=1)
        if not show.ghost:
            drawn.pop("ghost", None)
        elif drawn.get("ghost") != snap.ghost.trail_version:
            drawn["ghost"] = snap.ghost.trail_version
            self.trail_ghost.points = _segments(snap.ghost.trail[:, :3])

    def _draw_arrows(self, snap: Snapshot, show: Display) -> None:
        self.arrows.visible = show.forces and bool(snap.forces)
        if self.arrows.visible:
            ends = []
            for kind in ARROW_RGB:
                vec = snap.forces[kind] * ARROW_SCALE[kind]
                n = float(np.linalg.norm(vec))
                if n > ARROW_MAX_M:
                    vec = vec * (ARROW_MAX_M / n)
                ends.append([snap.main.ee, snap.main.ee + vec])
            self.arrows.points = np.asarray(ends, dtype=np.float32)
        field = snap.field
        self.field.visible = show.field and field is not None and len(field) > 0
        if field is not None and self.field.visible and self._frame_count % 3 == 0:
            self.field.points = field.astype(np.float32)
