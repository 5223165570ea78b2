"""Scrubbing the run's history: a past moment shown, described, and gone on from.

:class:`Scrubbing` is the part of :class:`~.session.Session` that restores both arms, their
trails and the plots to the latest checkpoint of :class:`~.history.History` at or before a
time (paused), and forks the run there when it goes on: later history and inputs dropped,
the settings as the panel has them now.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import gyrodemo as gd
from gyrodemo.demo_file import settings_of
from gyrodemo.tape import TapeRecorder

from . import probe
from .arms import TRAIL_LEN, LiveArm
from .history import History, Moment
from .intent import Intent
from .playback import TapePlayer
from .publishing import PLOT_LEN
from .ring import Ring


class Scrubbing:
    """The history part of :class:`~.session.Session` (what it uses of it: below)."""

    status: str
    intent: Intent
    history: History
    _robot: gd.Robot
    _scenario: gd.Scenario
    _main: LiveArm
    _ghost: LiveArm
    _plots: Ring
    _recorder: TapeRecorder
    _player: TapePlayer | None
    _scrubbed: Moment | None
    _history_text_at: float
    _history_described: str
    _motion_t0: float
    _settled_s: float
    _apply_changes: Callable[[dict[str, Any]], None]

    @property
    def scrubbed_t(self) -> float | None:
        """The past time shown while scrubbing (None: the present)."""
        return None if self._scrubbed is None else self._scrubbed.t

    def _history_text(self) -> str:
        """The history's description, refreshed once a second (it sums every array)."""
        now = time.monotonic()
        if now - self._history_text_at >= 1.0 or self._scrubbed is not None:
            self._history_text_at = now
            self._history_described = self.history.describe()
        return self._history_described

    def _scrub_to(self, t: float) -> None:
        """Show the run as it was at the latest checkpoint at or before ``t``, paused."""
        moment = self.history.at(t)
        if moment is None:
            return
        self._player = None  # scrubbing a demo stops it playing
        self._main.sim.restore(moment.main)
        self._ghost.sim.restore(moment.ghost)
        for i, arm in enumerate((self._main, self._ghost)):
            arm.show_trail(self.history.trail_until(i, moment.t, TRAIL_LEN))
        width = probe.row_width(self._scenario.law, self._robot.nv)
        rows = self.history.plots_until(moment.t, PLOT_LEN, width)
        self._plots.clear()
        for row in rows:
            self._plots.push(row)
        self._scrubbed = moment
        self.status = "running"
        self.intent.set_paused(True)

    def _fork_here(self) -> None:
        """Go on from the moment shown: later history and inputs dropped, today's settings."""
        moment = self._scrubbed
        assert moment is not None
        self._scrubbed = None
        self.history.forget_after(moment.t)
        self._recorder.truncate(moment.main.step_count)
        now = self._scenario  # what the sliders say; the checkpoint ran with its own
        self._scenario = self._main.sim.scenario
        changes = settings_of(now, self._main.sim.scenario)
        if changes:
            self._apply_changes(changes)
        self._motion_t0 = self._main.sim.t
        self._settled_s = 0.0
