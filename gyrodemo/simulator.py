"""Forward-dynamics simulation of an arm under the gyroscopic controller.

One physics step (semi-implicit Euler on the configuration manifold):

    τ   = τ_hold − D q̇⁺ − f_c(q̇)         (τ_hold from the last control step: zero-order hold)
    q̇⁺ = q̇ + Δt (M + Δt D)⁻¹ (τ_hold − D q̇ − f_c − b(q, q̇))
    q⁺  = q ⊕ Δt q̇⁺                       (pinocchio.integrate)

D = C_d + viscous is treated implicitly: adding Δt D to the model's armature makes
Pinocchio's ABA solve (M + Δt D) a = …, which costs nothing extra and keeps the WAM's light
wrist stable for any damping (explicit damping at 1 ms diverges for the thesis's C_d). The
smoothed Coulomb friction f_c = c tanh(q̇/ε) is linearised the same way. Control
(gravity, APE and gyroscopic terms) runs every physics step or at ``control_rate_hz``,
from a velocity measurement that may carry noise and pass a first-order low-pass filter.
"""

from __future__ import annotations

import collections

import numpy as np
import pinocchio as pin

from gyrodemo.errors import SimulationDiverged
from gyrodemo.law import chain, diagnostics, fused, kernel_mode
from gyrodemo.law.control import Controller
from gyrodemo.robots import Robot
from gyrodemo.run_log import RunLog
from gyrodemo.scenario import Scenario
from gyrodemo.sim_checkpoint import Checkpoints
from gyrodemo.sim_general_step import GeneralStep
from gyrodemo.sim_settings import PlantSettings

MAX_JOINT_SPEED = 100.0
"""rad/s; a faster joint means the run has blown up."""

_NO_LOG = np.zeros((0, 0))
"""The log argument of a batched step that logs nothing."""

_CRBA, _NLE, _GRAVITY = pin.crba, pin.nonLinearEffects, pin.computeGeneralizedGravity
_PLACE, _WORLD = pin.updateFramePlacement, pin.Convention.WORLD
_VMAX = MAX_JOINT_SPEED
"""The Pinocchio calls of the batched step, looked up once."""

_EUCLIDEAN_JOINTS = frozenset(
    f"JointModel{kind}"
    for kind in ("RX", "RY", "RZ", "RevoluteUnaligned", "PX", "PY", "PZ", "PrismaticUnaligned")
)
"""Joints whose configuration integrates as q + Δq (one coordinate, not wrapped)."""


def _euclidean(model: pin.Model) -> bool:
    """True when ``pinocchio.integrate(q, Δq)`` is q + Δq for every joint of the model."""
    return all(joint.shortname() in _EUCLIDEAN_JOINTS for joint in list(model.joints)[1:])


def _support_mask(model: pin.Model, frame_id: int) -> np.ndarray:
    """1 for each velocity coordinate of a joint that moves the frame, else 0."""
    mask = np.zeros(model.nv)
    for joint in model.supports[model.frames[frame_id].parentJoint]:
        if joint > 0:
            start = model.joints[joint].idx_v
            mask[start : start + model.joints[joint].nv] = 1.0
    return mask


