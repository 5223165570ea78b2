"""A viser server that opens no socket: for recording a scene into a published page.

Built the way viser 1.1's ``ViserServer.__init__`` builds one (internals checked by
:func:`gyrodemo.app.wire.viser_compat.check`), around a websocket server that is never bound.
"""

from __future__ import annotations

import asyncio
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import viser
from viser import _gui_api, _messages, _scene_api, _viser
from viser.infra import _async_message_buffer

from .viser_compat import check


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
