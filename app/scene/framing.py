"""Camera framing, pure NumPy: what the view must hold, and where the camera goes.

From a snapshot of the run (the arm at its start and goal, the desired path, the trails, the
goal) this finds the points the view must hold, the direction to look from (the one from
which the arm hides least of the path, by :mod:`.arm_surface`), and the camera (eye,
look-at) that fits them into a canvas of a given aspect: a phone's band above viser's
control sheet, a projector's view between the docked panels. Nothing here talks to viser.
"""

from __future__ import annotations

import math
import threading

import numpy as np

import gyrodemo as gd
from gyrodemo.orientations.base import GoalKind
from gyrodemo.paths.strokes import plane_axes

from ..live.kinematics import LinkPoser, follow
from ..live.snapshot import Snapshot
from .arm_surface import arm_surface, hidden_share, moving_surface

VFOV_RAD = 1.309
"""viser's default vertical field of view (75 deg)."""
MAIN_WIDTH_PX = 384
"""The control panel: viser's "large" control width, 24 em (the 3-D view has the rest)."""

ASPECT = 0.83
"""Width / height of the 3-D view between the two docked panels at 1600 x 900."""
PHONE_ASPECT = 0.7
"""Canvas width / height below which a canvas is a phone's (390×844: 0.46); a tablet
upright (768×1024: 0.75) or a projector is not."""
PHONE_SHOWN = 0.4
"""The fraction of a phone's canvas, from the top, that viser's control sheet leaves.

viser's mobile sheet is fixed to the bottom and grows with its contents up to 60 % of the
height (its ``maxHeight``), so only the top 40 % is always free: a question's answers or an
open folder must not push the sheet over the arm."""
CENTRING_STEPS = 40
"""Bisection steps that centre a camera fit's other extent (to 1e-12 of its range)."""
FRAME_FILL = 0.62
"""Half the view the workspace fills (margin for the ghost's bow and the gizmo)."""
FRAME_MID_Y = -0.12
"""Where the workspace sits vertically (NDC): a little low, clear of the top-left toast.

Not on a phone, where the band's bottom is viser's control sheet: there it is centred."""
ELEVATION_RAD = math.atan(0.6)
"""The 3-D arms' preferred camera elevation (31 deg)."""
TRAIL_FRAME_POINTS = 200
"""At most this many points of each trail enter the framing."""


def ground_height(robot: gd.Robot) -> float:
    """Z of the floor grid: the WAM's base plate lies 0.346 m below its shoulder frame."""
    if robot.name in ("wam4", "wam7"):  # (not an operator's arm that happens to be named so)
        return -0.346
    return -0.05 if robot.planar else 0.0


def goal_kind(snap: Snapshot) -> GoalKind:
    """What the orientation goal is (none, rotation, axis, angle): it shapes the gizmo."""
    return gd.orientation_mode(snap.scenario.orientation).goal_kind


def goal_matters(sc: gd.Scenario) -> bool:
    """False under the joint-space law: it steers joint velocities, there is no goal or path."""
    return sc.law != "joint"


def writes(sc: gd.Scenario) -> bool:
    """True when the run writes a word: the class watches the word, read from its front."""
    return sc.law != "joint" and sc.path == "strokes"


WRITING_TURN_DEG = 45.0
"""How far from the writing plane's normal the camera may turn to see past the arm."""


def _reach_points(snap: Snapshot) -> np.ndarray:
    """Where the end effector may wander (joint law): the reach circle, or the ball's poles."""
    reach = snap.reach
    if reach.planar:
        a = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
        ring = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
        return reach.centre + reach.outer * ring
    return reach.centre + reach.outer * np.vstack([np.eye(3), -np.eye(3)])


def _thin(points: np.ndarray, n: int) -> np.ndarray:
    return points if len(points) <= n else points[np.linspace(0, len(points) - 1, n).astype(int)]


def _workspace_points(
    snap: Snapshot, trails: bool = False, way: np.ndarray | None = None
) -> np.ndarray:
    # the arm as drawn: its moving links' own surface (a desk arm's jaws, a wrist's bulk)
    arm = snap.main
    joints = [arm.joint_position, moving_surface(snap.robot, arm.joint_wxyz, arm.joint_position)]
    if way is not None:
        joints.append(way)
    if goal_matters(snap.scenario):
        task = np.vstack([snap.goal[None], snap.path.reshape(-1, 3)])
    else:
        task = _reach_points(snap)
    pts = [*joints, snap.main.ee[None], task]
    if trails:
        pts += [_thin(arm.trail[:, :3], TRAIL_FRAME_POINTS) for arm in (snap.main, snap.ghost)]
    return np.vstack(pts)


