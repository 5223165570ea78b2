"""Run a recorded tape again: the same run exactly, or the same hand motion with other gains.

:func:`replay` starts the tape's scenario at step 0 and applies each event before the
physics step it was recorded at, as the live run did. Given ``changes``, those settings
are set from the start and kept: a tape's own change of the same field is left out (the
point of "replay my motion with these gains" is that the gains stay the ones asked for),
its other changes and every goal move still apply at their steps.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from gyrodemo.errors import SimulationDiverged
from gyrodemo.law.control import Controller
from gyrodemo.robots import Robot, load_robot
from gyrodemo.run_log import RunLog
from gyrodemo.scenario import with_changes
from gyrodemo.simulation import Result, _check_fits, _finish, run_bytes
from gyrodemo.simulator import Simulator
from gyrodemo.studies.metrics import compute_metrics
from gyrodemo.tape import ChangeEvent, GoalEvent, Tape


def place_goal(ctrl: Controller, event: GoalEvent) -> None:
    """Put a recorded goal and its path back, as the live run had them."""
    ctrl.set_goal(
        event.position, event.rotation, event.axis, anchor_p=event.anchor, theta=event.theta
    )
    ctrl.path.params[:] = event.path_params


GOAL_LIMIT_M = 10.0
"""Farthest a recorded goal may lie from the base in any coordinate (the scenarios' limit)."""


def check_tape(tape: Tape, robot: Robot | None = None) -> None:
    """Apply every event of ``tape`` to a fresh simulator, without stepping.

    A tape read from a file may be well-formed and still not fit its arm: a goal of the
    wrong size or too far, a path state of another length, a change the scenario refuses.

    Raises:
        ValueError: The first event that does not fit, named by its index.

    """
    if robot is None:
        robot = load_robot(tape.scenario.robot, ee_frame=tape.scenario.ee_frame or None)
    if robot.name != tape.robot:
        raise ValueError(f"the tape was recorded on {tape.robot}, not {robot.name}")
    sim = Simulator(robot, tape.scenario)
    for i, event in enumerate(tape.events):
        try:
            if isinstance(event, GoalEvent):
                if np.max(np.abs(event.position)) > GOAL_LIMIT_M:
                    raise ValueError(f"the goal is over {GOAL_LIMIT_M:g} m away")
                place_goal(sim.controller, event)
            elif isinstance(event, ChangeEvent):
                sim.apply_changes(**event.changes)
        except ValueError as err:  # InvalidScenario is a ValueError too
            raise ValueError(f"events[{i}] does not fit {robot.name}: {err}") from None


def replay(
    tape: Tape, changes: Mapping[str, Any] | None = None, robot: Robot | None = None
) -> Result:
    """The run the tape recorded, measured like :func:`gyrodemo.simulate`'s.

    Args:
        tape: What to run again.
        changes: Settings by flat name that hold for the whole replay (e.g.
            ``{"k_pg": 0}``); None replays exactly.
        robot: The loaded arm to reuse (default: loads ``tape.robot``).

    Returns:
        The trajectory, one sample per control step. Its path deviation is each sample's
        from the path in force then (a drag re-anchors the path); its energies and final
        error are measured against the goal as it is at the end.

    Raises:
        InvalidScenario: ``changes`` names an unknown field or an invalid value.
        ValueError: The tape is for another arm than ``robot``, or too long to log.
        SimulationDiverged: The replay blew up; ``err.result`` holds it up to then.

    """
    held = dict(changes or {})
    scenario = with_changes(tape.scenario, **held)
    if robot is None:
        robot = load_robot(scenario.robot, ee_frame=scenario.ee_frame or None)
    elif scenario.ee_frame:
        robot = robot.with_ee_frame(scenario.ee_frame)
    if robot.name != tape.robot:
        raise ValueError(f"the tape was recorded on {tape.robot}, not {robot.name}")
    sim = Simulator(robot, scenario)
    ctrl = sim.controller
    n_log = tape.steps // max(1, sim.steps_per_control) + 2 + len(tape.events)
    dim = len(ctrl.goal_task)
    _check_fits(sim, n_log, run_bytes(1, robot.model.nq, robot.model.nv, dim))
    log = RunLog(n_log, robot.model.nq, robot.model.nv, dim)
    diverged: SimulationDiverged | None = None
    paths = [(0, ctrl.path)]
    """(first log row, path) of each stretch between goal moves."""
    try:
        for event in tape.events:
            if event.step > sim.step_count:
                sim.advance(event.step - sim.step_count, log)
            if isinstance(event, GoalEvent):
                place_goal(ctrl, event)
                paths.append((log.count, ctrl.path))
            elif isinstance(event, ChangeEvent):
                kept = {k: v for k, v in event.changes.items() if k not in held}
                if kept:
                    sim.apply_changes(**kept)
        if tape.steps > sim.step_count:
            sim.advance(tape.steps - sim.step_count, log)
    except SimulationDiverged as err:
        diverged = err
    result = _finish(robot, ctrl, sim.scenario, log, diverged is not None)
    result.metrics = compute_metrics(result, ctrl)
    if not ctrl.joint_law and result.t.size:
        dim = 2 if robot.planar else 3
        deviation = np.zeros(len(result.t))
        for (start, path), (end, _) in zip(paths, [*paths[1:], (len(result.t), None)]):
            if end > start:
                deviation[start:end] = path.deviation(result.p[start:end, :dim])
        result.deviation_m = deviation
        result.metrics[ctrl.path.deviation_metric] = float(np.max(deviation))
    if diverged is not None:
        raise SimulationDiverged(str(diverged), result=result, time_s=diverged.time_s)
    return result
