"""Keep the server's log readable when clients misbehave.

A port scanner, a browser's speculative preconnect or a bare TCP probe that never sends a
request makes websockets log "opening handshake failed" with a 30-line traceback per
connection. :class:`HandshakeNoise` turns those into one line at most every
:data:`EVERY_S` seconds, with a count, and lets every other record through.

A client that leaves while its own panel is being built makes viser warn once per GUI
element ("Queued a ... on a closed connection"); the app expects that (the panel is then
thrown away), so :func:`install` silences exactly that warning.
"""

from __future__ import annotations

import logging
import math
import time
import warnings
from collections.abc import Callable

EVERY_S = 10.0
"""At most one line about failed handshakes this often."""

LOGGER = "websockets.server"
"""Where websockets' asyncio server logs a failed opening handshake."""


class HandshakeNoise(logging.Filter):
    """Drop "opening handshake failed" records; report them as a rate-limited count."""

    def __init__(
        self, report: Callable[[str], None], clock: Callable[[], float] = time.monotonic
    ) -> None:
        super().__init__()
        self.report = report
        self.clock = clock
        self.suppressed = 0
        self._stamp = -math.inf

    def filter(self, record: logging.LogRecord) -> bool:
        """False for a failed handshake (counted and reported now and then), else True."""
        if record.getMessage() != "opening handshake failed":
            return True
        self.suppressed += 1
        now = self.clock()
        if now - self._stamp >= EVERY_S:
            self._stamp = now
            self.report(
                f"[gyrodemo] {self.suppressed} connection(s) closed before a websocket "
                "handshake (a probe or a preconnect; harmless)"
            )
            self.suppressed = 0
        return False


def install(report: Callable[[str], None]) -> HandshakeNoise:
    """Filter websockets' server logger; returns the filter (remove it with ``uninstall``)."""
    noise = HandshakeNoise(report)
    logging.getLogger(LOGGER).addFilter(noise)
    warnings.filterwarnings(
        "ignore", message=r"Queued a \w+ on a closed connection", category=UserWarning
    )
    return noise


def uninstall(noise: HandshakeNoise) -> None:
    """Remove a filter :func:`install` added."""
    logging.getLogger(LOGGER).removeFilter(noise)
