"""A minimal viser websocket client: what a browser sends, without a browser.

Tests use it to act exactly as a client would (drag the gizmo, move a slider, ask for a
share URL); the load test opens many of them. Incoming messages are read and dropped
(counted), so the server sees a live viewer that keeps up.
"""

from __future__ import annotations

import asyncio
import socket
import threading
from typing import Any

import msgspec
import numpy as np
import viser
import websockets
import websockets.sync.client
import zstandard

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


def decode_frame(raw: bytes) -> tuple[list[dict[str, Any]], list[np.ndarray]]:
    """A server -> client frame: its messages and its binary arrays (viser 1.1's format).

    The frame is [8-byte msgpack size][8-byte compressed size][zstd msgpack][padded buffers];
    arrays appear in the messages as ``{"__binary_index": i, "dtype": ...}`` placeholders.
    """
    size = int.from_bytes(raw[:8], "little")
    packed = int.from_bytes(raw[8:16], "little")
    inner = msgspec.msgpack.decode(
        zstandard.ZstdDecompressor().decompress(raw[16 : 16 + packed], max_output_size=size)
    )
    placeholders: dict[int, str] = {}

    def walk(value: Any) -> None:
        if isinstance(value, dict):
            if "__binary_index" in value and "dtype" in value:
                placeholders[int(value["__binary_index"])] = str(value["dtype"])
            for v in value.values():
                walk(v)
        elif isinstance(value, (list, tuple)):
            for v in value:
                walk(v)

    walk(inner["messages"])
    arrays, offset = [], 16 + packed
    for i, length in enumerate(inner["binaryBufferLengths"]):
        offset += (8 - offset % 8) % 8
        arrays.append(np.frombuffer(raw[offset : offset + length], dtype=placeholders.get(i, "u1")))
        offset += length
    return list(inner["messages"]), arrays


