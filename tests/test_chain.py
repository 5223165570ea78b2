"""The compiled serial-arm dynamics against Pinocchio, and the compiled loop against its steps.

Pinocchio is the oracle: on random states of every shipped arm (with an armature, so that
term is checked too) :func:`gyrodemo.law.chain.dynamics` must give Pinocchio's mass matrix,
nonlinear effects (with and without gravity), gravity torque, joint Jacobians and the end
effector's placement to 1e-12. Then the physics: the compiled loop of ``Simulator.advance``
takes the same steps as the loop over Pinocchio's calls, and its energy balance holds.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from gyrodemo.bench import bench_scenario
from gyrodemo.law import chain
from gyrodemo.robots import load_robot, robot_names
from gyrodemo.run_log import RunLog
from gyrodemo.simulator import Simulator

TOL = 1e-12


def _outputs(n: int) -> tuple[np.ndarray, ...]:
    return (
        np.zeros((n, n)),
        np.zeros(n),
        np.zeros(n),
        np.zeros((6, n)),
        np.zeros(3),
        np.zeros((3, 3)),
    )


@pytest.mark.parametrize("name", robot_names())
def test_the_compiled_dynamics_equal_pinocchio_on_random_states(name: str) -> None:
    robot = load_robot(name)
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    model = robot.model.copy()
    model.armature[:] = rng.uniform(0.0, 0.2, model.nv)
    data = model.createData()
    free = model.copy()
    free.gravity.setZero()
    data_free = free.createData()
    fid = robot.ee_frame_id
    found = chain.chain_of(model, fid)
    assert found is not None, f"{name} is a serial arm of one-axis joints"
    joints, tip = found
    scratch = chain.scratch_of(joints)
    n = model.nv
    for _ in range(25):
        q = rng.uniform(-np.pi, np.pi, n)
        v = rng.uniform(-4.0, 4.0, n)
        M, b, g, J, x, R = _outputs(n)
        chain.dynamics(joints, tip, q, v, True, (M, b, g, J, x, R), scratch)
        pin.crba(model, data, q, pin.Convention.WORLD)
        pin.nonLinearEffects(model, data, q, v)
        pin.computeGeneralizedGravity(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        upper = np.triu(data.M)
        np.testing.assert_allclose(M, upper + np.triu(upper, 1).T, rtol=0, atol=TOL)
        np.testing.assert_allclose(b, data.nle, rtol=0, atol=TOL)
        np.testing.assert_allclose(g, data.g, rtol=0, atol=TOL)
        np.testing.assert_allclose(J, data.J, rtol=0, atol=TOL)
        np.testing.assert_allclose(x, data.oMf[fid].translation, rtol=0, atol=TOL)
        np.testing.assert_allclose(R, data.oMf[fid].rotation, rtol=0, atol=TOL)
        # without gravity in b, and no g asked for (g left as it was)
        b_free, g_kept = np.zeros(n), g.copy()
        chain.dynamics(joints, tip, q, v, False, (M, b_free, np.zeros(0), J, x, R), scratch)
        pin.nonLinearEffects(free, data_free, q, v)
        np.testing.assert_allclose(b_free, data_free.nle, rtol=0, atol=TOL)
        np.testing.assert_array_equal(g, g_kept)


def test_a_prismatic_and_an_unaligned_joint_equal_pinocchio() -> None:
    model = pin.Model()
    rng = np.random.default_rng(7)
    parent = 0

    def unit(*axis: float) -> np.ndarray:
        return np.array(axis) / np.linalg.norm(axis)

    kinds = (
        pin.JointModelRevoluteUnaligned(unit(0.3, -0.5, 0.8)),
        pin.JointModelPY(),
        pin.JointModelPrismaticUnaligned(unit(1.0, 2.0, -0.5)),
        pin.JointModelRX(),
    )
    for k, joint in enumerate(kinds):
        placement = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3) * 0.3)
        parent = model.addJoint(parent, joint, placement, f"j{k}")
        inertia = pin.Inertia.Random()
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    tool = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3) * 0.1)
    fid = model.addFrame(pin.Frame("tool", parent, 0, tool, pin.FrameType.OP_FRAME))
    data = model.createData()
    found = chain.chain_of(model, fid)
    assert found is not None
    joints, tip = found
    scratch = chain.scratch_of(joints)
    for _ in range(10):
        q, v = rng.normal(size=4), rng.normal(size=4) * 3.0
        M, b, g, J, x, R = _outputs(4)
        chain.dynamics(joints, tip, q, v, True, (M, b, g, J, x, R), scratch)
        pin.crba(model, data, q, pin.Convention.WORLD)
        pin.nonLinearEffects(model, data, q, v)
        pin.computeGeneralizedGravity(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        np.testing.assert_allclose(np.triu(M), np.triu(data.M), rtol=0, atol=TOL)
        np.testing.assert_allclose(b, data.nle, rtol=0, atol=TOL)
        np.testing.assert_allclose(g, data.g, rtol=0, atol=TOL)
        np.testing.assert_allclose(J, data.J, rtol=0, atol=TOL)
        np.testing.assert_allclose(x, data.oMf[fid].translation, rtol=0, atol=TOL)
        np.testing.assert_allclose(R, data.oMf[fid].rotation, rtol=0, atol=TOL)


def test_an_arm_that_is_not_a_serial_chain_of_one_axis_joints_is_not_taken() -> None:
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "a")
    model.addJoint(j1, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    assert chain.chain_of(model, 0) is None
    tree = pin.Model()
    root = tree.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "root")
    tree.addJoint(root, pin.JointModelRY(), pin.SE3.Identity(), "left")
    tree.addJoint(root, pin.JointModelRY(), pin.SE3.Identity(), "right")
    assert chain.chain_of(tree, 0) is None
    scaled = pin.Model()
    scaled.addJoint(
        0, pin.JointModelPrismaticUnaligned(np.array([0.0, 0.0, 2.0])), pin.SE3.Identity(), "p"
    )
    assert chain.chain_of(scaled, 0) is None  # Pinocchio slides 2 q along it


def _pair(name: str) -> tuple[Simulator, Simulator]:
    sc = bench_scenario(name)
    robot = load_robot(sc.robot)
    compiled, stepped = Simulator(robot, sc), Simulator(robot, sc)
    assert compiled._arm is not None
    stepped._arm = None  # the loop over Pinocchio's calls
    return compiled, stepped


@pytest.mark.parametrize("name", ["planar3", "wam7", "panda"])
def test_the_compiled_loop_takes_the_steps_of_the_loop_over_pinocchio(name: str) -> None:
    compiled, stepped = _pair(name)
    compiled.advance(1500)
    stepped.advance(1500)
    assert compiled.t == stepped.t and compiled.step_count == stepped.step_count == 1500
    np.testing.assert_allclose(compiled.q, stepped.q, rtol=0, atol=1e-10)
    np.testing.assert_allclose(compiled.v, stepped.v, rtol=0, atol=1e-10)
    np.testing.assert_allclose(compiled.tau, stepped.tau, rtol=0, atol=1e-9)
    logs = []
    for sim in (compiled, stepped):
        sim.reset()
        model = sim.model
        log = RunLog(1201, model.nq, model.nv, len(sim.controller.goal_task))
        assert sim.advance(1200, log) == 1200
        logs.append(log.array[: log.count])
    scale = np.maximum(1.0, np.abs(logs[1]).max(axis=0))
    assert (np.abs(logs[0] - logs[1]) / scale).max() < 1e-9


def test_the_compiled_loop_keeps_the_energy_balance() -> None:
    """Without gyroscopic steering the controlled arm is passive: T + Û falls by the damping's
    work, step by step (semi-implicit Euler: to first order in Δt)."""
    sc = dataclasses.replace(bench_scenario("wam7"), k_pg=0.0)
    sim = Simulator(load_robot(sc.robot), sc)
    assert sim._arm is not None
    energies = []
    for _ in range(400):
        sim.advance(5)
        energies.append(sum(sim.energies()))
    drops = np.diff(energies)
    assert drops.max() < 1e-6 * max(1.0, abs(energies[0]))
    assert energies[-1] < energies[0]


@pytest.mark.parametrize("n", [1, 3, 7])
def test_the_implicit_solve_solves_the_step_s_system_as_woodbury_does(n: int) -> None:
    """(M' − Δt U Vᵀ) a = r with a skew gyroscopic U Vᵀ: the direct LU of the batched step
    gives what the Woodbury identity on M'⁻¹ gives (the general step's way), and the
    system's residual is at rounding."""
    from gyrodemo.law import fused, kernels

    rng = np.random.default_rng(n)
    for _ in range(20):
        A = rng.normal(size=(n, n))
        M = A @ A.T + 0.5 * np.eye(n)
        extra = rng.uniform(0.0, 0.1, n)
        g, h = rng.normal(size=n), rng.normal(size=n)
        U = np.column_stack([g, -h, np.zeros(n), np.zeros(n)])  # τ_g = (g hᵀ − h gᵀ) q̇
        V = np.column_stack([h, g, np.zeros(n), np.zeros(n)])
        assert np.allclose(U @ V.T, -(U @ V.T).T)  # skew: no work
        r, dt = rng.normal(size=n), 1e-3
        a, work = np.zeros(n), np.zeros((n, n))
        kernels.implicit_solve(np.triu(M), extra, (U, V), dt, r, work, a)
        system = M + np.diag(extra) - dt * U @ V.T
        np.testing.assert_allclose(system @ a, r, rtol=0, atol=1e-12 * max(1, abs(r).max()))
        Minv = np.linalg.inv(M + np.diag(extra))
        via_woodbury = np.zeros(n)
        scratch = np.zeros(fused.woodbury_scratch_size(n, 4))
        kernels.woodbury_step(Minv, U, V, Minv @ r, dt, via_woodbury, scratch)
        np.testing.assert_allclose(a, via_woodbury, rtol=1e-10, atol=1e-12)
