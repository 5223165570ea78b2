"""The control law term by term: zero gyroscopic power, APE = −∂Û/∂q, and every sign."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import gyrodemo as gd
from gyrodemo.law import diagnostics

ROBOTS = gd.robot_names()


def gyro_scenario(robot: gd.Robot, orientation: str) -> gd.Scenario:
    sc = gd.Scenario(
        name="test",
        robot=robot.name,
        orientation=orientation,
        ape="quadratic",
        K_p=7.0,
        gamma=2.0,
        C_d=0.3,
        k_pg=40.0,
        k_og=15.0,
    )
    return gd.with_changes(sc, rho=20.0)


def random_state(robot: gd.Robot, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    q = pin.randomConfiguration(robot.model, -np.pi * np.ones(robot.nq), np.pi * np.ones(robot.nq))
    return q, rng.normal(scale=1.0, size=robot.nv)


def orientations_for(robot: gd.Robot) -> list[str]:
    return ["none", "planar"] if robot.planar else ["none", "full", "axis"]


@pytest.mark.parametrize("name", ROBOTS)
def test_gyroscopic_terms_do_no_work(name: str) -> None:
    robot = gd.load_robot(name)
    rng = np.random.default_rng(1)
    for orientation in orientations_for(robot):
        ctrl = gd.Controller(robot, gyro_scenario(robot, orientation))
        for _ in range(20):
            q, v = random_state(robot, rng)
            tau, terms = ctrl.torque(q, v)
            gyro = terms["gyro_position"] + terms["gyro_orientation"]
            scale = np.linalg.norm(gyro) * np.linalg.norm(v) + 1e-12
            assert np.linalg.norm(gyro) > 1e-6  # the term is really on
            assert abs(v @ gyro) <= 1e-12 * scale
            assert np.allclose(tau, sum(terms.values()))


def test_joint_space_gyroscopic_law_does_no_work() -> None:
    robot = gd.load_robot("wam7")
    sc = dataclasses.replace(
        gd.scenario("joint-gyro"), robot="wam7", q0=(), v0=(), q_bar=tuple(np.arange(1.0, 8.0))
    )
    ctrl = gd.Controller(robot, sc)
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, v = random_state(robot, rng)
        _, terms = ctrl.torque(q, v)
        g = terms["gyro_joint"]
        assert np.linalg.norm(g) > 1e-6
        assert abs(v @ g) <= 1e-12 * np.linalg.norm(g) * np.linalg.norm(v)


def fd_gradient(ctrl: gd.Controller, q: np.ndarray, part: int, eps: float = 1e-6) -> np.ndarray:
    model, data = ctrl.model, ctrl.model.createData()

    def potential(qq: np.ndarray) -> float:
        pin.framesForwardKinematics(model, data, qq)
        pose = data.oMf[ctrl.frame_id]
        return diagnostics.ape_potentials(ctrl, pose.translation, pose.rotation)[part]

    grad = np.zeros(model.nv)
    for i in range(model.nv):
        dv = np.zeros(model.nv)
        dv[i] = eps
        grad[i] = (
            potential(pin.integrate(model, q, dv)) - potential(pin.integrate(model, q, -dv))
        ) / (2 * eps)
    return grad


APE_CASES = [
    ("planar2", "none", "quadratic"),
    ("planar2", "none", "logcosh"),
    ("planar3", "planar", "quadratic"),
    ("planar3", "planar", "logcosh"),
    ("wam4", "none", "logcosh"),
    ("wam7", "full", "quadratic"),
    ("wam7", "axis", "quadratic"),
    ("wam7", "full", "logcosh"),
    ("panda", "full", "quadratic"),
    ("ur5", "axis", "logcosh"),
]


@pytest.mark.parametrize(("name", "orientation", "ape"), APE_CASES)
def test_ape_terms_are_minus_the_potential_gradient(name: str, orientation: str, ape: str) -> None:
    robot = gd.load_robot(name)
    sc = dataclasses.replace(gyro_scenario(robot, orientation), ape=ape, lam=3.0)
    ctrl = gd.Controller(robot, sc)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, v = random_state(robot, rng)
        _, terms = ctrl.torque(q, v)
        for part, key in ((0, "ape_position"), (1, "ape_orientation")):
            expected = -fd_gradient(ctrl, q, part)
            assert np.allclose(terms[key], expected, atol=1e-6, rtol=1e-5), key
        if orientation != "none":
            assert np.linalg.norm(terms["ape_orientation"]) > 1e-4


@pytest.mark.parametrize(
    ("name", "orientation", "lam_o"),
    [("wam7", "full", 10.0), ("wam7", "axis", 4.0), ("panda", "full", 40.0), ("ur5", "axis", 1.0)],
)
def test_a_log_cosh_orientation_ape_is_minus_its_potential_gradient(
    name: str, orientation: str, lam_o: float
) -> None:
    robot = gd.load_robot(name)
    sc = dataclasses.replace(
        gyro_scenario(robot, orientation), orientation_ape="logcosh", lam_o=lam_o, gamma=2.0
    )
    ctrl = gd.Controller(robot, sc)
    quadratic = gd.Controller(robot, dataclasses.replace(sc, orientation_ape="quadratic"))
    rng = np.random.default_rng(4)
    for _ in range(6):
        q, v = random_state(robot, rng)
        _, terms = ctrl.torque(q, v)
        expected = -fd_gradient(ctrl, q, 1)
        assert np.allclose(terms["ape_orientation"], expected, atol=1e-6, rtol=1e-5)
        # the same direction as the thesis's torque, scaled by tanh(λ_o s) / s
        _, quad = quadratic.torque(q, v)
        ratio = (
            terms["ape_orientation"]
            @ quad["ape_orientation"]
            / np.sum(quad["ape_orientation"] ** 2)
        )
        assert np.allclose(terms["ape_orientation"], ratio * quad["ape_orientation"], atol=1e-9)
        assert 0.0 < ratio <= lam_o * (1 + 1e-12)


@pytest.mark.parametrize("orientation", ["full", "axis"])
def test_orientation_terms_follow_the_rotation_vector_for_small_errors(orientation: str) -> None:
    # e_o = ½ Σ r_i × r̄_i and ω̄ = (R̄Rᵀ − I)^∨ both ≈ the world-frame rotation vector w
    # that takes R to R̄ = exp(w) R: the APE torque and ω̄ must point along w.
    robot = gd.load_robot("wam7")
    q = robot.q_home
    R = robot.ee_placement(q).rotation
    rng = np.random.default_rng(4)
    w = 1e-4 * rng.normal(size=3)
    sc = dataclasses.replace(gyro_scenario(robot, orientation), gamma=2.0)
    if orientation == "full":
        sc = dataclasses.replace(sc, goal_rotation=tuple(map(tuple, pin.exp3(w) @ R)))
        expected = w
    else:
        sc = dataclasses.replace(sc, goal_axis=tuple(pin.exp3(w) @ R[:, 2]))
        expected = w - (w @ R[:, 2]) * R[:, 2]  # rotation about the axis itself is free
    ctrl = gd.Controller(robot, sc)
    ctrl.torque(q, np.zeros(robot.nv))
    torque = ctrl.step.wrench[1, 3:6]
    assert np.allclose(torque, 2.0 * expected, rtol=2e-3, atol=1e-10)
    assert np.allclose(ctrl.last.omega_bar, expected, rtol=2e-3, atol=1e-10)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_gyroscopic_force_turns_velocity_toward_field(side: float) -> None:
    # Only the gyroscopic force acts (no APE, damping or gravity) and the field is uniform
    # (rho = 0): the angle between ẋ and v̄ must shrink from 60°, from either side. The
    # misprinted sign (ẋ v̄ᵀ − v̄ ẋᵀ) ẋ would turn it away; without the force it stays.
    robot = gd.load_robot("planar2")
    base = gd.with_changes(
        gd.scenario("line-2dof"),
        K_p=0.0,
        C_d=0.0,
        coulomb=0.0,
        control_rate_hz=0.0,
        duration_s=0.3,
        dt_s=1e-4,
        rho=0.0,
    )
    ctrl = gd.Controller(robot, base)
    data = robot.model.createData()
    frame, lwa = robot.ee_frame_id, pin.LOCAL_WORLD_ALIGNED
    J0 = pin.computeFrameJacobian(robot.model, data, ctrl.q0, frame, lwa)[:2]
    v_bar = ctrl.path(robot.ee_position(ctrl.q0))
    c, s = np.cos(np.radians(60)), side * np.sin(np.radians(60))
    xdot = 0.3 * np.array([c * v_bar[0] - s * v_bar[1], s * v_bar[0] + c * v_bar[1]])
    v0 = np.linalg.solve(J0, xdot)

    def final_angle(k_pg: float) -> float:
        res = gd.simulate(dataclasses.replace(base, k_pg=k_pg, v0=tuple(v0)), robot)
        J = pin.computeFrameJacobian(robot.model, data, res.q[-1], frame, lwa)[:2]
        xd = J @ res.v[-1]
        return float(np.degrees(np.arccos(xd @ v_bar / np.linalg.norm(xd))))

    assert final_angle(100.0) < 10.0
    assert final_angle(0.0) > 55.0


def test_gyroscopic_force_formula_is_the_cross_product_form() -> None:
    robot = gd.load_robot("wam7")
    ctrl = gd.Controller(robot, dataclasses.replace(gyro_scenario(robot, "none"), K_p=0.0))
    rng = np.random.default_rng(5)
    q, v = random_state(robot, rng)
    forces = diagnostics.task_forces(ctrl, q, v)
    xd, vb = forces["velocity"], forces["v_bar"]
    expected = ctrl.k_pg * np.cross(xd, np.cross(vb, xd))
    assert np.allclose(forces["gyro"], expected)
    # it has a positive component along v̄: it pulls ẋ toward v̄
    assert forces["gyro"] @ vb >= 0.0


@pytest.mark.parametrize(
    ("orientation", "key"),
    [("none", "ape_position"), ("full", "ape_orientation"), ("axis", "ape_orientation")],
)
def test_each_ape_term_lowers_its_potential(orientation: str, key: str) -> None:
    # With damping and only one APE term, its potential must fall along the motion.
    robot = gd.load_robot("wam7")
    sc = dataclasses.replace(
        gd.scenario("wam7-tj-full"),
        orientation=orientation,
        duration_s=1.5,
        K_p=0.0 if key == "ape_orientation" else 10.0,
        goal_rotation=tuple(map(tuple, pin.exp3(np.array([0.4, -0.3, 0.2])))),
        goal_axis=(0.3, 0.0, 0.95),
    )
    res = gd.simulate(sc, robot)
    assert res.potential_j[0] > 1e-3
    assert res.potential_j[-1] < 0.5 * res.potential_j[0]
    assert res.metrics["energy_increase_j"] < 1e-3 * res.energy_j[0]


def test_damping_term_removes_energy() -> None:
    robot = gd.load_robot("wam7")
    ctrl = gd.Controller(robot, gd.scenario("wam7-gyro-full"))
    rng = np.random.default_rng(6)
    for _ in range(10):
        q, v = random_state(robot, rng)
        _, terms = ctrl.torque(q, v)
        assert v @ terms["damping"] < 0.0


def test_gravity_term_matches_rnea_at_rest() -> None:
    robot = gd.load_robot("wam7")
    ctrl = gd.Controller(robot, gd.scenario("wam7-tj-full"))
    q = robot.q_home
    _, terms = ctrl.torque(q, np.zeros(robot.nv))
    data = robot.model.createData()
    tau_static = pin.rnea(robot.model, data, q, np.zeros(robot.nv), np.zeros(robot.nv))
    assert np.allclose(terms["gravity"], tau_static)
    assert np.linalg.norm(terms["gravity"]) > 1.0


def test_goal_moves_and_line_reanchors_at_current_position() -> None:
    robot = gd.load_robot("wam7")
    sim = gd.Simulator(robot, gd.scenario("wam7-gyro-axis"))
    for _ in range(300):
        sim.step()
    here = sim.controller.last.x
    sim.controller.set_goal([-0.4, 0.2, 0.1])
    assert np.allclose(sim.controller.anchor, here)
    assert np.allclose(sim.controller.path.goal, [-0.4, 0.2, 0.1])


@pytest.mark.parametrize(
    "bad",
    [[np.nan, 0.0, 0.0], [0.0, 0.0], [1e9, 0.0, 0.0]],
)
def test_bad_goal_raises_and_keeps_the_old_goal(bad: list[float]) -> None:
    robot = gd.load_robot("wam7")
    ctrl = gd.Controller(robot, gd.scenario("wam7-gyro-full"))
    before = ctrl.goal_position.copy()
    if np.isfinite(bad).all() and len(bad) == 3:
        ctrl.set_goal(bad)  # far but finite: allowed (the badge says unreachable)
        return
    with pytest.raises(ValueError, match="goal position"):
        ctrl.set_goal(bad)
    assert np.allclose(ctrl.goal_position, before)


@pytest.mark.parametrize("name", ["planar3", "wam7"])
def test_each_term_s_power_is_its_share_of_the_energy_budget(name: str) -> None:
    # APE: q̇ᵀτ = −dÛ/dt (finite differences along q̇); damping ≤ 0; gyroscopic: 0
    robot = gd.load_robot(name)
    sc = gd.with_changes(
        gd.scenario("circle-3dof" if name == "planar3" else "wam7-gyro-full"), k_pg=60.0
    )
    ctrl = gd.Controller(robot, sc)
    rng = np.random.default_rng(12)
    for _ in range(10):
        q = robot.q_home + rng.uniform(-0.5, 0.5, robot.nv)
        v = rng.normal(0.0, 1.0, robot.nv)
        powers = diagnostics.term_powers(ctrl, q, v)
        h = 1e-6
        rate = (
            diagnostics.potential(ctrl, pin.integrate(robot.model, q, h * v))
            - diagnostics.potential(ctrl, pin.integrate(robot.model, q, -h * v))
        ) / (2 * h)
        ape_power = powers["ape_position"] + powers["ape_orientation"]
        assert ape_power == pytest.approx(-rate, rel=1e-5, abs=1e-7)
        assert powers["damping"] <= 0.0
        scale = max(1.0, abs(ape_power))
        assert abs(powers["gyro_position"]) < 1e-12 * scale * 1e3
        assert abs(powers["gyro_orientation"]) < 1e-12 * scale * 1e3


@pytest.mark.parametrize("name", ["wam7-gyro-full", "wam7-gyro-axis", "se2-3dof", "line-2dof"])
def test_the_potential_of_a_whole_run_equals_the_per_sample_sums(name: str) -> None:
    sc = gd.scenario(name)
    robot = gd.load_robot(sc.robot)
    ctrl = gd.Controller(robot, sc)
    rng = np.random.default_rng(5)
    poses = [robot.ee_placement(robot.q_home + rng.uniform(-0.7, 0.7, robot.nv)) for _ in range(30)]
    x = np.array([p.translation for p in poses])
    R = np.array([p.rotation for p in poses])
    series = diagnostics.ape_potential_series(ctrl, x, R)
    one_by_one = [sum(diagnostics.ape_potentials(ctrl, xi, Ri)) for xi, Ri in zip(x, R)]
    assert np.allclose(series, one_by_one, rtol=1e-12, atol=1e-14)
