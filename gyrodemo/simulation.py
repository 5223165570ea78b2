"""Runs of a scenario: :func:`simulate` steps a simulator from its start and measures it.

A run's logs are sized up front (one sample per control step) and refused before anything
is allocated if they would not fit in :func:`memory_budget_bytes`; the sampled trajectory,
its energies and metrics come back as a :class:`Result`. The steppable simulator itself is
:class:`gyrodemo.simulator.Simulator`.
"""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pinocchio as pin

from gyrodemo.errors import SimulationDiverged
from gyrodemo.law import diagnostics, fused
from gyrodemo.law.control import Controller
from gyrodemo.robots import Robot, load_robot
from gyrodemo.run_log import RunLog
from gyrodemo.scenario import Scenario, validate
from gyrodemo.simulator import Simulator
from gyrodemo.studies.metrics import compute_metrics

LOG_BUDGET_BYTES = 2 * 1024**3
"""Most memory one :func:`simulate` run may hold (2 GiB); see :func:`memory_budget_bytes`."""

_WORK_FLOATS_PER_SAMPLE = 24
"""Floats per sample :func:`simulate` allocates beyond its logs: the energies of ``Result``
(kinetic, potential, their sum and a temporary) and the metrics' temporaries (errors,
deviations, angles, reached indices; at most about 20 alive at once)."""


