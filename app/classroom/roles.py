"""Who may change the class run: presenters (who know the passcode) and viewers.

On loopback (``gyrodemo serve``) there is one person at the machine: every client is a
presenter. In a classroom (``gyrodemo serve --classroom``) a client is a viewer until it
enters the presenter passcode. Wrong guesses are throttled per device (its address, see
:mod:`gyrodemo.app.wire.devices`), not per client: a reconnect is a new client id, so a
per-client limit would not limit anything, and one budget for the whole server let a
guesser lock the lecturer out.
A page reload is a new connection and asks for the passcode again; nothing is stored in
the browser.
"""

from __future__ import annotations

import dataclasses
import hmac
import secrets
import threading
import time
from collections.abc import Callable, Hashable
from typing import Literal

GUESSES_BURST = 5
GUESS_EVERY_S = 3.0
"""Passcode attempts: 5 at once, then one every 3 s, per device (~1 200 an hour each)."""

PASSCODE_MIN, PASSCODE_MAX = 4, 12
"""Digits a passcode has: it is typed on the login keypad (see :mod:`.login`)."""
PASSCODE_DIGITS = 8
"""Digits of a random passcode (27 bits: at one guess every 3 s, ~9 years to try half)."""

Attempt = Literal["presenter", "wrong", "throttled"]


def new_passcode() -> str:
    """A random presenter passcode of :data:`PASSCODE_DIGITS` digits."""
    return "".join(secrets.choice("0123456789") for _ in range(PASSCODE_DIGITS))


def passcode_problem(passcode: str) -> str | None:
    """Why ``passcode`` cannot be the presenter passcode, or None if it can."""
    digits = passcode.isascii() and passcode.isdigit()
    if digits and PASSCODE_MIN <= len(passcode) <= PASSCODE_MAX:
        return None
    return (
        f"the passcode must be {PASSCODE_MIN} to {PASSCODE_MAX} digits, got {len(passcode)} "
        f"{'digits' if digits else 'characters'} (presenters type it on a keypad that shows dots)"
    )


@dataclasses.dataclass
class Roles:
    """The class's presenters, its passcode and its lock.

    Args:
        classroom: Viewers exist (else every client presents).
        passcode: The presenter passcode (classroom only); default: :func:`new_passcode`.
        clock: Monotonic seconds (tests pass a fake).

    """

    classroom: bool = False
    passcode: str = dataclasses.field(default_factory=new_passcode)
    clock: Callable[[], float] = time.monotonic
    locked: bool = False
    """The presenter's "lock class" switch: later parts (sandboxes, quiz) respect it."""

    def __post_init__(self) -> None:
        problem = passcode_problem(self.passcode)
        if problem is not None:
            raise ValueError(problem)
        self._presenters: set[int] = set()
        self._lock = threading.Lock()
        self._budgets: dict[Hashable, tuple[float, float]] = {}
        """Each device's guesses left and when they were counted (full ones are dropped)."""
        self.wrong_guesses = 0

    def joined(self, client_id: int) -> bool:
        """A client connected; True if it presents from the start (loopback)."""
        if not self.classroom:
            with self._lock:
                self._presenters.add(client_id)
            return True
        return False

    def grant(self, client_id: int) -> None:
        """Make ``client_id`` a presenter without a passcode (the server's own machine)."""
        with self._lock:
            self._presenters.add(client_id)

    def left(self, client_id: int) -> None:
        """A client disconnected."""
        with self._lock:
            self._presenters.discard(client_id)

    def is_presenter(self, client_id: int) -> bool:
        """Whether ``client_id`` may change the class run."""
        with self._lock:
            return client_id in self._presenters

    def presenters(self) -> set[int]:
        """The presenting clients' ids (a copy)."""
        with self._lock:
            return set(self._presenters)

    def try_passcode(self, client_id: int, guess: str, device: Hashable) -> Attempt:
        """Check a passcode; the right one makes ``client_id`` a presenter.

        Every attempt, right or wrong, spends from its device's budget
        (:data:`GUESSES_BURST`, one more every :data:`GUESS_EVERY_S`), however many tabs or
        connections it guesses from; another device's budget is its own, so a guesser
        never locks the lecturer out.
        """
        with self._lock:
            tokens = self._refilled(device)
            if tokens < 1.0:
                return "throttled"
            tokens -= 1.0
            if hmac.compare_digest(guess.encode(), self.passcode.encode()):
                self._presenters.add(client_id)
                tokens = min(GUESSES_BURST, tokens + 1.0)  # a success is free
                self._budgets[device] = (tokens, self.clock())
                return "presenter"
            self._budgets[device] = (tokens, self.clock())
            self.wrong_guesses += 1
            return "wrong"

    def retry_in_s(self, device: Hashable) -> float:
        """Seconds until ``device`` may try a passcode again (0 if now)."""
        with self._lock:
            missing = 1.0 - self._refilled(device)
            return max(0.0, missing * GUESS_EVERY_S)

    def _refilled(self, device: Hashable) -> float:
        now = self.clock()
        tokens, stamp = self._budgets.get(device, (float(GUESSES_BURST), now))
        tokens = min(float(GUESSES_BURST), tokens + (now - stamp) / GUESS_EVERY_S)
        self._budgets[device] = (tokens, now)
        if len(self._budgets) > 256:  # devices whose budget is full again: nothing to keep
            full = [d for d, (t, _) in self._budgets.items() if t >= GUESSES_BURST]
            for d in full:
                if d != device:
                    del self._budgets[d]
        return tokens
