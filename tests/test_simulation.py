"""Simulation: energy behaviour, convergence, path straightening, divergence guard."""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Iterator, Mapping

import numpy as np
import pinocchio as pin
import pytest
from tools.marks import slow_but

import gyrodemo as gd
from gyrodemo.run_log import RunLog

TASK_SCENARIOS = [n for n in gd.scenario_names() if gd.scenario(n).law == "task"]
GYRO_LINE_SCENARIOS = [
    n
    for n in gd.scenario_names()
    if gd.scenario(n).path == "line"
    and gd.scenario(n).k_pg > 0
    and gd.scenario(n).orientation != "planar"
    and gd.scenario(n).obstacle is None  # a detour round a sphere is meant to leave the line
    and f"{n}-kg0" in gd.scenario_names()
]


def ideal_sensing(sc: gd.Scenario) -> bool:
    """Exact, undelayed measurements: the conditions of the zero-work property."""
    return (
        sc.velocity_noise == 0
        and sc.encoder_bits == 0
        and sc.control_delay_s == 0
        and not sc.digital_damping
    )


class Runs(Mapping[str, gd.Result]):
    """Every shipped scenario's run, each simulated the first time a test reads it."""

    def __init__(self) -> None:
        self._done: Mapping[str, gd.Result] = {}

    def __getitem__(self, name: str) -> gd.Result:
        if name not in self._done:
            self._done[name] = gd.simulate(gd.scenario(name))
        return self._done[name]

    def __iter__(self) -> Iterator[str]:
        return iter(gd.scenario_names())

    def __len__(self) -> int:
        return len(gd.scenario_names())


@pytest.fixture(scope="module")
def results() -> Mapping[str, gd.Result]:
    return Runs()


@pytest.mark.parametrize("name", slow_but(TASK_SCENARIOS, "line-2dof"))
def test_every_scenario_reaches_its_goal(results: Mapping[str, gd.Result], name: str) -> None:
    sc = gd.scenario(name)
    m = results[name].metrics
    assert m["final_position_error_m"] <= sc.goal_tolerance_m, m
    assert np.isfinite(m["time_to_goal_s"])


@pytest.mark.parametrize("name", slow_but(GYRO_LINE_SCENARIOS, "line-2dof"))
def test_gyroscopic_force_at_least_halves_the_worst_deviation(
    results: Mapping[str, gd.Result], name: str
) -> None:
    with_gyro = results[name].metrics["max_path_deviation_m"]
    without = results[f"{name}-kg0"].metrics["max_path_deviation_m"]
    assert with_gyro <= 0.5 * without, (with_gyro, without)


def test_planar_pose_line_is_straighter_and_holds_theta_better(
    results: Mapping[str, gd.Result],
) -> None:
    # se2-3dof's line runs through the q2 = pi singularity of the arm (the wrist passes
    # 109.96 mm from the shoulder, |l1 - l2| = 110 mm: docs/reproduction.md), so the
    # gyroscopic force cannot halve the deviation there at k^g = 200; it must still improve
    # both the path and the orientation.
    gyro, twin = results["se2-3dof"].metrics, results["se2-3dof-kg0"].metrics
    assert gyro["max_path_deviation_m"] < 0.7 * twin["max_path_deviation_m"]
    assert gyro["max_orientation_error_deg"] < 0.5 * twin["max_orientation_error_deg"]


def test_line_scenarios_with_twins_exist() -> None:
    assert {"line-2dof", "line-3dof", "line-wam4", "wam7-gyro-full", "wam7-gyro-axis"} <= set(
        GYRO_LINE_SCENARIOS
    )


@pytest.mark.parametrize(
    "name",
    slow_but([n for n in gd.scenario_names() if ideal_sensing(gd.scenario(n))], "line-2dof"),
)
def test_energy_never_rises_with_damping_and_no_noise(
    results: Mapping[str, gd.Result], name: str
) -> None:
    res = results[name]
    sc = gd.scenario(name)
    if sc.law == "joint":
        # no damping: the law does no work, so V = T stays constant to integration error
        drift = np.max(np.abs(res.energy_j - res.energy_j[0])) / res.energy_j[0]
        assert drift < 2e-3
        return
    assert res.metrics["energy_increase_j"] <= 1e-6 * res.energy_j[0] + 1e-9
    # writing: each waypoint switch moves the APE goal and does work, booked in switch_work_j
    switched_in = res.metrics.get("switch_work_j", 0.0)
    assert res.energy_j[-1] - switched_in < res.energy_j[0]


