"""The gain-schedule contract: any scalar gain keeps the gyroscopic force work-free."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo import gains
from gyrodemo.law import kernels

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


def test_the_speed_normalised_gain_is_k_pg_times_v_ref_over_the_floored_speed() -> None:
    arm = gd.load_robot("wam7")
    sc = gd.with_changes(
        gd.scenario("wam7-gyro-axis"),
        k_pg_mode="speed-normalised",
        k_pg_v_ref=0.7,
        k_pg_v_min=0.05,
    )
    ctrl = gd.Controller(arm, sc)
    rng = np.random.default_rng(3)
    for scale in (1e-3, 0.1, 1.0, 3.0):  # below the floor and above it
        q = arm.q_home + rng.uniform(-0.5, 0.5, arm.nv)
        v = rng.normal(0.0, scale, arm.nv)
        ctrl.torque(q, v)
        speed = float(np.linalg.norm(ctrl.step.p_dot[:3]))
        expected = sc.k_pg * 0.7 / max(speed, 0.05)
        assert ctrl.step._state[kernels.ST_K_PG] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("name", ["circle-3dof-speednorm", "wam7-gyro-axis"])
def test_with_the_speed_normalised_gain_the_energy_only_falls(name: str) -> None:
    sc = gd.with_changes(gd.scenario(name), k_pg_mode="speed-normalised", duration_s=2.0)
    res = gd.simulate(sc)
    assert np.all(np.abs(res.gyro_power_w) < 1e-9)
    # V = T + Û never rises: the steering costs nothing, only damping dissipates
    assert np.max(np.diff(res.energy_j)) < 1e-9
    assert res.energy_j[-1] < 0.5 * res.energy_j[0]


def test_the_speed_normalised_gain_follows_the_circle_closer_than_the_constant_one() -> None:
    sn = gd.simulate(gd.scenario("circle-3dof-speednorm"))
    const = gd.simulate(gd.with_changes(gd.scenario("circle-3dof-speednorm"), k_pg_mode="constant"))
    assert sn.metrics["max_contour_error_m"] < 0.012  # the thesis's 1.2 cm
    assert sn.metrics["max_contour_error_m"] < 0.5 * const.metrics["max_contour_error_m"]
