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
import dataclasses
import math
import os
from typing import Any

import numpy as np
import pinocchio as pin

from gyrodemo import diagnostics, fused, kernels
from gyrodemo.control import Controller, only_law, per_axis
from gyrodemo.errors import SimulationDiverged
from gyrodemo.metrics import compute_metrics
from gyrodemo.robots import Robot, load_robot
from gyrodemo.run_log import RunLog
from gyrodemo.scenario import Scenario, validate, with_changes
from gyrodemo.sim_state import SimState

MAX_JOINT_SPEED = 100.0
"""rad/s; a faster joint means the run has blown up."""

LOG_BUDGET_BYTES = 2 * 1024**3
"""Most memory one :func:`simulate` run may hold (2 GiB); see :func:`memory_budget_bytes`."""

_WORK_FLOATS_PER_SAMPLE = 24
"""Floats per sample :func:`simulate` allocates beyond its logs: the energies of ``Result``
(kinetic, potential, their sum and a temporary) and the metrics' temporaries (errors,
deviations, angles, reached indices; at most about 20 alive at once)."""

_MAX_STEPS_PER_CONTROL = 2**53
"""Cap on physics steps per control step, so a rate of 1e-300 Hz cannot overflow."""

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


class Simulator:
    """Steppable simulation state: the app drives it live, :func:`simulate` in a loop.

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
        self._configure_plant(scenario)
        self.reset()

    # ------------------------------------------------------------------ settings
    def _configure_plant(self, sc: Scenario) -> None:
        plant, nv = sc.plant_settings, self.model.nv
        self.dt = float(sc.run_settings.dt_s)
        if plant.control_rate_hz > 0:
            # (1/rate)/dt, not 1/(rate*dt): the product of two tiny numbers underflows to 0
            steps = 1.0 / plant.control_rate_hz / self.dt
            self.steps_per_control = max(1, int(round(min(steps, _MAX_STEPS_PER_CONTROL))))
        else:
            self.steps_per_control = 1
        self.C_d = per_axis(sc.law_settings.C_d, nv, "C_d")  # the analog damper
        self.digital_damping = bool(plant.digital_damping)
        viscous = per_axis(plant.viscous, nv, "viscous")
        # the plant's implicit damping: friction, plus C_d unless the controller applies it
        self.damping = viscous if self.digital_damping else self.C_d + viscous
        self.coulomb = per_axis(plant.coulomb, nv, "coulomb")
        self.has_coulomb = bool(np.any(self.coulomb > 0))
        self.coulomb_eps = float(plant.coulomb_smoothing)
        limit = per_axis(plant.torque_limit, nv, "torque_limit")
        self.torque_limit = np.where(limit > 0, limit, np.inf)
        self.has_limit = bool(np.any(limit > 0))
        self.noise = float(plant.velocity_noise)
        control_dt = self.dt * self.steps_per_control
        self.control_dt = control_dt
        self.encoder_res = (
            2.0 * math.pi / 2.0**plant.encoder_bits if plant.encoder_bits > 0 else 0.0
        )
        if self.encoder_res > 0 and self.model.nq != self.model.nv:
            raise ValueError("encoder_bits needs an arm of revolute joints only (nq == nv)")
        self.delay_steps = int(round(plant.control_delay_s / self.dt))
        fc = float(plant.velocity_filter_hz)
        self.filter_gain = 1.0 - math.exp(-2.0 * math.pi * fc * control_dt) if fc > 0 else 1.0
        # a continuous-time law (control every step, exact velocity) treats the gyroscopic
        # force implicitly; a sampled-data controller holds it, as hardware would
        self.implicit_gyro = (
            self.steps_per_control == 1
            and plant.control_rate_hz == 0
            and self.noise == 0.0
            and self.filter_gain == 1.0
            and self.encoder_res == 0.0
            and self.delay_steps == 0
            and not self.digital_damping
        )
        self._implicit = self._armature0 + self.dt * self.damping
        self.model_sim.armature = self._implicit
        self._arm_buf = self._implicit.copy()
        self._batched = (
            self.implicit_gyro
            and not (self.has_coulomb or self.has_limit)
            and not self.controller.joint_law
        )
        """The physics step is the batched one (see advance)."""
        # rows by kernels.PLANT_*: what plant_torque and the batched step read every step
        rows = (self.damping, self.coulomb, self.torque_limit, self._implicit, self._armature0)
        for i, row in enumerate(rows):
            self._plant[i] = row

    def set_scenario(self, scenario: Scenario) -> None:
        """Apply new gains and plant settings without resetting the state."""
        validate(scenario)
        self.controller.set_gains(scenario)
        self.scenario = scenario
        self._configure_plant(scenario)

    def apply_changes(self, **changes: Any) -> Scenario:
        """Change settings by flat name without resetting the state; returns the new scenario.

        One slider's worth of work: only the changed fields are checked
        (:func:`gyrodemo.scenario.with_changes`), the law's numbers are updated in place, and
        the path and the plant are rebuilt only if one of their settings changed.

        Raises:
            InvalidScenario: An unknown name or an invalid value; nothing changes.

        """
        scenario = with_changes(self.scenario, **changes)
        self.controller.set_gains(scenario, changed=set(changes))
        self.scenario = scenario
        if not only_law(changes) or "C_d" in changes:
            self._configure_plant(scenario)
        return scenario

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
    def _measure(self) -> tuple[np.ndarray, np.ndarray]:
        """What the controller sees: (q, q̇) through the encoder model, noise and filter."""
        q, v = self.q, self.v
        if self.encoder_res > 0.0:
            res = self.encoder_res
            q = np.round(self.q / res) * res
            if self._q_encoder is not None:
                v = (q - self._q_encoder) / self.control_dt
            self._q_encoder = q
        if self.noise > 0.0:
            v = v + self.noise * self.rng.standard_normal(v.shape)
        if self.filter_gain < 1.0:
            self._v_filtered += self.filter_gain * (v - self._v_filtered)
            v = self._v_filtered
        self.v_measured = v
        return q, v

    def _control(self) -> None:
        q, v = self._measure()
        ctrl = self.controller
        tau = ctrl.compute(q, v, self.v).tau
        if self.digital_damping:
            tau = tau - self.C_d * v
        self.gyro_power = ctrl.gyro_power
        if self.delay_steps == 0:
            self.tau_hold = tau.copy()
        else:
            self._pending.append((self.step_count + self.delay_steps, tau.copy()))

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
                ctrl.took_batched_steps()
                self.t = t
                self.step_count += done
                self._gravity_left_out = leave_out
                self.gyro_power = float(self._power[0])
                self.controlled = True
                if log is not None:
                    log.count = k
        return done if log is not None else 0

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

    def _general_step(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, v_new: np.ndarray, dq: np.ndarray
    ) -> float:
        """ABA with friction, saturation and the sampled-data cases; returns max |q̇⁺|."""
        dt = self.dt
        kernels.plant_torque(
            self.tau_hold, v, self._plant, self.coulomb_eps, dt, tau, self._arm_buf
        )
        if self.has_coulomb or self.has_limit:
            self.model_sim.armature = self._arm_buf
        a = pin.aba(self.model_sim, self.data_sim, q, v, tau)
        if self.implicit_gyro:
            factors = self.controller.gyro_factors(v)
            if factors is not None:
                Minv = pin.computeMinverse(self.model_sim, self.data_sim, q)
                U, V = factors
                kernels.woodbury_step(
                    Minv, U, V, a, dt, self._a_buf, self._woodbury[2 * U.shape[0] :]
                )
                a = self._a_buf
        return float(kernels.euler_update(v, a, dt, v_new, dq))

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

    def energies(self) -> tuple[float, float]:
        """(T, Û) of the current state: kinetic and artificial potential energy (J)."""
        return self.kinetic_energy(), diagnostics.potential(self.controller, self.q)

    def kinetic_energy(self) -> float:
        """T = ½ q̇ᵀ M(q) q̇ of the current state (J), with the true inertia."""
        return float(pin.computeKineticEnergy(self.model, self.data, self.q, self.v))


@dataclasses.dataclass
class Result:
    """A simulated run, sampled at every control step.

    Attributes:
        t: Time (s), (N,).
        q, v: Joint positions and velocities, (N, nq), (N, nv).
        tau: Applied joint torque at the sample (N, nv).
        x: End-effector position (N, 3), world frame.
        R: End-effector rotation (N, 3, 3).
        p: Task point (N, dim): (x, y), (x, y, z) or (x, y, θ).
        v_bar: Desired task velocity at the sample (N, dim).
        gyro_power_w: q̇ᵀ τ_g with the true velocity (N,).
        tau_gyro: τ_g as computed at each control step, before any latency (N, nv).
        kinetic_j, potential_j, energy_j: T, Û and V = T + Û (N,).
        metrics: Scalar results, units in the names.
        scenario: The scenario that ran.
        anchor: Start of the desired path (task point).
        goal: Goal task point.
        diverged: True if the run ended early by divergence.

    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    x: np.ndarray
    R: np.ndarray
    p: np.ndarray
    v_bar: np.ndarray
    gyro_power_w: np.ndarray
    kinetic_j: np.ndarray
    potential_j: np.ndarray
    energy_j: np.ndarray
    metrics: dict[str, float]
    scenario: Scenario
    anchor: np.ndarray
    goal: np.ndarray
    diverged: bool = False
    tau_gyro: np.ndarray | None = None
    """Gyroscopic joint torque the controller computed at each sample (N, nv)."""
    deviation_m: np.ndarray | None = None
    """Each sample's distance from the desired path in force then (N,) [m]; None for the
    joint-space law, which has no path."""


