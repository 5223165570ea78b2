"""The run's tapes: the one recorded as the run goes, and one played back in its place.

:class:`TapeDeck` is the part of :class:`~.session.Session` that records the run's inputs
(goals, setting changes, pauses) on a :class:`~gyrodemo.tape.TapeRecorder` from its start,
and plays a tape (through :class:`~.playback.TapePlayer`): its scenario loaded, its events
applied at the steps the live run applied them, again from the start at its end.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import gyrodemo as gd
from gyrodemo.demo_file import settings_of
from gyrodemo.replay import place_goal
from gyrodemo.tape import ChangeEvent, Event, GoalEvent, Tape, TapeRecorder

from .arms import LiveArm
from .history import Moment
from .playback import TapePlayer


class TapeDeck:
    """The tape part of :class:`~.session.Session` (what it uses of it: below)."""

    loops: int
    _robot: gd.Robot
    _scenario: gd.Scenario
    _main: LiveArm
    _ghost: LiveArm
    _recorder: TapeRecorder
    _player: TapePlayer | None
    _scrubbed: Moment | None
    _step_lock: threading.Lock
    _motion_t0: float
    _load: Callable[[gd.Scenario], None]
    _reset: Callable[[], None]
    _apply_changes: Callable[[dict[str, Any]], None]

    def _new_tape(self) -> None:
        """Start recording the run from its start (step 0), with the goal it has."""
        sim = self._main.sim
        self._recorder = TapeRecorder(sim.scenario, self._robot.name, sim.dt)
        self._record_goal()

    def _record_goal(self) -> None:
        ctrl = self._main.sim.controller
        self._recorder.goal(self._main.sim.step_count, ctrl.goal, ctrl.path.params)

    def tape(self) -> Tape:
        """The current run's input tape so far (from its last reset or switch)."""
        with self._step_lock:
            return self._recorder.tape(self._main.sim.step_count)

    def _record_pause(self, paused: bool) -> None:
        """Note a pause on the tape (not while a past moment is shown: it is not the run's)."""
        if self._scrubbed is None:
            self._recorder.pause(self._main.sim.step_count, paused)

    @property
    def playing(self) -> Tape | None:
        """The tape being played (None: the run is live)."""
        return None if self._player is None else self._player.tape

    @property
    def held(self) -> dict[str, Any]:
        """Settings held over the tape being played (empty: it plays as recorded)."""
        return dict(self._player.held) if self._player is not None else {}

    def _start_playing(self, tape: Tape, held: dict[str, Any] | None = None) -> None:
        """Load the tape's scenario, start at step 0 and play its events as they come.

        ``held``: settings set from the start and kept (see :class:`.playback.TapePlayer`).
        """
        if tape.robot != self._robot.name or tape.scenario.name != self._scenario.name:
            self._load(tape.scenario)  # another arm or preset: meshes and panel anew
        else:
            back = settings_of(tape.scenario, self._scenario)  # the same one, other settings
            if back:
                self._apply_changes(back)
        player = TapePlayer(tape, held)
        if player.held:
            self._apply_changes(player.held)
        self._reset()
        self._player = player
        self._play_due()

    def _play_due(self) -> None:
        """Apply the tape's events due at this step (the step the live run applied them).

        At the tape's end the run starts again with the tape's first settings. A tape
        whose event cannot be applied stops playing (the run goes on live) rather than
        failing every tick.
        """
        player = self._player
        if player is None:
            return
        try:
            self._apply_events(player.due(self._main.sim.step_count))
            if player.at_end(self._main.sim.step_count):  # again from the start
                back = settings_of(player.start_settings, self._scenario)
                if back:
                    self._apply_changes(back)
                self._reset()
                self.loops += 1
                self._player = player
                player.rewind()
                self._apply_events(player.due(0))  # the step-0 events (a tape has a step)
        except Exception:
            self._player = None
            raise

    def _apply_events(self, events: list[Event]) -> None:
        for event in events:
            if isinstance(event, GoalEvent):
                for arm in (self._main, self._ghost):
                    place_goal(arm.sim.controller, event)
                self._record_goal()
                self._motion_t0 = self._main.sim.t
            elif isinstance(event, ChangeEvent):
                self._apply_changes(dict(event.changes))

    def _steps_to_next_event(self) -> int | None:
        """Physics steps until the tape's next event or its end (None: not playing)."""
        if self._player is None:
            return None
        return self._player.steps_to_next(self._main.sim.step_count)
