"""The gated receive loop: every client frame is budgeted, decoded and gated before dispatch.

viser 1.1 reads each client's frames in a loop of its own; :func:`install_gate` replaces that
loop (for the servers it gates) by one that caps frame sizes, budgets bytes before decoding,
drops what does not decode and hands each message to the app's gate
(:class:`gyrodemo.app.wire.inbound.Gate`). :func:`refuse_before_upgrade` refuses a websocket
before its handshake; :func:`count_handled` counts the app callbacks that have returned.
"""

from __future__ import annotations

import asyncio
import weakref
from collections.abc import Callable
from http import HTTPStatus
from typing import Any, Protocol

import viser
from viser.infra import _infra
from websockets.asyncio import server as websockets_server

from .viser_compat import UPLOAD_PART_BYTES, check, is_file_part


class Gate(Protocol):
    """What the gated receive loop needs of the app's :class:`gyrodemo.app.wire.inbound.Gate`.

    (A protocol, so this module never imports the gate.)
    """

    def admit(self, client_id: int, message: Any) -> Any | None:
        """The message to dispatch, or None to drop it."""

    def release(self, client_id: int) -> list[Any]:
        """Held messages whose budget has come."""

    def hold_wait_s(self, client_id: int) -> float | None:
        """Seconds until held messages may go (None: no release to schedule)."""

    def forget(self, client_id: int) -> None:
        """The client left."""

    def refuse_undecodable(self, client_id: int, size: int) -> bool:
        """A frame that is not a viser message; True: close the connection."""

    def frame_in(self, client_id: int, size: int) -> bool:
        """Whether a frame of ``size`` bytes (not a file part) may be decoded now."""

    def flooding(self, client_id: int) -> bool:
        """Whether the client's frames keep coming past its byte budget (close it)."""


MAX_MESSAGE_BYTES = 64 * 1024
"""Largest client message accepted but a file part; a camera report or a GUI update is
well under 1 kB. viser itself accepts 50 MiB per message (for renders and uploads)."""
MAX_FRAME_BYTES = UPLOAD_PART_BYTES + 4096
"""Largest websocket frame read at all (a file part and its envelope); a larger one closes
that connection. A frame over :data:`MAX_MESSAGE_BYTES` that is not a file part is dropped."""


_GATES: weakref.WeakKeyDictionary[Any, Gate] = weakref.WeakKeyDictionary()
"""The gate of each gated server, by its ``WebsockServer``."""

_VISER_CONSUMER = _infra._message_consumer
"""viser's own receive loop (decode a frame, hand it to every handler)."""
_WEBSOCKETS_SERVE = websockets_server.serve
"""websockets' own server (viser's looks it up by name when it starts)."""


def install_gate(server: viser.ViserServer, gate: Gate) -> None:
    """Put ``gate`` in front of viser's dispatch of every message from ``server``'s clients.

    viser 1.1 receives each client's frames in ``viser.infra._infra._message_consumer``
    (looked up by name when a client connects), decodes them and hands each to the server's
    and the connection's handlers. This replaces that loop, once per process, by one that,
    for a gated server's connection:

    - lowers the websocket's message limit from viser's 50 MiB to
      :data:`MAX_FRAME_BYTES` (a larger frame closes that one connection with code 1009,
      "message too big"), and drops any frame over :data:`MAX_MESSAGE_BYTES` but a file
      part (which the gate checks against the upload it belongs to);
    - drops frames that are not binary or do not decode, instead of ending the connection
      with a traceback;
    - hands each message to :meth:`Gate.admit` and passes on only what it returns; held
      messages are released from the event loop when the client's budget allows.

    Connections of servers without a gate run viser's own loop.
    """
    check(server)
    ws_server = server._websock_server
    _GATES[ws_server] = gate
    gate_receive_loops()
    # fail closed: a connection that came in before the gate may already run viser's own
    # loop, ungated; once its receive loop has surely started, it is closed unless it is
    # the gate's (a browser reconnects, through the gate)
    loop = getattr(ws_server, "_background_event_loop", None)
    early = list(ws_server._live_connections.values())
    if early and loop is not None:
        asyncio.run_coroutine_threadsafe(_close_ungated(early), loop)


