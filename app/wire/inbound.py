"""The one gate every client message passes before viser stores, relays or echoes it.

Every browser is untrusted: it can send any viser message with any uuid it has seen. viser
applies a ``GuiUpdateMessage`` (every key of it, not just ``value``) to the element's
server-side state and re-broadcasts it to every client *before* any app callback runs, so
checks in callbacks come too late. :class:`Gate` runs first, on viser's event loop, for each
decoded message (``viser_compat.install_gate`` puts it in front of viser's dispatch):

- only the message types the app uses pass: GUI updates of the controls the app registered,
  drags of its goal gizmo, triggers of its keyboard shortcuts, camera reports and uploads to
  its upload buttons; everything else (form-dirty relays, scene-node updates and clicks,
  share requests, ...) is dropped;
- an upload must announce a size within its button's cap and viser's part count for it; its
  parts must come in order, one transfer at a time per client, and add up to no more than
  announced (a client that stalls one may start another after :data:`UPLOAD_STALE_S`);
- a GUI update may carry only ``value``; a number must be finite and inside the control's
  range, a dropdown value one of its options (compared, never loaded), a checkbox a bool, a
  button press ``True``; a gizmo pose finite and within its bound; a camera report finite,
  with a whole-number canvas size;
- each client has a budget of messages per second; beyond it the latest message per
  control is held and delivered when the budget allows (latest value wins, nothing lost),
  so a flood of valid values cannot starve the session thread;
- a refusal names the control by its label, quotes at most a short prefix of the value and
  goes only to the sender (``on_refused``), at most a few a second per client; the server
  log gets at most one line a second for all clients together.

The gate keeps per-client state only while a client is connected (:meth:`Gate.forget`).
"""

from __future__ import annotations

import collections
import dataclasses
import math
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

from viser import _messages

from gyrodemo.messages import quote

from .viser_compat import UPLOAD_PART_BYTES, handle_uuid

MAX_TEXT = 200
"""Longest string accepted in any message."""

MAX_CANVAS_PX = 65_536
"""Largest canvas width or height a camera report may claim (an 8K screen at 4x is 30 720)."""

MESSAGES_PER_S = 60.0
BURST = 120.0
"""Each client's budget: a steady rate and a burst (a 60 Hz drag with a camera is fine)."""

REFUSALS_PER_S = 2.0
REFUSAL_BURST = 4.0
"""Refusal notices per client: a flood of bad input shows a few toasts, not thousands."""

FRAME_BYTES_PER_S = 128 * 1024
FRAME_BYTES_BURST = 256 * 1024
"""Bytes of messages (but file parts) each client may have decoded: a browser sends a few
kB a second; a frame of 64 kB of empty containers costs the decoder milliseconds."""

DEVICES_REMEMBERED = 4096
"""Devices whose budgets are kept after their tabs leave (the least recent go first)."""

MAX_UNDECODABLE = 5
"""Frames that are not viser messages before the connection is closed (a browser sends none)."""

MAX_OVER_BYTE_BUDGET = 64
"""Frames dropped over the byte budget before the connection is closed: a browser drops none,
and each dropped frame still costs its reading on the event loop every client shares (a
flood of 50 000 small frames a second slowed everyone's stream by 12 %)."""

UPLOAD_STALE_S = 30.0
"""An upload with no part for this long may be replaced by a new one from the same client."""
UPLOADS_PER_CONNECTION = 20
"""Uploads one connection may start: viser keeps an abandoned upload's parts until the
client leaves, so a client starting and abandoning uploads in a loop is cut off."""

LOG_EVERY_S = 1.0
"""At most one log line per second about refused or dropped messages (all clients)."""

Refused = Callable[[int, str, str, Any], None]
"""(client id, control label, reason, handle or None) -> None: tell the sender only."""


def _scope(owner: int | None) -> str:
    """The owner stamp viser puts on a scene node: "" (server) or the client id."""
    return "" if owner is None else str(owner)


class Refusal(ValueError):
    """A value a control does not take; the message says what is valid."""


