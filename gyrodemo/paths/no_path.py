"""No desired path: v̄ = 0, so the gyroscopic position force is off (the k^g = 0 law).

The straight segment from start to goal is still the reference its deviation is measured
against, so a run without a path compares with a line run on the same numbers.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo.measures import segment_deviation
from gyrodemo.params import Param, Value
from gyrodemo.paths.base import Floats


@njit(cache=True)
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄ = 0 (``out`` is left as the law cleared it)."""


class NoPath:
    """No field; the start-to-goal segment as the reference for deviation."""

    kind: ClassVar[str] = "none"
    params_declared: ClassVar[tuple[Param, ...]] = ()
    deviation_metric: ClassVar[str] = "max_path_deviation_m"
    steers: ClassVar[bool] = False

    def __init__(self, start: Floats, goal: Floats):
        self.start = [float(s) for s in start]
        self.goal = [float(g) for g in goal]
        self.dim = len(self.goal)
        self.params = np.zeros(1)

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> NoPath:
        """No field between the anchor and the goal."""
        return cls(anchor, goal)

    def __call__(self, x: Floats) -> np.ndarray:
        """Zero."""
        return np.zeros(len(x))

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point from the start-to-goal segment (m)."""
        points = np.atleast_2d(points)
        n = points.shape[1]
        return np.atleast_1d(segment_deviation(points, self.start[:n], self.goal[:n]))

    def polyline(self, n: int | None = None) -> np.ndarray:
        """Nothing to draw: (0, dim)."""
        return np.zeros((0, self.dim))

    def desired_length(self, n: int) -> float:
        """‖goal − start‖ over the first ``n`` coordinates (m)."""
        return float(np.linalg.norm(np.array(self.goal[:n]) - np.array(self.start[:n])))


PATH = NoPath
