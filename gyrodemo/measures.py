"""Per-sample error measures of a pose against its goal, one definition for every consumer.

The run's metrics, the figures, the report and the app's probe all measure through these
functions, so a number means the same thing wherever it is printed or plotted. Each takes
one sample or a stack of samples (a leading ``...`` batch shape) and returns an array of the
batch shape: a 0-d array for one sample (``float()`` it). Rotations act on column vectors
(world = R @ body), as in :mod:`gyrodemo.rotations`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

_MIN_NORM = 1e-12
"""Vectors shorter than this have no direction: :func:`signed_angle_deg` gives them 0."""


def _relative_trace(R: ArrayLike, R_goal: ArrayLike) -> np.ndarray:
    """tr(R̄ᵀR) = Σᵢⱼ R̄ᵢⱼ Rᵢⱼ, in [−1, 3] for rotations."""
    return np.einsum("...ij,...ij->...", np.asarray(R_goal, float), np.asarray(R, float))


def rotation_error_deg(R: ArrayLike, R_goal: ArrayLike) -> np.ndarray:
    """Geodesic angle between a rotation and its goal: the angle of R̄ᵀR.

    φ = arccos((tr(R̄ᵀR) − 1) / 2), with the cosine clipped to [−1, 1] so that rounding
    cannot leave the domain of arccos; φ ∈ [0°, 180°].

    Args:
        R: Rotation(s), (..., 3, 3).
        R_goal: Goal rotation R̄, (3, 3) or broadcastable to ``R``.

    Returns:
        φ in degrees, shape (...).

    """
    cos_angle = np.clip((_relative_trace(R, R_goal) - 1.0) / 2.0, -1.0, 1.0)
    return np.asarray(np.degrees(np.arccos(cos_angle)))


def orientation_ape(R: ArrayLike, R_goal: ArrayLike) -> np.ndarray:
    """The orientation APE per unit γ: ½ tr(I − R̄ᵀR) = ½ (3 − tr(R̄ᵀR)) = 1 − cos φ.

    Dimensionless, in [0, 2]: 0 at the goal, 2 at a half turn (φ of
    :func:`rotation_error_deg`).

    Args:
        R: Rotation(s), (..., 3, 3).
        R_goal: Goal rotation R̄, (3, 3) or broadcastable to ``R``.

    Returns:
        The APE per unit γ, shape (...).

    """
    return np.asarray(0.5 * (3.0 - _relative_trace(R, R_goal)))


def tilt_deg(axis: ArrayLike, axis_goal: ArrayLike) -> np.ndarray:
    """Tilt of a unit axis from the goal axis: arccos(a · ā), the cosine clipped to [−1, 1].

    Both must be unit vectors (the one-axis task compares the EEF z axis, a column of R,
    with the normalised goal axis ā); the result is in [0°, 180°].

    Args:
        axis: Unit axis (3,) or axes (N, 3), e.g. ``R[..., :, 2]``.
        axis_goal: Unit goal axis ā, (3,).

    Returns:
        The tilt in degrees, shape () or (N,).

    """
    cos_tilt = np.clip(np.asarray(axis, float) @ np.asarray(axis_goal, float), -1.0, 1.0)
    return np.asarray(np.degrees(np.arccos(cos_tilt)))


def segment_deviation(p: ArrayLike, a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Distance of a point from the segment a–b (the desired straight path), in metres.

    d = ‖p − (a + s (b − a))‖ with s = clip((p − a)·(b − a) / ‖b − a‖², 0, 1): the nearest
    point of the segment, so beyond either end the distance is to that end. A degenerate
    segment (a = b) gives ‖p − a‖.

    Args:
        p: Point (dim,) or points (N, dim) [m].
        a: Start of the segment (dim,) [m].
        b: End of the segment (dim,) [m].

    Returns:
        d [m], shape () or (N,).

    """
    p, a, b = (np.asarray(v, float) for v in (p, a, b))
    seg = b - a
    length_sq = float(seg @ seg)
    s = np.clip((p - a) @ seg / length_sq, 0.0, 1.0) if length_sq > 0.0 else np.zeros(p.shape[:-1])
    return np.asarray(np.linalg.norm(p - (a + np.asarray(s)[..., None] * seg), axis=-1))


def wrap_angle(theta: ArrayLike, ref: ArrayLike = 0.0) -> np.ndarray:
    """θ moved by whole turns to within π of ``ref``: ref + ((θ − ref + π) mod 2π) − π.

    The result lies in [ref − π, ref + π) [rad]; with ref = 0, in [−π, π). The same formula
    as the law's own :func:`gyrodemo.law.kernels.wrap_angle` (compiled, scalar).

    Args:
        theta: Angle(s) [rad].
        ref: Reference angle(s) [rad], broadcastable to ``theta``.

    Returns:
        The wrapped angle(s) [rad].

    """
    ref_arr = np.asarray(ref, float)
    return np.asarray(
        ref_arr + np.mod(np.asarray(theta, float) - ref_arr + math.pi, 2.0 * math.pi) - math.pi
    )


def heading_error_deg(theta: ArrayLike, theta_goal: ArrayLike) -> np.ndarray:
    """Planar heading error, the short way round: |wrap(θ − θ̄)| in degrees, in [0°, 180°].

    Args:
        theta: Heading(s) θ of the EEF in the plane [rad].
        theta_goal: Goal heading θ̄ [rad], broadcastable to ``theta``.

    Returns:
        |θ − θ̄| wrapped to at most a half turn [deg].

    """
    diff = np.asarray(theta, float) - np.asarray(theta_goal, float)
    return np.asarray(np.abs(np.degrees(wrap_angle(diff))))


def signed_angle_deg(v: ArrayLike, ref: ArrayLike) -> np.ndarray:
    """Angle of each row of ``v`` from ``ref`` [deg]: signed in 2-D, unsigned otherwise.

    2-D: atan2(r × v, r · v) ∈ (−180°, 180°], positive counter-clockwise from r. Otherwise
    arccos(v · r / (‖v‖ ‖r‖)) ∈ [0°, 180°], the cosine clipped to [−1, 1]. A row (or a
    reference) shorter than 1e-12 has no direction and gives 0. The joint law's direction
    error θ = angle(q̇, q̄) is this angle.

    Args:
        v: Vectors as rows, (N, n).
        ref: Reference vector r, (n,).

    Returns:
        The angles [deg], (N,).

    """
    v = np.asarray(v, float)
    ref = np.asarray(ref, float)
    dots = v @ ref
    norms = np.linalg.norm(v, axis=1) * np.linalg.norm(ref)
    safe = np.where(norms > _MIN_NORM, norms, 1.0)
    if v.shape[1] == 2:
        crosses = ref[0] * v[:, 1] - ref[1] * v[:, 0]
        ang = np.degrees(np.arctan2(crosses, dots))
    else:
        ang = np.degrees(np.arccos(np.clip(dots / safe, -1.0, 1.0)))
    return np.where(norms > _MIN_NORM, ang, 0.0)


def energy_increase(energy: np.ndarray) -> float:
    """Largest rise of an energy signal along the run: max over t of V(t) − min_{s≤t} V(s)."""
    if energy.size == 0:
        return 0.0
    return float(np.max(energy - np.minimum.accumulate(energy)))
