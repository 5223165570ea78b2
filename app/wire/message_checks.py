"""What each message type the app uses may carry, checked against what the app registered.

:class:`MessageChecks` is the part of :class:`gyrodemo.app.wire.inbound.Gate` that reads one
decoded message: a GUI update of a registered control (only its ``value``, which the
control's check must take), a drag of a registered gizmo, a camera report, a trigger of a
registered command, and an upload's start and parts (within its button's cap, in order,
one at a time per client). It says which control a message is for, or that the app does
not use it, or raises :class:`~gyrodemo.app.wire.values.Refusal`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

from viser import _messages

from gyrodemo.messages import quote

from .budgets import ClientLedger, Transfer
from .values import MAX_TEXT, Refusal, finite_number, finite_vector
from .viser_compat import UPLOAD_PART_BYTES

MAX_CANVAS_PX = 65_536
"""Largest canvas width or height a camera report may claim (an 8K screen at 4x is 30 720)."""

UPLOAD_STALE_S = 30.0
"""An upload with no part for this long may be replaced by a new one from the same client."""
UPLOADS_PER_CONNECTION = 20
"""Uploads one connection may start: viser keeps an abandoned upload's parts until the
client leaves, so a client starting and abandoning uploads in a loop is cut off."""


def owner_scope(owner: int | None) -> str:
    """The owner stamp viser puts on a scene node: "" (server) or the client id."""
    return "" if owner is None else str(owner)


@dataclasses.dataclass(frozen=True)
class Control:
    """A registered GUI input: its label and the check of a new value."""

    label: str
    check: Callable[[Any], Any]
    """Returns the value to apply, or raises :class:`Refusal` naming what is valid."""
    handle: Any
    button: bool = False
    owner: int | None = None
    """The one client whose updates count (a per-client control), or None for any."""


@dataclasses.dataclass(frozen=True)
class UploadButton:
    """A registered upload button: its label, its cap and whose it is."""

    label: str
    max_bytes: int
    owner: int | None


class MessageChecks(ClientLedger):
    """The checks of each message type against the registered controls, gizmos and uploads.

    A base of :class:`gyrodemo.app.wire.inbound.Gate`, whose ``__init__`` and registration
    methods set the attributes declared here.
    """

    _controls: dict[str, Control]
    _gizmos: dict[tuple[str, str], float]
    _commands: dict[str, tuple[str, int | None]]
    _uploads: dict[str, UploadButton]

    def _check(self, client_id: int, message: Any) -> str | None:
        """The control key of an acceptable message, None for one the app does not use.

        Raises:
            Refusal: A message for a control of the app with a value it does not take.

        """
        for field in ("uuid", "name", "owner"):  # viser's decoder does not check types
            if not isinstance(getattr(message, field, ""), str):
                return None
        if isinstance(message, _messages.GuiUpdateMessage):
            control = self._controls.get(message.uuid)
            if control is None or control.owner not in (None, client_id):
                return None
            updates = message.updates
            if not isinstance(updates, dict) or set(updates) != {"value"}:
                keys = sorted(map(str, updates))[:5] if isinstance(updates, dict) else []
                raise Refusal(f"only a value may change, not {quote(keys)}")
            value = control.check(updates["value"])
            message.updates = {"value": value}
            return message.uuid
        if isinstance(message, _messages.TransformControlsUpdateMessage):
            if message.owner not in ("", owner_scope(client_id)):
                return None  # another client's own gizmo
            bound = self._gizmos.get((message.owner, message.name))
            if bound is None:
                return None
            finite_vector(message.position, 3, bound)
            wxyz = finite_vector(message.wxyz, 4, 1.0 + 1e-6)
            if not 0.5 < math.fsum(c * c for c in wxyz) < 1.5:
                raise Refusal("the orientation is not a unit quaternion")
            return f"gizmo:{message.name}"
        if isinstance(
            message,
            (
                _messages.TransformControlsDragStartMessage,
                _messages.TransformControlsDragEndMessage,
            ),
        ):
            known = message.owner in ("", owner_scope(client_id)) and (
                (message.owner, message.name) in self._gizmos
            )
            return f"drag:{message.name}" if known else None
        if isinstance(message, _messages.ViewerCameraMessage):
            for field, n in (("wxyz", 4), ("position", 3), ("look_at", 3), ("up_direction", 3)):
                finite_vector(getattr(message, field), n, 1e6)  # of its own length, not any
            for field in ("fov", "near", "far"):
                finite_number(getattr(message, field))
            for field in ("image_width", "image_height"):  # the layout reads them
                size = getattr(message, field)
                if isinstance(size, bool) or not isinstance(size, int):
                    raise Refusal(f"{field} {quote(size)} is not a whole number")
                if not 0 <= size <= MAX_CANVAS_PX:
                    raise Refusal(f"{field} {quote(size)} is outside 0 to {MAX_CANVAS_PX}")
            return "camera"
        if isinstance(message, _messages.CommandTriggerMessage):
            with self._lock:
                command = self._commands.get(message.uuid)
            if command is None or command[1] not in (None, client_id):
                return None
            return f"command:{message.uuid}"
        if isinstance(message, _messages.FileTransferStartUpload):
            return self._upload_start(client_id, message)
        if isinstance(message, _messages.FileTransferPart):
            return self._upload_part(client_id, message)
        if isinstance(message, _messages.ShareUrlRequest):
            self.stats.share_requests += 1
        return None

    def _upload_start(self, client_id: int, message: Any) -> str | None:
        with self._lock:
            button = self._uploads.get(message.source_component_uuid)
        if button is None or button.owner not in (None, client_id):
            return None
        for field in ("source_component_uuid", "transfer_uuid", "filename", "mime_type"):
            value = getattr(message, field)
            if not isinstance(value, str) or len(value) > MAX_TEXT:
                raise Refusal(f"the file's {field} is not a string of at most {MAX_TEXT}")
        size, parts = message.size_bytes, message.part_count
        if isinstance(size, bool) or not isinstance(size, int) or not 0 < size <= button.max_bytes:
            raise Refusal(f"a file of 1 B to {button.max_bytes // 1024} kB, not {quote(size)} B")
        if parts != -(-size // UPLOAD_PART_BYTES):
            raise Refusal(f"{quote(parts)} parts for {size} B is not how a browser sends it")
        state, now = self._state(client_id), self.clock()
        busy = state.transfer
        if busy is not None and now - busy.stamp < UPLOAD_STALE_S:
            raise Refusal("one file at a time: wait for the last one to finish")
        if state.uploads_started >= UPLOADS_PER_CONNECTION:
            raise Refusal(f"{UPLOADS_PER_CONNECTION} files per visit; reload the page for more")
        state.uploads_started += 1
        state.transfer = Transfer(
            message.transfer_uuid, message.source_component_uuid, size, parts, stamp=now
        )
        return f"upload:{message.transfer_uuid}"

    def _upload_part(self, client_id: int, message: Any) -> str | None:
        state = self._state(client_id)
        transfer = state.transfer
        if (
            transfer is None
            or message.transfer_uuid != transfer.uuid
            or message.source_component_uuid != transfer.source
        ):
            return None  # not this client's upload in flight
        content, index = message.content, message.part_index
        if not isinstance(content, bytes) or index != transfer.next_part:
            state.transfer = None
            raise Refusal("the file's parts came out of order; send it again")
        transfer.received += len(content)
        if len(content) > UPLOAD_PART_BYTES or transfer.received > transfer.size:
            state.transfer = None
            raise Refusal("the file is larger than it said; send it again")
        transfer.next_part += 1
        transfer.stamp = self.clock()
        if transfer.next_part == transfer.parts:
            state.transfer = None
            if transfer.received != transfer.size:
                raise Refusal("the file is shorter than it said; send it again")
        return f"upload:{transfer.uuid}:{index}"

    def _label(self, message: Any) -> tuple[str, Any]:
        if isinstance(message, _messages.GuiUpdateMessage):
            control = self._controls.get(message.uuid)
            if control is not None:
                return control.label, control.handle
        if isinstance(message, _messages.TransformControlsUpdateMessage):
            return "Goal", None
        if isinstance(message, _messages.ViewerCameraMessage):
            return "Camera", None
        if isinstance(message, _messages.CommandTriggerMessage):
            with self._lock:
                command = self._commands.get(message.uuid)
            return (command[0] if command else "Shortcut"), None
        if isinstance(message, _messages.FileTransferStartUpload | _messages.FileTransferPart):
            with self._lock:
                button = self._uploads.get(str(message.source_component_uuid))
            return (button.label if button else "Upload"), None
        return type(message).__name__, None
