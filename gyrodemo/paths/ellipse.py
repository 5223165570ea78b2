"""An ellipse through the start and the goal: eq. (3.17)'s circle field on stretched axes.

With Q the rotation by the chord's direction plus ``ellipse_angle_rad`` (so at 0 the
semi-axis a lies along the start-to-goal chord, and the ellipse turns with a dragged goal)
and S = diag(a, b) the semi-axes, the local
coordinates ξ = S⁻¹ Qᵀ (x − c) turn the ellipse into the unit circle, and the field is the
circle's there, mapped back:

    v̄(x) = Q S V̄(ξ),  V̄(ξ) = (−β ξ₂ − α ξ₁ (1 − 1/‖ξ‖),  β ξ₁ − α ξ₂ (1 − 1/‖ξ‖)).

So ξ̇ = V̄(ξ) along the flow: the unit circle (the ellipse) attracts at rate α and is
travelled at β radians of the ellipse's parameter per second (sign = direction). The
centre c puts the anchor and the goal on the ellipse, the short way round (the circle's
rule in ξ); where they are too far apart, c is their midpoint. In 3-D the ellipse lies in
the plane z = c_z and the field also pulls toward that plane with rate α.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo.law.layout import SIZE, offsets
from gyrodemo.params import Param, Slider, Value
from gyrodemo.paths.base import Floats, evaluate
from gyrodemo.paths.circle import ALPHA, BETA, circle_through

SEMI_AXIS_A = Param(
    "ellipse_a",
    0.2,
    0.01,
    2.0,
    "m",
    "Semi-axis a of the ellipse, along its local x.",
    slider=Slider("a semi-axis [m]", 0.02, 0.5, 0.01),
)
SEMI_AXIS_B = Param(
    "ellipse_b",
    0.1,
    0.01,
    2.0,
    "m",
    "Semi-axis b of the ellipse, along its local y.",
    slider=Slider("b semi-axis [m]", 0.02, 0.5, 0.01),
)
ANGLE = Param(
    "ellipse_angle_rad",
    0.0,
    -math.pi,
    math.pi,
    "rad",
    "Angle of the ellipse's local x axis (semi-axis a) from the start-to-goal chord.",
    slider=Slider("ellipse angle [rad]", -3.14, 3.14, 0.05),
)

_PARAMS = offsets(
    (("alpha", 1), ("beta", 1), ("a", 1), ("b", 1), ("cos", 1), ("sin", 1), ("center", 3))
)
"""The layout of the ellipse's parameters (cos, sin: of its angle), read by the field."""
_ALPHA, _BETA, _A, _B, _COS, _SIN, _CENTER = (
    _PARAMS[k] for k in ("alpha", "beta", "a", "b", "cos", "sin", "center")
)
_SIZE = _PARAMS[SIZE]
_SEEDS = 64
"""Samples of the parameter that start the nearest-point search of :meth:`deviation`."""


