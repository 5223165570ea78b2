"""A sandbox worker process: steps its sandboxes in real time and publishes their frames.

Each sandbox is a :class:`gyrodemo.Simulator` restored from the class run's checkpoint, with
its ghost (the same run without gyroscopic forces) restored from the class ghost's. The
loop ticks every :data:`TICK_S`: it applies the commands waiting on the pipe, advances each
running sandbox by the wall time since its last tick (at most :data:`MAX_CATCH_UP_S` at
once, so a stalled worker slows its sandboxes rather than freezing them), and sends each
sandbox's :class:`~app.sandbox.protocol.Frame` every :data:`PUBLISH_S`, with a plot row
(:func:`app.live.probe.plot_row`: errors, energies, powers, torques of arm and ghost) every
:data:`PLOT_ROW_S` of simulated time for the sandbox's own charts, and the trail points of
arm and ghost added since the last frame (as the class run's: one every
:data:`~app.live.arms.TRAIL_DT_S` once the hand moved, :func:`app.live.arms.trail_row`).

A sandbox runs as the class run does: a change of its gains starts it over from the
scenario's start (so its trail shows those gains from the first step, next to its ghost's),
a moved goal retargets it on the way, and once both arms have settled (or the scenario's
duration passed) for :data:`~app.live.arms.REPLAY_AFTER_S` it starts over again.
"""

from __future__ import annotations

import dataclasses
import math
import time
from multiprocessing.connection import Connection
from typing import Any

import numpy as np

import gyrodemo as gd
from gyrodemo import own_arm
from gyrodemo.lifeline import hold_on
from gyrodemo.robots import RobotSpec
from gyrodemo.sim_state import SimState

from ..live import probe
from ..live.arms import REPLAY_AFTER_S, TRAIL_DT_S, settled, trail_row
from ..live.catalog import ghost_changes
from . import protocol

TICK_S = 1.0 / 100.0
PUBLISH_S = 1.0 / 30.0
MAX_CATCH_UP_S = 0.05
RTF_WINDOW_S = 1.0
PLOT_ROW_S = 0.1
"""Simulated seconds between a sandbox's plot rows: 100 rows fill a chart's 10-s window,
the points a chart draws (:data:`app.gui.plots.PLOT_POINTS`)."""


@dataclasses.dataclass
class _Sandbox:
    sim: gd.Simulator
    ghost: gd.Simulator | None = None
    """The same run with its gyroscopic gains zero, stepped alongside (or none)."""
    paused: bool = False
    owed_s: float = 0.0
    """Wall time not yet simulated (less than a step)."""
    window: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0])
    """Simulated and wall seconds in the current real-time-factor window."""
    rtf: float = math.nan
    next_row_t: float = -math.inf
    """Simulated time of the next plot row."""
    trail_last: list[np.ndarray | None] = dataclasses.field(default_factory=lambda: [None, None])
    """Where the last trail point of the arm and of the ghost lies (None: none yet)."""
    trail_new: tuple[list[list[float]], list[list[float]]] = dataclasses.field(
        default_factory=lambda: ([], [])
    )
    """Trail rows of the arm and the ghost not yet sent."""
    epoch: int = 0
    """Counts the starts over (see :attr:`protocol.Frame.epoch`)."""
    path: np.ndarray | None = None
    """The desired path, when it changed and was not sent yet."""
    motion_t0: float = 0.0
    """Simulated time the current motion began (the start, a fork, a goal moved)."""
    settled_s: float = 0.0
    """Wall seconds the motion has been over (see :func:`_motion_over`)."""

    def arms(self) -> list[gd.Simulator]:
        """The arm, and its ghost if it has one."""
        return [self.sim] if self.ghost is None else [self.sim, self.ghost]

    def new_path(self) -> None:
        """The desired path changed (fork, goal, start over): send it with the next frame."""
        self.path = probe.path_points(self.sim.controller)

    def start_over(self) -> None:
        """Both arms back to the scenario's start at rest, their trails cleared."""
        for sim in self.arms():
            sim.reset()
        self.trail_last = [None, None]
        self.trail_new = ([], [])
        self.epoch += 1
        self.next_row_t = -math.inf
        self.motion_t0 = self.sim.t
        self.settled_s = 0.0
        self.new_path()


def run(
    conn: Connection, line: Connection | None = None, arms: dict[str, RobotSpec] | None = None
) -> None:
    """The worker's main loop, until a stop command or the pipe closes.

    Args:
        conn: Commands in, frames and notices out.
        line: A :func:`gyrodemo.lifeline.lifeline`: the worker exits when the server dies.
        arms: The operator's own arms, registered in the server (:mod:`gyrodemo.own_arm`).

    """
    if line is not None:
        hold_on(line)
    own_arm.adopt(arms or {})
    robots: dict[tuple[str, str], gd.Robot] = {}
    boxes: dict[int, _Sandbox] = {}
    last = time.perf_counter()
    last_publish = last
    while True:
        while conn.poll():
            try:
                command = conn.recv()
            except (EOFError, OSError):
                return
            if command[0] == protocol.STOP:
                return
            _apply(conn, boxes, robots, command)
        now = time.perf_counter()
        wall, last = now - last, now
        for sid, box in list(boxes.items()):
            if not box.paused:
                _advance(conn, boxes, sid, box, min(wall, MAX_CATCH_UP_S), wall)
        if now - last_publish >= PUBLISH_S:
            last_publish = now
            for sid, box in boxes.items():
                conn.send(_frame(sid, box))
        time.sleep(max(0.0, TICK_S - (time.perf_counter() - now)))


