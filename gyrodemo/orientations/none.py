"""No orientation goal: no orientation APE, no ω̄ (the orientation gyroscopic term is off).

A spatial arm's rotation is still reported against its start rotation, so a run with a
free wrist shows how far it turned.
"""

from __future__ import annotations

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
    """Nothing: no torque, no ω̄ (the law cleared both); −1: no potential to shape."""
    return -1.0


class NoOrientation:
    """No orientation control."""

    kind: ClassVar[str] = "none"
    planar_arms: ClassVar[bool] = True
    spatial_arms: ClassVar[bool] = True
    angle_in_task: ClassVar[bool] = False
    steers: ClassVar[bool] = False
    goal_kind: ClassVar[GoalKind] = "none"

    def potential(self, R: np.ndarray, goal: OrientationGoal, gamma: float) -> Potential:
        """0: no orientation potential."""
        return 0.0

    def error_deg(self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal) -> np.ndarray:
        """nan: nothing to plot."""
        return np.full(np.shape(theta), np.nan)

    def metrics(
        self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal, spatial: bool
    ) -> dict[str, float]:
        """A spatial arm's rotation away from its start rotation (the goal's R̄)."""
        if not spatial:
            return {}
        angle = measures.rotation_error_deg(R, goal.rotation)
        return {
            "max_orientation_ape": float(np.max(measures.orientation_ape(R, goal.rotation))),
            "max_orientation_error_deg": float(np.max(angle)),
            "final_orientation_error_deg": float(angle[-1]),
        }

    def frame(self, goal: OrientationGoal) -> np.ndarray:
        """R̄ (the gizmo does not turn)."""
        return goal.rotation

    def from_frame(self, frame: np.ndarray) -> FrameGoal:
        """Nothing: a turned gizmo sets no orientation goal."""
        return FrameGoal()


MODE = NoOrientation
