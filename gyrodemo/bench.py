"""``gyrodemo bench``: the physics step against its bare Pinocchio floor (and MuJoCo).

For each robot a full-law scenario (APE, damping, gyroscopic steering, orientation where
the arm has it, control at every physics step) runs for a while. Per robot, medians over
``repeats`` samples of the same run in one process:

- ``step_us``: one ``Simulator.step`` call;
- ``advance_us_per_step``: ``Simulator.advance(n)``, n steps in one call, no log (how the
  app's session thread steps);
- ``advance_logged_us_per_step``: the same with each step logged (how ``simulate`` runs);
- ``floor_us``: the same states replayed through only the Pinocchio calls ``step`` makes,
  with no controller math: on the batched path the mass matrix with the joint Jacobians,
  the nonlinear effects (of the arm without gravity where the law's gravity compensation
  cancels the plant's gravity) and the end effector's placement; a logged step adds the
  gravity pass, since the log keeps the whole torque. On the general path (friction,
  saturation, sampled control): the frame Jacobian, gravity, ABA, and M'⁻¹ when the
  gyroscopic force is implicit, and integrate;
- ``cpp_floor_us`` (with a C++ compiler and Eigen's headers, the ``bench`` extra): the
  unlogged batched step's three Pinocchio calls made from C++ on the same states
  (:mod:`gyrodemo.native_floor`): what no Python at all would cost;
- ``mujoco_same_law_us`` (with MuJoCo installed, the ``bench`` extra): the same arm and
  law on MuJoCo (:mod:`gyrodemo.bench_mujoco`), over the first 0.6 s of the run, and when
  its explicitly applied gyroscopic force makes it diverge (``mujoco_diverges_at_s``).

The ratio ``step_us / floor_us`` shows what the law and the Python around it cost on top
of the dynamics library; ``advance_vs_mujoco`` (``advance_us_per_step`` over
``mujoco_same_law_us``) and ``advance_vs_cpp_floor`` (the median over the repeats of each
one's ``advance_us_per_step`` over the C++ floor measured right after it, so that both of a
pair saw the machine at the same speed) are the targets of :data:`TARGETS`, and
``meets_targets`` says whether this run met them.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from typing import Any

import numpy as np
import pinocchio as pin

from gyrodemo import bench_mujoco, native_floor
from gyrodemo.robots import load_robot
from gyrodemo.run_log import RunLog
from gyrodemo.scenario import scenario
from gyrodemo.scenario_fields import Scenario
from gyrodemo.simulator import Simulator

BENCH_ROBOTS = ("planar2", "planar3", "wam7", "panda")

TARGETS = {"advance_vs_mujoco": 0.6, "advance_vs_cpp_floor": 1.6}
"""Most ``advance_us_per_step`` may be, as a multiple of MuJoCo running the same law and of
the C++ floor."""

TARGET_ROBOTS = ("planar3", "wam7", "panda")
"""The arms :data:`TARGETS` hold for. planar2 is timed too, but its C++ floor is under half
a microsecond, so its ratio measures the law's fixed cost per step, not the dynamics."""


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


def _time_advance(sim: Simulator, n: int, logged: bool) -> float:
    nq, nv, dim = sim.model.nq, sim.model.nv, len(sim.controller.goal_task)
    log = RunLog(n + 1, nq, nv, dim) if logged else None
    t0 = time.perf_counter()
    sim.advance(n, log)
    return (time.perf_counter() - t0) / n * 1e6


def _time_floor(sim: Simulator, states: list[tuple[np.ndarray, np.ndarray]]) -> float:
    ctrl = sim.controller
    fid = ctrl.frame_id
    tau = np.zeros(sim.model.nv)
    t0 = time.perf_counter()
    if sim._batched:
        # what an unlogged step calls: the law's gravity compensation cancels the plant's
        # gravity, so b comes from the arm without gravity and g is not computed
        model, data = ctrl.model, ctrl.data
        cancels = ctrl.gravity_compensation
        nle_model = sim._model_free if cancels else model
        nle_data = sim._data_free if cancels else data
        world = pin.Convention.WORLD
        for q, v in states:
            pin.crba(model, data, q, world)
            pin.nonLinearEffects(nle_model, nle_data, q, v)
            pin.updateFramePlacement(model, data, fid)
    else:
        model, data = sim.model_sim, sim.data_sim
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        dt = sim.dt
        for q, v in states:
            pin.computeFrameJacobian(model, data, q, fid, lwa)
            pin.computeGeneralizedGravity(model, data, q)
            pin.aba(model, data, q, v, tau)
            if sim.implicit_gyro:
                pin.computeMinverse(model, data, q)
            pin.integrate(model, q, v * dt)
    return (time.perf_counter() - t0) / len(states) * 1e6


