"""What the viewers asked of the run: one queue of commands and the run's levels.

Callbacks run on viser's thread pool, concurrently with the simulation and with each
other. They never touch a simulator: they put a command (:mod:`app.live.commands`) here, or
set a level (pause, slow motion, loop, the v̄ field), under one lock, and the session thread
takes everything between two ticks and applies the commands in the order they came.

The queue stays short whatever comes in: a command like the one before it is merged into it
(a slider dragged through thirty values between two ticks is one change, so the settings are
validated and applied once a tick, not once a message), a load (switch, reload) makes moot
what was asked of the run it replaces, and a flood past :data:`MAX_QUEUED` merges into the
latest command of its kind.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import threading
import time
from collections.abc import Callable
from typing import Any

from .commands import (
    LOADS,
    Change,
    Command,
    MoveGoal,
    Play,
    Reset,
    RestoreGoal,
    Scrub,
    Step,
)

SWITCH_EVERY_S = 1.0
"""At most one scenario or robot switch (or reload) a second, whoever asks: each resends
every mesh to every viewer (MBs), so a flood of valid switches is held, the latest request
winning; the commands after a held one wait behind it."""

MAX_QUEUED = 256
"""Commands queued between two ticks before new ones merge into the latest of their kind
(a tick is 10 ms: the gate's budgets keep a class far below it)."""

ASKED_OF_THE_RUN = (Change, MoveGoal, RestoreGoal, Reset)
"""Commands asked of the run as it is: a load (switch, reload) replaces that run, so these,
queued before it or taken with it after it, are dropped."""


@dataclasses.dataclass(frozen=True)
class Levels:
    """The run's levels as set when the commands were taken (held until set again)."""

    paused: bool = False
    slowmo: float = 1.0
    """Simulated seconds per wall-clock second."""
    want_field: bool = False
    """Compute the v̄ arrows for display."""
    loop: bool = True
    """Replay from the start once both arms have settled."""


@dataclasses.dataclass(frozen=True)
class Batch:
    """What one take brings: the commands in the order they came, and the levels."""

    commands: tuple[Command, ...] = ()
    levels: Levels = Levels()

    @property
    def steps(self) -> int:
        """Physics steps asked for (while paused) in this batch."""
        return sum(c.n for c in self.commands if isinstance(c, Step))


def _merged(last: Command, new: Command) -> Command | None:
    """``new`` merged into ``last`` when both are of one kind (None: they do not merge)."""
    if type(last) is not type(new):
        return None
    if isinstance(new, Change) and isinstance(last, Change):
        return Change({**last.changes, **new.changes})
    if isinstance(new, Step) and isinstance(last, Step):
        return Step(last.n + new.n)
    if isinstance(new, Reset) and isinstance(last, Reset):
        return Reset(last.then_pause or new.then_pause)
    if isinstance(new, (MoveGoal, Scrub, Play)):
        return new  # the latest wins
    return last  # RestoreGoal, Fork: once is as good as twice


class Intent:
    """The run's command queue and levels, under one lock.

    Args:
        clock: Monotonic seconds (tests pass a fake).

    """

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock
        """Monotonic seconds of the switch pace (tests move it on)."""
        self._switched_at = -math.inf
        self._lock = threading.Lock()
        self._queue: collections.deque[Command] = collections.deque()
        self._levels = Levels()

    # ------------------------------------------------------------------ commands
    def put(self, command: Command) -> None:
        """Queue ``command`` after those already waiting (merged into its like)."""
        with self._lock:
            queue = self._queue
            if isinstance(command, LOADS):
                # the run they were asked of is being replaced: the latest load wins
                kept = [c for c in queue if not isinstance(c, (*ASKED_OF_THE_RUN, *LOADS))]
                queue.clear()
                queue.extend(kept)
                queue.append(command)
                return
            if queue:
                merged = _merged(queue[-1], command)
                if merged is not None:
                    queue[-1] = merged
                    return
            if len(queue) >= MAX_QUEUED:  # a flood: into the latest of its kind
                for i in range(len(queue) - 1, -1, -1):
                    merged = _merged(queue[i], command)
                    if merged is not None:
                        queue[i] = merged
                        return
            queue.append(command)

    def pending_changes(self) -> dict[str, Any]:
        """The changes queued and not yet applied, merged (those a load drops left out)."""
        out: dict[str, Any] = {}
        with self._lock:
            for command in self._queue:
                if isinstance(command, LOADS):
                    out.clear()  # asked after the load: of the run it loads
                elif isinstance(command, Change):
                    out.update(command.changes)
        return out

    def take(self) -> Batch:
        """The commands waiting, in order, and the levels now; the queue is left empty.

        A switch or reload comes out at most every :data:`SWITCH_EVERY_S`; until then it
        and the commands after it stay queued.
        """
        with self._lock:
            now, out, queue = self.clock(), [], self._queue
            while queue:
                if isinstance(queue[0], LOADS):
                    if now - self._switched_at < SWITCH_EVERY_S:
                        break  # held: the next take after the interval brings it
                    self._switched_at = now
                out.append(queue.popleft())
            return Batch(tuple(out), self._levels)

    # ------------------------------------------------------------------ levels
    @property
    def levels(self) -> Levels:
        """The levels as set now."""
        with self._lock:
            return self._levels

    def _set(self, **levels: Any) -> None:
        with self._lock:
            self._levels = dataclasses.replace(self._levels, **levels)

    def set_paused(self, paused: bool) -> None:
        """Pause or resume real-time stepping."""
        self._set(paused=bool(paused))

    @property
    def paused(self) -> bool:
        """True while stepping is paused."""
        return self.levels.paused

    def set_slowmo(self, factor: float) -> None:
        """Simulated seconds per wall-clock second (clipped to [0.01, 1])."""
        self._set(slowmo=float(min(1.0, max(0.01, factor))))

    @property
    def slowmo(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.levels.slowmo

    def set_want_field(self, on: bool) -> None:
        """Compute the v̄ arrows for display (costs a little, so only when shown)."""
        self._set(want_field=bool(on))

    def set_loop(self, on: bool) -> None:
        """Replay automatically once the motion has settled (a classroom demo keeps going)."""
        self._set(loop=bool(on))

    @property
    def loop(self) -> bool:
        """True while automatic replay is on."""
        return self.levels.loop
