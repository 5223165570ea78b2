"""The log-cosh APE: U = K/λ log cosh(λ e), force K tanh(λ e) (thesis Sec. 3.3).

Quadratic near the goal, linear far from it: the force saturates at K, so a far goal does
not demand a huge torque, and near the goal the pull stays stiffer than a spring's of the
same far-field force, which beats Coulomb friction.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo.ape.base import Number


@njit(cache=True)
def force(e: float, k: float, lam: float) -> float:
    """K tanh(λ e)."""
    return k * math.tanh(lam * e)


class LogCosh:
    """A saturating spring."""

    kind: ClassVar[str] = "logcosh"

    def potential(self, e: Number, k: float, lam: float) -> Number:
        """K/λ log cosh(λ e), without overflow: log cosh z = |z| + log1p(e^(−2|z|)) − log 2."""
        z = np.abs(lam * e)
        return k / lam * (z + np.log1p(np.exp(-2.0 * z)) - math.log(2.0))


SHAPE = LogCosh
