"""A desired-path plug-in: an arc that rises ``arc_height`` above the start-to-goal chord.

A path is a module with a compiled ``velocity(params, p, dim, out)`` (the desired velocity
field v̄) and a class that places it (see ``gyrodemo/paths/base.py``). This one samples the
arc at 64 points; v̄ at p is the arc's direction at the nearest sample, turned back toward
the arc as the line's field is (ρ sets how hard):

    v̄(p) = (t + ρ (c − p)) / √(1 + ρ² ‖c − p‖²),

with c the nearest sample and t the unit tangent there, toward the goal. Registered with
``gyrodemo.paths.register(ArcPath)``; ``custom_path.py`` uses it.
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
from gyrodemo.paths.line import RHO  # a name two paths share is declared once

ARC_HEIGHT = Param(
    "arc_height",
    0.05,
    -1.0,
    1.0,
    "m",
    "Height of the arc's middle above the start-to-goal chord.",
    slider=Slider("arc height [m]", -0.3, 0.3, 0.01),
)
SAMPLES = 64
_PARAMS = offsets((("rho", 1), ("points", 3 * SAMPLES)))
"""The layout of the buffer the compiled field reads: ρ, then the samples, 3 numbers each."""
_RHO, _POINTS = _PARAMS["rho"], _PARAMS["points"]


@njit
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄(p) of the arc field into out[:dim]."""
    nearest, best = 0, math.inf
    for k in range(SAMPLES):
        d2 = 0.0
        for i in range(dim):
            d = p[i] - fp[_POINTS + 3 * k + i]
            d2 += d * d
        if d2 < best:
            nearest, best = k, d2
    k = min(nearest, SAMPLES - 2)
    norm = 0.0
    for i in range(dim):
        out[i] = fp[_POINTS + 3 * (k + 1) + i] - fp[_POINTS + 3 * k + i]
        norm += out[i] * out[i]
    norm = math.sqrt(norm)
    if norm < 1e-12:
        return
    rho = fp[_RHO]
    scale = 1.0 / math.sqrt(1.0 + rho * rho * best)
    for i in range(dim):
        toward = fp[_POINTS + 3 * nearest + i] - p[i]
        out[i] = (out[i] / norm + rho * toward) * scale


class ArcPath:
    """The arc from ``start`` to ``goal`` bulging by ``height`` (up in 3-D, left in 2-D)."""

    kind: ClassVar[str] = "arc"
    params_declared: ClassVar[tuple[Param, ...]] = (RHO, ARC_HEIGHT)
    deviation_metric: ClassVar[str] = "max_path_deviation_m"
    steers: ClassVar[bool] = True

    def __init__(self, start: Floats, goal: Floats, rho: float, height: float):
        a, b = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        self.dim = len(b)
        chord = b - a
        if self.dim == 2:
            normal = np.array([-chord[1], chord[0]])
        else:  # up, square to the chord
            up = np.array([0.0, 0.0, 1.0])
            normal = up - chord * (chord @ up) / max(chord @ chord, 1e-12)
        normal = normal / max(float(np.linalg.norm(normal)), 1e-12)
        s = np.linspace(0.0, 1.0, SAMPLES)[:, None]
        self.points = a + s * chord + 4.0 * height * s * (1.0 - s) * normal
        self.params = np.zeros(_PARAMS[SIZE])
        self.params[_RHO] = rho
        for k, point in enumerate(self.points):
            self.params[_POINTS + 3 * k : _POINTS + 3 * k + self.dim] = point

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> ArcPath:
        """The arc from the anchor to the goal."""
        rho, height = values["rho"], values["arc_height"]
        assert isinstance(rho, float) and isinstance(height, float)
        return cls(anchor, goal, rho, height)

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x``."""
        return evaluate(velocity, self.params, x)

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (rows) from the arc (metres; through its samples)."""
        points = np.atleast_2d(points)
        n = points.shape[1]
        ends = zip(self.points[:-1, :n], self.points[1:, :n], strict=True)
        return np.min([segment_deviation(points, a, b) for a, b in ends], axis=0)

    def polyline(self, n: int | None = None) -> np.ndarray:
        """The arc's samples, start to goal (SAMPLES, dim)."""
        return self.points.copy()

    def desired_length(self, n: int) -> float:
        """Length of the arc over the first ``n`` (position) coordinates (m)."""
        return float(np.linalg.norm(np.diff(self.points[:, :n], axis=0), axis=1).sum())


PATH = ArcPath