def with_arrays(value: Any, arrays: list[np.ndarray]) -> Any:
    """``value`` (decoded messages) with each binary placeholder replaced by its array."""
    if isinstance(value, dict):
        if "__binary_index" in value and "dtype" in value:
            return arrays[int(value["__binary_index"])]
        return {k: with_arrays(v, arrays) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [with_arrays(v, arrays) for v in value]
    return value


def non_finite_in(raw: bytes) -> list[str]:
    """Where a frame carries a NaN or an infinity: message types, in the fields or arrays."""
    messages, arrays = decode_frame(raw)
    found: list[str] = []

    def walk(value: Any, where: str) -> None:
        if isinstance(value, float) and not np.isfinite(value):
            found.append(where)
        elif isinstance(value, dict):
            for v in value.values():
                walk(v, where)
        elif isinstance(value, (list, tuple)):
            for v in value:
                walk(v, where)

    for message in messages:
        walk(message, str(message.get("type")))
    found += [
        f"array {i}"
        for i, a in enumerate(arrays)
        if a.dtype.kind == "f" and not np.isfinite(a).all()
    ]
    return found


def encode(message_type: str, **fields: Any) -> bytes:
    """A client -> server message on the wire (msgpack of the message fields plus type)."""
    return msgspec.msgpack.encode({"type": message_type, **fields})


class WireClient:
    """One synchronous websocket client with a background reader.

    Args:
        url: ``ws://host:port``.
        keep: Keep every frame received (for :meth:`messages`).
        source: The local address to connect from: another loopback address
            (``127.0.0.2``, ...) is another device to the server; default the kernel's
            choice (``127.0.0.1``: the server's own machine).
        camera: Send the first camera report at once, as a browser does.

    """

    def __init__(self, url: str, keep: bool = True, source: str | None = None, camera: bool = True):
        sock = None
        if source is not None:
            host, port = url.split("//", 1)[1].rsplit(":", 1)
            sock = socket.create_connection((host, int(port)), 10, source_address=(source, 0))
        self.close_reason: str | None = None
        """Why the server closed the connection ("" for no reason), or refused it before
        its handshake (the HTTP response's text), once it did."""
        try:
            self.ws: Any = websockets.sync.client.connect(
                url, sock=sock, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=10
            )
        except websockets.exceptions.InvalidStatus as refused:
            self.ws = _Refused()
            self.close_reason = refused.response.body.decode(errors="replace").strip()
        self.received = 0
        self.bytes = 0
        self.largest = 0
        self.keep = keep
        self.frames: list[bytes] = []
        """Every frame received, when ``keep``."""
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        try:
            if camera:  # (a tab that never reports one is not a client to viser)
                self.send("ViewerCameraMessage", **CAMERA)
        except websockets.exceptions.ConnectionClosed:
            pass  # refused at once: close_reason says why

    def _read(self) -> None:
        if isinstance(self.ws, _Refused):
            return
        try:
            for raw in self.ws:
                self.received += 1
                self.bytes += len(raw)
                self.largest = max(self.largest, len(raw))
                if self.keep and isinstance(raw, bytes):
                    self.frames.append(raw)
        except websockets.exceptions.ConnectionClosed as closed:
            self.close_reason = closed.rcvd.reason if closed.rcvd is not None else ""

    def messages(self) -> list[dict[str, Any]]:
        """Every message of the kept frames, decoded."""
        return [m for raw in list(self.frames) for m in decode_frame(raw)[0]]

    def messages_with_arrays(self) -> list[dict[str, Any]]:
        """Every message of the kept frames, decoded, its binary arrays in place."""
        return [m for raw in list(self.frames) for m in with_arrays(*decode_frame(raw))]

    def uuid_of(self, label: str) -> str | None:
        """The uuid of the latest GUI element labelled ``label`` this client still has.

        What a browser knows: the elements in its own panel (needs ``keep=True``); one
        the server removed since (a button that was replaced) is gone.
        """
        found = None
        for m in self.messages():
            if m["type"] == "GuiRemoveMessage" and m.get("uuid") == found:
                found = None
            elif m["type"].startswith("Gui") and m.get("props", {}).get("label") == label:
                found = m["uuid"]
        return found

    def gizmo_owner(self, name: str = "/goal") -> str | None:
        """The owner stamp of the transform controls ``name`` this client was sent."""
        found = None
        for m in self.messages():
            if m["type"] == "TransformControlsMessage" and m.get("name") == name:
                found = m.get("owner", "")
        return found

    @property
    def open(self) -> bool:
        """The connection is still up."""
        return self.ws.close_code is None

    def send(self, message_type: str, **fields: Any) -> None:
        """Send one message, e.g. ``send("GuiUpdateMessage", uuid=..., updates={...})``."""
        self.ws.send(encode(message_type, **fields))

    def move_gizmo(
        self,
        name: str,
        position: tuple[float, float, float],
        wxyz: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
        owner: str | None = None,
    ) -> None:
        """Drag transform controls ``name`` to a pose, as the browser does.

        ``owner``: the scope stamp to echo (a browser echoes the one it was sent); default:
        the one this client was sent for ``name`` (``keep=True``), else the server's ("").
        """
        if owner is None:
            owner = (self.gizmo_owner(name) if self.keep else None) or ""
        self.send("TransformControlsDragStartMessage", name=name, owner=owner)
        self.send(
            "TransformControlsUpdateMessage",
            name=name,
            wxyz=[float(c) for c in wxyz],
            position=[float(c) for c in position],
            owner=owner,
        )
        self.send("TransformControlsDragEndMessage", name=name, owner=owner)

    def set_gui(self, uuid: str, value: Any) -> None:
        """Set a GUI input's value, as typing into it does."""
        if hasattr(value, "item"):
            value = value.item()  # numpy scalar -> Python number
        self.send("GuiUpdateMessage", uuid=uuid, updates={"value": value})

    def close(self) -> None:
        """Close the connection."""
        self.ws.close()
        self._reader.join(2.0)


class _Refused:
    """The websocket of a connection the server refused before its handshake."""

    close_code = 1013

    def send(self, data: Any) -> None:
        raise websockets.exceptions.ConnectionClosed(None, None)

    def close(self) -> None:
        pass

    def __iter__(self) -> Any:
        return iter(())


async def watch(
    url: str,
    seconds: float,
    counts: list[int],
    press: str | None = None,
    source: str | None = None,
) -> None:
    """Stay connected for ``seconds``, reading everything; add bytes read to ``counts``.

    ``press``: the label of a button to press once the server has sent it (a viewer's
    "Try it yourself", for the sandbox load test). ``source``: the address to connect from
    (another loopback address is another device). Refused by the server: adds nothing.
    """
    sock = None
    if source is not None:
        host, port = url.split("//", 1)[1].rsplit(":", 1)
        sock = socket.create_connection((host, int(port)), 10, source_address=(source, 0))
        sock.setblocking(False)
    try:
        connecting = websockets.connect(
            url, sock=sock, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=30
        )  # type: ignore[list-item]
        ws = await connecting
    except websockets.exceptions.InvalidStatus:
        return
    async with ws:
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
            if press is not None and isinstance(raw, bytes):
                for m in decode_frame(raw)[0]:
                    if m["type"].startswith("Gui") and m.get("props", {}).get("label") == press:
                        await ws.send(
                            encode("GuiUpdateMessage", uuid=m["uuid"], updates={"value": True})
                        )
                        press = None
                        break
        counts.append(n)