def workspace(
    snap: Snapshot, trails: bool = False, way: np.ndarray | None = None
) -> tuple[np.ndarray, float]:
    """Centre and radius [m] of what the class must see.

    Args:
        snap: The run: the arm, its start and, unless the law is joint-space, goal and path
            (joint law: the end effector's reach instead).
        trails: Also the two arms' trails as they are now.
        way: Points of the arm on its way to the goal and at it (n, 3) [m]: its joints
            (:func:`joints_on_the_way`) or its surface there (:func:`arm_on_the_way`),
            which may reach beyond its start pose.

    """
    pts = _workspace_points(snap, trails, way)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return 0.5 * (lo + hi), max(0.2, 0.5 * float(np.linalg.norm(hi - lo)))


def gizmo_size(snap: Snapshot) -> float:
    """Goal gizmo handle length [m]: a quarter of the workspace radius, within 0.05-0.22.

    The same share of the screen on every arm: a desk arm's is 7 cm, not a metre arm's.
    """
    return float(np.clip(0.25 * workspace(snap)[1], 0.05, 0.22))


CUP_RADIUS_M, CUP_HEIGHT_M, CUP_OFFSET_M = 0.035, 0.08, 0.06
"""The held cup on an arm of :data:`CUP_FULL_SIZE_M` or more: radius, height, and how far
along the tool axis its centre sits from the end effector."""
CUP_FULL_SIZE_M = 0.6
"""Workspace radius [m] from which the cup is drawn full size (the WAM's is 0.65)."""


def cup_size(snap: Snapshot) -> tuple[float, float, float]:
    """(radius, height, offset) [m] of the held cup: in proportion to a smaller arm.

    A 7 cm cup fits a metre-scale arm's wrist; a desk arm (27 cm workspace radius) holds
    one of its own size, not one as wide as its forearm is long.
    """
    scale = min(1.0, workspace(snap)[1] / CUP_FULL_SIZE_M)
    return CUP_RADIUS_M * scale, CUP_HEIGHT_M * scale, CUP_OFFSET_M * scale


def _along(path: np.ndarray, n: int = 40) -> np.ndarray:
    """``n`` points evenly spaced along a polyline (n, 3)."""
    if len(path) < 2:
        return path.reshape(-1, 3)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    if s[-1] <= 0.0:
        return path[:1]
    at = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(at, s, path[:, i]) for i in range(3)], axis=1)


def _preferred_azimuth(snap: Snapshot) -> float:
    """Broadside to the desired line (so a bow off it shows), from the side the line is on."""
    view = np.array([1.0, -1.25, 0.0])
    if len(snap.path) >= 2 and goal_matters(snap.scenario):
        u = snap.path[-1] - snap.path[0]
        side = np.array([u[1], -u[0], 0.0])
        if np.linalg.norm(side) > 0.05:
            away = 0.5 * (snap.path[0] + snap.path[-1]) - snap.main.joint_position[0]
            view = side if side @ away >= 0 else -side
    return math.atan2(view[1], view[0])


def _direction(azimuth: float, elevation: float) -> np.ndarray:
    c = math.cos(elevation)
    return np.array([c * math.cos(azimuth), c * math.sin(azimuth), math.sin(elevation)])


def _poses_on_the_way(snap: Snapshot) -> list[tuple[np.ndarray, np.ndarray]]:
    """Joint poses (wxyz, position): now, and a third, two thirds and all the way along.

    The later ones by inverse kinematics (:func:`follow`) from the scenario's start.
    """
    robot, sc = snap.robot, snap.scenario
    poses = [(snap.main.joint_wxyz, snap.main.joint_position)]
    q0 = np.asarray(sc.q0, dtype=float) if sc.q0 else robot.q_home
    if q0.shape != (robot.nq,):
        return poses
    poser = LinkPoser(robot)
    points = _along(snap.path, 4)[1:]
    return poses + [poser.poses(q) for q in follow(robot, q0, points)]


def joints_on_the_way(snap: Snapshot) -> np.ndarray:
    """Joint positions (n, 3) [m] of the arm now, on its way along the path and at the goal.

    The arm at its goal pose may stand where its start pose does not (an elbow swung out):
    the camera frames these too. Under the joint-space law there is no path: the pose now.
    """
    if not goal_matters(snap.scenario):
        return snap.main.joint_position
    return np.vstack([position for _, position in _poses_on_the_way(snap)])


