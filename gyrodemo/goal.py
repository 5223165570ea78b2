"""The controller's goal: where the APE pulls and where the desired path starts.

An immutable value: moving the goal makes a new one (:meth:`Goal.checked`), so a reader
never sees a half-moved goal and no field exists only sometimes.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from gyrodemo.messages import quote
from gyrodemo.orientations.base import OrientationGoal

Floats = Sequence[float] | np.ndarray


@dataclasses.dataclass(frozen=True, eq=False)
class Goal:
    """A placed goal (arrays are read-only copies)."""

    position: np.ndarray
    """x̄: 2 entries for planar arms, else 3 (m)."""
    rotation: np.ndarray
    """R̄ (3, 3), a rotation."""
    axis: np.ndarray
    """ā (3,), unit."""
    theta: float
    """θ̄ (rad), the planar pose task's goal angle."""
    task: tuple[float, ...]
    """The goal task point: x̄, with θ̄ appended for the planar pose task."""
    anchor: tuple[float, ...]
    """The task point where the desired path starts (the EEF when the goal was placed)."""

    @property
    def orientation(self) -> OrientationGoal:
        """R̄, ā and θ̄ for the orientation mode."""
        return OrientationGoal(self.rotation, self.axis, self.theta)

    @classmethod
    def checked(
        cls,
        position: Floats,
        rotation: Floats | np.ndarray,
        axis: Floats,
        theta: float,
        *,
        planar: bool,
        angle_in_task: bool,
        anchor: Floats,
    ) -> Goal:
        """A goal from raw values, checked; R̄ is projected onto SO(3), ā normalised.

        Raises:
            ValueError: Wrong sizes, non-finite numbers, a singular or reflecting R̄, a zero
                ā; the message names what is wrong.

        """
        pos = np.asarray(position, dtype=float).ravel()
        want = 2 if planar else 3
        if pos.size != want or not np.all(np.isfinite(pos)):
            raise ValueError(f"goal position must be {want} finite numbers, got {quote(position)}")
        R = np.asarray(rotation, dtype=float)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)):
            raise ValueError("goal rotation must be a finite 3x3 matrix")
        u, sing, vt = np.linalg.svd(R)
        if sing[-1] < 1e-6 * max(sing[0], 1e-300):
            raise ValueError("goal rotation must be a rotation matrix; this one is singular")
        R = u @ vt  # project to SO(3) so drift or rounding never breaks the APE
        if np.linalg.det(R) < 0:
            raise ValueError("goal rotation must be a rotation (det = +1)")
        ax = np.asarray(axis, dtype=float)
        n = float(np.linalg.norm(ax)) if ax.shape == (3,) else math.nan
        if not math.isfinite(n) or n < 1e-9:
            raise ValueError("goal axis must be a non-zero finite 3-vector")
        if not math.isfinite(float(theta)):
            raise ValueError("goal theta must be finite")
        task = (*pos.tolist(), float(theta)) if angle_in_task else tuple(pos.tolist())
        arrays = [pos, R, ax / n]
        for a in arrays:
            a.setflags(write=False)
        return cls(
            position=arrays[0],
            rotation=arrays[1],
            axis=arrays[2],
            theta=float(theta),
            task=task,
            anchor=tuple(float(a) for a in anchor),
        )