def count_handled(server: viser.ViserServer, handled: Callable[[int], None]) -> None:
    """Call ``handled(client_id)`` each time a callback of a client's event has returned.

    viser 1.1 runs the callbacks of GUI and scene events on the server's thread pool
    (``ViserServer._thread_executor``, shared by its GUI and scene APIs and every client
    handle), each given an event that names its client. This wraps that pool's ``submit``
    so that such a callback reports its return, whatever it raised; other work (a client's
    connect callbacks) runs as before.
    """
    executor = server._thread_executor
    submit = executor.submit

    def counted(fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Any:
        event = args[0] if args else None
        client_id = getattr(event, "client_id", None)
        if client_id is None or not type(event).__name__.endswith("Event"):
            return submit(fn, *args, **kwargs)

        def run() -> Any:
            try:
                return fn(*args, **kwargs)
            finally:
                handled(int(client_id))

        return submit(run)

    executor.submit = counted  # type: ignore[method-assign]


def gate_receive_loops() -> None:
    """From now on every new connection of this process runs the gate's receive loop.

    Call it before creating a server that :func:`install_gate` will gate: a connection that
    comes in between the two then waits (up to :data:`GATE_WAIT_S`) for its server's gate
    instead of running viser's own loop, ungated. A server that never gets a gate serves
    its connections with viser's own loop after that wait. Servers created from now on
    also ask :func:`refuse_before_upgrade`'s check before a websocket's handshake.
    """
    if _infra._message_consumer is not _gated_consumer:
        _infra._message_consumer = _gated_consumer
    if websockets_server.serve is not _ServeWithAdmission:
        websockets_server.serve = _ServeWithAdmission  # type: ignore[misc]


UpgradeCheck = Callable[[str | None], str | None]
"""(the connecting address) -> why its websocket is refused, or None to let it upgrade."""

_UPGRADE_CHECKS: dict[int, tuple[weakref.ref[Any], UpgradeCheck]] = {}
"""Each server's check, by its port (with its ``WebsockServer``, to skip a stopped one's)."""


def refuse_before_upgrade(server: viser.ViserServer, check: UpgradeCheck) -> None:
    """Ask ``check`` before each websocket handshake of ``server``: refused ones get a 503.

    A websocket refused after its handshake (a connect callback closing it) has cost the
    event loop a viser client, its message buffers and its producers: 500 of them at once
    starved every honest viewer for seconds. Refused before, it costs an HTTP response.
    Needs :func:`gate_receive_loops` before the server was created.
    """
    _UPGRADE_CHECKS[server.get_port()] = (weakref.ref(server._websock_server), check)


def _admitting(inner: Callable[..., Any] | None) -> Callable[..., Any]:
    def process_request(connection: Any, request: Any) -> Any:
        if request.headers.get("Upgrade", "").lower() == "websocket":
            local = connection.local_address
            entry = _UPGRADE_CHECKS.get(int(local[1])) if local else None
            if entry is not None and entry[0]() is not None:
                remote = connection.remote_address
                reason = entry[1](str(remote[0]) if remote else None)
                if reason is not None:
                    return connection.respond(HTTPStatus.SERVICE_UNAVAILABLE, reason)
        return inner(connection, request) if inner is not None else None

    return process_request


class _ServeWithAdmission(_WEBSOCKETS_SERVE):
    """``websockets.asyncio.server.serve`` with :func:`refuse_before_upgrade`'s check first."""

    def __init__(self, *args: Any, process_request: Any = None, **kwargs: Any) -> None:
        super().__init__(*args, process_request=_admitting(process_request), **kwargs)


GATE_WAIT_S = 2.0
"""How long a new connection waits for its server's gate (see :func:`gate_receive_loops`)."""


def _gate_of(websocket: Any) -> tuple[Gate, int] | None:
    for ws_server, gate in list(_GATES.items()):
        for client_id, connection in list(ws_server._live_connections.items()):
            if connection is websocket:
                return gate, int(client_id)
    return None


_SERVED: weakref.WeakSet[Any] = weakref.WeakSet()
"""The websockets whose messages the gate reads."""

FLOOD_REASON = "far more messages than a browser sends: reload the page"
"""The close reason of a connection cut off for flooding (see ``Gate.flooding``)."""

EARLY_CHECK_S = 1.0
"""How long after the gate is installed the connections that came before it are checked."""


async def _close_ungated(websockets: list[Any]) -> None:
    await asyncio.sleep(EARLY_CHECK_S)
    for websocket in websockets:
        if websocket not in _SERVED:
            await websocket.close(1012, "the server is starting: reconnect")


async def _gated_consumer(
    websocket: Any, handle_message: Callable[[Any], None], message_class: type[Any]
) -> None:
    """Receive, gate and dispatch one connection's messages (see :func:`install_gate`)."""
    found = _gate_of(websocket)
    waited = 0.0
    while found is None and waited < GATE_WAIT_S:  # its server's gate may be on its way
        await asyncio.sleep(0.01)
        waited += 0.01
        found = _gate_of(websocket)
    if found is None:  # a server without a gate (not the app's): viser's own loop
        await _VISER_CONSUMER(websocket, handle_message, message_class)
        return
    gate, client_id = found
    _SERVED.add(websocket)
    websocket.protocol.max_message_size = MAX_FRAME_BYTES
    loop = asyncio.get_running_loop()

    def release() -> None:
        for message in gate.release(client_id):
            handle_message(message)
        schedule()

    def schedule() -> None:
        wait = gate.hold_wait_s(client_id)
        if wait is not None:
            loop.call_later(wait, release)

    async def undecodable(size: int) -> bool:
        """Count it; close the connection after a few (True: closed)."""
        if gate.refuse_undecodable(client_id, size):
            await websocket.close(1008, "too many malformed messages")
            return True
        return False

    try:
        while True:
            raw = await websocket.recv()
            if not isinstance(raw, bytes):
                if await undecodable(len(raw)):
                    return
                continue
            # the cost is budgeted before any decoding: a large frame must be a file part,
            # read by a strict decoder that stops at the first field of another shape; a
            # small one spends its bytes from the client's budget first (over it: dropped
            # unread)
            if len(raw) > MAX_MESSAGE_BYTES:
                if not is_file_part(raw):
                    if await undecodable(len(raw)):
                        return
                    continue
            elif not gate.frame_in(client_id, len(raw)):
                if gate.flooding(client_id):
                    await websocket.close(1008, FLOOD_REASON)
                    return
                continue
            try:
                message = message_class.deserialize(raw)
            except Exception:  # noqa: BLE001 - any undecodable frame is dropped
                if await undecodable(len(raw)):
                    return
                continue
            admitted = gate.admit(client_id, message)
            if admitted is not None:
                handle_message(admitted)
            schedule()
    finally:
        gate.forget(client_id)
