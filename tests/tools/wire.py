"""A minimal viser websocket client: what a browser sends, without a browser.

Tests use it to act exactly as a client would (drag the gizmo, move a slider, ask for a
share URL); the load test opens many of them. Incoming messages are read and dropped
(counted), so the server sees a live viewer that keeps up.
"""

from __future__ import annotations

import asyncio
import threading
from typing import Any

import msgspec
import viser
import websockets
import websockets.sync.client

SUBPROTOCOL = f"viser-v{viser.__version__}"


CAMERA = {
    "wxyz": [1.0, 0.0, 0.0, 0.0],
    "position": [2.0, -2.0, 1.5],
    "fov": 1.3,
    "near": 0.01,
    "far": 100.0,
    "image_height": 720,
    "image_width": 1280,
    "look_at": [0.0, 0.0, 0.0],
    "up_direction": [0.0, 0.0, 1.0],
}
"""The first camera report: viser counts a client as connected once it has one."""


def encode(message_type: str, **fields: Any) -> bytes:
    """A client -> server message on the wire (msgpack of the message fields plus type)."""
    return msgspec.msgpack.encode({"type": message_type, **fields})


class WireClient:
    """One synchronous websocket client with a background reader.

    Args:
        url: ``ws://host:port``.

    """

    def __init__(self, url: str):
        self.ws = websockets.sync.client.connect(
            url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=10
        )
        self.received = 0
        self.bytes = 0
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.send("ViewerCameraMessage", **CAMERA)

    def _read(self) -> None:
        try:
            for raw in self.ws:
                self.received += 1
                self.bytes += len(raw)
        except websockets.exceptions.ConnectionClosed:
            pass

    def send(self, message_type: str, **fields: Any) -> None:
        """Send one message, e.g. ``send("GuiUpdateMessage", uuid=..., updates={...})``."""
        self.ws.send(encode(message_type, **fields))

    def move_gizmo(
        self,
        name: str,
        position: tuple[float, float, float],
        wxyz: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
    ) -> None:
        """Drag transform controls ``name`` to a pose, as the browser does."""
        self.send("TransformControlsDragStartMessage", name=name, owner="")
        self.send(
            "TransformControlsUpdateMessage",
            name=name,
            wxyz=[float(c) for c in wxyz],
            position=[float(c) for c in position],
            owner="",
        )
        self.send("TransformControlsDragEndMessage", name=name, owner="")

    def set_gui(self, uuid: str, value: Any) -> None:
        """Set a GUI input's value, as typing into it does."""
        if hasattr(value, "item"):
            value = value.item()  # numpy scalar -> Python number
        self.send("GuiUpdateMessage", uuid=uuid, updates={"value": value})

    def close(self) -> None:
        """Close the connection."""
        self.ws.close()
        self._reader.join(2.0)


async def watch(url: str, seconds: float, counts: list[int]) -> None:
    """Stay connected for ``seconds``, reading everything; add bytes read to ``counts``."""
    async with websockets.connect(
        url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=30
    ) as ws:  # type: ignore[list-item]
        await ws.send(encode("ViewerCameraMessage", **CAMERA))
        loop = asyncio.get_running_loop()
        end = loop.time() + seconds
        n = 0
        while (left := end - loop.time()) > 0:
            try:
                raw = await asyncio.wait_for(ws.recv(), timeout=left)
            except asyncio.TimeoutError:
                break
            n += len(raw)
        counts.append(n)
