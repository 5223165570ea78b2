"""The viser internals the app relies on, in one place, checked before the server starts.

viser's public API has no switch for some things a classroom server must refuse (a client's
request for a public share tunnel, for one). The app reaches into these internals of viser
1.1 (:data:`SUPPORTED_MINOR`); :func:`check` fails loudly, naming what is missing, if an
installed viser differs, and ``pyproject.toml`` pins viser to that minor version.
"""

from __future__ import annotations

import asyncio
import dataclasses
import threading
import weakref
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from http import HTTPStatus
from typing import Any, Literal, Protocol

import msgspec
import numpy as np
import viser
from viser import _gui_api, _gui_handles, _messages, _scene_api, _viser
from viser.infra import _async_message_buffer, _infra
from websockets.asyncio import server as websockets_server


class Gate(Protocol):
    """What the gated receive loop needs of the app's :class:`gyrodemo.app.wire.inbound.Gate`.

    (A protocol, so this module, which the gate imports, never imports the gate.)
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
UPLOAD_PART_BYTES = 512 * 1024
"""The part size viser 1.1's browser side cuts an upload into."""
MAX_FRAME_BYTES = UPLOAD_PART_BYTES + 4096
"""Largest websocket frame read at all (a file part and its envelope); a larger one closes
that connection. A frame over :data:`MAX_MESSAGE_BYTES` that is not a file part is dropped."""

SUPPORTED_VERSION = "1.1.1"
"""The one viser release the gate was checked against (``pyproject.toml`` pins it): its
receive loop, message classes and fields are what :func:`install_gate` replaces and reads."""
SUPPORTED_MINOR = (1, 1)
"""The viser minor version whose internals this module was written against."""

INTERNALS = (
    ("viser.ViserServer", "request_share_url"),
    ("viser.infra._infra", "_message_consumer"),
    ("viser.infra.WebsockServer", "register_handler"),
    ("viser.infra.WebsockServer", "unregister_handler"),
    ("viser._messages", "ShareUrlRequest"),
    ("viser._messages", "CommandTriggerMessage"),
    ("viser._messages", "GuiSetPanelPositionMessage"),
    ("viser._messages", "GuiSetPanelWidthMessage"),
    ("viser._messages", "GuiSetPanelCollapsedMessage"),
    ("viser._gui_api.GuiApi", "_next_layout_counter"),
    ("viser._gui_handles", "CONTROL_PANEL_ID"),
    ("viser._gui_handles.GuiUplotHandle", "_queue_update"),
    ("viser._viser", "InitialCameraConfig"),
    ("viser.infra.WebsockServer", "_background_worker"),
    ("viser.infra._async_message_buffer", "AsyncMessageBuffer"),
)
"""(owner, attribute) pairs the app uses that are not viser's public API."""

SERVER_INTERNALS = ("_websock_server", "_thread_executor")
"""Attributes of a ``ViserServer`` instance the app uses (set in its ``__init__``)."""


class ViserMismatch(RuntimeError):
    """The installed viser is not the one whose internals the app relies on."""


def installed_minor() -> tuple[int, int]:
    """The (major, minor) version of the installed viser."""
    major, minor = viser.__version__.split(".")[:2]
    return int(major), int(minor)