def _frame(sid: int, box: _Sandbox) -> protocol.Frame:
    """The sandbox's frame: its state, a plot row if one is due, the new trail points."""
    sim = box.sim
    T_world_ee = sim.controller.robot.ee_placement(sim.q)
    ghost_q = None if box.ghost is None else box.ghost.q.copy()
    width = probe.row_width(sim.scenario.law, sim.controller.robot.nv)
    rows = np.zeros((0, width))
    controlled = sim.controller.last is not None or sim.controller.joint_law
    if sim.t >= box.next_row_t and controlled:
        box.next_row_t = sim.t + PLOT_ROW_S
        rows = np.asarray([probe.plot_row(sim, box.ghost)])
    trail, ghost_trail = (np.asarray(new, dtype=float).reshape(-1, 4) for new in box.trail_new)
    box.trail_new = ([], [])
    path, box.path = box.path, None
    return protocol.Frame(
        sid,
        sim.t,
        sim.q.copy(),
        T_world_ee.translation.copy(),
        T_world_ee.rotation.copy(),
        ghost_q,
        box.rtf,
        box.paused,
        rows,
        trail,
        ghost_trail,
        box.epoch,
        path,
    )


def _motion_over(box: _Sandbox) -> bool:
    """Both arms settled at the goal, or the scenario's duration passed since the motion began."""
    if box.sim.t - box.motion_t0 >= box.sim.scenario.duration_s:
        return True
    return all(settled(sim) for sim in box.arms())


def _push_trails(box: _Sandbox) -> None:
    for i, sim in enumerate(box.arms()):
        row = trail_row(sim, box.trail_last[i])
        if row is not None:
            box.trail_new[i].append(row)
            box.trail_last[i] = np.array(row[:3])


def _advance(
    conn: Connection, boxes: dict[int, _Sandbox], sid: int, box: _Sandbox, due: float, wall: float
) -> None:
    sim = box.sim
    box.owed_s += due
    steps = int(box.owed_s / sim.dt)
    box.owed_s -= steps * sim.dt
    every = max(1, round(TRAIL_DT_S / sim.dt))
    try:
        done = 0
        while done < steps:  # in batches up to each trail point, as the class run
            chunk = min(steps - done, every - sim.step_count % every)
            for arm in box.arms():
                arm.advance(chunk)
            done += chunk
            if sim.step_count % every == 0:
                _push_trails(box)
    except gd.SimulationDiverged as err:
        del boxes[sid]
        conn.send(protocol.Notice(sid, "diverged", str(err)))
        return
    box.window[0] += steps * sim.dt
    box.window[1] += wall
    if box.window[1] >= RTF_WINDOW_S:
        box.rtf = box.window[0] / box.window[1]
        box.window[:] = [0.0, 0.0]
    box.settled_s = box.settled_s + wall if _motion_over(box) else 0.0
    if box.settled_s >= REPLAY_AFTER_S:
        box.start_over()  # the loop, as the class run's


def _apply(
    conn: Connection,
    boxes: dict[int, _Sandbox],
    robots: dict[tuple[str, str], gd.Robot],
    command: tuple[Any, ...],
) -> None:
    verb, sid = command[0], command[1]
    try:
        if verb == protocol.FORK:
            state, ghost = command[2], command[3]
            forked = boxes[sid] = _Sandbox(
                _fork(robots, state), None if ghost is None else _fork(robots, ghost)
            )
            forked.motion_t0 = forked.sim.t
            forked.new_path()
            return
        box = boxes.get(sid)
        if box is None:
            return  # dropped or diverged meanwhile
        if verb == protocol.CHANGE:
            box.sim.apply_changes(**command[2])
            if box.ghost is not None:
                box.ghost.apply_changes(**ghost_changes(command[2]))  # its k^g stay zero
            box.start_over()  # the new gains from the first step: the trail shows them
        elif verb == protocol.GOAL:
            position, rotation, axis, theta = command[2:6]
            for sim in box.arms():
                sim.controller.set_goal(position, rotation, axis, theta=theta)
            box.motion_t0, box.settled_s = box.sim.t, 0.0  # retargeted on the way
            box.new_path()
        elif verb in (protocol.PAUSE, protocol.RESUME):
            box.paused = verb == protocol.PAUSE
            if not box.paused:  # resumed: shown where it was before the loop starts over
                box.settled_s = 0.0
            box.window[:] = [0.0, 0.0]
            box.rtf = math.nan
        elif verb == protocol.DROP:
            del boxes[sid]
    except Exception as err:  # noqa: BLE001 - one sandbox's failure must not end the others
        boxes.pop(sid, None)
        conn.send(protocol.Notice(sid, "error", f"{type(err).__name__}: {err}"))


def _fork(robots: dict[tuple[str, str], gd.Robot], state: SimState) -> gd.Simulator:
    sc = state.scenario
    key = (sc.robot, sc.ee_frame or "")
    robot = robots.get(key)
    if robot is None:
        robot = gd.load_robot(sc.robot)
        if sc.ee_frame:
            robot = robot.with_ee_frame(sc.ee_frame)
        robots[key] = robot
    sim = gd.Simulator(robot, sc)
    sim.restore(state)
    return sim
