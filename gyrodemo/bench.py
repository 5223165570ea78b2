"""``gyrodemo bench``: cost of one physics step against its bare Pinocchio floor.

For each robot a full-law scenario (APE, damping, gyroscopic steering, orientation where
the arm has it, control at every physics step) runs for a while; ``step_us`` is the median
wall time of ``Simulator.step``. ``floor_us`` replays the same states through only the
Pinocchio calls that step makes, with no controller math: frame Jacobian with kinematics,
gravity, M'⁻¹ and the nonlinear effects, integrate on the one-call path (continuous
control, no friction or saturation, gyroscopic steering on); ABA in place of the nonlinear
effects, with M'⁻¹ only when the gyroscopic force is implicit, on the general path. The
ratio shows what the control law and the Python around it cost on top of the dynamics
library.
"""

from __future__ import annotations

import dataclasses
import statistics
import time

import numpy as np
import pinocchio as pin

from gyrodemo.robots import load_robot
from gyrodemo.scenario import Scenario, scenario
from gyrodemo.simulation import Simulator

BENCH_ROBOTS = ("planar2", "planar3", "wam7", "panda")


def bench_scenario(robot_name: str) -> Scenario:
    """The full-law scenario timed for a robot."""
    if robot_name == "planar2":
        base = scenario("line-2dof")
    elif robot_name == "planar3":
        base = scenario("se2-3dof")
    else:
        base = dataclasses.replace(scenario("wam7-gyro-full"), name=f"bench-{robot_name}")
        if robot_name != "wam7":
            robot = load_robot(robot_name)
            base = dataclasses.replace(
                base,
                robot=robot_name,
                q0=tuple(robot.q_home),
                goal_position=(),
                goal_rotation=None,
                C_d=1.0,
            )
    return dataclasses.replace(
        base, control_rate_hz=0.0, coulomb=0.0, velocity_noise=0.0, velocity_filter_hz=0.0
    )


def _time_steps(sim: Simulator, n: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n):
        sim.step()
    return (time.perf_counter() - t0) / n * 1e6


def _time_floor(sim: Simulator, states: list[tuple[np.ndarray, np.ndarray]]) -> float:
    model, data = sim.model_sim, sim.data_sim
    fid = sim.controller.frame_id
    dt = sim.dt
    tau = np.zeros(model.nv)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    need_minv = sim.implicit_gyro
    one_call = sim._one_call and (sim.controller.k_pg != 0.0 or sim.controller.k_og != 0.0)
    t0 = time.perf_counter()
    for q, v in states:
        pin.computeFrameJacobian(model, data, q, fid, lwa)
        pin.computeGeneralizedGravity(model, data, q)
        if one_call:
            pin.computeMinverse(model, data, q)
            pin.nonLinearEffects(model, data, q, v)
        else:
            pin.aba(model, data, q, v, tau)
            if need_minv:
                pin.computeMinverse(model, data, q)
        pin.integrate(model, q, v * dt)
    return (time.perf_counter() - t0) / len(states) * 1e6


def bench_robot(robot_name: str, seconds: float = 1.0, repeats: int = 5) -> dict[str, float]:
    """Median step and floor times (µs) for one robot, over ``repeats`` samples."""
    sc = bench_scenario(robot_name)
    sim = Simulator(load_robot(sc.robot), sc)
    n = max(50, int(seconds / sim.dt))
    steps, floors = [], []
    for _ in range(repeats):
        sim.reset()
        states = []
        probe = Simulator(sim.robot, sc)
        for _ in range(n):
            states.append((probe.q.copy(), probe.v.copy()))
            probe.step()
        steps.append(_time_steps(sim, n))
        floors.append(_time_floor(sim, states))
    step_us = statistics.median(steps)
    floor_us = statistics.median(floors)
    return {
        "step_us": round(step_us, 2),
        "floor_us": round(floor_us, 2),
        "ratio": round(step_us / floor_us, 2),
        "steps": n,
        "repeats": repeats,
        "implicit_gyro": bool(sim.implicit_gyro),
    }


def run_bench(robots: list[str] | None = None, seconds: float = 1.0) -> dict[str, dict]:
    """Benchmark each robot; JSON shape ``{robot: {"step_us": .., "floor_us": .., ...}}``."""
    return {name: bench_robot(name, seconds) for name in (robots or BENCH_ROBOTS)}