@pytest.mark.slow
def test_gyroscopic_power_is_zero_without_noise(results: Mapping[str, gd.Result]) -> None:
    for name, res in results.items():
        if ideal_sensing(gd.scenario(name)):
            assert res.metrics["max_gyro_power_w"] < 1e-9, name


def test_noise_breaks_the_zero_work_property(results: Mapping[str, gd.Result]) -> None:
    # Remark 5: differentiated encoder velocity and latency make the gyroscopic force do work
    assert results["line-2dof-chatter"].metrics["max_gyro_power_w"] > 1e-3
    noisy = dataclasses.replace(gd.scenario("line-2dof"), velocity_noise=0.02, duration_s=2.0)
    assert gd.simulate(noisy).metrics["max_gyro_power_w"] > 1e-3


def test_free_motion_conserves_kinetic_energy() -> None:
    # Gravity compensated, no APE, no damping, no gyro: T must stay constant over 10 s, up to
    # the first-order integration error, which halves with the step.
    def drift(dt: float) -> float:
        sc = dataclasses.replace(
            gd.scenario("wam7-tj-full"),
            orientation="none",
            K_p=0.0,
            C_d=0.0,
            duration_s=10.0,
            dt_s=dt,
            v0=(0.3, -0.2, 0.4, 0.3, -0.5, 0.6, 0.8),
        )
        res = gd.simulate(sc)
        assert res.kinetic_j[0] > 0.01
        return float(np.max(np.abs(res.kinetic_j - res.kinetic_j[0])) / res.kinetic_j[0])

    coarse, fine = drift(1e-3), drift(5e-4)
    assert coarse < 5e-3
    assert 0.4 < fine / coarse < 0.6


def test_gyroscopic_force_does_not_change_energy_of_free_motion() -> None:
    # Same free motion, now with strong gyroscopic steering: the energy must not rise.
    sc = dataclasses.replace(
        gd.scenario("wam7-gyro-full"),
        K_p=0.0,
        gamma=0.0,
        C_d=0.0,
        duration_s=5.0,
        k_pg=300.0,
        k_og=300.0,
        v0=(0.3, -0.2, 0.4, 0.3, -0.5, 0.6, 0.8),
    )
    res = gd.simulate(sc)
    assert np.max(res.kinetic_j) <= res.kinetic_j[0] * 1.02


@pytest.mark.parametrize("k", [0.0, 100.0, 1000.0])
def test_wam_wrist_is_stable_for_any_gain_in_range(k: float) -> None:
    # explicit damping at 1 ms diverges on the 4e-5 kg m² wrist for C_d >= 0.1; the
    # implicit step must hold for the largest damping and gyroscopic gains of the sliders
    for damping in (50.0, 0.1):
        sc = dataclasses.replace(
            gd.scenario("wam7-gyro-full"), k_pg=k, k_og=k, C_d=damping, duration_s=2.0
        )
        res = gd.simulate(sc)
        assert np.all(np.isfinite(res.q))
        assert res.metrics["energy_increase_j"] <= 1e-6 * res.energy_j[0] + 1e-9


def test_coulomb_friction_leaves_error_under_quadratic_ape() -> None:
    base = dataclasses.replace(gd.scenario("line-2dof"), k_pg=0.0, duration_s=12.0)
    quadratic = gd.simulate(dataclasses.replace(base, ape="quadratic"))
    logcosh = gd.simulate(base)
    no_friction = gd.simulate(dataclasses.replace(base, ape="quadratic", coulomb=0.0))
    # the thesis saw ~5 cm on the 2-DoF arm with the quadratic APE; log-cosh cured it
    assert quadratic.metrics["final_position_error_m"] > 0.04
    assert (
        quadratic.metrics["final_position_error_m"]
        > 1.5 * no_friction.metrics["final_position_error_m"]
    )
    assert (
        logcosh.metrics["final_position_error_m"]
        < 0.25 * quadratic.metrics["final_position_error_m"]
    )