def finite_number(value: object) -> float:
    """``value`` as a float if it is a finite int or float (not a bool).

    Raises:
        Refusal: Anything else.

    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise Refusal(f"{quote(value)} is not a number")
    number = float(value)
    if not math.isfinite(number):
        raise Refusal(f"{quote(value)} is not a finite number")
    return number


def finite_vector(value: object, n: int, bound: float) -> tuple[float, ...]:
    """``value`` as ``n`` finite floats each within ±``bound``.

    Raises:
        Refusal: Wrong length, a non-number, a non-finite or an out-of-bound entry.

    """
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise Refusal(f"expected {n} numbers, got {quote(value)}")
    out = tuple(finite_number(v) for v in value)
    if any(abs(v) > bound for v in out):
        raise Refusal(f"{quote(value)} is outside ±{bound:g}")
    return out


def number_check(lo: float, hi: float) -> Callable[[Any], float]:
    """The check of a slider or number box: a finite number in [lo, hi]."""

    def check(value: Any) -> float:
        number = finite_number(value)
        if not lo <= number <= hi:
            raise Refusal(f"{quote(value)} is outside {lo:g} to {hi:g}")
        return number

    return check


def press(value: Any) -> bool:
    """The check of a button: a press is ``True``.

    Raises:
        Refusal: Anything else.

    """
    if value is not True:
        raise Refusal(f"{quote(value)} is not a press")
    return True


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


@dataclasses.dataclass
class _Budget:
    """A token bucket."""

    rate: float
    burst: float
    tokens: float
    stamp: float

    def take(self, now: float, n: float = 1.0) -> bool:
        self.tokens = min(self.burst, self.tokens + (now - self.stamp) * self.rate)
        self.stamp = now
        if self.tokens >= n:
            self.tokens -= n
            return True
        return False

    def wait_s(self) -> float:
        """Seconds until one token is back."""
        return max(0.0, (1.0 - self.tokens) / self.rate)


@dataclasses.dataclass(frozen=True)
class UploadButton:
    """A registered upload button: its label, its cap and whose it is."""

    label: str
    max_bytes: int
    owner: int | None


@dataclasses.dataclass
class _Transfer:
    """A client's upload in flight."""

    uuid: str
    source: str
    size: int
    parts: int
    next_part: int = 0
    received: int = 0
    stamp: float = 0.0


def _new_budgets(now: float) -> tuple[_Budget, _Budget]:
    """Full (messages, frame bytes) budgets."""
    return (
        _Budget(MESSAGES_PER_S, BURST, BURST, now),
        _Budget(FRAME_BYTES_PER_S, FRAME_BYTES_BURST, FRAME_BYTES_BURST, now),
    )


@dataclasses.dataclass
class _ClientState:
    messages: _Budget
    refusals: _Budget
    frame_bytes: _Budget
    """Bytes of frames (but file parts) it may have decoded: charged before decoding."""
    undecodable: int = 0
    """Frames that were not viser messages (at :data:`MAX_UNDECODABLE` it is cut off)."""
    over_byte_budget: int = 0
    """Frames dropped over the byte budget (at :data:`MAX_OVER_BYTE_BUDGET` it is cut off)."""
    held: dict[str, Any] = dataclasses.field(default_factory=dict)
    """Latest over-budget message per control key, delivered by :meth:`Gate.release`."""
    release_scheduled: bool = False
    transfer: _Transfer | None = None
    uploads_started: int = 0


@dataclasses.dataclass
class GateStats:
    """What the gate did, for tests, the status line and the closing note."""

    admitted: int = 0
    held: int = 0
    refused: int = 0
    dropped: int = 0
    """Messages of types or targets the app does not use, or undecodable ones."""
    undecodable: int = 0
    """Of those, frames that were not viser messages."""
    over_byte_budget: int = 0
    """Of those, frames dropped unread over their client's byte budget."""
    share_requests: int = 0
    told: int = 0
    """Refusals told to their sender (the rest went over its budget of notices)."""


