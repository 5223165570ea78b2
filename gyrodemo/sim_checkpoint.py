"""A simulator's checkpoints: take its whole state as a value, and continue from one.

:class:`Checkpoints` is a mixin of :class:`gyrodemo.simulator.Simulator`:
:meth:`~Checkpoints.state` copies what the next steps read into a
:class:`~gyrodemo.sim_state.SimState`, :meth:`~Checkpoints.restore` puts one back (into
the same simulator or a new one of the same arm), so that it continues bit for bit.
"""

from __future__ import annotations

import collections
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from gyrodemo.law.control import Controller
from gyrodemo.robots import Robot
from gyrodemo.scenario import Scenario
from gyrodemo.sim_state import SimState


class Checkpoints:
    """Mixin of :class:`~gyrodemo.simulator.Simulator`: its state as a checkpoint.

    Reads and writes the simulator's state, clock, held and delayed torques, sensing
    memory and random generator; restores settings through ``set_scenario``.
    """

    robot: Robot
    model: pin.Model
    controller: Controller
    scenario: Scenario
    q: np.ndarray
    v: np.ndarray
    q_before: np.ndarray
    v_before: np.ndarray
    t: float
    step_count: int
    _until_control: int
    _gravity_left_out: bool
    tau_hold: np.ndarray
    tau: np.ndarray
    _pending: collections.deque[tuple[int, np.ndarray]]
    v_measured: np.ndarray
    _v_filtered: np.ndarray
    _q_encoder: np.ndarray | None
    rng: np.random.Generator
    gyro_power: float
    controlled: bool
    set_scenario: Callable[[Scenario], None]

    def state(self) -> SimState:
        """A checkpoint of everything the next steps read (copies; see gyrodemo.sim_state)."""
        ctrl = self.controller
        return SimState(
            scenario=self.scenario,
            robot=self.robot.name,
            q=np.array(self.q, dtype=float),
            v=np.array(self.v, dtype=float),
            t=self.t,
            step_count=self.step_count,
            until_control=self._until_control,
            tau_hold=np.array(self.tau_hold, dtype=float),
            tau=np.array(self.tau, dtype=float),
            pending=tuple((at, torque.copy()) for at, torque in self._pending),
            v_measured=np.array(self.v_measured, dtype=float),
            v_filtered=self._v_filtered.copy(),
            q_encoder=None if self._q_encoder is None else self._q_encoder.copy(),
            rng=dict(self.rng.bit_generator.state),
            gyro_power=float(self.gyro_power),
            controlled=bool(self.controlled),
            goal=ctrl.goal,
            path_params=ctrl.path.params.copy(),
            evaluation=ctrl.evaluation(),
        )

    def restore(self, state: SimState) -> None:
        """Continue from a checkpoint of this arm: the next steps are those it would take.

        The checkpoint's settings replace this simulator's (as :meth:`set_scenario`), then
        its state, goal, path and the law's last evaluation.

        Raises:
            ValueError: The checkpoint is of another arm; nothing changes.

        """
        if state.robot != self.robot.name or state.q.shape != (self.model.nq,):
            raise ValueError(
                f"a checkpoint of {state.robot!r} cannot restore into a {self.robot.name!r}"
                " simulator"
            )
        if state.scenario is not self.scenario:
            self.set_scenario(state.scenario)
        self.controller.restore_goal(state.goal, state.path_params)
        self.controller.restore_evaluation(*state.evaluation)
        self.q, self.v = state.q.copy(), state.v.copy()
        self.q_before, self.v_before = self.q, self.v
        self.t, self.step_count = state.t, state.step_count
        self._until_control = state.until_control
        self._gravity_left_out = False
        self.tau_hold, self.tau = state.tau_hold.copy(), state.tau.copy()
        self._pending = collections.deque((at, torque.copy()) for at, torque in state.pending)
        self.v_measured = state.v_measured.copy()
        self._v_filtered = state.v_filtered.copy()
        self._q_encoder = None if state.q_encoder is None else state.q_encoder.copy()
        self.rng = np.random.default_rng()
        self.rng.bit_generator.state = state.rng
        self.gyro_power, self.controlled = state.gyro_power, state.controlled
