"""How a browser becomes a presenter, without the passcode ever showing on a screen.

viser has no password field: a text box shows what is typed, and in a lecture theatre the
screen being typed on is often the projector. So:

- a browser on the **server's own machine** (its websocket comes from 127.0.0.1 or ::1:
  the lecturer's laptop, which usually drives the projector) presents with one press and
  no passcode. ``gyrodemo serve --classroom --no-local-presenter`` turns this off, for a
  server behind a reverse proxy or a tunnel, where every connection comes from loopback;
- any **other device** types the passcode on a keypad of digit buttons; the folder shows a
  dot per digit typed, never the digits. The digits typed so far live on the server, per
  client, and are dropped after each try and when the client leaves.

Every keypad press and button goes through the inbound gate, registered for its client.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import viser

from ..wire.controls import Controls
from ..wire.devices import Device
from ..wire.inbound import Gate
from .roles import PASSCODE_MAX, Roles

KEYPAD_ROWS = (("1", "2", "3"), ("4", "5", "6"), ("7", "8", "9"), ("Clear", "0", "⌫"))
"""The keypad's rows, as button groups."""
DOT, EMPTY = "●", "○"
LOCAL_TEXT = (
    "This browser runs on the server's own machine: it presents without a passcode. "
    "(Other devices type the passcode on a keypad that shows dots.)"
)
KEYPAD_TEXT = "Type the passcode the lecturer's terminal shows."


def dots(typed: int) -> str:
    """The keypad's display for ``typed`` digits: a dot each, never the digits."""
    return f"Passcode: **{DOT * typed or EMPTY}**" + (" (full)" if typed >= PASSCODE_MAX else "")


class Login:
    """One client's *Presenter* folder: a keypad, or a single button on this machine.

    Args:
        client: The browser.
        gate: The inbound gate (the folder's inputs are registered for this client only).
        roles: The passcode and the presenters.
        local: The client is on the server's own machine and presents without a passcode.
        on_presenter: Called once the client presents (after the folder is gone).
        device: The device it connects from (its passcode attempts count there).

    """

    def __init__(
        self,
        client: viser.ClientHandle,
        gate: Gate,
        roles: Roles,
        local: bool,
        on_presenter: Callable[[], None],
        device: Device,
    ) -> None:
        self.client, self.gate, self.roles = client, gate, roles
        self.device = device
        self.on_presenter = on_presenter
        self._typed = ""
        self._lock = threading.Lock()
        gui, owner = client.gui, client.client_id
        with gui.add_folder("Presenter", expand_by_default=False) as self.folder:
            if local:
                gui.add_markdown(LOCAL_TEXT)
                self.display = None
            else:
                gui.add_markdown(KEYPAD_TEXT)
                self.display = gui.add_markdown(dots(0))
                for i, row in enumerate(KEYPAD_ROWS):
                    # not through Controls: its presses are taken in order on viser's
                    # event loop (see _pressed), not on the thread pool
                    keys = gui.add_button_group(" " * (i + 1), row)
                    gate.choice(keys, "Passcode keypad", owner=owner)
                    keys.on_click(self._pressed)
            Controls(gui, gate, owner).button(
                "Present", self._present_local if local else self._try
            )

    @property
    def typed(self) -> int:
        """Digits typed so far."""
        with self._lock:
            return len(self._typed)

    async def _pressed(self, event: viser.GuiEvent) -> None:
        # on viser's event loop, in the order the presses came: a thread-pool callback
        # could read the group's value after the next press had replaced it
        if event.client is None:
            return
        key = str(event.target.value)
        with self._lock:
            if key == "Clear":
                self._typed = ""
            elif key == "⌫":
                self._typed = self._typed[:-1]
            elif key.isdigit() and len(self._typed) < PASSCODE_MAX:
                self._typed += key
            typed = len(self._typed)
        if self.display is not None:
            self.display.content = dots(typed)

    def _present_local(self, _sender: viser.ClientHandle) -> None:
        self.roles.grant(self.client.client_id)
        self._became_presenter()

    def _try(self, _sender: viser.ClientHandle) -> None:
        with self._lock:
            guess, self._typed = self._typed, ""
        if self.display is not None:
            self.display.content = dots(0)
        device = self.device
        outcome = self.roles.try_passcode(self.client.client_id, guess, device)
        if outcome == "presenter":
            self._became_presenter()
            return
        wait = self.roles.retry_in_s(device)
        body = (
            "Wrong passcode."
            if outcome == "wrong"
            else f"Too many attempts; try again in {wait:.0f} s."
        )
        self.client.add_notification("Not a presenter", body, color="red", auto_close_seconds=5)

    def _became_presenter(self) -> None:
        self.folder.remove()
        self.client.add_notification(
            "Presenting", "You now drive the class run.", color="green", auto_close_seconds=4
        )
        self.on_presenter()
