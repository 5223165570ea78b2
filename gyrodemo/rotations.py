"""Small SO(3) helpers on plain floats and NumPy arrays.

Conventions: rotation matrices act on column vectors, world = R @ body. viser wants
quaternions as (w, x, y, z), Pinocchio stores (x, y, z, w); convert only here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

Mat3 = Sequence[Sequence[float]]


def orientation_error(R: Mat3, R_goal: Mat3) -> list[float]:
    """e_o = ½ (n × n̄ + s × s̄ + a × ā), eq. (4.7), with n, s, a the columns of R.

    γ e_o is the world-frame torque −∂Û_o/∂θ of Û_o = ½ γ tr(I − R̄ᵀR).
    """
    ex = ey = ez = 0.0
    for i in range(3):
        a0, a1, a2 = R[0][i], R[1][i], R[2][i]
        b0, b1, b2 = R_goal[0][i], R_goal[1][i], R_goal[2][i]
        ex += a1 * b2 - a2 * b1
        ey += a2 * b0 - a0 * b2
        ez += a0 * b1 - a1 * b0
    return [0.5 * ex, 0.5 * ey, 0.5 * ez]


def desired_angular_velocity(R: Mat3, R_goal: Mat3) -> list[float]:
    """ω̄ = (R̄Rᵀ − I)^∨ ≈ ½ (dR₃₂ − dR₂₃, dR₁₃ − dR₃₁, dR₂₁ − dR₁₂), dR = R̄Rᵀ, eq. (4.15).

    This is sin(angle) times the world-frame axis that rotates R onto R̄.
    """

    def d(i: int, j: int) -> float:
        return R_goal[i][0] * R[j][0] + R_goal[i][1] * R[j][1] + R_goal[i][2] * R[j][2]

    return [0.5 * (d(2, 1) - d(1, 2)), 0.5 * (d(0, 2) - d(2, 0)), 0.5 * (d(1, 0) - d(0, 1))]


def cross(a: Sequence[float], b: Sequence[float]) -> list[float]:
    """A × b for 3-vectors of floats (np.cross costs microseconds a call)."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def angle_between_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two vectors in degrees (0 if either is zero)."""
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na < 1e-15 or nb < 1e-15:
        return 0.0
    return math.degrees(math.acos(max(-1.0, min(1.0, float(a @ b) / (na * nb)))))


def rotation_angle_deg(R: np.ndarray, R_goal: np.ndarray) -> float:
    """Geodesic angle between two rotations, degrees."""
    c = (float(np.trace(np.asarray(R_goal).T @ np.asarray(R))) - 1.0) / 2.0
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def rpy_deg(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (degrees) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return np.degrees(pin.rpy.matrixToRpy(np.asarray(R, dtype=float)))


def wxyz_from_matrix(R: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of a rotation matrix, as viser wants it."""
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    return np.array([w, x, y, z])


def matrix_from_wxyz(wxyz: Sequence[float]) -> np.ndarray:
    """Rotation matrix of a (w, x, y, z) quaternion (normalised first)."""
    w, x, y, z = (float(c) for c in wxyz)
    q = pin.Quaternion(w, x, y, z)
    q.normalize()
    return q.toRotationMatrix()