def missing_internals(server: viser.ViserServer | None = None) -> list[str]:
    """The internals the installed viser lacks (of ``server`` too, if one is given)."""
    owners: dict[str, object] = {
        "viser.ViserServer": viser.ViserServer,
        "viser.infra._infra": _infra,
        "viser.infra.WebsockServer": viser.infra.WebsockServer,
        "viser._messages": _messages,
        "viser._gui_api.GuiApi": _gui_api.GuiApi,
        "viser._gui_handles": _gui_handles,
        "viser._gui_handles.GuiUplotHandle": _gui_handles.GuiUplotHandle,
        "viser._viser": _viser,
        "viser.infra._async_message_buffer": _async_message_buffer,
    }
    missing = [f"{o}.{a}" for o, a in INTERNALS if not hasattr(owners[o], a)]
    part_fields = {f.name for f in dataclasses.fields(_messages.FileTransferPart)}
    if part_fields != set(_FilePartFrame.__struct_fields__) - {"type"}:
        missing.append(f"viser._messages.FileTransferPart fields {sorted(part_fields)}")
    if server is not None:
        missing += [f"ViserServer().{a}" for a in SERVER_INTERNALS if not hasattr(server, a)]
        ws = getattr(server, "_websock_server", None)
        for attr in ("_live_connections", "_client_connect_cb"):  # devices, admission
            if ws is not None and not hasattr(ws, attr):
                missing.append(f"WebsockServer().{attr}")
    return missing


def check(server: viser.ViserServer | None = None) -> None:
    """Fail loudly unless the installed viser has every internal the app uses.

    Raises:
        ViserMismatch: Another viser release or a missing internal; the message says which.

    """
    if viser.__version__ != SUPPORTED_VERSION:
        raise ViserMismatch(
            f"gyrodemo's app needs viser {SUPPORTED_VERSION}, found {viser.__version__}; "
            f"install it with `pip install 'viser=={SUPPORTED_VERSION}'`"
        )
    missing = missing_internals(server)
    if missing:
        raise ViserMismatch(f"viser {viser.__version__} lacks {', '.join(missing)}")


def refuse_share_requests(server: viser.ViserServer, on_refused: Callable[[int], None]) -> None:
    """Make viser refuse every client's request for a public share tunnel.

    viser registers its ShareUrlRequest handler unconditionally in
    ``ViserServer.__init__``, whatever ``show_share_button`` says. Replace it by one that
    only reports the client id, and make ``request_share_url`` a no-op, so no code path
    opens a tunnel.
    """
    check(server)
    ws = server._websock_server
    ws.unregister_handler(_messages.ShareUrlRequest)  # drops every handler of this type
    ws.register_handler(_messages.ShareUrlRequest, lambda client_id, _msg: on_refused(client_id))
    server.request_share_url = lambda *args, **kwargs: None  # type: ignore[method-assign]


# ---------------------------------------------------------------------- recording offline
class _UnboundWebsockServer(viser.infra.WebsockServer):
    """viser's websocket server with its event loop and broadcast buffer, never serving.

    ``WebsockServer.start`` runs ``_background_worker`` on a thread, which makes the event
    loop and the persistent broadcast buffer (what a scene serializer snapshots) and then
    binds a port and serves. This worker makes the same two and waits for ``stop``,
    binding nothing; viser's own ``start`` and ``stop`` run around it unchanged.
    """

    def _background_worker(self, ready_sem: threading.Semaphore) -> None:
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        self._stop_event = asyncio.Event()
        self._background_event_loop = loop
        self._broadcast_buffer = _async_message_buffer.AsyncMessageBuffer(
            loop, persistent_messages=True
        )
        ready_sem.release()
        try:
            loop.run_until_complete(self._stop_event.wait())
        finally:
            loop.close()