@dataclasses.dataclass
class Result:
    """A simulated run, sampled at every control step.

    Attributes:
        t: Time (s), (N,).
        q, v: Joint positions and velocities, (N, nq), (N, nv).
        tau: Applied joint torque at the sample (N, nv).
        x: End-effector position (N, 3), world frame.
        R: End-effector rotation (N, 3, 3).
        p: Task point (N, dim): (x, y), (x, y, z) or (x, y, θ).
        v_bar: Desired task velocity at the sample (N, dim).
        gyro_power_w: q̇ᵀ τ_g with the true velocity (N,).
        tau_gyro: τ_g as computed at each control step, before any latency (N, nv).
        kinetic_j, potential_j, energy_j: T, Û and V = T + Û (N,).
        metrics: Scalar results, units in the names.
        scenario: The scenario that ran.
        anchor: Start of the desired path (task point).
        goal: Goal task point.
        diverged: True if the run ended early by divergence.

    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    tau: np.ndarray
    x: np.ndarray
    R: np.ndarray
    p: np.ndarray
    v_bar: np.ndarray
    gyro_power_w: np.ndarray
    kinetic_j: np.ndarray
    potential_j: np.ndarray
    energy_j: np.ndarray
    metrics: dict[str, float]
    scenario: Scenario
    anchor: np.ndarray
    goal: np.ndarray
    diverged: bool = False
    tau_gyro: np.ndarray | None = None
    """Gyroscopic joint torque the controller computed at each sample (N, nv)."""
    deviation_m: np.ndarray | None = None
    """Each sample's distance from the desired path in force then (N,) [m]; None for the
    joint-space law, which has no path."""


def simulate(scenario: Scenario, robot: Robot | None = None) -> Result:
    """Run a scenario from its start for ``duration_s`` and measure it.

    Args:
        scenario: What to run (``gyrodemo.scenario(name)``, possibly replaced).
        robot: A loaded robot to reuse; default loads ``scenario.robot``.

    Returns:
        The sampled trajectory with its metrics.

    Raises:
        ValueError: Invalid scenario (the message names the field and its range), a
            duration shorter than one step, or a run whose logs would not fit in
            :func:`memory_budget_bytes` (the message names the longest duration that fits
            at that step). Both are refused before anything is allocated.
        SimulationDiverged: The run blew up; ``err.result`` holds it up to then.

    """
    robot, sim, n_steps, n_log = _prepared(scenario, robot)
    ctrl = sim.controller
    nq, nv, dim = robot.model.nq, robot.model.nv, len(ctrl.goal_task)
    log = RunLog(n_log, nq, nv, dim)
    diverged: SimulationDiverged | None = None
    try:
        sim.advance(n_steps, log)
    except SimulationDiverged as err:
        diverged = err
    result = _finish(robot, ctrl, scenario, log, diverged is not None)
    result.metrics = compute_metrics(result, ctrl)
    if not ctrl.joint_law:
        result.deviation_m = ctrl.path.deviation(result.p[:, : 2 if robot.planar else 3])
    if diverged is not None:
        raise SimulationDiverged(str(diverged), result=result, time_s=diverged.time_s)
    return result


def check_fits(scenario: Scenario, robot: Robot | None = None) -> None:
    """Raise what :func:`simulate` would raise before it steps.

    A bad scenario, or logs over :func:`memory_budget_bytes` (the message names the longest
    duration that fits). For programs that do other work before simulating (``gyrodemo
    export`` records the run first): they refuse at once instead of after that work.

    Raises:
        ValueError: As :func:`simulate`.

    """
    _prepared(scenario, robot)


def _prepared(scenario: Scenario, robot: Robot | None) -> tuple[Robot, Simulator, int, int]:
    """(robot, simulator, steps, log rows) of a checked run that fits its memory budget."""
    validate(scenario)
    if robot is None:
        robot = load_robot(scenario.robot)
    if scenario.ee_frame:
        robot = robot.with_ee_frame(scenario.ee_frame)
    sim = Simulator(robot, scenario)
    n_steps, n_log = _log_size(sim)
    nq, nv, dim = robot.model.nq, robot.model.nv, len(sim.controller.goal_task)
    _check_fits(sim, n_log, run_bytes(1, nq, nv, dim))
    return robot, sim, n_steps, n_log


def memory_budget_bytes() -> int:
    """Most memory one :func:`simulate` run may hold for its logs and results.

    :data:`LOG_BUDGET_BYTES` (2 GiB), or a quarter of the machine's physical memory
    (``os.sysconf``) if that is less, so that a run plus a CSV export of it (a copy of its
    columns) stays within half the machine. Where ``os.sysconf`` cannot tell, 2 GiB.
    """
    try:
        physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, OSError, ValueError):
        return LOG_BUDGET_BYTES
    return min(LOG_BUDGET_BYTES, physical // 4) if physical > 0 else LOG_BUDGET_BYTES


def run_bytes(n_samples: int, nq: int, nv: int, dim: int) -> int:
    """Estimated peak bytes :func:`simulate` holds for a run of ``n_samples`` samples.

    Args:
        n_samples: Logged samples (one per control step, plus two).
        nq: Configuration size of the robot.
        nv: Velocity size of the robot.
        dim: Task dimension (2 or 3).

    Returns:
        The preallocated logs (t, q, v, tau, x, R, p, v_bar, gyro power, tau_gyro) plus
        what the results and metrics add per sample, in bytes.

    """
    logged = fused.log_width(nq, nv, dim)
    return 8 * n_samples * (logged + _WORK_FLOATS_PER_SAMPLE)


def _log_size(sim: Simulator) -> tuple[int, int]:
    """(physics steps, log rows) of a run; a run must take at least one step."""
    sc = sim.scenario
    n_steps = int(round(sc.duration_s / sim.dt))
    if n_steps < 1:
        raise ValueError(
            f"duration_s={sc.duration_s:g} is shorter than one step of dt_s={sim.dt:g};"
            f" give duration_s >= {sim.dt:g}"
        )
    return n_steps, n_steps // sim.steps_per_control + 2


def _check_fits(sim: Simulator, n_log: int, sample_bytes: int) -> None:
    """Refuse a run whose logs would not fit, naming the longest duration that would."""
    budget = memory_budget_bytes()
    need = n_log * sample_bytes
    if need <= budget:
        return
    sc, dt, per_control = sim.scenario, sim.dt, sim.steps_per_control
    gib = 1024.0**3
    # the largest n_steps with n_steps // per_control + 2 <= budget // sample_bytes
    max_steps = (budget // sample_bytes - 1) * per_control - 1
    longest = _round_down(max_steps * dt)
    fits = (
        f"at dt_s={dt:g} the longest duration that fits is duration_s={longest:g}"
        if longest >= dt
        else f"no duration fits at dt_s={dt:g}"
    )
    rate = " or a lower control_rate_hz" if sc.control_rate_hz > 0 else ""
    raise ValueError(
        f"duration_s={sc.duration_s:g} at dt_s={dt:g} would log {n_log:,} samples, about"
        f" {need / gib:.1f} GiB, over the {budget / gib:.1f} GiB memory budget of one run;"
        f" {fits} (a larger dt_s{rate} logs fewer samples)"
    )


def _round_down(x: float, digits: int = 3) -> float:
    """``x`` rounded down to ``digits`` significant digits (0 for x <= 0)."""
    if x <= 0:
        return 0.0
    step = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.floor(x / step * (1.0 + 1e-12)) * step


def _finish(
    robot: Robot, ctrl: Controller, scenario: Scenario, log: RunLog, diverged: bool
) -> Result:
    t, q, v, x, R = (log.column(name) for name in ("t", "q", "v", "x", "R"))
    p, vb = log.column("p"), log.column("v_bar")
    if ctrl.joint_law:
        # Appendix A runs carry no APE; fill the task arrays from kinematics
        data = robot.model.createData()
        for i in range(len(t)):
            pin.framesForwardKinematics(robot.model, data, q[i])
            x[i] = data.oMf[ctrl.frame_id].translation
            R[i] = data.oMf[ctrl.frame_id].rotation
            p[i] = ctrl.task_point(x[i], R[i])
            vb[i] = 0.0
    data = robot.model.createData()
    n = len(t)
    kinetic = log.column("kinetic").copy()
    if ctrl.joint_law:
        potential = np.zeros(n)
    else:
        potential = diagnostics.ape_potential_series(ctrl, x, R)
    if robot.has_gravity and not ctrl.gravity_compensation:
        potential += np.fromiter(
            (pin.computePotentialEnergy(robot.model, data, qi) for qi in q), float, n
        )
    return Result(
        t=t,
        q=q,
        v=v,
        tau=log.column("tau"),
        x=x,
        R=R,
        p=p,
        v_bar=vb,
        gyro_power_w=log.column("power"),
        tau_gyro=log.column("tau_gyro"),
        kinetic_j=kinetic,
        potential_j=potential,
        energy_j=kinetic + potential,
        metrics={},
        scenario=scenario,
        anchor=np.array(ctrl.anchor),
        goal=np.array(ctrl.goal_task),
        diverged=diverged,
    )
