"""A circle of radius r about a centre, eq. (3.17), with an optional affine stretch.

In local coordinates ξ (centred, rotated by ``angle`` and divided by ``stretch``):

    V̄(ξ) = (−β ξ₂ − α ξ₁ (1 − r/‖ξ‖),  β ξ₁ − α ξ₂ (1 − r/‖ξ‖)),  V̄(0) = 0,

mapped back to the world by the stretch and rotation. β sets the direction and speed of
travel, α the pull onto the curve; the field is not unit length. In 3-D the curve lies in
the plane z = centre z and the field also pulls toward that plane with rate α.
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

RADIUS = Param(
    "circle_radius",
    0.18,
    0.01,
    2.0,
    "m",
    "Circle radius r.",
    slider=Slider("r radius [m]", 0.02, 0.5, 0.01),
)
ALPHA = Param(
    "alpha",
    100.0,
    0.0,
    1000.0,
    "1/s",
    "Pull onto the curve α.",
    slider=Slider("alpha pull", 0.0, 300.0, 1.0),
)
BETA = Param(
    "beta",
    5.0,
    -50.0,
    50.0,
    "rad/s",
    "Travel rate β along the curve (sign = direction).",
    slider=Slider("beta travel", -20.0, 20.0, 0.5),
)
CENTER = Param(
    "circle_center",
    None,
    -10.0,
    10.0,
    "m",
    "Centre (None = the centre that puts start and goal on the circle, short arc).",
    lengths=(2, 3),
    optional=True,
)
STRETCH = Param(
    "circle_stretch",
    (1.0, 1.0),
    0.1,
    10.0,
    "",
    "Stretch of the circle along its local x and y (an ellipse).",
    lengths=(2,),
)
ANGLE = Param(
    "circle_angle_rad",
    0.0,
    -math.pi,
    math.pi,
    "rad",
    "Rotation of the stretch axes about the plane normal.",
)

_PARAMS = offsets(
    (
        ("radius", 1),
        ("alpha", 1),
        ("beta", 1),
        ("stretch_x", 1),
        ("stretch_y", 1),
        ("cos", 1),  # of the stretch axes' angle
        ("sin", 1),
        ("center", 3),
    )
)
"""The layout of the circle's parameters, the buffer the compiled field reads."""
_R, _ALPHA, _BETA, _SX, _SY, _COS, _SIN, _CENTER = (
    _PARAMS[k]
    for k in ("radius", "alpha", "beta", "stretch_x", "stretch_y", "cos", "sin", "center")
)
_SIZE = _PARAMS[SIZE]


@njit(cache=True)
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄(p) of the (stretched) circle field into out[:dim]."""
    radius, alpha, beta = fp[_R], fp[_ALPHA], fp[_BETA]
    sx, sy, ca, sa = fp[_SX], fp[_SY], fp[_COS], fp[_SIN]
    dx, dy = p[0] - fp[_CENTER], p[1] - fp[_CENTER + 1]
    e1 = (ca * dx + sa * dy) / sx
    e2 = (-sa * dx + ca * dy) / sy
    norm = math.sqrt(e1 * e1 + e2 * e2)
    v1 = 0.0
    v2 = 0.0
    if norm > 1e-12:
        pull = alpha * (1.0 - radius / norm)
        v1 = (-beta * e2 - pull * e1) * sx
        v2 = (beta * e1 - pull * e2) * sy
    out[0] = ca * v1 - sa * v2
    out[1] = sa * v1 + ca * v2
    if dim == 3:
        out[2] = -alpha * (p[2] - fp[_CENTER + 2])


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


class CirclePath:
    """A circle (or, stretched, an ellipse) in the x-y plane at the centre's height."""

    kind: ClassVar[str] = "circle"
    params_declared: ClassVar[tuple[Param, ...]] = (RADIUS, ALPHA, BETA, CENTER, STRETCH, ANGLE)
    deviation_metric: ClassVar[str] = "max_contour_error_m"
    steers: ClassVar[bool] = True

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
        self.dim = len(self.center)
        self.radius = float(radius)
        self.alpha = float(alpha)
        self.beta = float(beta)
        self.stretch = (float(stretch[0]), float(stretch[1]))
        self.cos_a = math.cos(angle_rad)
        self.sin_a = math.sin(angle_rad)
        self.params = np.zeros(_SIZE)
        self.params[:_CENTER] = (
            self.radius,
            self.alpha,
            self.beta,
            *self.stretch,
            self.cos_a,
            self.sin_a,
        )
        self.params[_CENTER : _CENTER + self.dim] = self.center

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> CirclePath:
        """The circle about the given centre, or through the anchor and the goal."""
        radius, alpha, beta = values["circle_radius"], values["alpha"], values["beta"]
        stretch, angle, given = (
            values["circle_stretch"],
            values["circle_angle_rad"],
            values["circle_center"],
        )
        assert isinstance(radius, float) and isinstance(alpha, float)
        assert isinstance(beta, float) and isinstance(angle, float)
        assert isinstance(stretch, tuple)
        dim = len(anchor)
        if isinstance(given, tuple):
            center = list(given)
            if len(center) < dim:
                center += list(anchor[len(center) :])
        else:
            center = circle_through(anchor, goal, radius, beta)
        return cls(center[:dim], radius, alpha, beta, stretch, angle)

    def _to_local(self, x: Floats) -> tuple[float, float]:
        dx, dy = x[0] - self.center[0], x[1] - self.center[1]
        u = self.cos_a * dx + self.sin_a * dy
        w = -self.sin_a * dx + self.cos_a * dy
        return u / self.stretch[0], w / self.stretch[1]

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity at ``x`` (2-D or 3-D)."""
        return evaluate(velocity, self.params, x)

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point from the curve (exact for a circle, radial for an ellipse).

        Points with 3 coordinates about a 3-D centre also count their height off the plane.
        """
        points = np.atleast_2d(points)
        local = np.array([self._to_local(p) for p in points])
        radial = np.linalg.norm(local, axis=1)
        err = np.abs(radial - self.radius) * min(self.stretch)
        if points.shape[1] == 3 and self.dim == 3:
            err = np.hypot(err, points[:, 2] - self.center[2])
        return err

    contour_error = deviation

    def polyline(self, n: int | None = None) -> np.ndarray:
        """Points around the whole curve (n, dim); 128 by default."""
        n = n or 128
        phi = np.linspace(0.0, 2.0 * np.pi, n)
        u = self.radius * np.cos(phi) * self.stretch[0]
        w = self.radius * np.sin(phi) * self.stretch[1]
        x = self.center[0] + self.cos_a * u - self.sin_a * w
        y = self.center[1] + self.sin_a * u + self.cos_a * w
        cols = [x, y] + ([np.full(n, self.center[2])] if self.dim == 3 else [])
        return np.stack(cols, axis=1)

    def desired_length(self, n: int) -> None:
        """None: a closed curve."""
        return None


PATH = CirclePath