def offline_server() -> viser.ViserServer:
    """A ``ViserServer`` that opens no socket and prints nothing: for recording a scene.

    ``ViserServer.__init__`` always binds a port, serves the client, and prints its
    banner. A published page needs only its scene API and ``get_scene_serializer()``, so
    this builds the same object the way viser 1.1's ``__init__`` does (the attributes it
    sets, the same reset of scene and GUI at the end) around a websocket server that is
    never bound. ``tests/test_publish.py`` checks that it has exactly the attributes of a
    real server, so a viser that changes its ``__init__`` fails there. Call ``stop()``
    when done, as for a real one.
    """
    check()
    server = viser.ViserServer.__new__(viser.ViserServer)
    ws = _UnboundWebsockServer(
        host="127.0.0.1",
        port=0,
        message_class=_messages.Message,
        http_server_root=None,
        verbose=False,
        backlog_done_message=_messages.ReplayDoneMessage(),
    )
    attrs: dict[str, Any] = server.__dict__  # set as viser's __init__ sets them
    attrs["_websock_server"] = ws
    attrs["_initial_camera"] = _viser.InitialCameraConfig(broadcast=ws.queue_message)
    attrs["_connection"] = ws
    attrs["_connected_clients"] = {}
    attrs["_client_lock"] = threading.Lock()
    attrs["_scene_lifecycle_lock"] = threading.RLock()
    attrs["_client_connect_cb"] = []
    attrs["_client_disconnect_cb"] = []
    attrs["_thread_executor"] = ThreadPoolExecutor(max_workers=4)
    ws.start()
    attrs["_share_tunnel"] = None
    attrs["_share_tunnel_lock"] = threading.Lock()
    attrs["_event_loop"] = ws._broadcast_buffer.event_loop
    attrs["scene"] = _scene_api.SceneApi(
        server, thread_executor=server._thread_executor, event_loop=server._event_loop
    )
    attrs["gui"] = _gui_api.GuiApi(
        server, thread_executor=server._thread_executor, event_loop=server._event_loop
    )
    server.scene.reset()
    server.scene.set_up_direction("+z")
    server.gui.reset()
    server.gui.set_panel_label(None)
    return server


# ---------------------------------------------------------------------- the inbound gate
_GATES: weakref.WeakKeyDictionary[Any, Gate] = weakref.WeakKeyDictionary()
"""The gate of each gated server, by its ``WebsockServer``."""

_VISER_CONSUMER = _infra._message_consumer
_WEBSOCKETS_SERVE = websockets_server.serve
"""websockets' own server (viser's looks it up by name when it starts)."""
"""viser's own receive loop (decode a frame, hand it to every handler)."""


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


class _FilePartFrame(msgspec.Struct, forbid_unknown_fields=True):
    """A ``FileTransferPart`` as viser's browser sends it, and nothing else."""

    type: Literal["FileTransferPart"]
    source_component_uuid: str | None
    transfer_uuid: str
    part_index: int
    content: bytes


_FILE_PART = msgspec.msgpack.Decoder(_FilePartFrame)


def is_file_part(raw: bytes) -> bool:
    """Whether a frame is one file part: decoded strictly, failing at the first odd field.

    A frame of half a million empty containers costs viser's decoder (which builds them all)
    tens of milliseconds; this one rejects it at its first byte.
    """
    try:
        _FILE_PART.decode(raw)
    except (msgspec.DecodeError, msgspec.ValidationError):
        return False
    return True


def handle_uuid(handle: Any) -> str:
    """The uuid by which clients address a GUI handle (viser keeps it in ``_impl``)."""
    return str(handle._impl.uuid)


def restore_value(server: viser.ViserServer, client_id: int, handle: Any) -> bool:
    """Put one client's copy of a GUI control back to the server's value; False if it left."""
    return send_to(
        server, client_id, _messages.GuiUpdateMessage(handle_uuid(handle), {"value": handle.value})
    )


def send_to(server: viser.ViserServer, client_id: int, message: Any) -> bool:
    """Queue ``message`` for one client only; False if it has left.

    viser's public API sends a server-scoped element's value to every client; a refusal
    must put the sender's control back without touching anyone else's.
    """
    client = server.get_clients().get(client_id)
    if client is None:
        return False
    connection = getattr(client, "_websock_connection", None)
    if connection is None:
        raise ViserMismatch(f"viser {viser.__version__}: ClientHandle has no _websock_connection")
    connection.queue_message(message)
    return True


LOOPBACK_HOSTS = ("127.0.0.1", "::1", "::ffff:127.0.0.1")
"""Addresses a websocket from the server's own machine comes from (not 127.0.0.2 etc.)."""


