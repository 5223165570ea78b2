"""What the gate keeps of each client: its budgets, its upload in flight and its counts.

Each client has a budget of messages and one of frame bytes (shared by a device's tabs when
the gate knows devices), a budget of refusal notices, and counts of what it sent that
was dealt with. :class:`ClientLedger` is the part of :class:`gyrodemo.app.wire.inbound.Gate`
that keeps them, spends them and writes the rate-limited log line.
"""

from __future__ import annotations

import collections
import dataclasses
import threading
from collections.abc import Callable
from typing import Any

MESSAGES_PER_S = 60.0
BURST = 120.0
"""Each client's budget: a steady rate and a burst (a 60 Hz drag with a camera is fine)."""

REFUSALS_PER_S = 2.0
REFUSAL_BURST = 4.0
"""Refusal notices per client: a flood of bad input shows a few toasts, not thousands."""

FRAME_BYTES_PER_S = 128 * 1024
FRAME_BYTES_BURST = 256 * 1024
"""Bytes of messages (but file parts) each client may have decoded: a browser sends a few
kB a second; a frame of 64 kB of empty containers costs the decoder milliseconds."""

DEVICES_REMEMBERED = 4096
"""Devices whose budgets are kept after their tabs leave (the least recent go first)."""

MAX_UNDECODABLE = 5
"""Frames that are not viser messages before the connection is closed (a browser sends none)."""

MAX_OVER_BYTE_BUDGET = 64
"""Frames dropped over the byte budget before the connection is closed: a browser drops none,
and each dropped frame still costs its reading on the event loop every client shares (a
flood of 50 000 small frames a second slowed everyone's stream by 12 %)."""

LOG_EVERY_S = 1.0
"""At most one log line per second about refused or dropped messages (all clients)."""


@dataclasses.dataclass
class _Budget:
    """A token bucket."""

    rate: float
    burst: float
    tokens: float
    stamp: float

    def take(self, now: float, n: float = 1.0) -> bool:
        self.tokens = min(self.burst, self.tokens + (now - self.stamp) * self.rate)
        self.stamp = now
        if self.tokens >= n:
            self.tokens -= n
            return True
        return False

    def wait_s(self) -> float:
        """Seconds until one token is back."""
        return max(0.0, (1.0 - self.tokens) / self.rate)


@dataclasses.dataclass
class Transfer:
    """A client's upload in flight."""

    uuid: str
    source: str
    size: int
    parts: int
    next_part: int = 0
    received: int = 0
    stamp: float = 0.0


def _new_budgets(now: float) -> tuple[_Budget, _Budget]:
    """Full (messages, frame bytes) budgets."""
    return (
        _Budget(MESSAGES_PER_S, BURST, BURST, now),
        _Budget(FRAME_BYTES_PER_S, FRAME_BYTES_BURST, FRAME_BYTES_BURST, now),
    )


@dataclasses.dataclass
class _ClientState:
    messages: _Budget
    refusals: _Budget
    frame_bytes: _Budget
    """Bytes of frames (but file parts) it may have decoded: charged before decoding."""
    undecodable: int = 0
    """Frames that were not viser messages (at :data:`MAX_UNDECODABLE` it is cut off)."""
    over_byte_budget: int = 0
    """Frames dropped over the byte budget (at :data:`MAX_OVER_BYTE_BUDGET` it is cut off)."""
    held: dict[str, Any] = dataclasses.field(default_factory=dict)
    """Latest over-budget message per control key, delivered by :meth:`Gate.release`."""
    release_scheduled: bool = False
    transfer: Transfer | None = None
    uploads_started: int = 0


@dataclasses.dataclass
class GateStats:
    """What the gate did, for tests, the status line and the closing note."""

    admitted: int = 0
    held: int = 0
    refused: int = 0
    dropped: int = 0
    """Messages of types or targets the app does not use, or undecodable ones."""
    undecodable: int = 0
    """Of those, frames that were not viser messages."""
    over_byte_budget: int = 0
    """Of those, frames dropped unread over their client's byte budget."""
    share_requests: int = 0
    told: int = 0
    """Refusals told to their sender (the rest went over its budget of notices)."""