def simulate(scenario: Scenario, robot: Robot | None = None) -> Result:
    """Run a scenario from its start for ``duration_s`` and measure it.

    Args:
        scenario: What to run (``gyrodemo.scenario(name)``, possibly replaced).
        robot: A loaded robot to reuse; default loads ``scenario.robot``.

    Returns:
        The sampled trajectory with its metrics.

    Raises:
        ValueError: Invalid scenario (the message names the field and its range), a
            duration shorter than one step, or a run whose logs would not fit in
            :func:`memory_budget_bytes` (the message names the longest duration that fits
            at that step). Both are refused before anything is allocated.
        SimulationDiverged: The run blew up; ``err.result`` holds it up to then.

    """
    robot, sim, n_steps, n_log = _prepared(scenario, robot)
    ctrl = sim.controller
    nq, nv, dim = robot.model.nq, robot.model.nv, len(ctrl.goal_task)
    log = RunLog(n_log, nq, nv, dim)
    diverged: SimulationDiverged | None = None
    try:
        sim.advance(n_steps, log)
    except SimulationDiverged as err:
        diverged = err
    result = _finish(robot, ctrl, scenario, log, diverged is not None)
    result.metrics = compute_metrics(result, ctrl)
    if not ctrl.joint_law:
        result.deviation_m = ctrl.path.deviation(result.p[:, : 2 if robot.planar else 3])
    if diverged is not None:
        raise SimulationDiverged(str(diverged), result=result, time_s=diverged.time_s)
    return result


