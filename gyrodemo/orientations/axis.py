"""One goal axis ā for the end effector's z axis a: eq. (4.12) and ω̄ = a × ā.

    torque γ a × ā,  Û_o = γ (1 − āᵀa),  ω̄ = a × ā.

Rotation about the axis itself is free.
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
    """ω̄ = a × ā and the torque γ ω̄ (a: the EEF z axis, ā: ``axis``); returns s².

    s² = 2Û_o/γ = 2 (1 − āᵀa) = ‖a − ā‖², summed from the differences.
    """
    a0, a1, a2 = R[0, 2], R[1, 2], R[2, 2]
    b0, b1, b2 = axis[0], axis[1], axis[2]
    omega_bar[0] = a1 * b2 - a2 * b1
    omega_bar[1] = a2 * b0 - a0 * b2
    omega_bar[2] = a0 * b1 - a1 * b0
    for i in range(3):
        torque[i] = gamma * omega_bar[i]
    return (a0 - b0) ** 2 + (a1 - b1) ** 2 + (a2 - b2) ** 2


def axis_frame(axis: np.ndarray, R: np.ndarray) -> np.ndarray:
    """A rotation whose z column is ``axis``, as close to ``R`` as possible."""
    z = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    x = R[:, 0] - (R[:, 0] @ z) * z
    if np.linalg.norm(x) < 1e-6:
        x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


class AxisOrientation:
    """The end effector's z axis turns to the goal axis ā."""

    kind: ClassVar[str] = "axis"
    planar_arms: ClassVar[bool] = False
    spatial_arms: ClassVar[bool] = True
    angle_in_task: ClassVar[bool] = False
    steers: ClassVar[bool] = True
    goal_kind: ClassVar[GoalKind] = "axis"

    def potential(self, R: np.ndarray, goal: OrientationGoal, gamma: float) -> Potential:
        """Û_o = γ (1 − āᵀa): the potential whose force is γ J_oᵀ (a × ā), eq. 4.12."""
        return gamma * (1.0 - np.asarray(R)[..., :, 2] @ goal.axis)

    def error_deg(self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal) -> np.ndarray:
        """The tilt of a from ā."""
        return measures.tilt_deg(np.asarray(R)[..., :, 2], goal.axis)

    def metrics(
        self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal, spatial: bool
    ) -> dict[str, float]:
        """The tilt of the z axis from ā."""
        tilt = measures.tilt_deg(R[:, :, 2], goal.axis)
        return {"max_tilt_deg": float(np.max(tilt)), "final_tilt_deg": float(tilt[-1])}

    def frame(self, goal: OrientationGoal) -> np.ndarray:
        """A frame on ā, as close to R̄ as possible."""
        return axis_frame(goal.axis, goal.rotation)

    def from_frame(self, frame: np.ndarray) -> FrameGoal:
        """The gizmo's z axis is the new ā."""
        return FrameGoal(axis=frame[:, 2])


MODE = AxisOrientation