def test_zero_order_hold_holds_the_torque_between_control_steps() -> None:
    sc = dataclasses.replace(
        gd.scenario("line-2dof"), C_d=0.0, coulomb=0.0, dt_s=5e-4, control_rate_hz=100.0
    )
    sim = gd.Simulator(gd.load_robot("planar2"), sc)
    assert sim.steps_per_control == 20
    held = []
    for _ in range(40):
        sim.step()
        held.append(sim.tau.copy())
    assert np.allclose(held[0], held[19])
    assert not np.allclose(held[19], held[20])


def test_diverging_run_raises_with_the_partial_trajectory() -> None:
    # A sampled-data controller at 50 Hz with a huge stiffness is unstable (as on hardware)
    sc = dataclasses.replace(
        gd.scenario("wam7-tj-full"),
        gamma=30.0,
        control_rate_hz=100.0,
        duration_s=5.0,
    )
    with pytest.raises(gd.SimulationDiverged) as info:
        gd.simulate(sc)
    err = info.value
    assert err.result is not None
    assert 0 < err.result.t[-1] < 5.0
    assert np.all(np.isfinite(err.result.q))
    assert err.result.diverged


def test_torque_limit_saturates_the_applied_torque() -> None:
    sc = dataclasses.replace(gd.scenario("line-2dof"), torque_limit=(0.3, 0.1), duration_s=1.0)
    res = gd.simulate(sc)
    assert np.all(np.abs(res.tau[:, 0]) <= 0.3 + 1e-12)
    assert np.all(np.abs(res.tau[:, 1]) <= 0.1 + 1e-12)
    assert np.max(np.abs(res.tau[:, 0])) == pytest.approx(0.3)


def test_velocity_filter_smooths_noise() -> None:
    # arm at rest at its goal, so the measurement error is the noise alone
    base = dataclasses.replace(
        gd.scenario("line-2dof"),
        duration_s=1.0,
        K_p=0.0,
        k_pg=0.0,
        control_rate_hz=1000.0,
        velocity_noise=0.02,
    )
    noisy = gd.Simulator(gd.load_robot("planar2"), base)
    filtered = gd.Simulator(
        gd.load_robot("planar2"), dataclasses.replace(base, velocity_filter_hz=20.0)
    )
    err_noisy, err_filtered = [], []
    for _ in range(1000):
        noisy.step()
        filtered.step()
        err_noisy.append(noisy.v_measured - noisy.v_before)
        err_filtered.append(filtered.v_measured - filtered.v_before)
    assert np.std(err_filtered) < 0.5 * np.std(err_noisy)


def test_result_arrays_are_consistent() -> None:
    res = gd.simulate(dataclasses.replace(gd.scenario("wam7-gyro-axis"), duration_s=0.5))
    n = res.t.size
    assert n == 500
    assert res.q.shape == (n, 7) and res.v.shape == (n, 7) and res.tau.shape == (n, 7)
    assert res.x.shape == (n, 3) and res.R.shape == (n, 3, 3)
    assert np.allclose(np.diff(res.t), 1e-3)
    assert np.allclose(res.energy_j, res.kinetic_j + res.potential_j)
    # x is the forward kinematics of q
    robot = gd.load_robot("wam7")
    assert np.allclose(res.x[100], robot.ee_placement(res.q[100]).translation)


def test_reset_keeps_a_moved_goal_and_reanchors_at_the_start() -> None:
    robot = gd.load_robot("wam7")
    sim = gd.Simulator(robot, gd.scenario("wam7-gyro-axis"))
    for _ in range(500):
        sim.step()
    sim.controller.set_goal([-0.4, 0.1, 0.1])
    sim.reset()
    assert sim.t == 0.0 and np.allclose(sim.q, sim.controller.q0)
    assert np.allclose(sim.controller.goal_position, [-0.4, 0.1, 0.1])
    assert np.allclose(sim.controller.anchor, robot.ee_position(sim.controller.q0))


