"""The input tape: what an operator did to a run, keyed by physics step index.

A run is its scenario plus what was done to it while it ran: goal drags, gain and mode
changes, pauses. A :class:`Tape` holds the scenario the run started from (at step 0, at
rest, as :meth:`gyrodemo.simulator.Simulator.reset` leaves it) and the events, each with
the physics step it was applied before. :func:`gyrodemo.replay.replay` runs it again,
exactly, or with other gains; the app records one per run (a reset or a switch of
scenario starts another).

A goal event stores the goal as the controller placed it, the path's anchor and state
included, so a replay retargets the same path, not one re-anchored at a drifting point.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from gyrodemo.goal import Goal
from gyrodemo.scenario_fields import Scenario


@dataclasses.dataclass(frozen=True, eq=False)
class GoalEvent:
    """The goal moved (a drag, a goal reset): the controller's goal and path state after."""

    step: int
    position: np.ndarray
    """x̄: 2 entries for planar arms, else 3 (m)."""
    rotation: np.ndarray
    """R̄ (3, 3)."""
    axis: np.ndarray
    """ā (3,)."""
    theta: float
    """θ̄ (rad), the planar pose task's."""
    anchor: np.ndarray
    """The task point the desired path starts at."""
    path_params: np.ndarray
    """The path's parameter array, its own state included."""

    @classmethod
    def of(cls, step: int, goal: Goal, path_params: np.ndarray) -> GoalEvent:
        """The event of a placed goal (copies)."""
        return cls(
            step,
            np.array(goal.position, dtype=float),
            np.array(goal.rotation, dtype=float),
            np.array(goal.axis, dtype=float),
            float(goal.theta),
            np.array(goal.anchor, dtype=float),
            np.array(path_params, dtype=float),
        )


@dataclasses.dataclass(frozen=True)
class ChangeEvent:
    """Settings changed by flat name (a slider, a mode switch), as the simulator applied them."""

    step: int
    changes: Mapping[str, Any]


@dataclasses.dataclass(frozen=True)
class PauseEvent:
    """The run was paused or resumed: no effect on the trajectory, kept for playback."""

    step: int
    paused: bool


Event = GoalEvent | ChangeEvent | PauseEvent


@dataclasses.dataclass(frozen=True, eq=False)
class Tape:
    """A run's scenario at its start and what was done to it, in step order."""

    scenario: Scenario
    """The settings at step 0 (later changes are :class:`ChangeEvent`)."""
    robot: str
    """The arm's name (a tape replays on the same arm)."""
    dt_s: float
    """The physics step the step indices count (the scenario's at step 0)."""
    events: tuple[Event, ...]
    steps: int
    """Physics steps the run took while recorded (a replay runs as many)."""

    @property
    def duration_s(self) -> float:
        """Simulated time the tape covers."""
        return self.steps * self.dt_s


class TapeRecorder:
    """Records one run's tape as the run applies its inputs.

    Args:
        scenario: The settings at step 0.
        robot: The arm's name.
        dt_s: The physics step.

    """

    def __init__(self, scenario: Scenario, robot: str, dt_s: float):
        self.scenario, self.robot, self.dt_s = scenario, robot, dt_s
        self._events: list[Event] = []

    def goal(self, step: int, goal: Goal, path_params: np.ndarray) -> None:
        """The goal was placed before physics step ``step``."""
        self._check(step)
        self._events.append(GoalEvent.of(step, goal, path_params))

    def change(self, step: int, changes: Mapping[str, Any]) -> None:
        """Settings changed before physics step ``step``."""
        self._check(step)
        self._events.append(ChangeEvent(step, dict(changes)))

    def pause(self, step: int, paused: bool) -> None:
        """The run paused (or resumed) at physics step ``step``."""
        self._check(step)
        last = next((e for e in reversed(self._events) if isinstance(e, PauseEvent)), None)
        if (last.paused if last is not None else False) != paused:
            self._events.append(PauseEvent(step, paused))

    def truncate(self, step: int) -> None:
        """Forget the events after physics step ``step`` (the run forks back there)."""
        self._events = [e for e in self._events if e.step <= step]

    def tape(self, steps: int) -> Tape:
        """The tape so far, the run having taken ``steps`` physics steps."""
        if steps < 0 or not math.isfinite(steps):
            raise ValueError(f"steps must be a count >= 0, not {steps!r}")
        return Tape(self.scenario, self.robot, self.dt_s, tuple(self._events), int(steps))

    def _check(self, step: int) -> None:
        if self._events and step < self._events[-1].step:
            raise ValueError(f"event at step {step} after one at {self._events[-1].step}")
