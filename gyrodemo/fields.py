"""Desired velocity fields v̄(x) that encode a path (thesis Sec. 3.2.3).

Every field maps a task-space point to a desired velocity. The formulas live once, in
``gyrodemo.kernels.field_eval`` (compiled, called at every control step); these classes
hold the parameters and add what drawing and metrics need (polylines, distances).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from gyrodemo import kernels
from gyrodemo.measures import segment_deviation

Floats = Sequence[float] | np.ndarray
"""A vector given as a sequence of floats or a NumPy array."""


class LineField:
    """Rectilinear field from a start x₀ to a goal x̄, eqs. (3.14)-(3.16) placed by (3.15).

    With u = (x₀ − x̄)/L, L = ‖x₀ − x̄‖ and the scaled offset z = (x − x̄)/L split into its part
    along u and its perpendicular part z⊥, the field is

        v̄(x) = (−u − ρ z⊥) / √(1 + ρ² ‖z⊥‖²),

    a unit vector that points along the line toward the goal on it and turns back toward
    the line away from it. This equals Qᵀ V̄(Q z) for every rotation Q with Q u = e₁, since
    V̄ is equivariant under rotations that fix e₁. Works in any dimension (2-D, 3-D, or the
    (x, y, θ) task of Sec. 4.1).
    """

    def __init__(self, start: Floats, goal: Floats, rho: float):
        self.start = [float(s) for s in start]
        self.goal = [float(g) for g in goal]
        if len(self.start) != len(self.goal):
            raise ValueError("start and goal must have the same dimension")
        self.rho = float(rho)
        diff = [s - g for s, g in zip(self.start, self.goal)]
        self.length = math.sqrt(sum(d * d for d in diff))
        self.degenerate = self.length < 1e-9
        self.unit = [d / self.length for d in diff] if not self.degenerate else [0.0] * len(diff)

        self.kind = kernels.FIELD_LINE
        self.params = np.zeros(kernels.FIELD_PARAM_SIZE)
        self.params[0], self.params[1] = self.length, self.rho
        self.params[2 : 2 + len(self.goal)] = self.goal
        self.params[5 : 5 + len(self.unit)] = self.unit

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x`` (a unit vector; zero if start == goal)."""
        return _evaluate(self, x)

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (rows) from the segment start–goal (metres)."""
        points = np.atleast_2d(points)
        start, goal = np.array(self.start), np.array(self.goal)
        if self.degenerate:
            return np.linalg.norm(points - goal, axis=1)
        return np.atleast_1d(segment_deviation(points, start, goal))

    def polyline(self, n: int = 2) -> np.ndarray:
        """Points along the desired path, start to goal (n, dim)."""
        s = np.linspace(0.0, 1.0, n)[:, None]
        return np.array(self.start) + s * (np.array(self.goal) - np.array(self.start))


class CircleField:
    """Circular field of radius r about a centre, eq. (3.17), with an affine stretch.

    In local coordinates ξ (centred, rotated by ``angle`` and divided by ``stretch``):

        V̄(ξ) = (−β ξ₂ − α ξ₁ (1 − r/‖ξ‖),  β ξ₁ − α ξ₂ (1 − r/‖ξ‖)),  V̄(0) = 0,

    mapped back to the world by the stretch and rotation, so a stretched circle is an
    ellipse. β sets the direction and speed of travel, α the pull onto the curve; the field
    is not unit length. In 3-D the curve lies in the plane z = centre z and the field also
    pulls toward that plane with rate α.
    """

    def __init__(
        self,
        center: Floats,
        radius: float,
        alpha: float,
        beta: float,
        stretch: Floats = (1.0, 1.0),
        angle_rad: float = 0.0,
    ):
        self.center = [float(c) for c in center]
        self.radius = float(radius)
        self.alpha = float(alpha)
        self.beta = float(beta)
        self.stretch = (float(stretch[0]), float(stretch[1]))
        self.cos_a = math.cos(angle_rad)
        self.sin_a = math.sin(angle_rad)

        self.kind = kernels.FIELD_CIRCLE
        self.params = np.zeros(kernels.FIELD_PARAM_SIZE)
        self.params[:7] = (
            self.radius,
            self.alpha,
            self.beta,
            *self.stretch,
            self.cos_a,
            self.sin_a,
        )
        self.params[7 : 7 + len(self.center)] = self.center

    def _to_local(self, x: Floats) -> tuple[float, float]:
        dx, dy = x[0] - self.center[0], x[1] - self.center[1]
        u = self.cos_a * dx + self.sin_a * dy
        w = -self.sin_a * dx + self.cos_a * dy
        return u / self.stretch[0], w / self.stretch[1]

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x`` (2-D or 3-D)."""
        return _evaluate(self, x)

    def contour_error(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point from the curve (exact for a circle, radial for an ellipse)."""
        points = np.atleast_2d(points)
        local = np.array([self._to_local(p) for p in points])
        radial = np.linalg.norm(local, axis=1)
        err = np.abs(radial - self.radius) * min(self.stretch)
        if points.shape[1] == 3:
            err = np.hypot(err, points[:, 2] - self.center[2])
        return err

    def polyline(self, n: int = 128) -> np.ndarray:
        """Points around the whole curve (n, dim)."""
        phi = np.linspace(0.0, 2.0 * np.pi, n)
        u = self.radius * np.cos(phi) * self.stretch[0]
        w = self.radius * np.sin(phi) * self.stretch[1]
        x = self.center[0] + self.cos_a * u - self.sin_a * w
        y = self.center[1] + self.sin_a * u + self.cos_a * w
        cols = [x, y] + ([np.full(n, self.center[2])] if len(self.center) == 3 else [])
        return np.stack(cols, axis=1)


def circle_through(start: Floats, goal: Floats, radius: float, beta: float) -> list[float]:
    """Centre of the circle of ``radius`` through start and goal, travelled the short way.

    For β > 0 (counter-clockwise travel) the centre lies to the left of start → goal, so
    the short arc from start reaches the goal; for β < 0 to the right. If the two points are
    farther apart than the diameter, the centre is their midpoint (the curve then misses
    them and the APE finishes the motion).
    """
    sx, sy, gx, gy = float(start[0]), float(start[1]), float(goal[0]), float(goal[1])
    mx, my = (sx + gx) / 2.0, (sy + gy) / 2.0
    dx, dy = gx - sx, gy - sy
    chord = math.hypot(dx, dy)
    extra = list(start[2:3])
    if chord < 1e-12 or chord >= 2.0 * radius:
        return [mx, my, *extra]
    h = math.sqrt(radius * radius - chord * chord / 4.0)
    side = 1.0 if beta >= 0 else -1.0
    nx, ny = -dy / chord * side, dx / chord * side
    return [mx + h * nx, my + h * ny, *extra]


def _evaluate(field: LineField | CircleField, x: Floats) -> np.ndarray:
    p = np.zeros(3)
    dim = len(x)
    p[:dim] = x
    out = np.zeros(3)
    kernels.field_eval(field.kind, field.params, p, dim, out)
    return out[:dim]
