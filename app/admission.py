"""Who may connect: at most a few connections per device, and a cap for the whole class.

viser accepts every websocket. :func:`install` puts a check first among the websocket
server's connect callbacks, before viser builds a client for it: a connection over
:data:`PER_DEVICE` from one device (see :mod:`gyrodemo.app.devices`), or over the server's
total, is closed at once with a close reason that says why (the browser shows viser's
"disconnected"), and counted, with at most one log line a second. The server's own machine
is never refused: the lecturer's tabs, and a class full of other devices must not lock them
out.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import time
from typing import Any

import viser

from .viser_compat import LOOPBACK_HOSTS

PER_DEVICE = 4
"""Connections one device may hold (a phone, a laptop with a few tabs)."""
DEFAULT_MAX_CLIENTS = 200
"""Connections the whole class may hold, by default (``serve --max-clients``)."""
CLOSE_CODE = 1013
"""The websocket close code sent: "try again later"."""


@dataclasses.dataclass
class Admission:
    """The caps, and what they refused."""

    per_device: int = PER_DEVICE
    max_clients: int = DEFAULT_MAX_CLIENTS
    refused: int = 0
    """Connections closed at once, over a cap."""
    _logged_at: float = -1e9
    _lock: threading.Lock = dataclasses.field(default_factory=threading.Lock)

    def reason(self, host: str | None, hosts: list[str | None]) -> str | None:
        """Why a connection from ``host`` is refused (None: admitted).

        Args:
            host: Its address.
            hosts: The addresses of every live connection, this one included.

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
        return None

    def count(self, client_id: int, host: str, reason: str) -> None:
        """Count a refusal; one log line a second at most."""
        with self._lock:
            self.refused += 1
            now = time.monotonic()
            if now - self._logged_at < 1.0:
                return
            self._logged_at = now
            total = self.refused
        print(
            f"[gyrodemo] refused a connection from {host} (client {client_id}): {reason}"
            f" ({total} refused so far)",
            file=sys.stderr,
        )


def install(server: viser.ViserServer, admission: Admission) -> None:
    """Check every new websocket of ``server`` against ``admission`` before viser serves it."""
    ws_server = server._websock_server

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
        reason = admission.reason(host, [host_of(ws) for ws in live.values()])
        if reason is None or host is None:
            return
        admission.count(client_id, host, reason)
        await websocket.close(CLOSE_CODE, reason[:120])

    ws_server._client_connect_cb.insert(0, check)
