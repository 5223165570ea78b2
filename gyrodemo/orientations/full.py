"""A full goal rotation R̄: eq. (4.9)'s orientation APE with the desired ω̄ of (4.15).

e_o = ½ Σᵢ rᵢ × r̄ᵢ (columns of R and R̄),  torque γ e_o,  Û_o = ½ γ tr(I − R̄ᵀR),
ω̄ = vee(skew(R̄ Rᵀ)) = (R̄Rᵀ − I)^∨ for small errors.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo import measures
from gyrodemo.orientations.base import FrameGoal, GoalKind, OrientationGoal, Potential


@njit(cache=True)
def _goal_times_rt(g: np.ndarray, R: np.ndarray, i: int, j: int) -> float:
    """(R̄ Rᵀ)[i, j] with R̄ given by rows in ``g``."""
    return g[3 * i] * R[j, 0] + g[3 * i + 1] * R[j, 1] + g[3 * i + 2] * R[j, 2]


@njit(cache=True)
def orientation(
    gamma: float,
    g: np.ndarray,
    axis: np.ndarray,
    R: np.ndarray,
    omega_bar: np.ndarray,
    torque: np.ndarray,
) -> float:
    """Torque γ e_o and ω̄ = vee(skew(R̄ Rᵀ)), with R̄ by rows in ``g`` (9); returns s².

    s² = 2Û_o/γ = tr(I − R̄ᵀR) = ½ ‖R − R̄‖²_F, summed from the differences (exact near
    the goal, where 3 − tr(R̄ᵀR) would cancel).
    """
    ex = 0.0
    ey = 0.0
    ez = 0.0
    for i in range(3):
        a0, a1, a2 = R[0, i], R[1, i], R[2, i]
        b0, b1, b2 = g[i], g[3 + i], g[6 + i]
        ex += a1 * b2 - a2 * b1
        ey += a2 * b0 - a0 * b2
        ez += a0 * b1 - a1 * b0
    torque[0] = 0.5 * gamma * ex
    torque[1] = 0.5 * gamma * ey
    torque[2] = 0.5 * gamma * ez
    omega_bar[0] = 0.5 * (_goal_times_rt(g, R, 2, 1) - _goal_times_rt(g, R, 1, 2))
    omega_bar[1] = 0.5 * (_goal_times_rt(g, R, 0, 2) - _goal_times_rt(g, R, 2, 0))
    omega_bar[2] = 0.5 * (_goal_times_rt(g, R, 1, 0) - _goal_times_rt(g, R, 0, 1))
    s2 = 0.0
    for i in range(3):
        for j in range(3):
            s2 += (R[i, j] - g[3 * i + j]) ** 2
    return 0.5 * s2


class FullOrientation:
    """The end effector turns to the goal rotation R̄."""

    kind: ClassVar[str] = "full"
    planar_arms: ClassVar[bool] = False
    spatial_arms: ClassVar[bool] = True
    angle_in_task: ClassVar[bool] = False
    steers: ClassVar[bool] = True
    goal_kind: ClassVar[GoalKind] = "rotation"

    def potential(self, R: np.ndarray, goal: OrientationGoal, gamma: float) -> Potential:
        """Û_o = ½ tr(K_o (I − R̄ᵀR)) with K_o = γ I, tr(R̄ᵀR) = Σᵢⱼ R̄ᵢⱼ Rᵢⱼ."""
        return 0.5 * gamma * (3.0 - np.einsum("ij,...ij->...", goal.rotation, R))

    def error_deg(self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal) -> np.ndarray:
        """The angle of R̄ᵀR."""
        return measures.rotation_error_deg(R, goal.rotation)

    def metrics(
        self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal, spatial: bool
    ) -> dict[str, float]:
        """The rotation error and APE, and the tilt of the z axis from R̄'s."""
        angle = measures.rotation_error_deg(R, goal.rotation)
        tilt = measures.tilt_deg(R[:, :, 2], goal.rotation[:, 2])
        return {
            "max_orientation_ape": float(np.max(measures.orientation_ape(R, goal.rotation))),
            "max_orientation_error_deg": float(np.max(angle)),
            "final_orientation_error_deg": float(angle[-1]),
            "max_tilt_deg": float(np.max(tilt)),
            "final_tilt_deg": float(tilt[-1]),
        }

    def frame(self, goal: OrientationGoal) -> np.ndarray:
        """R̄."""
        return goal.rotation

    def from_frame(self, frame: np.ndarray) -> FrameGoal:
        """The gizmo's rotation is the new R̄."""
        return FrameGoal(rotation=frame)


MODE = FullOrientation
