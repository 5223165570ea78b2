"""The straight line from the start to the goal: eqs. (3.14)-(3.16) placed by (3.15).

With u = (x₀ − x̄)/L, L = ‖x₀ − x̄‖ and the scaled offset z = (x − x̄)/L split into its part
along u and its perpendicular part z⊥, the field is

    v̄(x) = (−u − ρ z⊥) / √(1 + ρ² ‖z⊥‖²),

a unit vector that points along the line toward the goal on it and turns back toward the
line away from it. This equals Qᵀ V̄(Q z) for every rotation Q with Q u = e₁, since V̄ is
equivariant under rotations that fix e₁. Works in any dimension (2-D, 3-D, or the
(x, y, θ) task of Sec. 4.1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo.law.layout import SIZE, offsets
from gyrodemo.measures import segment_deviation
from gyrodemo.params import Param, Slider, Value
from gyrodemo.paths.base import Floats, evaluate

RHO = Param(
    "rho",
    100.0,
    0.0,
    1000.0,
    "",
    "Rectilinear field sharpness ρ: how hard the field points back at the line.",
    slider=Slider("rho field", 0.0, 200.0, 1.0),
)

_PARAMS = offsets((("length", 1), ("rho", 1), ("goal", 3), ("unit", 3)))
"""The layout of :attr:`LinePath.params`, the buffer the compiled field reads."""
_LENGTH, _RHO, _GOAL, _UNIT = (_PARAMS[k] for k in ("length", "rho", "goal", "unit"))
_SIZE = _PARAMS[SIZE]


@njit(cache=True)
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄(p) of the line field into out[:dim]; zero when start and goal coincide."""
    length, rho = fp[_LENGTH], fp[_RHO]
    if length < 1e-9:
        return
    along = 0.0
    for i in range(dim):
        along += (p[i] - fp[_GOAL + i]) / length * fp[_UNIT + i]
    perp2 = 0.0
    for i in range(dim):
        z = (p[i] - fp[_GOAL + i]) / length - along * fp[_UNIT + i]
        out[i] = z
        perp2 += z * z
    scale = 1.0 / math.sqrt(1.0 + rho * rho * perp2)
    for i in range(dim):
        out[i] = (-fp[_UNIT + i] - rho * out[i]) * scale


class LinePath:
    """The segment from ``start`` to ``goal`` with field sharpness ρ."""

    kind: ClassVar[str] = "line"
    params_declared: ClassVar[tuple[Param, ...]] = (RHO,)
    deviation_metric: ClassVar[str] = "max_path_deviation_m"
    steers: ClassVar[bool] = True

    def __init__(self, start: Floats, goal: Floats, rho: float):
        self.start = [float(s) for s in start]
        self.goal = [float(g) for g in goal]
        if len(self.start) != len(self.goal):
            raise ValueError("start and goal must have the same dimension")
        self.dim = len(self.goal)
        self.rho = float(rho)
        diff = [s - g for s, g in zip(self.start, self.goal)]
        self.length = math.sqrt(sum(d * d for d in diff))
        self.degenerate = self.length < 1e-9
        self.unit = [d / self.length for d in diff] if not self.degenerate else [0.0] * len(diff)
        self.params = np.zeros(_SIZE)
        self.params[_LENGTH], self.params[_RHO] = self.length, self.rho
        self.params[_GOAL : _GOAL + self.dim] = self.goal
        self.params[_UNIT : _UNIT + self.dim] = self.unit

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> LinePath:
        """The line from the anchor to the goal."""
        rho = values["rho"]
        assert isinstance(rho, float)
        return cls(anchor, goal, rho)

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x`` (a unit vector; zero if start == goal)."""
        return evaluate(velocity, self.params, x)

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (rows) from the segment start–goal (metres)."""
        points = np.atleast_2d(points)
        n = points.shape[1]
        return np.atleast_1d(segment_deviation(points, self.start[:n], self.goal[:n]))

    def polyline(self, n: int | None = None) -> np.ndarray:
        """Points along the desired path, start to goal (n, dim); 2 by default."""
        s = np.linspace(0.0, 1.0, n or 2)[:, None]
        return np.array(self.start) + s * (np.array(self.goal) - np.array(self.start))

    def desired_length(self, n: int) -> float:
        """‖goal − start‖ over the first ``n`` (position) coordinates (m)."""
        return float(np.linalg.norm(np.array(self.goal[:n]) - np.array(self.start[:n])))


PATH = LinePath