def check_fits(scenario: Scenario, robot: Robot | None = None) -> None:
    """Raise what :func:`simulate` would raise before it steps.

    A bad scenario, or logs over :func:`memory_budget_bytes` (the message names the longest
    duration that fits). For programs that do other work before simulating (``gyrodemo
    export`` records the run first): they refuse at once instead of after that work.

    Raises:
        ValueError: As :func:`simulate`.

    """
    _prepared(scenario, robot)


def _prepared(scenario: Scenario, robot: Robot | None) -> tuple[Robot, Simulator, int, int]:
    """(robot, simulator, steps, log rows) of a checked run that fits its memory budget."""
    validate(scenario)
    if robot is None:
        robot = load_robot(scenario.robot)
    if scenario.ee_frame:
        robot = robot.with_ee_frame(scenario.ee_frame)
    sim = Simulator(robot, scenario)
    n_steps, n_log = _log_size(sim)
    nq, nv, dim = robot.model.nq, robot.model.nv, len(sim.controller.goal_task)
    _check_fits(sim, n_log, run_bytes(1, nq, nv, dim))
    return robot, sim, n_steps, n_log


def memory_budget_bytes() -> int:
    """Most memory one :func:`simulate` run may hold for its logs and results.

    :data:`LOG_BUDGET_BYTES` (2 GiB), or a quarter of the machine's physical memory
    (``os.sysconf``) if that is less, so that a run plus a CSV export of it (a copy of its
    columns) stays within half the machine. Where ``os.sysconf`` cannot tell, 2 GiB.
    """
    try:
        physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, OSError, ValueError):
        return LOG_BUDGET_BYTES
    return min(LOG_BUDGET_BYTES, physical // 4) if physical > 0 else LOG_BUDGET_BYTES


def run_bytes(n_samples: int, nq: int, nv: int, dim: int) -> int:
    """Estimated peak bytes :func:`simulate` holds for a run of ``n_samples`` samples.

    Args:
        n_samples: Logged samples (one per control step, plus two).
        nq: Configuration size of the robot.
        nv: Velocity size of the robot.
        dim: Task dimension (2 or 3).

    Returns:
        The preallocated logs (t, q, v, tau, x, R, p, v_bar, gyro power, tau_gyro) plus
        what the results and metrics add per sample, in bytes.

    """
    logged = fused.log_width(nq, nv, dim)
    return 8 * n_samples * (logged + _WORK_FLOATS_PER_SAMPLE)


def _log_size(sim: Simulator) -> tuple[int, int]:
    """(physics steps, log rows) of a run; a run must take at least one step."""
    sc = sim.scenario
    n_steps = int(round(sc.duration_s / sim.dt))
    if n_steps < 1:
        raise ValueError(
            f"duration_s={sc.duration_s:g} is shorter than one step of dt_s={sim.dt:g};"
            f" give duration_s >= {sim.dt:g}"
        )
    return n_steps, n_steps // sim.steps_per_control + 2


def _check_fits(sim: Simulator, n_log: int, sample_bytes: int) -> None:
    """Refuse a run whose logs would not fit, naming the longest duration that would."""
    budget = memory_budget_bytes()
    need = n_log * sample_bytes
    if need <= budget:
        return
    sc, dt, per_control = sim.scenario, sim.dt, sim.steps_per_control
    gib = 1024.0**3
    # the largest n_steps with n_steps // per_control + 2 <= budget // sample_bytes
    max_steps = (budget // sample_bytes - 1) * per_control - 1
    longest = _round_down(max_steps * dt)
    fits = (
        f"at dt_s={dt:g} the longest duration that fits is duration_s={longest:g}"
        if longest >= dt
        else f"no duration fits at dt_s={dt:g}"
    )
    rate = " or a lower control_rate_hz" if sc.control_rate_hz > 0 else ""
    raise ValueError(
        f"duration_s={sc.duration_s:g} at dt_s={dt:g} would log {n_log:,} samples, about"
        f" {need / gib:.1f} GiB, over the {budget / gib:.1f} GiB memory budget of one run;"
        f" {fits} (a larger dt_s{rate} logs fewer samples)"
    )


def _round_down(x: float, digits: int = 3) -> float:
    """``x`` rounded down to ``digits`` significant digits (0 for x <= 0)."""
    if x <= 0:
        return 0.0
    step = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.floor(x / step * (1.0 + 1e-12)) * step


def _finish(
    robot: Robot, ctrl: Controller, scenario: Scenario, log: RunLog, diverged: bool
) -> Result:
    t, q, v, x, R = (log.column(name) for name in ("t", "q", "v", "x", "R"))
    p, vb = log.column("p"), log.column("v_bar")
    if ctrl.joint_law:
        # Appendix A runs carry no APE; fill the task arrays from kinematics
        data = robot.model.createData()
        for i in range(len(t)):
            pin.framesForwardKinematics(robot.model, data, q[i])
            x[i] = data.oMf[ctrl.frame_id].translation
            R[i] = data.oMf[ctrl.frame_id].rotation
            p[i] = ctrl.task_point(x[i], R[i])
            vb[i] = 0.0
    data = robot.model.createData()
    n = len(t)
    kinetic = log.column("kinetic").copy()
    if ctrl.joint_law:
        potential = np.zeros(n)
    else:
        potential = diagnostics.ape_potential_series(ctrl, x, R)
    if robot.has_gravity and not ctrl.gravity_compensation:
        potential += np.fromiter(
            (pin.computePotentialEnergy(robot.model, data, qi) for qi in q), float, n
        )
    return Result(
        t=t,
        q=q,
        v=v,
        tau=log.column("tau"),
        x=x,
        R=R,
        p=p,
        v_bar=vb,
        gyro_power_w=log.column("power"),
        tau_gyro=log.column("tau_gyro"),
        kinetic_j=kinetic,
        potential_j=potential,
        energy_j=kinetic + potential,
        metrics={},
        scenario=scenario,
        anchor=np.array(ctrl.anchor),
        goal=np.array(ctrl.goal_task),
        diverged=diverged,
    )
