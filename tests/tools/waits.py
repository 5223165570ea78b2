"""Helpers the server tests share: a free loopback port, and waiting for a fact.

A test that asserts that a message changed nothing first waits for the message to be dealt
with (:func:`dealt_with`: the gate's count of that client's processed messages) and, if the
message asks the session for something, for the session to have applied it
(:func:`session_caught_up`), never for a time.
"""

from __future__ import annotations

import contextlib
import socket
import time
from collections.abc import Callable, Iterator
from typing import Any


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(cond: Callable[[], bool], timeout: float = 30.0, dt: float = 0.02) -> bool:
    """Poll ``cond`` until it holds or ``timeout`` seconds pass; its last value."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(dt)
    return bool(cond())


def server_id(app: Any, client: Any) -> int:
    """The server's id of a :class:`tools.wire.WireClient`'s connection to ``app``."""
    local = tuple(client.ws.socket.getsockname()[:2])

    def find() -> int | None:
        for client_id, connection in list(app.server._websock_server._live_connections.items()):
            remote = connection.remote_address
            if remote is not None and tuple(remote[:2]) == local:
                return int(client_id)
        return None

    assert wait_for(lambda: find() is not None), f"no connection from {local}"
    found = find()
    assert found is not None
    return found


@contextlib.contextmanager
def dealt_with(app: Any, client: Any, n: int = 1, timeout: float = 30.0) -> Iterator[None]:
    """Wait, on leaving the block, until ``n`` more of ``client``'s messages were dealt with.

    Dealt with: refused or dropped by the gate, or handled by an app callback that has
    returned (``Gate.processed``). Only then does "nothing changed" mean anything.
    """
    client_id = server_id(app, client)
    before = app.gate.processed(client_id)
    yield
    assert wait_for(lambda: app.gate.processed(client_id) >= before + n, timeout), (
        f"{app.gate.processed(client_id) - before} of {n} messages dealt with"
    )


def session_caught_up(session: Any, timeout: float = 30.0) -> None:
    """Wait until the session thread has applied whatever was asked of it before the call.

    A tick takes the pending intent at its start: the second tick to finish after now
    began after now.
    """
    ticks = session.ticks
    assert session.alive and wait_for(lambda: session.ticks >= ticks + 2, timeout)
