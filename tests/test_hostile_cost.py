"""The cost of a hostile frame is budgeted before any work: decode bombs and byte floods.

A frame of half a million empty msgpack arrays is under the frame cap; viser's decoder
builds every one of them, with the GIL, on the event loop that serves every client. These
tests send such frames over the websocket, as a script on a student's laptop would, and
check the facts the class relies on: the bomb never reaches viser's decoder, its sender is
cut off after a few, a flood of large-but-valid frames is dropped unread beyond its byte
budget (and a flood that goes on is cut off), and an honest viewer's stream and the run
go on.
"""

from __future__ import annotations

import time

import pytest
from tools.waits import wait_for
from tools.wire import WireClient, encode
from viser.infra import _messages as infra_messages

from gyrodemo.app.server import App
from gyrodemo.app.wire import budgets, receive_loop

ATTACKER = "127.0.3.7"
"""A student's laptop (another loopback address is another device)."""


def bomb(containers: int) -> bytes:
    """One msgpack array of ``containers`` empty arrays."""
    return b"\xdd" + containers.to_bytes(4, "big") + b"\x90" * containers


@pytest.fixture(scope="module")
def app(live_app_module) -> App:
    app = live_app_module(classroom=True)
    app.gate.log = lambda line: None
    return app


@pytest.fixture
def decoded(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """The sizes of the frames viser's own decoder was given."""
    sizes: list[int] = []
    original = infra_messages.Message.deserialize.__func__  # type: ignore[attr-defined]

    def counting(cls: type, raw: bytes) -> object:
        sizes.append(len(raw))
        return original(cls, raw)

    monkeypatch.setattr(infra_messages.Message, "deserialize", classmethod(counting))
    return sizes


def _honest_viewer_goes_on(app: App, viewer: WireClient) -> None:
    received, simulated = viewer.received, app.session.simulated_s
    assert wait_for(lambda: viewer.received > received + 5 and app.session.simulated_s > simulated)
    assert viewer.close_reason is None


def test_a_decode_bomb_is_refused_unread_and_its_sender_cut_off(app, decoded):
    viewer = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.8")
    attacker = WireClient(f"ws://127.0.0.1:{app.port}", source=ATTACKER)
    try:
        assert wait_for(lambda: viewer.received > 10)
        before = app.gate.stats.undecodable
        for _ in range(budgets.MAX_UNDECODABLE + 3):
            try:
                attacker.ws.send(bomb(520_000))  # 520 kB: under the 516 KiB frame cap
            except Exception:  # noqa: BLE001 - cut off before the last ones went
                break
        assert wait_for(lambda: attacker.close_reason is not None)
        assert attacker.close_reason == "too many malformed messages"
        assert app.gate.stats.undecodable - before == budgets.MAX_UNDECODABLE
        assert not [
            n for n in decoded if n > receive_loop.MAX_MESSAGE_BYTES
        ]  # never given to viser's decoder
        _honest_viewer_goes_on(app, viewer)
    finally:
        viewer.close()
        attacker.close()


def test_small_bombs_are_cut_off_too_and_a_flood_of_valid_frames_is_dropped_unread(app, decoded):
    viewer = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.9")
    attacker = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.10")
    try:
        assert wait_for(lambda: viewer.received > 10)
        # frames of 60 kB that are viser messages (a camera report with a long field): each
        # decodes fine, so only the byte budget stands between them and the decoder
        padded = encode("ViewerCameraMessage", padding="x" * 60_000)
        assert len(padded) <= receive_loop.MAX_MESSAGE_BYTES
        over_before = app.gate.stats.over_byte_budget
        sent = 60
        for _ in range(sent):
            attacker.ws.send(padded)
        assert wait_for(lambda: app.gate.stats.over_byte_budget - over_before > sent // 2)
        handed = [n for n in decoded if n == len(padded)]
        assert len(handed) <= budgets.FRAME_BYTES_BURST // len(padded) + 2  # the burst, no more
        assert attacker.close_reason is None  # valid frames: held to the budget, not cut off
        _honest_viewer_goes_on(app, viewer)
        # small bombs are no viser messages either: within the budget, cut off after a few
        small = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.11")
        size = budgets.FRAME_BYTES_BURST // (budgets.MAX_UNDECODABLE + 3) - 8
        for _ in range(budgets.MAX_UNDECODABLE + 3):
            try:
                small.ws.send(bomb(size))
            except Exception:  # noqa: BLE001 - cut off before the last ones went
                break
        assert wait_for(lambda: small.close_reason == "too many malformed messages")
        _honest_viewer_goes_on(app, viewer)
    finally:
        viewer.close()
        attacker.close()


def test_a_flood_of_small_valid_frames_cuts_its_sender_off_and_no_other_tab(app, decoded):
    # 20 000 goal drags as fast as a socket takes them: every frame a valid viser message,
    # each one still read on the event loop everyone shares, so past its budget the sender
    # is cut off; its device's other tab, within the budget, stays
    viewer = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.14")
    flooder = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.15")
    sibling = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.15")
    drag = encode(
        "TransformControlsUpdateMessage",
        name="/goal",
        wxyz=[1.0, 0.0, 0.0, 0.0],
        position=[0.4, 0.1, 0.5],
        owner="",
    )
    try:
        assert wait_for(lambda: viewer.received > 10 and sibling.received > 10)
        over_before = app.gate.stats.over_byte_budget
        started = time.monotonic()
        for _ in range(20_000):
            try:
                flooder.ws.send(drag)
            except Exception:  # noqa: BLE001 - cut off before the last ones went
                break
        assert wait_for(lambda: flooder.close_reason is not None)
        spent = time.monotonic() - started
        assert flooder.close_reason == receive_loop.FLOOD_REASON
        dropped = app.gate.stats.over_byte_budget - over_before
        assert dropped == budgets.MAX_OVER_BYTE_BUDGET  # read no further once it flooded
        handed = [n for n in decoded if n == len(drag)]  # the burst and the rate, no more
        budget = budgets.FRAME_BYTES_BURST + budgets.FRAME_BYTES_PER_S * spent
        assert len(handed) <= budget // len(drag) + 2
        assert sibling.open and sibling.close_reason is None
        _honest_viewer_goes_on(app, viewer)
    finally:
        for c in (viewer, flooder, sibling):
            c.close()


def test_a_devices_tabs_share_one_byte_budget_and_a_reconnect_does_not_refill_it(app, decoded):
    # one laptop opening its four tabs, then closing and reopening them, to get four bursts
    laptop = "127.0.3.12"
    viewer = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.3.13")
    padded = encode("ViewerCameraMessage", padding="y" * 60_000)
    tabs: list[WireClient] = []
    try:
        assert wait_for(lambda: viewer.received > 10)
        over_before = app.gate.stats.over_byte_budget
        for _round in range(2):
            batch = [WireClient(f"ws://127.0.0.1:{app.port}", source=laptop) for _ in range(4)]
            tabs += batch
            for tab in batch:
                for _ in range(6):  # each tab alone stays within one burst (6 x 60 kB)
                    tab.ws.send(padded)
            assert wait_for(lambda: app.gate.stats.over_byte_budget - over_before >= 16)
            for tab in batch:
                tab.close()
        handed = [n for n in decoded if n == len(padded)]
        # 48 frames sent, about 3 MB in a second or two: the device's one burst, not 8 of them
        assert len(handed) <= budgets.FRAME_BYTES_BURST // len(padded) + 4
        _honest_viewer_goes_on(app, viewer)
    finally:
        viewer.close()
        for tab in tabs:
            tab.close()
