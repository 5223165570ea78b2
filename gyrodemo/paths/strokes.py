"""Writing: a path of line and arc segments whose APE goal steps from waypoint to waypoint.

The thesis (Ch. 5) proposes breaking a complicated path into primal shapes and steering along
each with its own desired velocity field. Here the shapes are the strokes of a word in the
single-stroke font of :mod:`gyrodemo.font`, joined by pen-up moves, with a pen-up approach
from where the end effector starts. Each segment is a line or a circular arc; arcs longer
than :data:`MAX_ARC_DEG` are cut into shorter ones, so each waypoint lies no more than 45°
round an arc from the last.

The field is the active segment's, a unit vector along its direction of travel that turns
back toward it with distance z from it (z in metres, including any distance off the
writing plane):

    v̄ = (t − ρ_s z) / √(1 + ρ_s² ‖z‖²),

with t the line's direction or the arc's tangent at the nearest point. The APE pulls toward
the active segment's end (:func:`attractor`), and the path moves on to the next segment once
the hand has reached that end or passed it. "Reached" is within ``waypoint_radius`` times
the cosine of the turn to the next segment (at most a quarter of the segment's length): a
smooth continuation switches early and keeps its speed, a sharp corner or a reversal (up a
stem and back down it) only when the hand gets there. "Passed" is beyond the end along a
line, or round an arc past its sweep. It never goes back. Each switch moves the APE's
goal, so it changes the potential energy by a jump that the energy accounting books as the
switch's work (:mod:`gyrodemo.waypoint_metrics`); between switches the energy only falls.

Placement: the word lies in the arm's plane for a planar arm, else in the vertical plane
at the goal across the line from the base, to be read from beyond it, facing the robot.
The goal is where the pen stops: the end of the last stroke, so dragging the goal moves
the whole word.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo import font
from gyrodemo.measures import segment_deviation
from gyrodemo.params import Param, Slider, Value
from gyrodemo.paths.base import Floats, evaluate

TEXT = Param(
    "text",
    "hello",
    1.0,
    float(font.MAX_TEXT),
    "",
    "The word to write: lower-case a-z and spaces.",
    chars=font.SUPPORTED,
)
X_HEIGHT = Param(
    "x_height",
    0.05,
    0.005,
    0.5,
    "m",
    "Height of an x (ascenders reach twice it).",
    slider=Slider("x-height [m]", 0.01, 0.15, 0.005),
)
STROKE_RHO = Param(
    "stroke_rho",
    300.0,
    0.0,
    10000.0,
    "1/m",
    "How hard the stroke field points back at the stroke, per metre off it.",
    slider=Slider("stroke rho [1/m]", 0.0, 1000.0, 10.0),
)
WAYPOINT_RADIUS = Param(
    "waypoint_radius",
    0.01,
    0.0,
    0.1,
    "m",
    "The APE goal moves on when the hand is this close to it (or has passed it).",
    slider=Slider("waypoint radius [m]", 0.0, 0.05, 0.001),
)

MAX_ARC_DEG = 45.0
"""Arcs are cut into pieces of at most this sweep: the APE's pull toward a piece's end then
stays within 22.5° of the arc's tangent."""
MAX_SEGMENTS = 240
"""Segments a path may hold (a 12-letter word needs about 130)."""

# params: [rho, count, active, radius, then per segment the _SEG entries below]
_RHO, _COUNT, _ACTIVE, _RADIUS, _HEAD = 0, 1, 2, 3, 4
# per segment: kind (0 line, 1 arc), ink, start (3), end (3), centre (3), normal (3),
# sweep (signed, rad), length, the radius within which its end counts as reached
_KIND, _INK, _START, _END, _CENTER, _NORMAL, _SWEEP, _LEN, _REACH = 0, 1, 2, 5, 8, 11, 14, 15, 16
_SEG = 17


@njit(cache=True)
def _at(fp: np.ndarray, i: int) -> tuple[float, float, float]:
    """Three entries of ``fp`` from ``i`` as a value (no allocation in the step)."""
    return fp[i], fp[i + 1], fp[i + 2]


