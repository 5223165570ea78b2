"""One call adds a control, registers it with the gate and binds it (issue 26, item 3)."""

from __future__ import annotations

import itertools
import types
from collections.abc import Callable
from typing import Any

import pytest
from viser import _messages

from gyrodemo.app.wire.controls import Controls
from gyrodemo.app.wire.inbound import Gate

OWNER, OTHER = 7, 8


class _Handle:
    """A stand-in for a viser GUI handle: its value, uuid, label and callbacks."""

    _uuids = itertools.count()

    def __init__(self, label: str, value: Any = None, **props: Any) -> None:
        self.label, self.value, self.props = label, value, props
        self.options = props.get("options", ())
        self._impl = types.SimpleNamespace(uuid=f"h{next(self._uuids)}")
        self.callbacks: list[Callable[[Any], None]] = []

    def on_update(self, func: Callable[[Any], None]) -> Callable[[Any], None]:
        self.callbacks.append(func)
        return func

    on_click = on_upload = on_trigger = on_update

    def fire(self, client: Any) -> None:
        """What viser does after an update: every callback, with the sender (None: the server)."""
        for callback in self.callbacks:
            callback(types.SimpleNamespace(client=client, target=self))


class _Gui:
    """Records what was added; each ``add_*`` returns a :class:`_Handle`."""

    def add_slider(self, label: str, *, initial_value: float, **props: Any) -> _Handle:
        return _Handle(label, initial_value, **props)

    def add_checkbox(self, label: str, *, initial_value: bool, **props: Any) -> _Handle:
        return _Handle(label, initial_value, **props)

    def add_dropdown(self, label: str, options: tuple[str, ...], **props: Any) -> _Handle:
        return _Handle(label, props.pop("initial_value"), options=options, **props)

    def add_text(self, label: str, *, initial_value: str, **props: Any) -> _Handle:
        return _Handle(label, initial_value, **props)

    def add_button(self, label: str, **props: Any) -> _Handle:
        return _Handle(label, False, **props)


def _gate() -> tuple[Gate, list[tuple[int, str, str]]]:
    told: list[tuple[int, str, str]] = []
    gate = Gate(on_refused=lambda cid, label, reason, handle: told.append((cid, label, reason)))
    gate.log = lambda line: None
    for cid in (OWNER, OTHER):
        gate.frame_in(cid, 10)  # each client's first frame: the gate knows it from now on
    return gate, told


def _update(handle: _Handle, value: object) -> _messages.GuiUpdateMessage:
    return _messages.GuiUpdateMessage(handle._impl.uuid, {"value": value})


def test_a_slider_is_gated_to_its_valid_range_and_its_owner_in_the_same_call():
    gate, told = _gate()
    controls = Controls(_Gui(), gate, OWNER)
    slider = controls.slider("K_p", 0.0, 50.0, 1.0, 10.0, lambda c, v: None, valid=(0.0, 1e4))
    assert gate.admit(OWNER, _update(slider, 200.0)) is not None  # past the UI's end, valid
    assert gate.admit(OWNER, _update(slider, -1.0)) is None
    assert told and told[-1][:2] == (OWNER, "K_p") and "0 to 10000" in told[-1][2]
    assert gate.admit(OTHER, _update(slider, 5.0)) is None  # not its control: dropped
    assert len(told) == 1  # unseen: the other client is not told of a control it lacks


@pytest.mark.parametrize(
    ("kind", "args", "good", "bad"),
    [
        ("checkbox", ("Loop", False), True, "yes"),
        ("dropdown", ("Robot", ("wam7", "panda"), "wam7"), "panda", "ur5"),
        ("text", ("Word", "", 4), "abcd", "abcde"),
    ],
)
def test_each_kind_of_control_takes_only_what_it_shows(kind, args, good, bad):
    gate, told = _gate()
    handle = getattr(Controls(_Gui(), gate, OWNER), kind)(*args, lambda c, v: None)
    assert gate.admit(OWNER, _update(handle, good)) is not None
    assert gate.admit(OWNER, _update(handle, bad)) is None
    assert told == [(OWNER, handle.label, told[0][2])]


def test_the_callback_runs_for_a_client_never_for_the_server_showing_a_value():
    gate, _ = _gate()
    touched: list[Any] = []
    changes: list[tuple[Any, Any]] = []
    controls = Controls(_Gui(), gate, OWNER, touch=touched.append)
    box = controls.checkbox("Trails", True, lambda client, on: changes.append((client, on)))
    box.value = False
    box.fire(None)  # the server set it (a panel syncing itself)
    assert changes == [] and touched == []
    client = types.SimpleNamespace(client_id=OWNER)
    box.fire(client)
    assert changes == [(client, False)] and touched == [box]


def test_a_button_passes_its_sender_and_a_guard_refuses_at_the_gate_naming_the_control():
    gate, told = _gate()
    locked = [False]
    presses: list[Any] = []
    controls = Controls(
        _Gui(), gate, OWNER, guard=lambda: "the presenter locked the class" if locked[0] else None
    )
    button = controls.button("Try it yourself", presses.append)
    slider = controls.slider("My K_p", 0.0, 50.0, 1.0, 10.0, lambda c, v: None)
    assert gate.admit(OWNER, _update(button, True)) is not None
    client = types.SimpleNamespace(client_id=OWNER)
    button.fire(client)
    assert presses == [client]
    locked[0] = True
    assert gate.admit(OWNER, _update(button, True)) is None
    assert gate.admit(OWNER, _update(slider, 20.0)) is None
    assert [(label, reason) for _, label, reason in told] == [
        ("Try it yourself", "the presenter locked the class"),
        ("My K_p", "the presenter locked the class"),
    ]
    locked[0] = False
    assert gate.admit(OWNER, _update(slider, 20.0)) is not None