def test_encoder_model_quantises_angles_and_differentiates_velocity() -> None:
    sc = dataclasses.replace(
        gd.scenario("line-2dof"), encoder_bits=12, control_rate_hz=400.0, coulomb=0.0
    )
    sim = gd.Simulator(gd.load_robot("planar2"), sc)
    res = 2 * np.pi / 4096
    for _ in range(400):
        sim.step()
    q_meas, v_meas = sim._measure()
    assert np.allclose(q_meas / res, np.round(q_meas / res))
    assert np.max(np.abs(q_meas - sim.q)) <= res / 2 + 1e-12
    # a backward difference over one control period, in whole encoder counts
    counts = v_meas * sim.control_dt / res
    assert np.allclose(counts, np.round(counts))


def test_control_delay_applies_each_torque_later() -> None:
    base = dataclasses.replace(
        gd.scenario("line-2dof"), coulomb=0.0, control_rate_hz=0.0, dt_s=1e-3
    )
    now = gd.Simulator(gd.load_robot("planar2"), base)
    late = gd.Simulator(gd.load_robot("planar2"), dataclasses.replace(base, control_delay_s=0.005))
    assert late.delay_steps == 5 and not late.implicit_gyro
    now.step()
    first = now.tau.copy()
    applied = []
    for _ in range(6):
        late.step()
        applied.append(late.tau.copy())
    assert np.allclose(applied[:5], 0.0)  # at rest, nothing computed has arrived yet
    assert np.allclose(applied[5], first)


def test_digital_damping_is_held_by_the_controller() -> None:
    sc = dataclasses.replace(
        gd.scenario("line-2dof"),
        digital_damping=True,
        coulomb=0.0,
        viscous=0.1,
        control_rate_hz=100.0,
        dt_s=1e-3,
    )
    sim = gd.Simulator(gd.load_robot("planar2"), sc)
    assert np.allclose(sim.damping, 0.1)  # only friction stays in the plant
    for _ in range(21):  # control steps at 0, 10 and 20 ms
        sim.step()
    held = sim.tau_hold.copy()
    q20, v20 = sim.q_before, sim.v_measured
    assert np.linalg.norm(v20) > 1e-3
    expected = sim.controller.compute(q20, v20).tau.copy() - 0.5 * v20
    assert np.allclose(held, expected)


def test_one_gain_change_checks_one_field_and_keeps_the_path(monkeypatch) -> None:
    scenario_module = importlib.import_module("gyrodemo.settings_checks")
    checked: list[str] = []
    check = scenario_module._check_field
    monkeypatch.setattr(
        scenario_module,
        "_check_field",
        lambda name, kind, value: (checked.append(name), check(name, kind, value)),
    )
    sim = gd.Simulator(gd.load_robot("wam7"), gd.scenario("wam7-gyro-axis"))
    for _ in range(50):
        sim.step()
    path = sim.controller.path
    checked.clear()
    sim.apply_changes(k_pg=80.0)
    assert checked == ["k_pg"]  # not the whole scenario
    assert sim.controller.path is path  # the law's numbers changed in place
    fresh = gd.Controller(sim.robot, gd.with_changes(gd.scenario("wam7-gyro-axis"), k_pg=80.0))
    fresh.set_goal(sim.controller.goal_position, anchor_p=sim.controller.anchor)
    q, v = sim.q.copy(), sim.v.copy()
    assert np.allclose(
        sim.controller.torque(q, v)[0], fresh.torque(q, v)[0], rtol=1e-12, atol=1e-12
    )
    sim.apply_changes(rho=20.0)  # a path setting: the path is placed again, same anchor
    assert sim.controller.path is not path and sim.controller.path.rho == 20.0
    assert sim.controller.anchor == fresh.anchor