@njit(cache=True)
def _passed(fp: np.ndarray, s: int, p: np.ndarray, dim: int) -> bool:
    """The hand at p has reached or passed the end of segment s.

    Points and parameters are zero beyond ``dim``, so every sum runs over three entries.
    """
    px, py, pz = p[0], p[1], p[2] if dim == 3 else 0.0
    ex, ey, ez = _at(fp, s + _END)
    if math.sqrt((px - ex) ** 2 + (py - ey) ** 2 + (pz - ez) ** 2) <= fp[s + _REACH]:
        return True
    ax, ay, az = _at(fp, s + _START)
    if fp[s + _KIND] == 0.0:
        along = (px - ax) * (ex - ax) + (py - ay) * (ey - ay) + (pz - az) * (ez - az)
        return along >= fp[s + _LEN] ** 2
    # an arc: the angle turned from its start, in its direction of travel, in [0, 2π)
    cx, cy, cz = _at(fp, s + _CENTER)
    nx, ny, nz = _at(fp, s + _NORMAL)
    r0x, r0y, r0z = ax - cx, ay - cy, az - cz
    r1x, r1y, r1z = px - cx, py - cy, pz - cz
    h = r1x * nx + r1y * ny + r1z * nz
    r1x, r1y, r1z = r1x - h * nx, r1y - h * ny, r1z - h * nz
    cross = (r0y * r1z - r0z * r1y) * nx + (r0z * r1x - r0x * r1z) * ny
    cross += (r0x * r1y - r0y * r1x) * nz
    dot = r0x * r1x + r0y * r1y + r0z * r1z
    sweep = fp[s + _SWEEP]
    turned = math.atan2(cross, dot) * (1.0 if sweep > 0.0 else -1.0)
    if turned < 0.0:
        turned += 2.0 * math.pi
    span = abs(sweep)
    return span <= turned <= span + 0.5 * (2.0 * math.pi - span)


@njit(cache=True)
def advance(fp: np.ndarray, p: np.ndarray, dim: int) -> int:
    """Move the active segment on while the hand has reached or passed its end."""
    last = int(fp[_COUNT]) - 1
    i = int(fp[_ACTIVE])
    while i < last and _passed(fp, _HEAD + _SEG * i, p, dim):
        i += 1
    fp[_ACTIVE] = i
    return i


@njit(cache=True)
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄(p) of the active segment into out[:dim]; advances the segment first."""
    if fp[_COUNT] < 1.0:
        return
    s = _HEAD + _SEG * advance(fp, p, dim)
    rho = fp[_RHO]
    px, py, pz = p[0], p[1], p[2] if dim == 3 else 0.0
    ax, ay, az = _at(fp, s + _START)
    if fp[s + _KIND] == 0.0:
        ex, ey, ez = _at(fp, s + _END)
        length = fp[s + _LEN]
        tx, ty, tz = (ex - ax) / length, (ey - ay) / length, (ez - az) / length
        along = (px - ax) * tx + (py - ay) * ty + (pz - az) * tz
        zx, zy, zz = px - ax - along * tx, py - ay - along * ty, pz - az - along * tz
    else:
        cx, cy, cz = _at(fp, s + _CENTER)
        nx, ny, nz = _at(fp, s + _NORMAL)
        dx, dy, dz = px - cx, py - cy, pz - cz
        h = dx * nx + dy * ny + dz * nz
        dx, dy, dz = dx - h * nx, dy - h * ny, dz - h * nz
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        if dist < 1e-12:  # at the centre: the radial direction of the start
            dx, dy, dz = ax - cx, ay - cy, az - cz
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        radius = math.sqrt((ax - cx) ** 2 + (ay - cy) ** 2 + (az - cz) ** 2)
        sign = 1.0 if fp[s + _SWEEP] > 0.0 else -1.0
        ux, uy, uz = dx / dist, dy / dist, dz / dist
        tx, ty, tz = (
            sign * (ny * uz - nz * uy),
            sign * (nz * ux - nx * uz),
            sign * (nx * uy - ny * ux),
        )
        gap = dist - radius
        zx, zy, zz = gap * ux + h * nx, gap * uy + h * ny, gap * uz + h * nz
    scale = 1.0 / math.sqrt(1.0 + rho * rho * (zx * zx + zy * zy + zz * zz))
    out[0] = (tx - rho * zx) * scale
    out[1] = (ty - rho * zy) * scale
    if dim == 3:
        out[2] = (tz - rho * zz) * scale


@njit(cache=True)
def attractor(fp: np.ndarray, goal: np.ndarray, dim: int, out: np.ndarray) -> None:
    """The APE's goal now: the end of the active segment (``goal`` when there is none)."""
    if fp[_COUNT] < 1.0:
        for k in range(dim):
            out[k] = goal[k]
        return
    s = _HEAD + _SEG * int(fp[_ACTIVE])
    for k in range(dim):
        out[k] = fp[s + _END + k]


