"""Small SO(3) helpers for drawing and metrics (the law's own math is in kernels.py).

Conventions: rotation matrices act on column vectors, world = R @ body. viser wants
quaternions as (w, x, y, z), Pinocchio stores (x, y, z, w); convert only here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from gyrodemo import measures


def rotation_angle_deg(R: np.ndarray, R_goal: np.ndarray) -> float:
    """Geodesic angle between two rotations, degrees (:func:`measures.rotation_error_deg`)."""
    return float(measures.rotation_error_deg(R, R_goal))


def rpy_deg(R: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (degrees) of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return np.degrees(pin.rpy.matrixToRpy(np.asarray(R, dtype=float)))


def wxyz_from_matrix(R: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of a rotation matrix, as viser wants it."""
    # Column-major on purpose: eigenpy 3.13's Quaternion(matrix) leaks the 72-byte copy it
    # makes of a row-major (C-order) array, 80 B a call; the scene calls this every frame
    # (0.14 MB/min, found by the 30-minute soak). tests/test_rotations.py guards it.
    x, y, z, w = pin.Quaternion(np.asfortranarray(R, dtype=float)).coeffs()
    return np.array([w, x, y, z])


def matrix_from_wxyz(wxyz: Sequence[float] | np.ndarray) -> np.ndarray:
    """Rotation matrix of a (w, x, y, z) quaternion (normalised first)."""
    w, x, y, z = (float(c) for c in wxyz)
    q = pin.Quaternion(w, x, y, z)
    q.normalize()
    return q.toRotationMatrix()
