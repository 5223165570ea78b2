"""A planar arm's goal angle θ̄: the pose task (x, y, θ) of thesis Sec. 4.1.

θ = atan2(R₁₀, R₀₀) is the third task coordinate, unwrapped within π of θ̄, so the position
APE and the (x, y, θ) line field act on it; the mode itself adds no torque and no ω̄.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo import measures
from gyrodemo.orientations.base import FrameGoal, GoalKind, OrientationGoal, Potential


@njit(cache=True)
def orientation(
    gamma: float,
    g: np.ndarray,
    axis: np.ndarray,
    R: np.ndarray,
    omega_bar: np.ndarray,
    torque: np.ndarray,
) -> float:
    """Nothing: θ's torque is the position APE's third axis (task_law.place_task_force).

    Returns −1: no orientation potential of its own (θ's is shaped by the position APE).
    """
    return -1.0


class PlanarPose:
    """A planar arm's task is (x, y, θ)."""

    kind: ClassVar[str] = "planar"
    planar_arms: ClassVar[bool] = True
    spatial_arms: ClassVar[bool] = False
    angle_in_task: ClassVar[bool] = True
    steers: ClassVar[bool] = False
    goal_kind: ClassVar[GoalKind] = "angle"

    def potential(self, R: np.ndarray, goal: OrientationGoal, gamma: float) -> Potential:
        """0: θ's potential is part of the position APE's."""
        return 0.0

    def error_deg(self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal) -> np.ndarray:
        """|θ − θ̄| the short way round."""
        return measures.heading_error_deg(theta, goal.theta)

    def metrics(
        self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal, spatial: bool
    ) -> dict[str, float]:
        """The θ error."""
        err = measures.heading_error_deg(theta, goal.theta)
        return {
            "max_orientation_error_deg": float(np.max(err)),
            "final_orientation_error_deg": float(err[-1]),
        }

    def frame(self, goal: OrientationGoal) -> np.ndarray:
        """The rotation by θ̄ about z."""
        c, s = math.cos(goal.theta), math.sin(goal.theta)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def from_frame(self, frame: np.ndarray) -> FrameGoal:
        """The gizmo's yaw is the new θ̄."""
        return FrameGoal(theta=math.atan2(frame[1, 0], frame[0, 0]))


MODE = PlanarPose