def remote_host(server: viser.ViserServer, client_id: int) -> str | None:
    """The address a client's websocket connects from; None if it has left.

    viser keeps each live connection in ``WebsockServer._live_connections`` (checked by
    :func:`check`); the address is the TCP peer's, as the kernel reports it.
    """
    connection = server._websock_server._live_connections.get(client_id)
    address = None if connection is None else connection.remote_address
    return None if not address else str(address[0])


def connections(server: viser.ViserServer) -> int:
    """Open websockets: tabs that have not reported a camera yet count too.

    viser's ``get_clients`` leaves those out until they do.
    """
    return len(server._websock_server._live_connections)


def on_this_machine(server: viser.ViserServer, client_id: int) -> bool:
    """Whether a client connects from the machine that runs the server (loopback)."""
    return remote_host(server, client_id) in LOOPBACK_HOSTS


# ---------------------------------------------------------------------- per-client layout
def place_panel_for(
    client: viser.ClientHandle,
    panel: viser.PanelHandle,
    position: dict[str, Any],
    width: float | None = None,
    collapsed: bool | None = None,
) -> None:
    """Place a server-scoped panel differently for one client (and minimize or expand it).

    viser's placement commands on a server-scoped panel go to every client; a classroom's
    clients have screens of every size. The same messages, stamped with the client's own
    GUI scope (its run id and layout counter, so the browser takes them as fresh commands),
    go to that client only. ``position`` is viser's placement: ``{"kind": "edge", "edge":
    "left"}``, or ``{"kind": "split", "anchor_uuid": MAIN_PANEL, "side": "below"}``.
    """
    api: Any = client.gui
    run_id = getattr(api, "_layout_run_id", None)
    connection = getattr(client, "_websock_connection", None)
    if run_id is None or connection is None:
        raise ViserMismatch(f"viser {viser.__version__}: no per-client panel placement")
    uuid = handle_uuid(panel)
    counter = api._next_layout_counter()
    connection.queue_message(
        _messages.GuiSetPanelPositionMessage(uuid, position, counter=counter, run_id=run_id)  # type: ignore[arg-type]
    )
    if width is not None:
        connection.queue_message(
            _messages.GuiSetPanelWidthMessage(uuid, width, counter=counter, run_id=run_id)
        )
    if collapsed is not None:
        connection.queue_message(
            _messages.GuiSetPanelCollapsedMessage(uuid, collapsed, counter=counter, run_id=run_id)
        )


MAIN_PANEL: str = _gui_handles.CONTROL_PANEL_ID
"""The uuid viser gives the main control panel (an anchor for a split placement)."""


def set_uplot_data(handle: Any, data: tuple[np.ndarray, ...]) -> None:
    """A chart's data as float32 on the wire (half of viser's float64), for every client.

    viser casts a uPlot's ``data`` to float64 on assignment; its client decodes any dtype
    into the matching typed array, and uPlot draws Float32Array as well. So the arrays are
    stored and queued as given, through the handle's own update path.
    """
    arrays = tuple(np.ascontiguousarray(a, dtype=np.float32) for a in data)
    handle._impl.props.data = arrays
    handle._queue_update("data", arrays)


def set_props_for(server: viser.ViserServer, client_id: int, handle: Any, **props: Any) -> bool:
    """Give one client's copy of a server-scoped GUI element other props (e.g. hide it).

    The server's own later updates of the same props reach that client too, so use this
    only for props the server never changes afterwards. False if the client left.
    """
    return send_to(server, client_id, _messages.GuiUpdateMessage(handle_uuid(handle), props))


def remove_once(handle: Any) -> None:
    """Remove a GUI element unless viser already has.

    A client's element nested in a server container is removed by viser itself when its
    client disconnects (viser 1.1 tombstones it), and removing it again warns.
    """
    if not getattr(handle._impl, "removed", False):
        handle.remove()
