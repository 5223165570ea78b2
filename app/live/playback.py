"""Playing a tape in the live run: which of its events are due, and when it ends.

A :class:`TapePlayer` holds the tape, how far it has played, and the settings held over it
(the tape's hand motion with other gains). The session asks it for the events due before
each physics step and applies them as a live run would; at the tape's end it starts over.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gyrodemo as gd
from gyrodemo.tape import ChangeEvent, Event, GoalEvent, Tape


class TapePlayer:
    """One tape being played from its start, looping.

    Args:
        tape: What to play (its scenario at step 0 and its events).
        held: Settings set from the start and kept: the tape's own changes of them are
            left out, as :func:`gyrodemo.replay` does.

    """

    def __init__(self, tape: Tape, held: Mapping[str, Any] | None = None):
        self.tape = tape
        self.held: dict[str, Any] = dict(held or {})
        self._next = 0

    @property
    def start_settings(self) -> gd.Scenario:
        """The settings the tape starts from, the held ones applied."""
        return gd.with_changes(self.tape.scenario, **self.held) if self.held else self.tape.scenario

    def rewind(self) -> None:
        """Play again from the tape's first event."""
        self._next = 0

    def due(self, step: int) -> list[Event]:
        """The events due before physics step ``step`` not yet played, in order.

        A change event comes without the held settings (dropped if nothing else is left);
        pauses are the operator's, not the demo's: they are left out and playing goes on.
        """
        events, out = self.tape.events, list[Event]()
        while self._next < len(events) and events[self._next].step <= step:
            event = events[self._next]
            self._next += 1
            if isinstance(event, GoalEvent):
                out.append(event)
            elif isinstance(event, ChangeEvent):
                kept = {k: v for k, v in event.changes.items() if k not in self.held}
                if kept:
                    out.append(ChangeEvent(event.step, kept))
        return out

    def at_end(self, step: int) -> bool:
        """The run has taken as many steps as the tape holds."""
        return step >= self.tape.steps

    def steps_to_next(self, step: int) -> int:
        """Physics steps from ``step`` until the next event or the tape's end (at least 1)."""
        tape = self.tape
        nxt = tape.events[self._next].step if self._next < len(tape.events) else tape.steps
        return max(1, min(nxt, tape.steps) - step)