def arm_on_the_way(snap: Snapshot, poses: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """The arm's joints and moving surface at each of ``poses`` (n, 3) [m], for framing."""
    points = [position for _, position in poses]
    points += [moving_surface(snap.robot, wxyz, position) for wxyz, position in poses]
    return np.vstack(points)


def view_direction(
    snap: Snapshot, poses: list[tuple[np.ndarray, np.ndarray]] | None = None
) -> np.ndarray:
    """Unit vector from what the class watches toward the camera.

    Planar arms are seen from above at an angle. 3-D arms from the side of the desired line,
    a little from above. Among views up to 90 deg around and 15-65 deg up, the one that
    hides least of the path behind the arm's surface, at the start and at poses the arm
    will pass through, with a small price on turning away from the preferred broadside
    view at 31 deg up. The search takes about 0.1 s of the server's interpreter, so its
    answer is remembered for the last :data:`VIEWS_KEPT` scenes (the same arm, path, goal
    and poses: the same view).
    """
    if snap.robot.planar:
        view = np.array([0.0, -0.6, 1.0])
        return view / np.linalg.norm(view)
    key = _view_key(snap, poses)
    with _VIEWS_LOCK:
        known = _VIEWS.get(key)
    if known is not None and known[0] is snap.robot.visual_model:
        return known[1].copy()
    view = np.array(_least_hiding_view(snap, poses), dtype=float)
    with _VIEWS_LOCK:
        if len(_VIEWS) >= VIEWS_KEPT:
            _VIEWS.pop(next(iter(_VIEWS)))
        _VIEWS[key] = (snap.robot.visual_model, view)
    return view.copy()


VIEWS_KEPT = 64
"""Scene builds whose chosen view direction is remembered (the oldest goes first)."""

_VIEWS: dict[tuple[object, ...], tuple[object, np.ndarray]] = {}
_VIEWS_LOCK = threading.Lock()


def _view_key(
    snap: Snapshot, poses: list[tuple[np.ndarray, np.ndarray]] | None
) -> tuple[object, ...]:
    """Everything :func:`view_direction` reads: the same key, the same view."""
    sc = snap.scenario
    given = None if poses is None else tuple(a.tobytes() + b.tobytes() for a, b in poses)
    return (
        snap.robot.name,
        writes(sc),
        goal_matters(sc),
        tuple(sc.q0) if sc.q0 else None,
        np.asarray(snap.goal, dtype=float).tobytes(),
        np.asarray(snap.path, dtype=float).tobytes(),
        np.asarray(snap.main.joint_position, dtype=float).tobytes(),
        np.asarray(snap.main.joint_wxyz, dtype=float).tobytes(),
        given,
    )


def _least_hiding_view(
    snap: Snapshot, poses: list[tuple[np.ndarray, np.ndarray]] | None
) -> np.ndarray:
    """:func:`view_direction`'s search for a 3-D arm (about 0.1 s: remembered by key)."""
    az0 = _preferred_azimuth(snap)
    widest = 90.0
    if writes(snap.scenario):  # from in front of the word, so it reads left to right
        _, _, normal = plane_axes(snap.goal, planar=False)
        az0, widest = math.atan2(normal[1], normal[0]), WRITING_TURN_DEG
    if not goal_matters(snap.scenario) or len(snap.path) < 2:
        return _direction(az0, ELEVATION_RAD)
    turns = np.radians(np.arange(-widest, widest + 1.0, 15.0))
    ups = ELEVATION_RAD + np.radians(np.arange(-20.0, 31.0, 10.0))
    turn, up = (a.ravel() for a in np.meshgrid(turns, ups))
    views = np.stack([_direction(az0 + t, e) for t, e in zip(turn, up)])
    targets = np.vstack([_along(snap.path, 25), snap.goal[None]])
    hidden = np.mean(
        [
            hidden_share(targets, arm_surface(snap.robot, wxyz, pos), views)
            for wxyz, pos in (poses if poses is not None else _poses_on_the_way(snap))
        ],
        axis=0,
    )
    cost = hidden + 0.3 * (turn / (0.5 * np.pi)) ** 2 + 0.2 * ((up - ELEVATION_RAD) / 0.5) ** 2
    return views[int(np.argmin(cost))]


def fit_view(
    points: np.ndarray,
    view: np.ndarray,
    vfov_rad: float = VFOV_RAD,
    aspect: float = ASPECT,
    shown_top: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """(look_at, eye) looking along ``-view`` so that ``points`` fill the canvas.

    The projection's larger half-extent ends at :data:`FRAME_FILL` of the view, its middle
    at :data:`FRAME_MID_Y` (normalised device coordinates), both of the band shown; the
    other extent is centred. Solved exactly, not iterated: with the camera's orientation
    fixed, "every point left of the box's right edge" is one linear bound on the eye per
    edge (the edge's plane through the eye has every point on its inner side), so the
    eye that makes the points touch two opposite edges follows from two equations.

    Args:
        points: What must be in view (n, 3) [m].
        view: Unit vector toward the eye.
        vfov_rad: Vertical field of view.
        aspect: Canvas width / height.
        shown_top: The fraction of the canvas height, from its top, left to the 3-D view
            (a phone's control sheet covers the rest): the points fill that band.

    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    forward = -np.asarray(view, dtype=float)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-6:  # straight down: image up is +y
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    band_mid_y = FRAME_MID_Y if shown_top >= 1.0 else 0.0  # a phone's band: centred
    band_mid = 1.0 - shown_top * (1.0 - band_mid_y)
    tan_v = math.tan(vfov_rad / 2)
    tan_h = tan_v * aspect
    boxes = (  # (image axis, its tangent, box low, box high) in normalised coordinates
        (right, tan_h, -FRAME_FILL, FRAME_FILL),
        (up, tan_v, band_mid - FRAME_FILL * shown_top, band_mid + FRAME_FILL * shown_top),
    )
    # per image axis: the eye's depth coordinate that makes the points touch both edges,
    # and its lateral coordinate's bounds at a given depth (see _edge_bounds)
    depths = [_touching_depth(pts, axis, t, lo, hi, forward) for axis, t, lo, hi in boxes]
    eye_forward = min(depths)  # the farther back of the two, so both extents fit
    eye = forward * eye_forward
    for axis, t, lo, hi in boxes:
        low, high = _edge_bounds(pts, axis, t, lo, hi, forward, eye_forward)
        eye = eye + axis * _centred(pts @ axis, pts @ forward - eye_forward, t, lo, hi, low, high)
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    distance = max(float((centre - eye) @ forward), 1e-3)
    return eye + forward * distance, eye


def _centred(
    along: np.ndarray,
    depth: np.ndarray,
    tan: float,
    lo: float,
    hi: float,
    low: float,
    high: float,
) -> float:
    """The eye's coordinate in ``[low, high]`` that centres the projection in ``[lo, hi]``.

    ``along``, ``depth``: the points' coordinates along the axis and ahead of the eye.
    Moving the eye along the axis moves every projection the other way, so the middle of
    the projection falls monotonically: bisection finds where it is the box's middle.
    """
    goal = 0.5 * (lo + hi)
    for _ in range(CENTRING_STEPS):
        mid = 0.5 * (low + high)
        ndc = (along - mid) / depth / tan
        if 0.5 * (ndc.max() + ndc.min()) > goal:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


def _edge_planes(
    pts: np.ndarray, axis: np.ndarray, tan: float, lo: float, hi: float, forward: np.ndarray
) -> tuple[float, float]:
    """(m_hi, m_lo): the eye needs ``e_a - hi*tan*e_f >= m_hi`` and ``lo*tan*e_f - e_a >= m_lo``.

    ``e_a``, ``e_f``: the eye's coordinates along ``axis`` and ``forward``. A point's
    normalised coordinate ``(p - eye)·axis / ((p - eye)·forward) / tan`` is at most ``hi``
    when ``p·(axis - hi*tan*forward) <= eye·(same)``, and at least ``lo`` likewise.
    """
    m_hi = float(np.max(pts @ (axis - hi * tan * forward)))
    m_lo = float(np.max(pts @ (lo * tan * forward - axis)))
    return m_hi, m_lo


def _touching_depth(
    pts: np.ndarray, axis: np.ndarray, tan: float, lo: float, hi: float, forward: np.ndarray
) -> float:
    """The eye's ``forward`` coordinate at which the points touch both edges of one axis."""
    m_hi, m_lo = _edge_planes(pts, axis, tan, lo, hi, forward)
    return (m_hi + m_lo) / ((lo - hi) * tan)


def _edge_bounds(
    pts: np.ndarray,
    axis: np.ndarray,
    tan: float,
    lo: float,
    hi: float,
    forward: np.ndarray,
    eye_forward: float,
) -> tuple[float, float]:
    """The eye's coordinate along ``axis`` that keeps the points in the box, as an interval."""
    m_hi, m_lo = _edge_planes(pts, axis, tan, lo, hi, forward)
    return m_hi + hi * tan * eye_forward, lo * tan * eye_forward - m_lo


def camera_view(
    snap: Snapshot,
    vfov_rad: float = VFOV_RAD,
    aspect: float = ASPECT,
    view: np.ndarray | None = None,
    trails: bool = False,
    way: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(look_at, eye) that fit the workspace's projection in the view.

    A portrait canvas narrower than :data:`PHONE_ASPECT` is a phone's, whose lower part
    viser's control sheet covers: the workspace fills the top :data:`PHONE_SHOWN` of it.

    Args:
        snap: The run to frame (see :func:`workspace`).
        vfov_rad: Vertical field of view.
        aspect: Canvas width / height.
        view: Direction toward the eye; default :func:`view_direction`.
        trails: Fit the trails as they are now too.
        way: The arm's joints on its way to the goal (see :func:`workspace`).

    """
    if view is None:
        view = view_direction(snap)
    shown = PHONE_SHOWN if aspect < PHONE_ASPECT else 1.0
    return fit_view(_workspace_points(snap, trails, way), view, vfov_rad, aspect, shown)
