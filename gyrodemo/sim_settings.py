"""How a simulator takes its settings: the plant model, and changes while it runs.

:class:`PlantSettings` is a mixin of :class:`gyrodemo.simulator.Simulator`: it turns a
scenario's run and plant settings into the step's numbers (control rate, implicit damping,
friction, torque limits, the sensing model, the control delay), decides whether the
batched physics step applies, and applies new settings or flat-name changes without
resetting the state.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from gyrodemo.law.control import Controller, only_law
from gyrodemo.law.control_gains import per_axis
from gyrodemo.scenario import Scenario, validate, with_changes

_MAX_STEPS_PER_CONTROL = 2**53
"""Cap on physics steps per control step, so a rate of 1e-300 Hz cannot overflow."""


class PlantSettings:
    """Mixin of :class:`~gyrodemo.simulator.Simulator`: its settings (see the module).

    Expects of the simulator its ``model``, ``controller``, the unmodified armature
    ``_armature0``, the simulated model ``model_sim`` and the plant rows ``_plant``.
    """

    model: pin.Model
    controller: Controller
    scenario: Scenario
    _armature0: np.ndarray
    model_sim: pin.Model
    _plant: np.ndarray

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
