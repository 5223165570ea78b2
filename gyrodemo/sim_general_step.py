"""The general physics step: the sensing model, sampled-data control, friction and limits.

:class:`GeneralStep` is a mixin of :class:`gyrodemo.simulator.Simulator`: what the
controller measures (encoder quantisation, velocity noise, a first-order filter), a control
step with its zero-order hold and delay queue, and one step of the plant through
Pinocchio's ABA with Coulomb friction, torque saturation and, for continuous control, the
implicit gyroscopic solve. :meth:`~gyrodemo.simulator.Simulator.step` takes it wherever the
batched step does not apply.
"""

from __future__ import annotations

import collections

import numpy as np
import pinocchio as pin

from gyrodemo.law import kernels
from gyrodemo.law.control import Controller


class GeneralStep:
    """Mixin of :class:`~gyrodemo.simulator.Simulator`: its general (non-batched) step.

    Expects of the simulator its state, its settings (see
    :class:`~gyrodemo.sim_settings.PlantSettings`), the controller and the step's buffers.
    """

    q: np.ndarray
    v: np.ndarray
    v_measured: np.ndarray
    _v_filtered: np.ndarray
    _q_encoder: np.ndarray | None
    rng: np.random.Generator
    controller: Controller
    gyro_power: float
    tau_hold: np.ndarray
    _pending: collections.deque[tuple[int, np.ndarray]]
    step_count: int
    dt: float
    control_dt: float
    encoder_res: float
    noise: float
    filter_gain: float
    digital_damping: bool
    C_d: np.ndarray
    delay_steps: int
    coulomb_eps: float
    has_coulomb: bool
    has_limit: bool
    implicit_gyro: bool
    model_sim: pin.Model
    data_sim: pin.Data
    _plant: np.ndarray
    _arm_buf: np.ndarray
    _a_buf: np.ndarray
    _woodbury: np.ndarray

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
