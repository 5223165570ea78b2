"""The thesis's schedule: k_p^g as set, whatever the state (Table 4.1)."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo.params import Param


@njit(cache=True)
def gain(k: float, p_dot: np.ndarray, dim: int, params: np.ndarray) -> float:
    """k_p^g."""
    return k


class Constant:
    """k_p^g, constant."""

    kind: ClassVar[str] = "constant"
    params_declared: ClassVar[tuple[Param, ...]] = ()


SCHEDULE = Constant
