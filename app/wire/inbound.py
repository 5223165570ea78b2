"""The one gate every client message passes before viser stores, relays or echoes it.

Every browser is untrusted: it can send any viser message with any uuid it has seen. viser
applies a ``GuiUpdateMessage`` (every key of it, not just ``value``) to the element's
server-side state and re-broadcasts it to every client *before* any app callback runs, so
checks in callbacks come too late. :class:`Gate` runs first, on viser's event loop, for each
decoded message (``receive_loop.install_gate`` puts it in front of viser's dispatch):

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

The gate is put together from parts: :mod:`.values` (the checks of a value),
:mod:`.message_checks` (the checks of each message type) and :mod:`.budgets` (what it keeps
of each client: budgets, counts, the log line).
"""

from __future__ import annotations

import collections
import math
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

from viser import _messages

from gyrodemo.messages import quote

from .budgets import GateStats
from .message_checks import Control, MessageChecks, UploadButton, owner_scope
from .values import MAX_TEXT, Refusal, number_check, press
from .viser_compat import handle_uuid

Refused = Callable[[int, str, str, Any], None]
"""(client id, control label, reason, handle or None) -> None: tell the sender only."""


class Gate(MessageChecks):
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
        self._device_budgets = collections.OrderedDict()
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
        self._clients = {}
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
            self._gizmos[(owner_scope(owner), name)] = float(bound_m)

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
            self._gizmos.pop((owner_scope(owner), name), None)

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

    def _count_if_unchanged(self, client_id: int, message: Any) -> None:
        """Count a value its control holds already as dealt with: viser calls no callback."""
        if not isinstance(message, _messages.GuiUpdateMessage):
            return
        control = self._controls.get(message.uuid)
        if control is not None and not control.button:
            if getattr(control.handle, "value", None) == message.updates["value"]:
                self._dealt_with(client_id)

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
            for scope_name in [k for k in self._gizmos if k[0] == owner_scope(client_id)]:
                del self._gizmos[scope_name]

    # -------------------------------------------------------------- refusals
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