class ClientLedger:
    """The gate's per-client state: budgets, counts of messages dealt with, the log line.

    A base of :class:`gyrodemo.app.wire.inbound.Gate`, whose ``__init__`` sets the
    attributes declared here.
    """

    clock: Callable[[], float]
    log: Callable[[str], None]
    device_of: Callable[[int], str | None] | None
    stats: GateStats
    _device_budgets: collections.OrderedDict[str, tuple[_Budget, _Budget]]
    _clients: dict[int, _ClientState]
    _processed: dict[int, int]
    _lock: threading.Lock
    _log_stamp: float
    _log_suppressed: int

    def processed(self, client_id: int) -> int:
        """How many of ``client_id``'s messages were dealt with, so far.

        A message is dealt with once it is dropped or refused here, or once an app callback
        it triggered has returned (:meth:`handled`). One the app has no callback for (a
        camera report) is never counted. Tests read it before a message and wait for it to
        pass that count before asserting that the message changed nothing.
        """
        return self._processed.get(client_id, 0)

    def handled(self, client_id: int) -> None:
        """An app callback of one of ``client_id``'s messages has returned."""
        self._dealt_with(client_id)

    def _dealt_with(self, client_id: int) -> None:
        with self._lock:
            if client_id in self._clients:  # not one that left (nothing kept of it)
                self._processed[client_id] = self._processed.get(client_id, 0) + 1

    def hold_wait_s(self, client_id: int) -> float | None:
        """Seconds until held messages can go, or None if a release is already due."""
        state = self._clients.get(client_id)
        if state is None or not state.held or state.release_scheduled:
            return None
        state.release_scheduled = True
        return state.messages.wait_s()

    def refuse_undecodable(self, client_id: int, size: int) -> bool:
        """A frame that is not a viser message (or not binary); True: close the connection.

        A browser never sends one: after :data:`MAX_UNDECODABLE` the client is cut off.
        """
        self.stats.dropped += 1
        self.stats.undecodable += 1
        self._log_line(f"client {client_id}: dropped an undecodable message of {size} bytes")
        state = self._state(client_id)
        self._dealt_with(client_id)
        state.undecodable += 1
        return state.undecodable >= MAX_UNDECODABLE

    def frame_in(self, client_id: int, size: int) -> bool:
        """Whether a frame of ``size`` bytes (not a file part) may be decoded now.

        Its bytes are spent from the client's budget (:data:`FRAME_BYTES_PER_S`) before any
        decoding: a frame over it is dropped unread (a browser's messages are far below);
        see :meth:`flooding` for when to stop reading the connection at all.
        """
        state = self._state(client_id)
        if state.frame_bytes.take(self.clock(), float(size)):
            return True
        self.stats.dropped += 1
        self.stats.over_byte_budget += 1
        state.over_byte_budget += 1
        self._log_line(f"client {client_id}: dropped {size} bytes unread (over its byte budget)")
        self._dealt_with(client_id)
        return False

    def flooding(self, client_id: int) -> bool:
        """Whether its connection is to be closed: a flood goes on past its byte budget.

        True once :data:`MAX_OVER_BYTE_BUDGET` of the client's frames were dropped over it
        (reading a flood costs everyone).
        """
        return self._state(client_id).over_byte_budget >= MAX_OVER_BYTE_BUDGET

    def _state(self, client_id: int) -> _ClientState:
        state = self._clients.get(client_id)
        if state is None:
            now = self.clock()
            messages, frame_bytes = self._budgets_of(client_id, now)
            state = _ClientState(
                messages, _Budget(REFUSALS_PER_S, REFUSAL_BURST, REFUSAL_BURST, now), frame_bytes
            )
            self._clients[client_id] = state
        return state

    def _budgets_of(self, client_id: int, now: float) -> tuple[_Budget, _Budget]:
        """(messages, frame bytes) budgets: its device's, shared by the device's tabs."""
        device = self.device_of(client_id) if self.device_of is not None else None
        if device is None:
            return _new_budgets(now)
        with self._lock:
            budgets = self._device_budgets.get(device)
            if budgets is None:
                budgets = self._device_budgets[device] = _new_budgets(now)
                while len(self._device_budgets) > DEVICES_REMEMBERED:
                    self._device_budgets.popitem(last=False)
            self._device_budgets.move_to_end(device)
        return budgets

    def _log_line(self, line: str) -> None:
        now = self.clock()
        if now - self._log_stamp < LOG_EVERY_S:
            self._log_suppressed += 1
            return
        more = f" ({self._log_suppressed} more since the last line)" if self._log_suppressed else ""
        self._log_stamp, self._log_suppressed = now, 0
        self.log(f"[gyrodemo] {line}{more}")
