"""Who may connect: at most a few connections per device, and a cap for the whole class.

viser accepts every websocket. :func:`install` puts a check first among the websocket
server's connect callbacks, before viser builds a client for it: a connection over
:data:`PER_DEVICE` from one device (see :mod:`gyrodemo.app.wire.devices`), or over the server's
total, is closed at once with a close reason that says why (the browser shows viser's
"disconnected"), and counted, with at most one log line a second. A device that opens
connections faster than :data:`JOINS_PER_S` (after a burst) is refused the same way: each
join makes the server send the whole scene again. The server's own machine
is never refused: the lecturer's tabs, and a class full of other devices must not lock them
out.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

import viser

from . import receive_loop
from .viser_compat import LOOPBACK_HOSTS

PER_DEVICE = 4
"""Connections one device may hold (a phone, a laptop with a few tabs)."""
DEFAULT_MAX_CLIENTS = 200
"""Connections the whole class may hold, by default (``serve --max-clients``)."""
JOINS_BURST = 12
JOINS_PER_S = 0.2
"""Connections one device may open in a row, and then one per 5 s: each join costs the
server the whole scene backlog sent again (the device's byte budget out); a phone that
reloads a dozen times still gets in, a reconnect loop does not."""
DEVICES_REMEMBERED = 4096
"""Devices whose join budget is kept (the least recent are forgotten first)."""
CLOSE_CODE = 1013
"""The websocket close code sent: "try again later"."""


@dataclasses.dataclass
class Admission:
    """The caps, and what they refused."""

    per_device: int = PER_DEVICE
    max_clients: int = DEFAULT_MAX_CLIENTS
    refused: int = 0
    """Connections closed at once, over a cap."""
    joins_burst: float = JOINS_BURST
    joins_per_s: float = JOINS_PER_S
    clock: Callable[[], float] = time.monotonic
    _logged_at: float = -1e9
    _lock: threading.Lock = dataclasses.field(default_factory=threading.Lock)
    _joins: collections.OrderedDict[str, tuple[float, float]] = dataclasses.field(
        default_factory=collections.OrderedDict
    )
    """Each device's join budget: (tokens, when last filled)."""

    def reason(self, host: str | None, hosts: list[str | None], join: bool = True) -> str | None:
        """Why a connection from ``host`` is refused (None: admitted).

        Args:
            host: Its address.
            hosts: The addresses of every live connection, this one included.
            join: Spend one of the device's joins (the check before the handshake does;
                the one after it, for connections that raced past together, does not).

        """
        if host is None or host in LOOPBACK_HOSTS:
            return None
        from_device = sum(h == host for h in hosts)
        if from_device > self.per_device:
            return (
                f"this device has {self.per_device} connections to the class already: close a tab"
            )
        others = sum(h not in LOOPBACK_HOSTS for h in hosts)
        if others > self.max_clients:
            return f"the class is full ({self.max_clients} connections)"
        wait = self._join(host) if join else 0.0
        if wait > 0.0:
            return f"this device reconnected too often: try again in {math.ceil(wait)} s"
        return None

    def _join(self, host: str) -> float:
        """Spend one of ``host``'s joins: 0 if it had one, else seconds until it has."""
        now = self.clock()
        with self._lock:
            tokens, stamp = self._joins.pop(host, (self.joins_burst, now))
            tokens = min(self.joins_burst, tokens + (now - stamp) * self.joins_per_s)
            wait = 0.0 if tokens >= 1.0 else (1.0 - tokens) / self.joins_per_s
            self._joins[host] = (tokens - 1.0 if wait == 0.0 else tokens, now)
            while len(self._joins) > DEVICES_REMEMBERED:
                self._joins.popitem(last=False)
        return wait

    def count(self, client_id: int, host: str, reason: str) -> None:
        """Count a refusal (``client_id`` -1: before it had one); one log line a second."""
        with self._lock:
            self.refused += 1
            now = time.monotonic()
            if now - self._logged_at < 1.0:
                return
            self._logged_at = now
            total = self.refused
        who = "" if client_id < 0 else f" (client {client_id})"
        print(
            f"[gyrodemo] refused a connection from {host}{who}: {reason} ({total} refused so far)",
            file=sys.stderr,
        )


def install(server: viser.ViserServer, admission: Admission) -> None:
    """Check every new websocket of ``server`` against ``admission`` before viser serves it.

    Before its handshake (an HTTP 503 with the reason: the cheap refusal), and again once
    viser has it (handshakes that raced past the caps together are closed then).
    """
    ws_server = server._websock_server

    def before_upgrade(host: str | None) -> str | None:
        def host_of(ws: Any) -> str | None:
            address = ws.remote_address
            return None if not address else str(address[0])

        live = [host_of(ws) for ws in list(ws_server._live_connections.values())]
        reason = admission.reason(host, [*live, host])
        if reason is not None and host is not None:
            admission.count(-1, host, reason)
        return reason

    receive_loop.refuse_before_upgrade(server, before_upgrade)

    async def check(connection: Any) -> None:
        client_id = connection.client_id
        live = dict(ws_server._live_connections)
        websocket = live.get(client_id)
        if websocket is None:
            return

        def host_of(ws: Any) -> str | None:
            address = ws.remote_address
            return None if not address else str(address[0])

        host = host_of(websocket)
        reason = admission.reason(host, [host_of(ws) for ws in live.values()], join=False)
        if reason is None or host is None:
            return
        admission.count(client_id, host, reason)
        await websocket.close(CLOSE_CODE, reason[:120])

    ws_server._client_connect_cb.insert(0, check)
