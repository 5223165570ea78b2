"""A simulator's whole state as a value: checkpoints to fork, restore and replay from.

:meth:`gyrodemo.simulator.Simulator.state` takes one and
:meth:`gyrodemo.simulator.Simulator.restore` puts it back, into the same simulator or a
new one of the same arm. The restored simulator continues exactly as the original would
have: the same steps, bit for bit. So it carries everything a step reads besides the
settings: the state and the clock, the held torque and the torques still in the delay
queue, the sensing model's filter and encoder memory, the random generator's state, the
goal with its path (and the path's own state, such as a polyline's active segment), and
the law's last evaluation, which the implicit gyroscopic solve reuses between samples.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from gyrodemo.goal import Goal
from gyrodemo.scenario_fields import Scenario


@dataclasses.dataclass(frozen=True, eq=False)
class SimState:
    """A checkpoint of a :class:`gyrodemo.simulator.Simulator` (arrays are copies)."""

    scenario: Scenario
    """The settings it ran with (restore applies them)."""
    robot: str
    """The arm's name: a state restores only into a simulator of the same arm."""
    q: np.ndarray
    v: np.ndarray
    t: float
    step_count: int
    until_control: int
    """Physics steps until the next control step."""
    tau_hold: np.ndarray
    """The held torque, whole (with any gravity compensation)."""
    tau: np.ndarray
    """The torque the plant applied in the last step, whole."""
    pending: tuple[tuple[int, np.ndarray], ...]
    """Torques still in the delay queue: (step they apply at, torque)."""
    v_measured: np.ndarray
    v_filtered: np.ndarray
    q_encoder: np.ndarray | None
    rng: dict[str, Any]
    """``numpy.random.Generator.bit_generator.state``."""
    gyro_power: float
    controlled: bool
    goal: Goal
    path_params: np.ndarray
    """The path's parameter array, including any state the path keeps in it."""
    evaluation: tuple[np.ndarray, bool, np.ndarray, np.ndarray]
    """The law's last evaluation (``Controller.evaluation``): its arena (law, results,
    gyroscopic factors), whether it evaluated since the reset, and the end effector's x, R."""

    @property
    def nbytes(self) -> int:
        """Bytes of its arrays (what a ring of checkpoints holds per entry)."""
        arrays = [self.q, self.v, self.tau_hold, self.tau, self.v_measured, self.v_filtered]
        arena, _, x, R = self.evaluation
        arrays += [self.path_params, arena, x, R]
        arrays += [torque for _, torque in self.pending]
        if self.q_encoder is not None:
            arrays.append(self.q_encoder)
        return sum(a.nbytes for a in arrays)
