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
switch's work (:mod:`gyrodemo.studies.waypoint_metrics`); between switches the energy only falls.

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

from gyrodemo import font, font_segments
from gyrodemo.measures import segment_deviation
from gyrodemo.params import Param, Slider, Value
from gyrodemo.paths._strokes_field import (
    _ACTIVE,
    _CENTER,
    _COUNT,
    _END,
    _HEAD,
    _INK,
    _KIND,
    _LEN,
    _NORMAL,
    _RADIUS,
    _REACH,
    _RHO,
    _SEG,
    _START,
    _SWEEP,
    advance,
    attractor,  # noqa: F401 - the plug-in's contract (gyrodemo.paths.base): compose reads it
    velocity,
)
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

_BLOCK = 2048
"""Points :meth:`StrokesPath.deviation` measures at once."""
"""Segments a path may hold (a 12-letter word needs about 130)."""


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


def _split(segment: font_segments.Segment) -> list[font_segments.Segment]:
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
        font_segments.Segment(a, b, center=segment.center, ccw=segment.ccw, ink=segment.ink)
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
        segments: Sequence[font_segments.Segment],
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
        self._shapes = self._segment_arrays()

    def _segment_arrays(self) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
        """The segments stacked by kind, for :meth:`deviation` to measure all at once.

        The lines' (start, end) and the arcs' (centre, normal, start, end, sweep).
        """
        lines = [i for i, row in enumerate(self.segments) if row[0] == "line"]
        arcs = [i for i, row in enumerate(self.segments) if row[0] != "line"]
        fp, n = self.params, self.dim

        def field(rows: list[int], offset: int, size: int) -> np.ndarray:
            return np.array(
                [fp[_HEAD + _SEG * i + offset : _HEAD + _SEG * i + offset + size] for i in rows]
            ).reshape(len(rows), size)

        line_arrays = (field(lines, _START, n), field(lines, _END, n))
        arc_arrays = (
            field(arcs, _CENTER, n),
            field(arcs, _NORMAL, 3)[:, :n],
            field(arcs, _START, n),
            field(arcs, _END, n),
            field(arcs, _SWEEP, 1)[:, 0],
        )
        return line_arrays, arc_arrays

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
        seg: font_segments.Segment, origin: np.ndarray, right: np.ndarray, up: np.ndarray, dim: int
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
        :mod:`gyrodemo.studies.waypoint_metrics`.
        """
        pts = np.atleast_2d(np.asarray(points, dtype=float))[:, : self.dim]
        out = np.empty(len(pts))
        for first in range(0, len(pts), _BLOCK):  # (block × segments × dim temporaries)
            block = pts[first : first + _BLOCK]
            out[first : first + len(block)] = np.min(self._distances(block), axis=1)
        return out

    def _distances(self, pts: np.ndarray) -> np.ndarray:
        """(points, segments) distances: the lines' then the arcs', as segment_deviation."""
        (a, b), (center, normal, start, end, sweep) = self._shapes
        parts = []
        if len(a):  # to each line's nearest point: a + s (b − a), s clipped to [0, 1]
            seg = b - a
            length_sq = np.einsum("kd,kd->k", seg, seg)
            rel = pts[:, None, :] - a[None]
            safe = np.where(length_sq > 0.0, length_sq, 1.0)
            s = np.clip(np.einsum("nkd,kd->nk", rel, seg) / safe, 0.0, 1.0)
            s = np.where(length_sq > 0.0, s, 0.0)
            parts.append(np.linalg.norm(rel - s[..., None] * seg[None], axis=-1))
        if len(center):  # to each arc's circle within its sweep, else to its nearer end
            d = pts[:, None, :] - center[None]
            radius = np.linalg.norm(start - center, axis=1)
            if self.dim == 3:
                h = np.einsum("nkd,kd->nk", d, normal)
                d_in = d - h[..., None] * normal[None]
            else:
                h = np.zeros(d.shape[:2])
                d_in = d
            dist = np.linalg.norm(d_in, axis=-1)
            r0 = (start - center) / radius[:, None]
            if self.dim == 3:
                cross = np.einsum("nkd,kd->nk", np.cross(r0[None], d_in), normal)
            else:
                cross = r0[None, :, 0] * d_in[..., 1] - r0[None, :, 1] * d_in[..., 0]
            turned = np.arctan2(cross, np.einsum("nkd,kd->nk", d_in, r0)) * np.sign(sweep)
            turned = np.where(turned < 0.0, turned + 2.0 * math.pi, turned)
            on_circle = np.hypot(dist - radius, h)
            ends = np.minimum(
                np.linalg.norm(pts[:, None, :] - start[None], axis=-1),
                np.linalg.norm(pts[:, None, :] - end[None], axis=-1),
            )
            parts.append(np.where(turned <= np.abs(sweep), on_circle, ends))
        return np.concatenate(parts, axis=1)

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
