"""The viser internals the app relies on, in one place, checked before the server starts.

viser's public API has no switch for some things a classroom server must refuse (a client's
request for a public share tunnel, for one). The app reaches into these internals of viser
1.1 (:data:`SUPPORTED_MINOR`); :func:`check` fails loudly, naming what is missing, if an
installed viser differs, and ``pyproject.toml`` pins viser to that minor version.

The gated receive loop (:mod:`.receive_loop`) and the offline server (:mod:`.offline`) reach
into internals listed here too (:data:`INTERNALS`); :func:`check` covers them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, Literal

import msgspec
import numpy as np
import viser
from viser import _gui_api, _gui_handles, _messages, _viser
from viser.infra import _async_message_buffer, _infra

UPLOAD_PART_BYTES = 512 * 1024
"""The part size viser 1.1's browser side cuts an upload into."""
SUPPORTED_VERSION = "1.1.1"
"""The one viser release the gate was checked against (``pyproject.toml`` pins it): its
receive loop, message classes and fields are what
:func:`~gyrodemo.app.wire.receive_loop.install_gate` replaces and reads."""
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
