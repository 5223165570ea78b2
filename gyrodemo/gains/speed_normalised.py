"""A speed-normalised gyroscopic gain: k = k_p^g v_ref / max(‖ṗ‖, v_min) (thesis Ch. 5).

The gyroscopic force F^g = k ṗ × (v̄ × ṗ) is quadratic in the speed, so with a constant k
the rate at which it turns the velocity, ‖F^g‖ / (m ‖ṗ‖) ∝ k ‖ṗ‖, vanishes where the arm
is slow: at the start and near the goal, where the thesis's paths bow most. Dividing k by
the speed makes the force linear in it and the turning rate independent of it. The floor
v_min keeps k finite at rest (there F^g → 0 anyway); v_ref is the speed at which k equals
the set k_p^g, so the slider keeps its meaning. Any scalar k leaves F^g · ṗ = 0: the force
still does no work, and the energy still only falls.

‖ṗ‖ is the norm over the task coordinates (for the planar pose task it includes θ̇ in
rad/s, as the gyroscopic force itself does).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numba import njit

from gyrodemo.params import Param, Slider

V_REF = Param(
    "k_pg_v_ref",
    0.1,
    1e-3,
    10.0,
    "m/s",
    "Speed-normalised k_p^g: the speed at which the gain equals k_p^g.",
    slider=Slider("v_ref [m/s]", 0.01, 2.0, 0.01),
)
V_MIN = Param(
    "k_pg_v_min",
    0.02,
    1e-4,
    10.0,
    "m/s",
    "Speed-normalised k_p^g: the speed floor (the gain is at most k_p^g v_ref / v_min).",
    slider=Slider("v_min [m/s]", 0.001, 0.2, 0.001),
)


@njit(cache=True)
def gain(k: float, p_dot: np.ndarray, dim: int, params: np.ndarray) -> float:
    """k_p^g v_ref / max(‖ṗ‖, v_min), with (v_ref, v_min) = params[0:2]."""
    speed2 = 0.0
    for i in range(dim):
        speed2 += p_dot[i] * p_dot[i]
    return k * params[0] / max(math.sqrt(speed2), params[1])


class SpeedNormalised:
    """k_p^g scaled by v_ref / speed, floored at v_min: a turning rate that does not fade."""

    kind: ClassVar[str] = "speed-normalised"
    params_declared: ClassVar[tuple[Param, ...]] = (V_REF, V_MIN)


SCHEDULE = SpeedNormalised
