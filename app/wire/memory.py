"""Memory freed by tabs that left, handed back to the system.

Each tab costs the server about 1 MB while it is open (its panel, its queued frames). When
tabs close, Python frees those objects, but glibc's allocator keeps the freed pages for
reuse: 150 tabs opened and closed left the server's RSS 140 MB higher; ``malloc_trim``
returns 80 MB of it (measured on the wam7 default, glibc 2.36). :class:`Trimmer` trims once the
departures have settled (:data:`TRIM_AFTER_S` after the last), at most every
:data:`TRIM_EVERY_S`, on a timer thread. Where the C library has no ``malloc_trim`` (not
glibc) it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import threading
import time
from collections.abc import Callable

import viser

from . import presence

TRIM_AFTER_S = 5.0
"""Quiet seconds after the last departure before trimming (a class leaving at once: once)."""
TRIM_EVERY_S = 30.0
"""Fewest seconds between two trims (each locks the allocator for a few milliseconds)."""


def malloc_trim() -> Callable[[], None] | None:
    """Glibc's ``malloc_trim(0)``, or None where there is none."""
    name = ctypes.util.find_library("c")
    try:
        trim = ctypes.CDLL(name).malloc_trim if name else None
    except (OSError, AttributeError):
        return None
    if trim is None:
        return None
    trim.argtypes, trim.restype = [ctypes.c_size_t], ctypes.c_int

    def trim_all() -> None:
        trim(0)

    return trim_all


class Trimmer:
    """Trims the heap once departures settle.

    Args:
        trim: What trims (default :func:`malloc_trim`; None: nothing to do).
        after_s: Quiet seconds after the last departure.
        every_s: Fewest seconds between trims.
        clock: Monotonic seconds.

    """

    def __init__(
        self,
        trim: Callable[[], None] | None = None,
        after_s: float = TRIM_AFTER_S,
        every_s: float = TRIM_EVERY_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.trim = trim if trim is not None else malloc_trim()
        self.after_s, self.every_s, self.clock = after_s, every_s, clock
        self.trims = 0
        """Trims done."""
        self._lock = threading.Lock()
        self._last_left = self._last_trim = -float("inf")
        self._timer: threading.Timer | None = None
        self._closed = False

    def left(self) -> None:
        """A tab left: trim once the departures have settled."""
        if self.trim is None:
            return
        with self._lock:
            self._last_left = self.clock()
            if self._timer is None and not self._closed:
                self._schedule(self.after_s)

    def close(self) -> None:
        """No more trims (the server stops)."""
        with self._lock:
            self._closed = True
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None

    def _schedule(self, delay_s: float) -> None:
        self._timer = threading.Timer(delay_s, self._due)
        self._timer.daemon = True
        self._timer.start()

    def _due(self) -> None:
        with self._lock:
            if self._closed:
                return
            now = self.clock()
            wait = max(self._last_left + self.after_s - now, self._last_trim + self.every_s - now)
            if wait > 0.0:  # more left meanwhile, or the last trim was too recent
                self._schedule(wait)
                return
            self._timer = None
            self._last_trim = now
        assert self.trim is not None  # only scheduled with one
        self.trim()
        self.trims += 1


def install(server: viser.ViserServer) -> Trimmer:
    """Trim ``server``'s process heap once its departing tabs have settled."""
    trimmer = Trimmer()
    presence.track(server, lambda client: None, lambda client: trimmer.left())
    return trimmer