def paired_ratio(times: list[float], references: list[float]) -> float:
    """The median of ``times[i] / references[i]``: each sample over the one taken beside it.

    A ratio of the two medians would pair samples taken minutes apart, at different speeds of
    a shared machine (which drift by 1.5x); each pair here saw the same speed.
    """
    if len(times) != len(references) or not times:
        raise ValueError(f"{len(times)} samples against {len(references)} references")
    return statistics.median(t / r for t, r in zip(times, references))


def bench_robot(robot_name: str, seconds: float = 1.0, repeats: int = 5) -> dict[str, Any]:
    """Median step, batched and floor times (µs) for one robot, over ``repeats`` samples."""
    sc = bench_scenario(robot_name)
    robot = load_robot(sc.robot)
    sim = Simulator(robot, sc)
    n = max(50, int(seconds / sim.dt))
    samples: dict[str, list[float]] = {
        "step_us": [],
        "advance_us_per_step": [],
        "advance_logged_us_per_step": [],
        "floor_us": [],
    }
    why_not = native_floor.unavailable_reason()
    cpp: list[float] = []
    for _ in range(repeats):
        states = []
        probe = Simulator(sim.robot, sc)
        for _ in range(n):
            states.append((probe.q.copy(), probe.v.copy()))
            probe.step()
        sim.reset()
        samples["step_us"].append(_time_steps(sim, n))
        sim.reset()
        samples["advance_us_per_step"].append(_time_advance(sim, n, logged=False))
        sim.reset()
        samples["advance_logged_us_per_step"].append(_time_advance(sim, n, logged=True))
        samples["floor_us"].append(_time_floor(sim, states))
        if why_not is None:  # beside the others in time: the machine's speed drifts
            try:
                cpp.append(native_floor.floor_us(sim.model, sim.controller.frame_id, states, 3))
            except (RuntimeError, KeyError, OSError) as err:
                why_not = str(err)
    result: dict[str, Any] = {key: round(statistics.median(v), 2) for key, v in samples.items()}
    result["ratio"] = round(result["step_us"] / result["floor_us"], 2)
    result.update(
        steps=n, repeats=repeats, batched=bool(sim._batched), compiled_loop=sim._arm is not None
    )
    if why_not is None:
        result["cpp_floor_us"] = round(statistics.median(cpp), 2)
        result["advance_vs_cpp_floor"] = round(paired_ratio(samples["advance_us_per_step"], cpp), 2)
    else:
        result["cpp_floor_error"] = why_not
    if bench_mujoco.available():
        try:
            result.update(bench_mujoco.same_law_us(robot, sc, repeats=repeats))
        except ValueError as err:  # MuJoCo cannot load this URDF the same way
            result["mujoco_error"] = str(err)
    if "mujoco_same_law_us" in result:
        result["advance_vs_mujoco"] = round(
            result["advance_us_per_step"] / result["mujoco_same_law_us"], 2
        )
    return result


def meets_targets(results: dict[str, dict]) -> bool | None:
    """True when the measured ratios of :data:`TARGET_ROBOTS` are within :data:`TARGETS`.

    None: none of them measured (no MuJoCo, no C++ floor, or none of those arms timed).
    """
    found = [
        robot[name] <= limit
        for arm, robot in results.items()
        if arm in TARGET_ROBOTS
        for name, limit in TARGETS.items()
        if name in robot
    ]
    return all(found) if found else None


def run_bench(robots: list[str] | None = None, seconds: float = 1.0) -> dict[str, dict]:
    """Benchmark each robot; JSON shape ``{robot: {"step_us": .., "floor_us": .., ...}}``.

    ``mujoco_same_law_us`` is left out where MuJoCo is not installed; a robot MuJoCo cannot
    load as gyrodemo does gets ``mujoco_error`` instead.
    """
    return {name: bench_robot(name, seconds) for name in (robots or BENCH_ROBOTS)}