def plane_axes(goal: np.ndarray, planar: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(right, up, normal): the writing plane's axes in task coordinates.

    Planar arms write in their plane (x, y), read from above; spatial arms in the vertical
    plane at the goal across the line from the base, read from beyond it (a class facing the
    robot, which writes on a pane between them): the normal points from the base toward the
    reader, and right × up = normal.
    """
    if planar:
        return np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    ahead = np.array([goal[0], goal[1], 0.0])
    if np.linalg.norm(ahead) < 1e-6:
        ahead = np.array([1.0, 0.0, 0.0])
    ahead /= np.linalg.norm(ahead)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(up, ahead)
    return right, up, ahead


def _split(segment: font.Segment) -> list[font.Segment]:
    """An arc cut into pieces of at most :data:`MAX_ARC_DEG`; a line as it is."""
    if segment.center is None:
        return [segment]
    pieces = max(1, math.ceil(abs(math.degrees(segment.sweep)) / MAX_ARC_DEG - 1e-9))
    if pieces == 1:
        return [segment]
    cu, cv = segment.center
    a0 = math.atan2(segment.start[1] - cv, segment.start[0] - cu)
    r, step = segment.radius, segment.sweep / pieces
    points = [segment.start]
    for i in range(1, pieces):
        a = a0 + i * step
        points.append((cu + r * math.cos(a), cv + r * math.sin(a)))
    points.append(segment.end)
    return [
        font.Segment(a, b, center=segment.center, ccw=segment.ccw, ink=segment.ink)
        for a, b in zip(points, points[1:])
    ]


class StrokesPath:
    """A word in strokes, from an approach move to the goal where the pen stops."""

    kind: ClassVar[str] = "strokes"
    params_declared: ClassVar[tuple[Param, ...]] = (TEXT, X_HEIGHT, STROKE_RHO, WAYPOINT_RADIUS)
    deviation_metric: ClassVar[str] = "max_contour_error_m"
    steers: ClassVar[bool] = True
    moves_goal: ClassVar[bool] = True
    """The APE's goal is the active waypoint (:func:`attractor`), not the scenario's goal."""

    def __init__(
        self,
        segments: Sequence[font.Segment],
        origin: np.ndarray,
        axes: tuple[np.ndarray, np.ndarray, np.ndarray],
        anchor: np.ndarray,
        dim: int,
        rho: float,
        radius: float,
    ):
        right, up, normal = axes
        placed = [self._place(s, origin, right, up, dim) for s in segments]
        approach_end = placed[0][0]
        rows: list[tuple[str, bool, np.ndarray, np.ndarray, np.ndarray | None, float]] = []
        if np.linalg.norm(approach_end - anchor) > 1e-9:
            rows.append(("line", False, anchor, approach_end, None, 0.0))
        for (start, end, center), seg in zip(placed, segments):
            kind = "line" if center is None else "arc"
            rows.append((kind, seg.ink, start, end, center, seg.sweep))
        if len(rows) > MAX_SEGMENTS:
            raise ValueError(f"a strokes path holds at most {MAX_SEGMENTS} segments")
        self.dim = dim
        self.segments = rows
        """(kind, ink, start, end, centre or None, sweep) in task coordinates."""
        self.params = np.zeros(_HEAD + _SEG * len(rows))
        self.params[_RHO], self.params[_COUNT], self.params[_RADIUS] = rho, len(rows), radius
        for i, (kind, ink, start, end, center, sweep) in enumerate(rows):
            at = _HEAD + _SEG * i
            self.params[at + _KIND] = 0.0 if kind == "line" else 1.0
            self.params[at + _INK] = 1.0 if ink else 0.0
            self.params[at + _START : at + _START + dim] = start
            self.params[at + _END : at + _END + dim] = end
            if center is not None:
                self.params[at + _CENTER : at + _CENTER + dim] = center
                self.params[at + _NORMAL : at + _NORMAL + 3] = normal
                self.params[at + _SWEEP] = sweep
                radius_m = float(np.linalg.norm(start - center))
                self.params[at + _LEN] = radius_m * abs(sweep)
            else:
                self.params[at + _LEN] = float(np.linalg.norm(end - start))
        for i in range(len(rows)):
            at = _HEAD + _SEG * i
            turn = self._tangent(i, 1.0) @ self._tangent(i + 1, 0.0) if i + 1 < len(rows) else 0.0
            reach = radius * max(0.0, float(turn))
            self.params[at + _REACH] = min(reach, 0.25 * self.params[at + _LEN])
        self._initial = self.params.copy()

    def _tangent(self, index: int, s: float) -> np.ndarray:
        """The unit direction of travel of segment ``index`` at its start (0) or end (1)."""
        kind, _, start, end, center, sweep = self.segments[index]
        if kind == "line":
            return (end - start) / np.linalg.norm(end - start)
        at = _HEAD + _SEG * index
        normal = self.params[at + _NORMAL : at + _NORMAL + 3]
        radial = np.zeros(3)
        radial[: self.dim] = (end if s else start) - center
        t = np.sign(sweep) * np.cross(normal, radial)
        return t[: self.dim] / np.linalg.norm(t)

    @staticmethod
    def _place(
        seg: font.Segment, origin: np.ndarray, right: np.ndarray, up: np.ndarray, dim: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        def at(uv: Sequence[float]) -> np.ndarray:
            return (origin + uv[0] * right + uv[1] * up)[:dim]

        return at(seg.start), at(seg.end), None if seg.center is None else at(seg.center)

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> StrokesPath:
        """The word laid out so its last stroke ends at the goal, approached from the anchor."""
        text, x_height = values["text"], values["x_height"]
        rho, radius = values["stroke_rho"], values["waypoint_radius"]
        assert isinstance(text, str) and isinstance(x_height, float)
        assert isinstance(rho, float) and isinstance(radius, float)
        dim = len(goal)
        if dim not in (2, 3) or len(anchor) != dim:
            raise ValueError("writing needs an (x, y) or (x, y, z) task")
        goal3 = np.zeros(3)
        goal3[:dim] = goal
        anchor_v = np.asarray(anchor, dtype=float)
        segments = [piece for s in font.layout(text, x_height) for piece in _split(s)]
        axes = plane_axes(goal3, planar)
        last = segments[-1].end
        origin = goal3 - last[0] * axes[0] - last[1] * axes[1]
        return cls(segments, origin, axes, anchor_v, dim, rho, radius)

    @property
    def active_segment(self) -> int:
        """Index of the segment the field now steers along (0 = the approach, if any)."""
        return int(self.params[_ACTIVE])

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x`` (the active segment's; the path's state is untouched)."""
        return evaluate(velocity, self.params, x)

    def ink(self) -> np.ndarray:
        """Whether each segment is inked (bool per segment)."""
        return np.array([ink for _, ink, *_ in self.segments], dtype=bool)

    def active_series(self, points: np.ndarray) -> np.ndarray:
        """The active segment at each point of a trajectory, from the path's first segment.

        The switching of the law, replayed: exact on a run logged at every control step.
        """
        fp = self._initial.copy()
        pts = np.zeros((len(points), 3))
        pts[:, : self.dim] = np.asarray(points, dtype=float)[:, : self.dim]
        return np.array([advance(fp, p, self.dim) for p in pts], dtype=int)

    def targets(self, points: np.ndarray) -> np.ndarray:
        """The APE's goal at each point of a trajectory (N, dim), as the law had it."""
        ends = np.array([end for _, _, _, end, _, _ in self.segments])
        return ends[self.active_series(points)]

    def target(self) -> np.ndarray:
        """The APE's goal now (dim,)."""
        return np.asarray(self.segments[self.active_segment][3], dtype=float)

    def inking(self) -> bool:
        """Whether the pen is down now: the active segment is a stroke, not a pen-up move."""
        return bool(self.segments[self.active_segment][1])

    def segment_deviation(self, points: np.ndarray, index: int) -> np.ndarray:
        """Distance (m) of each point from segment ``index``."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        n = pts.shape[1]
        kind, _, start, end, center, sweep = self.segments[index]
        if kind == "line":
            return np.atleast_1d(segment_deviation(pts, start[:n], end[:n]))
        return _arc_deviation(pts, self.params, _HEAD + _SEG * index, n)

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) of each point from the nearest segment, pen-up moves included.

        The writing's own contour error (ink only, against the active stroke) is in
        :mod:`gyrodemo.waypoint_metrics`.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        return np.min([self.segment_deviation(pts, i) for i in range(len(self.segments))], axis=0)

    def polyline(self, n: int | None = None) -> np.ndarray:
        """Points along every segment, pen-up moves included (count, dim)."""
        per = 8 if n is None else max(2, n // max(1, len(self.segments)))
        out = [self._sample(i, per) for i in range(len(self.segments))]
        return np.vstack(out)

    def strokes(self, per_segment: int = 12) -> list[np.ndarray]:
        """The inked strokes as separate polylines (each (k, dim)), for drawing the ink."""
        runs: list[list[np.ndarray]] = []
        previous_ink = False
        for i, (_, ink, *_) in enumerate(self.segments):
            if ink:
                if not previous_ink:
                    runs.append([])
                runs[-1].append(self._sample(i, per_segment))
            previous_ink = ink
        return [np.vstack(r) for r in runs]

    def _sample(self, index: int, n: int) -> np.ndarray:
        kind, _, start, end, center, sweep = self.segments[index]
        s = np.linspace(0.0, 1.0, n)[:, None]
        if kind == "line":
            return start + s * (end - start)
        at = _HEAD + _SEG * index
        normal = self.params[at + _NORMAL : at + _NORMAL + 3]
        c3, r0 = np.zeros(3), np.zeros(3)
        c3[: self.dim], r0[: self.dim] = center, start - center
        turned = [_rotate(r0, normal, a) for a in sweep * s[:, 0]]
        return (c3 + np.array(turned))[:, : self.dim]

    def desired_length(self, n: int) -> float:
        """Total length of the inked strokes (m)."""
        lengths = self.params[_HEAD + _LEN :: _SEG][: len(self.segments)]
        return float(np.sum(lengths[self.ink()]))


def _rotate(v: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``v`` turned by ``angle`` about the unit ``axis`` (Rodrigues)."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * (axis @ v) * (1.0 - c)


def _arc_deviation(points: np.ndarray, fp: np.ndarray, s: int, n: int) -> np.ndarray:
    """Distance of each point from the arc at ``fp[s:]``.

    To its circle for a point within its sweep, else to the nearer end.
    """
    center = fp[s + _CENTER : s + _CENTER + n]
    normal = fp[s + _NORMAL : s + _NORMAL + 3][:n]
    start, end = fp[s + _START : s + _START + n], fp[s + _END : s + _END + n]
    sweep = fp[s + _SWEEP]
    radius = float(np.linalg.norm(start - center))
    d = points - center
    h = d @ normal if n == 3 else np.zeros(len(points))
    d_in = d - np.outer(h, normal) if n == 3 else d
    dist = np.linalg.norm(d_in, axis=1)
    r0 = (start - center) / radius
    if n == 3:
        cross = np.cross(np.broadcast_to(r0, d_in.shape), d_in) @ normal
    else:
        cross = r0[0] * d_in[:, 1] - r0[1] * d_in[:, 0]
    turned = np.arctan2(cross, d_in @ r0) * np.sign(sweep)
    turned = np.where(turned < 0.0, turned + 2.0 * math.pi, turned)
    on_circle = np.hypot(dist - radius, h)
    ends = np.minimum(np.linalg.norm(points - start, axis=1), np.linalg.norm(points - end, axis=1))
    return np.where(turned <= abs(sweep), on_circle, ends)


PATH = StrokesPath