@pytest.mark.parametrize(
    "name", ["wam7-gyro-full", "panda-gyro-axis", "circle-3dof", "se2-3dof", "line-2dof-kg0"]
)
def test_the_batched_step_equals_the_general_step_on_random_states(name: str) -> None:
    # the batched step (crba, nle, gravity and the frame placement from Pinocchio, then
    # M'⁻¹ by Cholesky, the law, the Woodbury solve and Euler compiled; unlogged, gravity
    # left out of both the law and the plant) against ABA plus the separate Woodbury solve:
    # the same state after one step, to rounding, logged or not
    sc = gd.with_changes(gd.scenario(name), coulomb=0.0, control_rate_hz=0.0)
    robot = gd.load_robot(sc.robot)
    fast, logged, general = (gd.Simulator(robot, sc) for _ in range(3))
    general._batched = False
    assert fast._batched and logged._batched
    log = RunLog(20, robot.model.nq, robot.nv, len(fast.controller.goal_task))
    rng = np.random.default_rng(21)
    for _ in range(20):
        q = robot.q_home + rng.uniform(-0.5, 0.5, robot.nv)
        v = rng.normal(0.0, 1.0, robot.nv)
        for sim in (fast, logged, general):
            sim.q, sim.v = q.copy(), v.copy()
        fast.step()
        logged.advance(1, log)
        general.step()
        a_general = (general.v - v) / sc.dt_s
        for sim in (fast, logged):
            a = (sim.v - v) / sc.dt_s
            assert np.abs(a - a_general).max() <= 1e-12 * np.abs(a_general).max()
            assert np.abs(sim.q - general.q).max() <= 1e-12 * max(np.abs(q).max(), 1.0)
            assert np.allclose(sim.tau, general.tau, rtol=1e-13, atol=1e-12)
            assert np.allclose(sim.tau_hold, general.tau_hold, rtol=1e-13, atol=1e-12)
            assert np.allclose(sim.controller.jacobian, general.controller.jacobian, atol=1e-14)
        assert fast._gravity_left_out == (robot.has_gravity and sc.gravity_compensation)
        assert not logged._gravity_left_out
    assert log.count == 20
    assert np.allclose(log.column("tau")[-1], general.tau, rtol=1e-13, atol=1e-12)
    assert np.array_equal(log.column("q")[-1], general.q_before)
    kinetic = pin.computeKineticEnergy(robot.model, robot.model.createData(), q, v)
    assert log.column("kinetic")[-1] == pytest.approx(kinetic, rel=1e-13)


@pytest.mark.parametrize(
    ("name", "changes", "samples"),
    [
        ("wam7-gyro-axis", {}, 300),
        ("wam7-gyro-axis", {"coulomb": 0.05}, 300),
        ("line-2dof", {"control_rate_hz": 50.0, "dt_s": 1e-3}, 15),
    ],
)
def test_advance_is_n_steps_and_logs_each_control_step(
    name: str, changes: dict, samples: int
) -> None:
    # the batched path, and the general one (friction; a sampled-data controller at 50 Hz):
    # advance(n) ends where n step() calls end, and logs exactly what simulate() logs
    sc = gd.with_changes(gd.scenario(name), duration_s=0.3, **changes)
    robot = gd.load_robot(sc.robot)
    one, many = gd.Simulator(robot, sc), gd.Simulator(robot, sc)
    assert sc.dt_s == 1e-3 and one._batched == (not changes)
    for _ in range(300):
        one.step()
    log = RunLog(302, robot.model.nq, robot.nv, len(one.controller.goal_task))
    assert many.advance(300, log) == samples
    # equal to rounding: unlogged batched steps leave the cancelling gravity terms out
    assert np.allclose(one.q, many.q, rtol=0, atol=1e-11)
    assert np.allclose(one.v, many.v, rtol=0, atol=1e-9)
    assert one.t == many.t and one.step_count == many.step_count == 300
    run = gd.simulate(sc, robot)
    assert log.count == len(run.t) == samples
    assert np.array_equal(log.column("q"), run.q)
    assert np.array_equal(log.column("tau"), run.tau)


def test_a_diverging_batched_run_keeps_its_last_good_state() -> None:
    sc = gd.with_changes(gd.scenario("wam7-gyro-axis"), coulomb=0.0, control_rate_hz=0.0)
    sim = gd.Simulator(gd.load_robot(sc.robot), sc)
    sim.advance(10)
    q, v, t = sim.q.copy(), sim.v.copy(), sim.t
    sim.v = v * 1e6  # a joint runs away in the next step
    with pytest.raises(gd.SimulationDiverged, match="rad/s"):
        sim.advance(5)
    assert sim.t == t and sim.step_count == 10
    assert np.array_equal(sim.q, q)
