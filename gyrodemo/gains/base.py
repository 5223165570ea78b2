"""The contract of a gain schedule for the position gyroscopic force.

The force F^g = k ẋ × (v̄ × ẋ) does no work for any scalar k, so k may depend on the state:
k = k(k_p^g, ẋ). One module per schedule holds a compiled ``gain(k, p_dot, dim, params)``
(by that name) that returns the gain to use this step from the set k_p^g, the task
velocity ṗ and the schedule's own parameters (packed in declared order), and a class
meeting :class:`GainSchedule`; :mod:`gyrodemo.law.compose` compiles it into the step kernel.
``tests/test_gains.py`` checks, for every registered schedule, that the gyroscopic power
stays zero on random states.
"""

from __future__ import annotations

from typing import ClassVar, Protocol

from gyrodemo.params import Param

MAX_PARAMS = 4
"""How many numbers a schedule may declare (their slots in the law's parameter array)."""


class GainSchedule(Protocol):
    """One gain schedule (stateless; its parameters come from the scenario)."""

    kind: ClassVar[str]
    """Its registered name, the scenario's ``k_pg_mode`` value."""
    params_declared: ClassVar[tuple[Param, ...]]
    """Its parameters, by flat name (at most :data:`MAX_PARAMS` numbers)."""