@njit(cache=True)
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄(p) of the ellipse field into out[:dim]."""
    alpha, beta, a, b, ca, sa = fp[_ALPHA], fp[_BETA], fp[_A], fp[_B], fp[_COS], fp[_SIN]
    dx, dy = p[0] - fp[_CENTER], p[1] - fp[_CENTER + 1]
    e1 = (ca * dx + sa * dy) / a
    e2 = (-sa * dx + ca * dy) / b
    norm = math.sqrt(e1 * e1 + e2 * e2)
    v1 = 0.0
    v2 = 0.0
    if norm > 1e-12:
        pull = alpha * (1.0 - 1.0 / norm)
        v1 = (-beta * e2 - pull * e1) * a
        v2 = (beta * e1 - pull * e2) * b
    out[0] = ca * v1 - sa * v2
    out[1] = sa * v1 + ca * v2
    if dim == 3:
        out[2] = -alpha * (p[2] - fp[_CENTER + 2])


class EllipsePath:
    """An ellipse with semi-axes a, b at an angle, in the x-y plane at the centre's height."""

    kind: ClassVar[str] = "ellipse"
    params_declared: ClassVar[tuple[Param, ...]] = (SEMI_AXIS_A, SEMI_AXIS_B, ANGLE, ALPHA, BETA)
    deviation_metric: ClassVar[str] = "max_contour_error_m"
    steers: ClassVar[bool] = True

    def __init__(
        self, center: Floats, a: float, b: float, angle_rad: float, alpha: float, beta: float
    ):
        self.center = [float(c) for c in center]
        self.dim = len(self.center)
        self.a, self.b = float(a), float(b)
        self.angle_rad = float(angle_rad)
        self.cos_a, self.sin_a = math.cos(angle_rad), math.sin(angle_rad)
        self.alpha, self.beta = float(alpha), float(beta)
        self.params = np.zeros(_SIZE)
        self.params[:_CENTER] = (self.alpha, self.beta, self.a, self.b, self.cos_a, self.sin_a)
        self.params[_CENTER : _CENTER + self.dim] = self.center

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> EllipsePath:
        """The ellipse through the anchor and the goal, the short way round for β's sign."""
        a, b, turn = values["ellipse_a"], values["ellipse_b"], values["ellipse_angle_rad"]
        alpha, beta = values["alpha"], values["beta"]
        assert isinstance(a, float) and isinstance(b, float) and isinstance(turn, float)
        assert isinstance(alpha, float) and isinstance(beta, float)
        dx, dy = goal[0] - anchor[0], goal[1] - anchor[1]
        angle = (math.atan2(dy, dx) if math.hypot(dx, dy) > 1e-12 else 0.0) + turn
        c, s = math.cos(angle), math.sin(angle)

        def to_unit(x: Sequence[float]) -> list[float]:
            return [(c * x[0] + s * x[1]) / a, (-s * x[0] + c * x[1]) / b, *x[2:3]]

        xi = circle_through(to_unit(anchor), to_unit(goal), 1.0, beta)
        u, w = xi[0] * a, xi[1] * b
        center = [c * u - s * w, s * u + c * w, *xi[2:]]
        return cls(center[: len(anchor)], a, b, angle, alpha, beta)

    def _local(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        dx = points[:, 0] - self.center[0]
        dy = points[:, 1] - self.center[1]
        return self.cos_a * dx + self.sin_a * dy, -self.sin_a * dx + self.cos_a * dy

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x`` (2-D or 3-D)."""
        return evaluate(velocity, self.params, x)

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Euclidean distance [m] of each point from the ellipse (its nearest point).

        The nearest point's parameter t solves g(t) = (b² − a²) sin t cos t + a u sin t
        − b w cos t = 0 (u, w: the point in the ellipse's axes); Newton's method from the
        nearest of 64 samples finds it. Points with 3 coordinates about a 3-D centre also
        count their height off the plane.
        """
        points = np.atleast_2d(np.asarray(points, dtype=float))
        u, w = self._local(points)
        a, b = self.a, self.b
        seeds = np.linspace(0.0, 2.0 * np.pi, _SEEDS, endpoint=False)
        gap = np.hypot(a * np.cos(seeds)[None] - u[:, None], b * np.sin(seeds)[None] - w[:, None])
        t = seeds[np.argmin(gap, axis=1)]
        for _ in range(12):
            sin_t, cos_t = np.sin(t), np.cos(t)
            g = (b * b - a * a) * sin_t * cos_t + a * u * sin_t - b * w * cos_t
            dg = (b * b - a * a) * (cos_t**2 - sin_t**2) + a * u * cos_t + b * w * sin_t
            step = np.where(np.abs(dg) > 1e-15, g / np.where(dg == 0.0, 1.0, dg), 0.0)
            t = t - np.clip(step, -0.2, 0.2)
        err = np.hypot(a * np.cos(t) - u, b * np.sin(t) - w)
        err = np.minimum(err, np.min(gap, axis=1))  # never worse than the best sample
        if points.shape[1] == 3 and self.dim == 3:
            err = np.hypot(err, points[:, 2] - self.center[2])
        return err

    def polyline(self, n: int | None = None) -> np.ndarray:
        """Points around the whole ellipse (n, dim); 128 by default."""
        n = n or 128
        t = np.linspace(0.0, 2.0 * np.pi, n)
        u, w = self.a * np.cos(t), self.b * np.sin(t)
        x = self.center[0] + self.cos_a * u - self.sin_a * w
        y = self.center[1] + self.sin_a * u + self.cos_a * w
        cols = [x, y] + ([np.full(n, self.center[2])] if self.dim == 3 else [])
        return np.stack(cols, axis=1)

    def desired_length(self, n: int) -> None:
        """None: a closed curve."""
        return None


PATH = EllipsePath
