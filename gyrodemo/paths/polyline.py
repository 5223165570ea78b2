"""A polyline from the start through waypoints to the goal, one line field per segment.

The waypoints are placed relative to the start x₀ and the goal x̄, so the shape follows a
goal that is dragged: each (s, d) pair of ``polyline_offsets`` is the point

    x₀ + s (x̄ − x₀) + d n,

a fraction s along the chord and d metres across it. For a planar arm n is the chord's
left normal in its plane (and θ, if the task has it, goes linearly with s); in 3-D n is
the part of the world's up axis (or, for a near-vertical chord, of x) across the chord.

The field is the rectilinear field of :mod:`gyrodemo.paths.line` on the active segment,
toward that segment's end. The path keeps which segment is active in its parameter
array: the compiled velocity moves on to the next segment once the point has reached or
passed the end of the current one (its projection on the segment is at the end), and
never goes back. The APE still pulls to the goal; the gyroscopic force, which does no
work, turns the motion along each segment in turn.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo.law.layout import SIZE, offsets
from gyrodemo.measures import segment_deviation
from gyrodemo.params import Param, Value
from gyrodemo.paths.base import Floats, evaluate
from gyrodemo.paths.line import RHO

MAX_WAYPOINTS = 6
OFFSETS = Param(
    "polyline_offsets",
    (0.5, 0.08),
    -2.0,
    2.0,
    "",
    "Waypoints as (s, d) pairs: s along the chord from start (0) to goal (1), d metres across.",
    lengths=tuple(range(2, 2 * MAX_WAYPOINTS + 1, 2)),
)

# params: [rho, vertex count, active segment, vertices (3 each)]
_PARAMS = offsets((("rho", 1), ("count", 1), ("active", 1), ("vertices", 3 * (MAX_WAYPOINTS + 2))))
"""The layout of the polyline's parameters: ρ, the vertex count, the active segment, and
the vertices (start, the waypoints, goal), three entries each."""
_RHO, _COUNT, _ACTIVE, _VERTICES = (_PARAMS[k] for k in ("rho", "count", "active", "vertices"))
_SIZE = _PARAMS[SIZE]


@njit(cache=True)
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄(p) of the active segment's line field into out[:dim]; advances the segment."""
    rho = fp[_RHO]
    last = int(fp[_COUNT]) - 2
    i = int(fp[_ACTIVE])
    while True:
        a, b = _VERTICES + 3 * i, _VERTICES + 3 * (i + 1)
        length = 0.0
        for k in range(dim):
            length += (fp[a + k] - fp[b + k]) ** 2
        length = math.sqrt(length)
        along = 0.0
        if length >= 1e-9:
            for k in range(dim):
                along += (p[k] - fp[b + k]) / length * (fp[a + k] - fp[b + k]) / length
        if i < last and (length < 1e-9 or along <= 0.0):
            i += 1
            fp[_ACTIVE] = i
            continue
        break
    if length < 1e-9:
        return
    perp2 = 0.0
    for k in range(dim):
        unit = (fp[a + k] - fp[b + k]) / length
        z = (p[k] - fp[b + k]) / length - along * unit
        out[k] = z
        perp2 += z * z
    scale = 1.0 / math.sqrt(1.0 + rho * rho * perp2)
    for k in range(dim):
        unit = (fp[a + k] - fp[b + k]) / length
        out[k] = (-unit - rho * out[k]) * scale


def across(chord: np.ndarray, planar: bool) -> np.ndarray:
    """The unit vector n that offsets are measured along (see the module docstring)."""
    n = np.zeros(len(chord))
    length = float(np.linalg.norm(chord[:2] if planar else chord))
    if planar:
        if length < 1e-12:
            n[1] = 1.0
        else:
            n[0], n[1] = -chord[1] / length, chord[0] / length
        return n
    u = chord / length if length > 1e-12 else np.array([1.0, 0.0, 0.0])
    ref = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    n = ref - (ref @ u) * u
    return n / np.linalg.norm(n)


class PolylinePath:
    """Segments from the anchor through the offset waypoints to the goal."""

    kind: ClassVar[str] = "polyline"
    params_declared: ClassVar[tuple[Param, ...]] = (RHO, OFFSETS)
    deviation_metric: ClassVar[str] = "max_path_deviation_m"
    steers: ClassVar[bool] = True

    def __init__(self, vertices: np.ndarray, rho: float):
        vertices = np.asarray(vertices, dtype=float)
        if vertices.ndim != 2 or not 2 <= len(vertices) <= MAX_WAYPOINTS + 2:
            raise ValueError(f"a polyline has 2 to {MAX_WAYPOINTS + 2} vertices")
        self.vertices = vertices
        self.dim = vertices.shape[1]
        self.rho = float(rho)
        self.params = np.zeros(_SIZE)
        self.params[_RHO], self.params[_COUNT] = self.rho, len(vertices)
        for i, vertex in enumerate(vertices):
            at = _VERTICES + 3 * i
            self.params[at : at + self.dim] = vertex

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> PolylinePath:
        """The anchor, each (s, d) waypoint, then the goal."""
        rho, offsets = values["rho"], values["polyline_offsets"]
        assert isinstance(rho, float) and isinstance(offsets, tuple)
        start, end = np.asarray(anchor, dtype=float), np.asarray(goal, dtype=float)
        chord = end - start
        n = across(chord, planar)
        points = [start]
        for s, d in zip(offsets[0::2], offsets[1::2]):
            points.append(start + s * chord + d * n)
        points.append(end)
        return cls(np.array(points), rho)

    @property
    def active_segment(self) -> int:
        """Index of the segment the field now steers along (0 = from the start)."""
        return int(self.params[_ACTIVE])

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x`` (the active segment's; the path's state is untouched)."""
        return evaluate(velocity, self.params, x)

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point from the nearest segment of the polyline (m)."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        n = points.shape[1]
        corners = self.vertices[:, :n]
        per_segment = [segment_deviation(points, a, b) for a, b in zip(corners, corners[1:])]
        return np.atleast_1d(np.min(per_segment, axis=0))

    def polyline(self, n: int | None = None) -> np.ndarray:
        """The vertices, start to goal (count, dim): the segments are drawn exactly."""
        return self.vertices.copy()

    def desired_length(self, n: int) -> float:
        """Total length of the segments over the first ``n`` coordinates (m)."""
        return float(np.sum(np.linalg.norm(np.diff(self.vertices[:, :n], axis=0), axis=1)))


PATH = PolylinePath