class Simulator(PlantSettings, GeneralStep, Checkpoints):
    """Steppable simulation state: the app drives it live, :func:`simulate` in a loop.

    Its settings are :class:`~gyrodemo.sim_settings.PlantSettings`, the general
    (non-batched) step :class:`~gyrodemo.sim_general_step.GeneralStep`, and its
    checkpoints :class:`~gyrodemo.sim_checkpoint.Checkpoints`; the batched step and the
    loop of :meth:`advance` are here. :func:`gyrodemo.simulation.simulate` runs one from its
    start.

    Args:
        robot: The arm.
        scenario: Start, law, gains and plant settings.

    """

    def __init__(self, robot: Robot, scenario: Scenario):
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        self.model_sim = self.model.copy()
        self.data_sim = self.model_sim.createData()
        self._armature0 = self.model.armature.copy()
        self.controller = Controller(robot, scenario)
        self.scenario = scenario
        nq, nv = self.model.nq, self.model.nv
        self._work = np.zeros(fused.work_size(nq, nv))
        """Every buffer of the physics step, in one array (see fused.work_views)."""
        views = fused.work_views(self._work, nq, nv)
        self._plant, self._w_tau_hold = views.plant, views.tau_hold
        self._tau_buf, self._a_buf, self._dq_buf = views.tau, views.a, views.dq
        support, self._w_v_before = views.support, views.v_before
        self._w_q_before, state, self._woodbury = views.q_before, views.state, views.woodbury
        self._q_state, self._v_state = state[:nq], state[nq:]
        """(q, q̇) of the batched steps, updated in place (see advance)."""
        data, ctrl = self.controller.data, self.controller
        self._power = ctrl.step.gyro_power_view
        # views into Pinocchio's Data, taken once: each attribute read builds a new array
        self._pin_views = (data.M, data.nle, data.J, ctrl.step.x, ctrl.step.R)
        self._model_free = self.model.copy()
        """The arm without gravity: its b = C(q, q̇) q̇ when the gravity terms cancel."""
        self._model_free.gravity.setZero()
        self._data_free = self._model_free.createData()
        self._b_free = self._data_free.nle
        self._gravity_left_out = False
        """The last batched steps left g(q) out of the law and the plant (see advance)."""
        support[:] = _support_mask(self.model, self.controller.frame_id)
        self._euclidean = _euclidean(self.model)
        found = chain.chain_of(self.model, self.controller.frame_id)
        self._arm = None if found is None else (*found, chain.scratch_of(found[0]))
        """The serial arm's tables for the compiled loop (see _advance_compiled), or None."""
        self._no_g = np.zeros(0)
        self._configure_plant(scenario)
        self.reset()

    def reset(self, q0: np.ndarray | None = None) -> None:
        """Back to the scenario's start (or ``q0``) at rest, time zero.

        The goal stays where it is (it may have been moved); the desired path is
        re-anchored at the start's end-effector position.
        """
        sc = self.scenario
        ctrl = self.controller
        self.q = (ctrl.q0 if q0 is None else np.asarray(q0, dtype=float)).copy()
        ctrl.last = None
        ctrl.set_goal(ctrl.goal_position, anchor_q=self.q)
        self.v = np.asarray(sc.v0, dtype=float).copy() if sc.v0 else np.zeros(self.model.nv)
        if self.v.shape != (self.model.nv,):
            raise ValueError(f"v0 must have {self.model.nv} entries, got {self.v.size}")
        self.t = 0.0
        self.step_count = 0
        self._until_control = 0
        self._gravity_left_out = False
        self.tau_hold = np.zeros(self.model.nv)
        self.tau = np.zeros(self.model.nv)
        self.v_measured = self.v.copy()
        self._v_filtered = self.v.copy()
        self._q_encoder: np.ndarray | None = None
        self._pending: collections.deque[tuple[int, np.ndarray]] = collections.deque()
        self.rng = np.random.default_rng(sc.seed)
        self.gyro_power = 0.0
        self.controlled = False
        self.q_before, self.v_before = self.q, self.v
        """The state at the start of the last step (what a control step then measured)."""

    # ------------------------------------------------------------------ stepping
    def step(self) -> None:
        """Advance one physics step of ``dt_s``.

        Raises:
            SimulationDiverged: The new state is not finite or a joint runs away; the
                simulator keeps the last good state.

        """
        if self._batched:
            self._advance_batched(1, None)
            return
        if self._until_control <= 0:
            self._control()
            self._until_control = self.steps_per_control
            self.controlled = True
        else:
            self.controlled = False
        self._until_control -= 1
        pending = self._pending
        while pending and pending[0][0] <= self.step_count:
            self.tau_hold = pending.popleft()[1]
        q, v = self.q, self.v
        v_new = np.empty_like(v)
        speed = self._general_step(q, v, self._tau_buf, v_new, self._dq_buf)
        self._check_speed(speed, self.t)
        self._tau = self._tau_buf
        self._gravity_left_out = False
        self.q_before, self.v_before = q, v
        self.q = pin.integrate(self.model, q, self._dq_buf)
        self.v = v_new
        self.t += self.dt
        self.step_count += 1

    def advance(self, n: int, log: RunLog | None = None) -> int:
        """Advance ``n`` physics steps in one call; logs each control step into ``log``.

        The same steps as ``n`` calls of :meth:`step`. On the continuous-control path (the
        law at every step from the exact state, no friction or torque limit, the task
        law) each step is four Pinocchio calls and one compiled call that evaluates the
        law, takes the physics step and writes the log row, with no Python between steps
        but the loop; elsewhere it loops over :meth:`step`.

        Args:
            n: Physics steps to take (≥ 0).
            log: Where each control step's sample goes, if anywhere (it must have room).

        Returns:
            The log rows written.

        Raises:
            SimulationDiverged: As :meth:`step`; the steps before it stand (and are
                logged), the simulator keeps the last good state.
            ValueError: ``log`` has no room for the control steps of ``n`` steps.

        """
        if n <= 0:
            return 0
        if log is not None:
            rows = self._control_steps_in(n)
            if log.count + rows > log.array.shape[0]:
                raise ValueError(
                    f"the log has room for {log.array.shape[0] - log.count} samples;"
                    f" {n} steps take {rows}"
                )
        if self._batched:
            return self._advance_batched(n, log)
        start = log.count if log is not None else 0
        step = self.controller.step
        for _ in range(n):
            self.step()
            if log is not None and self.controlled:
                state = (self.q_before, self.v_before, self.tau, step.tau_gyro)
                parts = (*state, step.x, step.R, step.p, step.v_bar)
                kinetic = pin.computeKineticEnergy(self.model, self.data, *state[:2])
                log.append(self.t - self.dt, (self.gyro_power, kinetic), parts)
        return log.count - start if log is not None else 0

    def _control_steps_in(self, n: int) -> int:
        """How many of the next ``n`` physics steps run the controller."""
        if self._batched:
            return n
        until, every = self._until_control, self.steps_per_control
        first = max(until, 0)  # the step index (from 0) of the next control step
        return 0 if first >= n else 1 + (n - 1 - first) // every

    def _advance_batched(self, n: int, log: RunLog | None) -> int:
        """Take n steps on the batched path (see advance); returns the rows logged."""
        ctrl = self.controller
        kernel, arena, params, g, gravity = ctrl.batched_operands()
        model, data = ctrl.model, ctrl.data
        M, b, Jw, x, R = self._pin_views
        # with exact gravity compensation the law's +g(q) and the plant's −g(q) cancel: an
        # unlogged run leaves both out (the plant's b without gravity), saving Pinocchio's
        # gravity pass; tau and tau_hold add g back when read
        leave_out = gravity and log is None
        nle_model, nle_data = model, data
        if leave_out:
            nle_model, nle_data, b = self._model_free, self._data_free, self._b_free
            g, gravity = ctrl.zeros, False
        q, v = self._q_state, self._v_state
        if (
            self.q is not q
            or self.v is not v
            or self._tau_hold is not self._w_tau_hold
            or self._tau is not self._tau_buf
        ):
            self._adopt_batched_state()
        rows, k = _NO_LOG, -1
        if log is not None:
            rows, k = log.array, log.count
        fid, work, euclidean = ctrl.frame_id, self._work, self._euclidean
        t, dt, done = self.t, self.dt, 0
        if self._arm is not None and not kernel_mode.interpreting():
            # the whole loop compiled: the arm's dynamics and the law, one call for n steps
            g_out = g if gravity else self._no_g
            steps = ctrl.kernel_module.advance_steps
            operands = (M, b, g, Jw, x, R, arena, params, work, rows, k, t, dt, _VMAX)
            done, speed, t = steps(n, self._arm, not leave_out, g_out, *operands)
            if done:
                self._took(done, t, leave_out, log, k + done if k >= 0 else k)
            if done < n:
                self._check_speed(speed, t)
            return done if log is not None else 0
        try:
            for _ in range(n):
                _CRBA(model, data, q, _WORLD)
                _NLE(nle_model, nle_data, q, v)
                if gravity:
                    _GRAVITY(model, data, q)
                _PLACE(model, data, fid)
                speed = kernel(M, b, g, Jw, x, R, arena, params, work, rows, k, t, dt, _VMAX)
                if not speed <= _VMAX:
                    self._check_speed(speed, t)
                if not euclidean:
                    q[:] = pin.integrate(model, self._w_q_before, self._dq_buf)
                t += dt
                done += 1
                if k >= 0:
                    k += 1
        finally:
            if done:
                self._took(done, t, leave_out, log, k)
        return done if log is not None else 0

    def _took(self, done: int, t: float, left_out: bool, log: RunLog | None, k: int) -> None:
        """Book ``done`` batched steps that ended at time t with the log's next row k."""
        self.controller.took_batched_steps()
        self.t = t
        self.step_count += done
        self._gravity_left_out = left_out
        self.gyro_power = float(self._power[0])
        self.controlled = True
        if log is not None:
            log.count = k

    def _adopt_batched_state(self) -> None:
        """Copy q, v into the batched path's state buffers and point the simulator at them.

        After a reset, a restore, a torque set from outside or steps of the general path,
        the batched path's own buffers (which the compiled step reads and writes in place)
        take the state over.
        """
        self._q_state[:] = self.q
        self._v_state[:] = self.v
        self.q, self.v = self._q_state, self._v_state
        self.q_before, self.v_before = self._w_q_before, self._w_v_before
        self._tau_hold, self._tau = self._w_tau_hold, self._tau_buf
        self.v_measured = self.v_before

    def _check_speed(self, speed: float, t: float) -> None:
        """Raise SimulationDiverged unless max |q̇⁺| is finite and below MAX_JOINT_SPEED."""
        if speed != speed:  # NaN
            raise SimulationDiverged(f"non-finite state at t = {t:.4f} s", time_s=t)
        if speed > MAX_JOINT_SPEED:
            raise SimulationDiverged(
                f"joint speed {speed:.0f} rad/s > {MAX_JOINT_SPEED:.0f} rad/s at t = {t:.4f} s",
                time_s=t,
            )

    @property
    def tau(self) -> np.ndarray:
        """The joint torque the plant applied in the last step (nv,): τ_hold − D q̇ − f_c."""
        if self._gravity_left_out:
            return self._tau + self._gravity_at(self.q_before)
        return self._tau

    @tau.setter
    def tau(self, value: np.ndarray) -> None:
        self._tau = value
        self._gravity_left_out = False

    @property
    def tau_hold(self) -> np.ndarray:
        """The torque the controller holds until its next step (nv,)."""
        if self._gravity_left_out:
            return self._tau_hold + self._gravity_at(self.q_before)
        return self._tau_hold

    @tau_hold.setter
    def tau_hold(self, value: np.ndarray) -> None:
        if self._gravity_left_out:
            self._tau = self.tau  # keep the applied torque of the last step whole
            self._gravity_left_out = False
        self._tau_hold = value

    def _gravity_at(self, q: np.ndarray) -> np.ndarray:
        """g(q) of the arm (a new array), from the controller's spare Pinocchio Data."""
        ctrl = self.controller
        return pin.computeGeneralizedGravity(ctrl.model, ctrl.aux_data, q).copy()

    def energies(self) -> tuple[float, float]:
        """(T, Û) of the current state: kinetic and artificial potential energy (J)."""
        return self.kinetic_energy(), diagnostics.potential(self.controller, self.q)

    def kinetic_energy(self) -> float:
        """T = ½ q̇ᵀ M(q) q̇ of the current state (J), with the true inertia."""
        return float(pin.computeKineticEnergy(self.model, self.data, self.q, self.v))
