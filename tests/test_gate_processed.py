"""The gate's count of each client's processed messages: what tests wait on, not a time."""

from __future__ import annotations

import threading
import types
from concurrent.futures import ThreadPoolExecutor

from viser import _messages

from gyrodemo.app.wire import receive_loop
from gyrodemo.app.wire.inbound import Gate


def _slider(value: float) -> types.SimpleNamespace:
    """A stand-in for a viser slider handle: its value and the uuid clients address."""
    return types.SimpleNamespace(value=value, _impl=types.SimpleNamespace(uuid="slider-1"))


def _update(value: object) -> _messages.GuiUpdateMessage:
    return _messages.GuiUpdateMessage("slider-1", {"value": value})


def _gate() -> tuple[Gate, types.SimpleNamespace]:
    gate = Gate(log=lambda line: None)
    handle = _slider(1.0)
    gate.number(handle, "k_p^g", 0.0, 10.0)
    gate.frame_in(7, 10)  # the client's first frame: the gate knows it from now on
    return gate, handle


def test_refused_and_dropped_messages_count_at_once_a_new_value_once_handled():
    gate, _ = _gate()
    assert gate.processed(7) == 0
    assert gate.admit(7, _update(99.0)) is None  # out of range: refused
    assert gate.processed(7) == 1
    assert gate.admit(7, _messages.GuiUpdateMessage("no-such", {"value": 1})) is None  # dropped
    assert gate.processed(7) == 2
    assert gate.admit(7, _update(2.0)) is not None  # to viser, whose callback is yet to run
    assert gate.processed(7) == 2
    gate.handled(7)  # the callback returned
    assert gate.processed(7) == 3
    assert gate.processed(8) == 0  # another client's count is its own


def test_a_value_the_control_holds_counts_at_once_viser_calls_no_callback_for_it():
    gate, handle = _gate()
    assert gate.admit(7, _update(1.0)) is not None
    assert gate.processed(7) == 1
    handle.value = 2.0
    assert gate.admit(7, _update(3.0)) is not None
    assert gate.processed(7) == 1


def test_a_client_that_left_is_forgotten_and_a_late_callback_stores_nothing():
    gate, _ = _gate()
    gate.admit(7, _update(99.0))
    gate.forget(7)
    gate.handled(7)  # a callback of the client that left returns after it left
    assert gate.processed(7) == 0 and 7 not in gate._processed


def test_the_pool_reports_an_event_callback_once_it_returned_even_if_it_raised():
    executor = ThreadPoolExecutor(max_workers=2)
    server = types.SimpleNamespace(_thread_executor=executor)
    handled: list[int] = []
    receive_loop.count_handled(server, handled.append)  # type: ignore[arg-type]

    class GuiEvent:  # what viser hands a GUI callback: it names the client
        client_id = 7

    release = threading.Event()

    def callback(event: object) -> None:
        release.wait(10)

    running = executor.submit(callback, GuiEvent())
    assert handled == []  # still running: not counted
    release.set()
    running.result(10)
    assert handled == [7]

    def failing(event: object) -> None:
        raise RuntimeError("a callback's bug")

    executor.submit(failing, GuiEvent()).exception(10)
    assert handled == [7, 7]
    executor.submit(lambda client: None, types.SimpleNamespace(client_id=7)).result(10)
    assert handled == [7, 7]  # a connect callback (given the client itself) is no event
    executor.shutdown()