class Gate:
    """Checks every client message against the app's registered controls and gizmos.

    Args:
        on_refused: Tells the sender (only) why a value was not applied.
        clock: Monotonic seconds (tests pass a fake).
        log: Where the rate-limited log line goes.
        device_of: The device a client connects from (see :mod:`gyrodemo.app.wire.devices`):
            its tabs then share one budget of messages and of bytes, which outlives them
            (a reconnect does not refill it). None: each client its own.

    """

    def __init__(
        self,
        on_refused: Refused | None = None,
        clock: Callable[[], float] = time.monotonic,
        log: Callable[[str], None] | None = None,
        device_of: Callable[[int], str | None] | None = None,
    ) -> None:
        self.device_of = device_of
        self._device_budgets: collections.OrderedDict[str, tuple[_Budget, _Budget]] = (
            collections.OrderedDict()
        )
        self.on_refused: Refused = on_refused or (lambda client, label, reason, handle: None)
        self.clock = clock
        self.log = log or (lambda line: print(line, file=sys.stderr, flush=True))
        self.stats = GateStats()
        self._controls: dict[str, Control] = {}
        self._gizmos: dict[tuple[str, str], float] = {}
        """Bound of each gizmo by (viser owner scope, name)."""
        self._commands: dict[str, tuple[str, int | None]] = {}
        """Command palette entries (keyboard shortcuts): uuid -> (label, owner)."""
        self._uploads: dict[str, UploadButton] = {}
        """Upload buttons by uuid."""
        self._input_at: dict[tuple[int, str], float] = {}
        """When each client last sent an acceptable value for each control (monotonic s)."""
        self._sent_values: dict[tuple[int, str], Any] = {}
        """The checked value each client last sent each GUI control (see :meth:`sent_value`)."""
        self._clients: dict[int, _ClientState] = {}
        self._processed: dict[int, int] = {}
        """How many of each client's messages were dealt with (see :meth:`processed`)."""
        self._lock = threading.Lock()  # registration comes from other threads
        self._log_stamp = -math.inf
        self._log_suppressed = 0

    # ------------------------------------------------------------- registration
    def register(
        self,
        handle: Any,
        label: str,
        check: Callable[[Any], Any],
        owner: int | None = None,
        button: bool = False,
    ) -> None:
        """Accept value updates of ``handle`` that pass ``check`` (only from ``owner``, if set).

        Updates of a per-client control from any other client are dropped unseen, as if
        the control did not exist.
        """
        with self._lock:
            self._controls[handle_uuid(handle)] = Control(label, check, handle, button, owner)

    def number(
        self, handle: Any, label: str, lo: float, hi: float, owner: int | None = None
    ) -> None:
        """A slider or number box: finite values in [lo, hi]."""
        self.register(handle, label, number_check(lo, hi), owner)

    def choice(self, handle: Any, label: str, owner: int | None = None) -> None:
        """A dropdown: one of the options it shows now (compared, never loaded)."""

        def check(value: Any) -> str:
            options: Sequence[str] = tuple(handle.options)
            if not isinstance(value, str) or len(value) > MAX_TEXT or value not in options:
                shown = ", ".join(options[:6]) + (
                    f", … ({len(options) - 6} more)" * (len(options) > 6)
                )
                raise Refusal(f"{quote(value)} is not one of: {shown}")
            return value

        self.register(handle, label, check, owner)

    def text(self, handle: Any, label: str, max_len: int, owner: int | None = None) -> None:
        """A text box: a string of at most ``max_len`` printable characters."""

        def check(value: Any) -> str:
            if not isinstance(value, str) or len(value) > max_len or not value.isprintable():
                raise Refusal(f"expected at most {max_len} printable characters")
            return value

        self.register(handle, label, check, owner)

    def toggle(self, handle: Any, label: str, owner: int | None = None) -> None:
        """A checkbox: True or False."""

        def check(value: Any) -> bool:
            if not isinstance(value, bool):
                raise Refusal(f"{quote(value)} is not true or false")
            return value

        self.register(handle, label, check, owner)

    def button(self, handle: Any, label: str, owner: int | None = None) -> None:
        """A button: a press is ``True``."""
        self.register(handle, label, press, owner, button=True)

    def gizmo(self, name: str, bound_m: float, owner: int | None = None) -> None:
        """Transform controls ``name``: finite poses with every coordinate within ±bound.

        ``owner``: a per-client gizmo (``client.scene``), moved only by that client;
        None: the server-scoped one.
        """
        with self._lock:
            self._gizmos[(_scope(owner), name)] = float(bound_m)

    def command(self, handle: Any, label: str, owner: int | None = None) -> None:
        """A command (keyboard shortcut): its trigger passes, from ``owner`` only if set."""
        with self._lock:
            self._commands[handle_uuid(handle)] = (label, owner)

    def unregister(self, handle: Any) -> None:
        """Stop accepting updates of ``handle`` (it was removed)."""
        with self._lock:
            self._controls.pop(handle_uuid(handle), None)
            self._commands.pop(handle_uuid(handle), None)

    def upload(self, handle: Any, label: str, max_bytes: int, owner: int | None = None) -> None:
        """Accept uploads of at most ``max_bytes`` to the upload button ``handle``."""
        with self._lock:
            self._uploads[handle_uuid(handle)] = UploadButton(label, max_bytes, owner)

    def unregister_gizmo(self, name: str, owner: int | None = None) -> None:
        """Stop accepting drags of a gizmo (it was removed)."""
        with self._lock:
            self._gizmos.pop((_scope(owner), name), None)

    # ------------------------------------------------------------------ gating
    def admit(self, client_id: int, message: Any) -> Any | None:
        """The message to hand to viser, or None to drop it (refusals are reported).

        Over-budget messages are held (latest per control) and come back through
        :meth:`release`; the caller schedules that after :meth:`hold_wait_s`. Never
        raises: a message the checks cannot even read is dropped.
        """
        try:
            key = self._check(client_id, message)
        except Refusal as err:
            self._refuse(client_id, message, str(err))
            self._dealt_with(client_id)
            return None
        except Exception as err:  # noqa: BLE001 - a malformed message, whatever it is
            self.stats.dropped += 1
            self._log_line(
                f"client {client_id}: dropped a malformed message ({type(err).__name__})"
            )
            self._dealt_with(client_id)
            return None
        if key is None:
            self._drop(client_id, message)
            self._dealt_with(client_id)
            return None
        # stamped before viser applies the value: a sync from another thread must not
        # overwrite it in the moment before the app's callback reads it
        self._input_at[(client_id, key)] = time.monotonic()
        if isinstance(message, _messages.GuiUpdateMessage):
            self._sent_values[(client_id, key)] = message.updates["value"]
        state = self._state(client_id)
        if not state.held and state.messages.take(self.clock()):
            self.stats.admitted += 1
            self._count_if_unchanged(client_id, message)
            return message
        state.held[key] = message  # latest wins; delivered by release()
        self.stats.held += 1
        return None

    def processed(self, client_id: int) -> int:
        """How many of ``client_id``'s messages were dealt with, so far.

        A message is dealt with once it is dropped or refused here, or once an app callback
        it triggered has returned (:meth:`handled`). One the app has no callback for (a
        camera report) is never counted. Tests read it before a message and wait for it to
        pass that count before asserting that the message changed nothing.
        """
        return self._processed.get(client_id, 0)

    def handled(self, client_id: int) -> None:
        """An app callback of one of ``client_id``'s messages has returned."""
        self._dealt_with(client_id)

    def _count_if_unchanged(self, client_id: int, message: Any) -> None:
        """Count a value its control holds already as dealt with: viser calls no callback."""
        if not isinstance(message, _messages.GuiUpdateMessage):
            return
        control = self._controls.get(message.uuid)
        if control is not None and not control.button:
            if getattr(control.handle, "value", None) == message.updates["value"]:
                self._dealt_with(client_id)

    def _dealt_with(self, client_id: int) -> None:
        with self._lock:
            if client_id in self._clients:  # not one that left (nothing kept of it)
                self._processed[client_id] = self._processed.get(client_id, 0) + 1

    def hold_wait_s(self, client_id: int) -> float | None:
        """Seconds until held messages can go, or None if a release is already due."""
        state = self._clients.get(client_id)
        if state is None or not state.held or state.release_scheduled:
            return None
        state.release_scheduled = True
        return state.messages.wait_s()

    def release(self, client_id: int) -> list[Any]:
        """Held messages the budget now allows, oldest control first."""
        state = self._clients.get(client_id)
        if state is None:
            return []
        state.release_scheduled = False
        out = []
        now = self.clock()
        while state.held and state.messages.take(now):
            key = next(iter(state.held))
            out.append(state.held.pop(key))
            self._count_if_unchanged(client_id, out[-1])
        self.stats.admitted += len(out)
        return out

    def input_at(self, client_id: int | None, key: str) -> float:
        """When ``client_id`` (None: any client) last sent a value for control ``key``.

        ``key``: a GUI handle's uuid, or ``"gizmo:NAME"``. Monotonic seconds; -inf if never.
        """
        if client_id is not None:
            return self._input_at.get((client_id, key), -math.inf)
        return max((t for (_, k), t in list(self._input_at.items()) if k == key), default=-math.inf)

    def sent_value(self, client_id: int, handle: Any, default: Any) -> Any:
        """The checked value ``client_id`` last sent control ``handle`` (``default``: none).

        A client's latest wish, in the order its messages came: viser runs the callbacks of
        one client's updates on a thread pool, in any order, and the server may have
        written the control since (a stale application of an earlier wish), so the
        handle's value at callback time is not always the last one the client sent.
        """
        return self._sent_values.get((client_id, handle_uuid(handle)), default)

    def forget(self, client_id: int) -> None:
        """Drop what the gate keeps about a client that left, and its own controls."""
        with self._lock:
            self._clients.pop(client_id, None)
            self._processed.pop(client_id, None)
        for entry in [e for e in list(self._input_at) if e[0] == client_id]:
            self._input_at.pop(entry, None)
            self._sent_values.pop(entry, None)
        with self._lock:
            for key in [k for k, c in self._controls.items() if c.owner == client_id]:
                del self._controls[key]
            for key in [k for k, (_, o) in self._commands.items() if o == client_id]:
                del self._commands[key]
            for key in [k for k, u in self._uploads.items() if u.owner == client_id]:
                del self._uploads[key]
            for scope_name in [k for k in self._gizmos if k[0] == _scope(client_id)]:
                del self._gizmos[scope_name]

    def refuse_undecodable(self, client_id: int, size: int) -> bool:
        """A frame that is not a viser message (or not binary); True: close the connection.

        A browser never sends one: after :data:`MAX_UNDECODABLE` the client is cut off.
        """
        self.stats.dropped += 1
        self.stats.undecodable += 1
        self._log_line(f"client {client_id}: dropped an undecodable message of {size} bytes")
        state = self._state(client_id)
        self._dealt_with(client_id)
        state.undecodable += 1
        return state.undecodable >= MAX_UNDECODABLE

    def frame_in(self, client_id: int, size: int) -> bool:
        """Whether a frame of ``size`` bytes (not a file part) may be decoded now.

        Its bytes are spent from the client's budget (:data:`FRAME_BYTES_PER_S`) before any
        decoding: a frame over it is dropped unread (a browser's messages are far below);
        see :meth:`flooding` for when to stop reading the connection at all.
        """
        state = self._state(client_id)
        if state.frame_bytes.take(self.clock(), float(size)):
            return True
        self.stats.dropped += 1
        self.stats.over_byte_budget += 1
        state.over_byte_budget += 1
        self._log_line(f"client {client_id}: dropped {size} bytes unread (over its byte budget)")
        self._dealt_with(client_id)
        return False

    def flooding(self, client_id: int) -> bool:
        """Whether its connection is to be closed: a flood goes on past its byte budget.

        True once :data:`MAX_OVER_BYTE_BUDGET` of the client's frames were dropped over it
        (reading a flood costs everyone).
        """
        return self._state(client_id).over_byte_budget >= MAX_OVER_BYTE_BUDGET

    # ---------------------------------------------------------------- checks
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
            if message.owner not in ("", _scope(client_id)):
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
            known = message.owner in ("", _scope(client_id)) and (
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
        state.transfer = _Transfer(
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

    def tell(self, client_id: int, label: str, reason: str, handle: Any = None) -> None:
        """Refuse a value of control ``label``: tell its sender (rate-limited) and log it."""
        self.stats.refused += 1
        self._log_line(f"client {client_id}: refused {label}: {reason}")
        if self._state(client_id).refusals.take(self.clock()):
            self.stats.told += 1
            self.on_refused(client_id, label, reason, handle)

    def _refuse(self, client_id: int, message: Any, reason: str) -> None:
        label, handle = self._label(message)
        if isinstance(message, _messages.ViewerCameraMessage):
            self.stats.refused += 1  # a camera is the client's own business: drop quietly
            self._log_line(f"client {client_id}: refused {label}: {reason}")
            return
        self.tell(client_id, label, reason, handle)

    def _drop(self, client_id: int, message: Any) -> None:
        self.stats.dropped += 1
        self._log_line(f"client {client_id}: dropped a {type(message).__name__}")

    def _state(self, client_id: int) -> _ClientState:
        state = self._clients.get(client_id)
        if state is None:
            now = self.clock()
            messages, frame_bytes = self._budgets_of(client_id, now)
            state = _ClientState(
                messages, _Budget(REFUSALS_PER_S, REFUSAL_BURST, REFUSAL_BURST, now), frame_bytes
            )
            self._clients[client_id] = state
        return state

    def _budgets_of(self, client_id: int, now: float) -> tuple[_Budget, _Budget]:
        """(messages, frame bytes) budgets: its device's, shared by the device's tabs."""
        device = self.device_of(client_id) if self.device_of is not None else None
        if device is None:
            return _new_budgets(now)
        with self._lock:
            budgets = self._device_budgets.get(device)
            if budgets is None:
                budgets = self._device_budgets[device] = _new_budgets(now)
                while len(self._device_budgets) > DEVICES_REMEMBERED:
                    self._device_budgets.popitem(last=False)
            self._device_budgets.move_to_end(device)
        return budgets

    def _log_line(self, line: str) -> None:
        now = self.clock()
        if now - self._log_stamp < LOG_EVERY_S:
            self._log_suppressed += 1
            return
        more = f" ({self._log_suppressed} more since the last line)" if self._log_suppressed else ""
        self._log_stamp, self._log_suppressed = now, 0
        self.log(f"[gyrodemo] {line}{more}")
