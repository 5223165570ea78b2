"""Gyroscopic obstacle avoidance: work-free steering, a conservative shell, the headline."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import gyrodemo as gd
from gyrodemo.law import diagnostics, kernels


def near_obstacle(robot: gd.Robot, rng: np.random.Generator, **changes: float):
    """A random state and a scenario whose sphere sits a few cm off the hand."""
    q = pin.randomConfiguration(robot.model, -np.pi * np.ones(robot.nq), np.pi * np.ones(robot.nq))
    x = robot.ee_placement(q).translation
    offset = rng.normal(size=3)
    if robot.planar:
        offset[2] = 0.0  # a circle in the arm's plane
    offset *= 0.1 / np.linalg.norm(offset)
    center = x + offset  # the hand is 10 cm from the centre: 4 cm off a 6-cm sphere
    sphere = (*center[:2], 0.06) if robot.planar else (*center, 0.06)
    base = gd.scenario("obstacle-wam7" if not robot.planar else "circle-3dof")
    settings = {
        "obstacle": sphere,
        "k_obs": 800.0,
        "obstacle_margin": 0.1,
        "k_repel": 3000.0,
        "repel_margin": 0.06,
    }
    sc = gd.with_changes(base, **{**settings, **changes})
    if robot.planar:
        sc = gd.with_changes(sc, q0=tuple(q))
    return q, rng.normal(size=robot.nv), gd.Controller(robot, sc), center


@pytest.mark.parametrize("name", ["wam7", "planar3"])
def test_the_obstacle_s_steering_does_no_work_and_turns_the_hand_away(name: str) -> None:
    robot = gd.load_robot(name)
    rng = np.random.default_rng(11)
    for _ in range(20):
        q, v, ctrl, center = near_obstacle(robot, rng, k_repel=0.0, k_pg=0.0)
        _, terms = ctrl.torque(q, v)
        gyro = terms["gyro_position"]
        assert np.linalg.norm(gyro) > 1e-6  # the steering is on (the path's gain is 0)
        assert abs(v @ gyro) <= 1e-12 * np.linalg.norm(gyro) * np.linalg.norm(v)
        # the task force turns the velocity toward the outward normal: F · n⊥ > 0
        n_pos = 2 if robot.planar else 3
        p, p_dot = ctrl.step.p[:n_pos], ctrl.step.p_dot[:n_pos]
        force = ctrl.step.wrench[kernels.W_GYRO_POSITION, :n_pos]
        normal = (p - center[:n_pos]) / np.linalg.norm(p - center[:n_pos])
        across = normal - (normal @ p_dot) * p_dot / (p_dot @ p_dot)
        assert force @ across > 0.0
        assert ctrl.step._state[kernels.ST_CLEARANCE] == pytest.approx(0.04, abs=1e-9)


@pytest.mark.parametrize("name", ["wam7", "planar3"])
def test_the_repelling_force_is_minus_the_gradient_of_its_potential(name: str) -> None:
    robot = gd.load_robot(name)
    rng = np.random.default_rng(12)
    model, data = robot.model, robot.model.createData()
    for _ in range(10):
        q, v, ctrl, _ = near_obstacle(robot, rng, K_p=0.0)  # only the repelling potential
        _, terms = ctrl.torque(q, v)

        def potential(qq: np.ndarray, ctrl: gd.Controller = ctrl) -> float:
            pin.framesForwardKinematics(model, data, qq)
            pose = data.oMf[ctrl.frame_id]
            return diagnostics.ape_potentials(ctrl, pose.translation, pose.rotation)[0]

        assert potential(q) > 0.0  # inside the repelling shell
        grad = np.array(
            [
                (
                    potential(pin.integrate(model, q, 1e-6 * e))
                    - potential(pin.integrate(model, q, -1e-6 * e))
                )
                / 2e-6
                for e in np.eye(robot.nv)
            ]
        )
        assert np.allclose(terms["ape_position"], -grad, atol=1e-6, rtol=1e-5)


def test_round_the_sphere_with_the_energy_never_rising() -> None:
    res = gd.simulate(gd.scenario("obstacle-wam7"))
    twin = gd.simulate(gd.with_changes(gd.scenario("obstacle-wam7"), k_obs=0.0, k_repel=0.0))
    assert twin.metrics["min_clearance_m"] < -0.05  # the thesis's law goes straight through
    assert res.metrics["min_clearance_m"] > 0.02  # the hand goes round
    assert res.metrics["final_position_error_m"] < res.scenario.goal_tolerance_m
    assert np.max(np.diff(res.energy_j)) < 1e-9
    assert np.all(np.abs(res.gyro_power_w) < 1e-9)


@pytest.mark.parametrize(
    ("obstacle", "message"),
    [
        ((0.1, 0.2, 0.05), "obstacle must be \\(x, y, z, radius\\) for this arm, got 3"),
        ((0.1, 0.2, 0.3, -0.05), "radius must be > 0"),
        ((0.1, 0.2, 0.3, 9.0), "out of range"),
        ((0.1, 0.2), "obstacle must have 3 or 4 entries"),
    ],
)
def test_a_bad_obstacle_is_refused_with_what_is_valid(obstacle, message) -> None:
    with pytest.raises((ValueError, gd.InvalidScenario), match=message):
        sc = gd.with_changes(gd.scenario("obstacle-wam7"), obstacle=obstacle)
        gd.Controller(gd.load_robot("wam7"), sc)
