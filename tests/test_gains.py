"""The gain-schedule contract: any scalar gain keeps the gyroscopic force work-free."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo import gains, kernels

KINDS = gains.gain_kinds()


@pytest.mark.parametrize("kind", KINDS)
def test_every_schedule_keeps_the_gyroscopic_power_zero_on_random_states(kind: str) -> None:
    arm = gd.load_robot("wam7")
    ctrl = gd.Controller(arm, gd.with_changes(gd.scenario("wam7-gyro-axis"), k_pg_mode=kind))
    rng = np.random.default_rng(8)
    for _ in range(30):
        q = arm.q_home + rng.uniform(-0.6, 0.6, arm.nv)
        v = rng.normal(0.0, 1.0, arm.nv)
        _, terms = ctrl.torque(q, v)
        gyro = terms["gyro_position"]
        assert abs(gyro @ v) <= 1e-12 * max(1.0, np.linalg.norm(gyro) * np.linalg.norm(v))
        # the step used the schedule's gain, and reports it
        used = ctrl.step._state[kernels.ST_K_PG]
        assert used >= 0.0 and np.isfinite(used)


@pytest.mark.parametrize("kind", KINDS)
def test_every_schedule_declares_at_most_its_share_of_the_law_array(kind: str) -> None:
    schedule = gains.gain_schedule(kind)
    assert len(schedule.params_declared) <= gains.MAX_PARAMS
    module = importlib.import_module(schedule.__module__)
    assert callable(module.gain)


def test_the_constant_schedule_is_the_thesis_s_law() -> None:
    from gyrodemo.gains.constant import gain

    assert gain(37.5, np.array([0.3, -0.1, 0.2]), 3, np.zeros(4)) == 37.5
    with pytest.raises(gd.InvalidScenario, match="choose one of constant"):
        gd.with_changes(gd.scenario("line-2dof"), k_pg_mode="wild")
