"""What the commands change of the run: a scenario loaded, its settings, its goal, a reset.

:class:`RunChanges` is the part of :class:`~.session.Session` that loads a scenario (the
arm and its k^g = 0 ghost anew), applies setting changes to both (the ghost keeps its
gyroscopic gains at zero), retargets the goal from where the arms are, and puts both arms
back at the start. Each is recorded on the run's tape as it happens.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

import gyrodemo as gd
from gyrodemo.orientations.base import FrameGoal
from gyrodemo.tape import Tape, TapeRecorder

from . import catalog, probe
from .arms import TRAIL_DT_S, LiveArm
from .commands import Reload, Switch
from .history import History, Moment
from .intent import Intent
from .kinematics import Reach, reach_estimate
from .publishing import PLOT_LEN
from .ring import Ring


class RunChanges:
    """The run-changing part of :class:`~.session.Session` (what it uses of it: below)."""

    version: int
    status: str
    resets: int
    last_run_s: float
    last_tape: Tape | None
    preset: gd.Scenario
    reach: Reach
    intent: Intent
    history: History
    _robot: gd.Robot
    _scenario: gd.Scenario
    _main: LiveArm
    _ghost: LiveArm
    _dt: float
    _trail_every: int
    _plots: Ring
    _plots_due: bool
    _recorder: TapeRecorder
    _scrubbed: Moment | None
    _motion_t0: float
    _settled_s: float
    _need_kernels: Callable[[], None]
    _new_tape: Callable[[], None]
    _record_goal: Callable[[], None]

    def _load_asked(self, command: Switch | Reload, diverged: bool) -> None:
        """Load the run a switch or reload asks for (a switch to the run here: nothing)."""
        if isinstance(command, Reload):
            sc, name = self.preset, self.preset.name
        else:
            here = self._scenario.name if command.kind == "scenario" else self._robot.name
            if command.name == here:
                return
            name = command.name
            if command.kind == "scenario":
                sc = gd.scenario(name)
            else:
                sc = catalog.scenario_for_robot(name)
        try:
            self._load(sc)
        except Exception as err:
            raise ValueError(f"cannot switch to {name}: {err}") from err
        if diverged:
            self.status = "running"
            self.intent.set_paused(False)

    def _apply_changes(self, changes: dict[str, Any]) -> None:
        law_before = self._scenario.law
        sc = self._main.sim.apply_changes(**changes)  # checks only what changed
        self._recorder.change(self._main.sim.step_count, changes)
        ghost_changes = catalog.ghost_changes(changes)
        if ghost_changes:  # the ghost keeps its gyroscopic gains at zero
            self._ghost.sim.apply_changes(**ghost_changes)
        if sc.law != law_before:  # other plots: a new history, a rebuilt scene
            self._plots = Ring(PLOT_LEN, probe.row_width(sc.law, self._robot.nv))
            self.version += 1
        self._scenario = sc
        self._dt = self._main.sim.dt
        self._trail_every = max(1, round(TRAIL_DT_S / self._dt))
        self._settled_s = 0.0

    def _restore_goal(self) -> None:
        """Both arms retarget the scenario's own goal from where they are."""
        preset = gd.Controller(self._robot, self._scenario)  # the goal the scenario sets
        for arm in (self._main, self._ghost):
            arm.sim.controller.set_goal(
                preset.goal_position, preset.R_goal, preset.goal_axis, theta=preset.goal_theta
            )
        self._record_goal()
        self._motion_t0 = self._main.sim.t
        self._settled_s = 0.0

    def _set_goal(self, position: np.ndarray, rotation: np.ndarray | None) -> None:
        position = self.reach.clamp(position)  # a far drag aims at the edge of the reach
        pos = position[:2] if self._robot.planar else position
        # the mode says what a turned gizmo sets: R̄ (full), ā (axis), θ̄ (planar pose)
        mode = gd.orientation_mode(self._scenario.orientation)
        goal = mode.from_frame(rotation) if rotation is not None else FrameGoal()
        for arm in (self._main, self._ghost):
            arm.sim.controller.set_goal(pos, goal.rotation, goal.axis, theta=goal.theta)
        self._record_goal()
        # retargeted online: a new motion starts here, the loop waits for it to settle
        self._motion_t0 = self._main.sim.t
        self._settled_s = 0.0

    def _reset(self) -> None:
        """Both arms back to the start at rest; the goal stays, the path re-anchors."""
        self.last_run_s = self._main.sim.t
        if self._main.sim.step_count:
            self.last_tape = self._recorder.tape(self._main.sim.step_count)
        for arm in (self._main, self._ghost):
            arm.sim.reset()
            arm.clear_trail()
        self._new_tape()
        self.history.clear()
        self._scrubbed = None
        self._plots.clear()
        self._plots_due = True
        self.resets += 1
        self._motion_t0 = 0.0
        self._settled_s = 0.0
        self.status = "running"
        self.intent.set_paused(False)

    def _load(self, sc: gd.Scenario) -> None:
        robot = gd.load_robot(sc.robot, ee_frame=sc.ee_frame or None)
        main, ghost = LiveArm(robot, sc), LiveArm(robot, catalog.ghost_of(sc))
        self._robot, self._scenario, self._main, self._ghost = robot, sc, main, ghost
        self._need_kernels()
        self.last_tape = None
        self._new_tape()
        self.history.clear()
        self._scrubbed = None
        self.reach = reach_estimate(robot)
        self._dt = main.sim.dt
        self._trail_every = max(1, round(TRAIL_DT_S / self._dt))
        self._plots = Ring(PLOT_LEN, probe.row_width(sc.law, robot.nv))
        self._plots_due = True
        self.preset = sc
        self._motion_t0 = 0.0
        self._settled_s = 0.0
        self.status = "running"
        self.version += 1
