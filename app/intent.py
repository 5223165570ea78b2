"""What the user asked for, written by GUI callbacks and read by the session thread.

Callbacks run on viser's thread pool, concurrently with the simulation and with each
other. They never touch a simulator: they write here, under one lock, and the session
thread takes everything pending between physics steps.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np


@dataclasses.dataclass
class Pending:
    """Everything asked for since the last take (one-shot requests are cleared)."""

    goal: tuple[np.ndarray, np.ndarray | None] | None
    """New goal: world position (3,) and rotation matrix (3, 3) or None."""
    changes: dict[str, Any]
    """Scenario field changes, already validated against the current scenario."""
    reset: bool
    steps: int
    """Single steps requested while paused."""
    switch: tuple[str, str] | None
    """("scenario", name) or ("robot", name)."""
    paused: bool
    slowmo: float
    want_field: bool
    loop: bool = True
    """Replay from the start once both arms have settled."""
    restore_goal: bool = False
    """Put the goal back where the scenario puts it."""
    pause_after_reset: bool = False
    """Stay paused at the start after the reset (a question freezes the run there)."""
    play: Any = None
    """(tape, held settings) to play from its start, looping (None: none asked)."""
    scrub: float | None = None
    """Show the run as it was at this simulated time (None: not asked)."""
    fork: bool = False
    """Go on from the past moment shown."""


SWITCH_EVERY_S = 1.0
"""At most one scenario or robot switch a second, whoever asks: each resends every mesh to
every viewer (MBs), so a flood of valid switches is held, the latest request winning."""


class Intent:
    """Lock-guarded user intent: goal, gains, reset, pause, steps, slow motion, switching.

    Args:
        clock: Monotonic seconds (tests pass a fake).

    """

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock
        """Monotonic seconds of the switch pace (tests move it on)."""
        self._switched_at = -math.inf
        self._lock = threading.Lock()
        self._goal: tuple[np.ndarray, np.ndarray | None] | None = None
        self._changes: dict[str, Any] = {}
        self._reset = False
        self._pause_after_reset = False
        self._steps = 0
        self._switch: tuple[str, str] | None = None
        self._paused = False
        self._slowmo = 1.0
        self._want_field = False
        self._loop = True
        self._restore_goal = False
        self._play: Any = None
        self._scrub: float | None = None
        self._fork = False

    def set_goal(self, position: np.ndarray, rotation: np.ndarray | None = None) -> None:
        """Ask for a new goal pose (world position (3,), rotation (3, 3) or None).

        Raises:
            ValueError: Not 3 finite coordinates, or not a finite 3x3 rotation.

        """
        p = np.array(position, dtype=float)
        R = None if rotation is None else np.array(rotation, dtype=float)
        if p.shape != (3,) or not np.isfinite(p).all():
            raise ValueError("the goal position must be 3 finite coordinates")
        if R is not None and (R.shape != (3, 3) or not np.isfinite(R).all()):
            raise ValueError("the goal rotation must be a finite 3x3 matrix")
        with self._lock:
            self._goal = (p, R)
            self._restore_goal = False  # the latest wins

    def change(self, **changes: Any) -> None:
        """Ask for scenario field changes (validate them first: see Session.propose)."""
        with self._lock:
            self._changes.update(changes)

    def pending_changes(self) -> dict[str, Any]:
        """A copy of the changes not yet applied."""
        with self._lock:
            return dict(self._changes)

    def request_reset(self, paused: bool = False) -> None:
        """Ask to restart from the scenario's start (and, if ``paused``, wait there)."""
        with self._lock:
            self._reset = True
            self._pause_after_reset = self._pause_after_reset or paused

    def request_goal_restore(self) -> None:
        """Ask to put the goal back at the scenario's preset goal (a drag is dropped)."""
        with self._lock:
            self._restore_goal = True
            self._goal = None

    def request_reload(self) -> None:
        """Ask to reload the preset scenario whole: gains, goal and start (held like a switch)."""
        self.request_switch("reload", "")

    def request_play(self, tape: Any, held: dict[str, Any] | None = None) -> None:
        """Ask to play ``tape`` (a :class:`gyrodemo.Tape`) from its start, looping.

        ``held``: settings kept over the whole tape (its hand motion with other gains).
        """
        with self._lock:
            self._play = (tape, dict(held or {}))

    def request_scrub(self, t: float) -> None:
        """Ask to show the run as it was at simulated time ``t`` (checked by the caller)."""
        with self._lock:
            self._scrub = float(t)

    def request_fork(self) -> None:
        """Ask to go on from the past moment shown, with the settings as they are now."""
        with self._lock:
            self._fork = True

    def request_step(self, n: int = 1) -> None:
        """Ask for ``n`` physics steps (used while paused)."""
        with self._lock:
            self._steps += max(0, int(n))

    def request_switch(self, kind: str, name: str) -> None:
        """Ask to switch to scenario or robot ``name`` (kind: "scenario", "robot" or "reload")."""
        with self._lock:
            self._switch = (kind, name)
            self._changes.clear()
            self._goal = None
            self._restore_goal = False

    def set_paused(self, paused: bool) -> None:
        """Pause or resume real-time stepping."""
        with self._lock:
            self._paused = bool(paused)

    @property
    def paused(self) -> bool:
        """True while stepping is paused."""
        with self._lock:
            return self._paused

    def set_slowmo(self, factor: float) -> None:
        """Simulated seconds per wall-clock second (clipped to [0.01, 1])."""
        with self._lock:
            self._slowmo = float(min(1.0, max(0.01, factor)))

    @property
    def slowmo(self) -> float:
        """Simulated seconds per wall-clock second."""
        with self._lock:
            return self._slowmo

    def set_want_field(self, on: bool) -> None:
        """Compute the v̄ arrows for display (costs a little, so only when shown)."""
        with self._lock:
            self._want_field = bool(on)

    def set_loop(self, on: bool) -> None:
        """Replay automatically once the motion has settled (a classroom demo keeps going)."""
        with self._lock:
            self._loop = bool(on)

    @property
    def loop(self) -> bool:
        """True while automatic replay is on."""
        with self._lock:
            return self._loop

    def take(self) -> Pending:
        """Everything pending; clears the one-shot requests.

        A switch comes out at most every :data:`SWITCH_EVERY_S`; until then it stays
        pending (a later request replaces it).
        """
        with self._lock:
            switch, now = self._switch, self.clock()
            if switch is not None and now - self._switched_at < SWITCH_EVERY_S:
                switch = None  # held: the next take after the interval brings it
            elif switch is not None:
                self._switched_at, self._switch = now, None
            out = Pending(
                self._goal,
                self._changes,
                self._reset,
                self._steps,
                switch,
                self._paused,
                self._slowmo,
                self._want_field,
                self._loop,
                self._restore_goal,
                self._pause_after_reset,
                self._play,
                self._scrub,
                self._fork,
            )
            self._goal, self._changes, self._reset, self._steps = None, {}, False, 0
            self._restore_goal = self._pause_after_reset = False
            self._play = self._scrub = None
            self._fork = False
            return out
