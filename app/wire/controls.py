"""Controls added, gated and bound in one call.

Every input of the app is three things that must agree: the viser control, its check at
the inbound gate (type, size, range, and which client may drive it), and the callback
that acts on it. :class:`Controls` makes them one: ``controls.slider(label, ..., on_change)``
adds the slider to its GUI scope, registers it with the gate for the scope's owner and
binds ``on_change``, which runs only for a client's input. A programmatic update (the
server setting a value to show the class's truth arrives with ``event.client is None``)
never reaches it, so syncing a panel never loops back into the run.

Each callback is called with the sending client and the control's value after the gate
let it through (a button's and a command's with the client only). ``touch``, if given, is
called with the handle first: a panel uses it to leave a control alone while its presenter
is at it. ``guard``, if given, is asked at the gate before every slider and button input
and refuses it with its reason (a sandbox's controls while the presenter has locked the
class): the sender alone is told, naming the control.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

import viser

from .inbound import Gate
from .values import Refusal, number_check, press

if TYPE_CHECKING:
    from viser._messages import HotkeyKey, KeyModifier

T = TypeVar("T")

OnChange = Callable[[viser.ClientHandle, T], None]
"""What a control does with a client's checked value."""
OnPress = Callable[[viser.ClientHandle], None]
"""What a button or command does when a client presses it."""


@dataclasses.dataclass
class Controls:
    """Adds gated, bound controls to one GUI scope.

    Args:
        gui: ``client.gui`` of the client that owns the controls, or ``server.gui``.
        gate: The inbound gate every input passes.
        owner: The client id that alone may drive them (None: any client, server-scoped).
        touch: Called with a control's handle on each of its client inputs, before the
            callback.
        guard: Why every slider and button input is refused now, or None while they are
            taken.

    """

    gui: Any
    gate: Gate
    owner: int | None = None
    touch: Callable[[Any], None] | None = None
    guard: Callable[[], str | None] | None = None

    def slider(
        self,
        label: str,
        lo: float,
        hi: float,
        step: float,
        initial: float,
        on_change: OnChange[float],
        *,
        valid: tuple[float, float] | None = None,
        **options: Any,
    ) -> viser.GuiSliderHandle:
        """A slider from ``lo`` to ``hi``; the gate takes finite values in ``valid``.

        Args:
            label: What the client sees, and what a refusal names.
            lo: The slider's low end.
            hi: The slider's high end.
            step: Its step.
            initial: Its first value.
            on_change: Called with (client, value) on each client change.
            valid: The range the gate accepts (the library's); the slider's ends if None.
            **options: Passed to viser (``hint``, ``visible``, ``disabled``, ``order``...).

        """
        handle = self.gui.add_slider(
            label, min=lo, max=hi, step=step, initial_value=initial, **options
        )
        check = self._guarded(number_check(*(valid or (lo, hi))))
        self.gate.register(handle, label, check, self.owner)
        self._bind_value(handle, on_change)
        return handle

    def number(
        self,
        label: str,
        initial: float,
        lo: float,
        hi: float,
        on_change: OnChange[float],
        **options: Any,
    ) -> viser.GuiNumberHandle:
        """A number box; the gate takes finite values in [lo, hi]."""
        handle = self.gui.add_number(label, initial_value=initial, min=lo, max=hi, **options)
        self.gate.number(handle, label, lo, hi, owner=self.owner)
        self._bind_value(handle, on_change)
        return handle

    def checkbox(
        self, label: str, initial: bool, on_change: OnChange[bool], **options: Any
    ) -> viser.GuiCheckboxHandle:
        """A checkbox; the gate takes True or False."""
        handle = self.gui.add_checkbox(label, initial_value=initial, **options)
        self.gate.toggle(handle, label, owner=self.owner)
        self._bind_value(handle, on_change)
        return handle

    def dropdown(
        self,
        label: str,
        choices: Sequence[str],
        initial: str,
        on_change: OnChange[str],
        **options: Any,
    ) -> viser.GuiDropdownHandle:
        """A dropdown; the gate takes only an option it shows at the time."""
        handle = self.gui.add_dropdown(label, tuple(choices), initial_value=initial, **options)
        self.gate.choice(handle, label, owner=self.owner)
        self._bind_value(handle, on_change)
        return handle

    def text(
        self,
        label: str,
        initial: str,
        max_chars: int,
        on_change: OnChange[str] | None,
        **options: Any,
    ) -> viser.GuiTextHandle:
        """A text box; the gate takes at most ``max_chars`` printable characters.

        ``on_change`` None: the box is read by another control (a button beside it), and
        only touched on input.
        """
        handle = self.gui.add_text(label, initial_value=initial, **options)
        self.gate.text(handle, label, max_chars, owner=self.owner)
        self._bind_value(handle, on_change)
        return handle

    def button(
        self, label: str, on_press: OnPress, *, name: str | None = None, **options: Any
    ) -> viser.GuiButtonHandle:
        """A button; the gate takes a press.

        ``name``: what the gate's notices call it, if not its label (a button whose label
        changes, such as Play and Pause).
        """
        handle = self.gui.add_button(label, **options)
        self.gate.register(handle, name or label, self._guarded(press), self.owner, button=True)

        @handle.on_click
        def _(event: viser.GuiEvent) -> None:
            if event.client is None:
                return
            if self.touch is not None:
                self.touch(handle)
            on_press(event.client)

        return handle

    def upload(
        self, label: str, max_bytes: int, on_upload: OnChange[Any], **options: Any
    ) -> viser.GuiUploadButtonHandle:
        """An upload button; the gate takes one file of at most ``max_bytes``.

        ``on_upload`` gets the client and the file (its ``name`` and ``content``).
        """
        handle = self.gui.add_upload_button(label, **options)
        self.gate.upload(handle, label, max_bytes, owner=self.owner)

        @handle.on_upload
        def _(event: viser.GuiEvent) -> None:
            if event.client is None:
                return
            if self.touch is not None:
                self.touch(handle)
            on_upload(event.client, handle.value)

        return handle

    def command(
        self,
        label: str,
        hotkey: HotkeyKey,
        on_press: OnPress,
        description: str | None = None,
        modifier: KeyModifier | None = None,
    ) -> Any:
        """A keyboard shortcut (viser's command palette); the gate takes its trigger."""
        handle = self.gui.add_command(
            label, hotkey=hotkey, description=description, modifier=modifier
        )
        self.gate.command(handle, label, owner=self.owner)

        @handle.on_trigger
        def _(event: Any) -> None:
            client = getattr(event, "client", None)
            if client is not None:
                on_press(client)

        return handle

    def _guarded(self, check: Callable[[Any], T]) -> Callable[[Any], T]:
        guard = self.guard
        if guard is None:
            return check

        def guarded(value: Any) -> T:
            reason = guard()
            if reason is not None:
                raise Refusal(reason)
            return check(value)

        return guarded

    def _bind_value(self, handle: Any, on_change: OnChange[Any] | None) -> None:
        @handle.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is None:  # the server showing a value: not an input
                return
            if self.touch is not None:
                self.touch(handle)
            if on_change is not None:
                on_change(event.client, handle.value)
