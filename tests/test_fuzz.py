"""Hostile clients against a real server: each attack of issue 8 and its neighbours.

One in-process server (so an audit hook sees every file it opens) watched by a victim
client that keeps every frame it receives. Each test attacks over the websocket as a
scripted browser would, then checks what the class relies on: the victim still receives
frames with no NaN in them and no oversized message, the session keeps running, no control
was disabled or removed, the attacker got at most a few refusals, and the server's memory
and open files stay clean.
"""

from __future__ import annotations

import ctypes
import gc
import logging
import math
import os
import re
import socket
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import msgspec
import numpy as np
import pytest
import viser
import websockets
from tools.waits import dealt_with, session_caught_up, wait_for
from tools.wire import CAMERA, WireClient, encode, non_finite_in

from gyrodemo.app.live import catalog
from gyrodemo.app.server import App
from gyrodemo.app.wire import budgets, receive_loop
from gyrodemo.app.wire.budgets import MAX_OVER_BYTE_BUDGET

TITLES = {name: title for title, name in catalog.menu()}

OPENED: list[str] = []


def _audit(event: str, args: tuple) -> None:
    if event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
        OPENED.append(os.fsdecode(args[0]))


sys.addaudithook(_audit)  # stays for the process; it only records paths


def rss_mb() -> float:
    """Resident memory of this process [MB], after handing freed heap back to the system.

    What is measured is memory held, not glibc's free lists: without the trim, one run
    measured +42 MB after all attacks of which +20 MB were free heap kept in the arenas.
    """
    gc.collect()
    ctypes.CDLL("libc.so.6").malloc_trim(0)
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return math.nan


@pytest.fixture(scope="module")
def app(live_app_module) -> App:
    app = live_app_module()
    app.gate.log = lambda line: None  # the log's rate limit has its own test
    return app


@pytest.fixture(scope="module")
def victim(app: App) -> Iterator[WireClient]:
    c = WireClient(f"ws://127.0.0.1:{app.port}", keep=True)
    assert wait_for(lambda: app.session.latest().t > 0.3 and c.received > 10)
    yield c
    c.close()


@pytest.fixture(scope="module")
def baseline(app: App, victim: WireClient) -> dict[str, float]:
    time.sleep(1.0)
    return {"rss_mb": rss_mb()}


@pytest.fixture
def attacker(app: App, victim: WireClient, baseline: dict[str, float]) -> Iterator[WireClient]:
    before = set(app.server.get_clients())
    c = WireClient(f"ws://127.0.0.1:{app.port}", keep=True)
    assert wait_for(lambda: set(app.server.get_clients()) - before)
    (c.client_id,) = set(app.server.get_clients()) - before  # type: ignore[attr-defined]
    assert wait_for(lambda: c.client_id in app.classroom.panels and c.gizmo_owner() is not None)
    victim.frames.clear()
    yield c
    if c.open:
        c.close()
    _the_class_is_fine(app, victim)


def _the_class_is_fine(app: App, victim: WireClient) -> None:
    """What every attack must leave intact."""
    t0, n0, wall0 = app.session.simulated_s, victim.received, time.monotonic()
    assert wait_for(lambda: app.session.simulated_s > t0 + 0.3 and victim.received > n0 + 3)
    simulated = app.session.simulated_s - t0
    assert simulated > 0.5 * (time.monotonic() - wall0)  # alive and near real time
    assert victim.open
    assert app.session.latest().status == "running"
    assert not app.session.errors and not app.draw_errors
    for raw in list(victim.frames):
        assert len(raw) < 2_000_000
        assert non_finite_in(raw) == []
    for control in list(app.gate._controls.values()):
        impl = control.handle._impl
        assert not impl.removed and not getattr(impl, "disabled", False)
        assert impl.update_cb, f"{control.label} lost its callback"
    marker = app.scene.marker
    assert np.isfinite(marker.position).all() and np.isfinite(marker.wxyz).all()
    for client_id in list(app.classroom.panels):
        gizmo = app.scene.gizmo_of(client_id)
        assert gizmo is None or np.isfinite(gizmo.position).all()


def uuid(handle) -> str:
    return handle._impl.uuid


def own(app: App, client: WireClient):
    """The panel of ``client`` (on loopback every client presents, attackers too)."""
    return app.panel_of(client.client_id)  # type: ignore[attr-defined]


def notices(client: WireClient) -> list[str]:
    return [m["props"]["body"] for m in client.messages() if m["type"] == "NotificationShowMessage"]


# ------------------------------------------------------------------ size and strings
def test_a_frame_over_the_limit_closes_only_the_senders_connection(app, attacker):
    frame = encode("GuiUpdateMessage", uuid="x", updates={"value": "a" * (8 << 20)})
    rss = rss_mb()  # after the client, in this same process, built its 8 MB frame
    attacker.ws.send(frame)
    assert wait_for(lambda: not attacker.open)
    assert attacker.ws.close_code == 1009  # message too big
    assert rss_mb() - rss < 20


def test_a_long_string_under_the_limit_is_refused_with_a_short_quote(app, victim, attacker):
    scenario = own(app, attacker).dropdowns["scenario"]
    before = scenario.value
    attacker.set_gui(uuid(scenario), "z" * 60_000)
    assert wait_for(lambda: notices(attacker))
    (body,) = notices(attacker)
    assert body.startswith("Scenario: ") and len(body) < 600 and "zzzz" * 20 not in body
    assert scenario.value == before == TITLES[app.session.scenario.name]
    assert notices(victim) == []  # to the sender only


@pytest.mark.parametrize("name", ["../../pyproject", "/tmp/x/evil", "line-2dof/../../x"])
def test_a_scenario_name_is_never_a_path(app, victim, attacker, tmp_path, name):
    OPENED.clear()
    attacker.set_gui(uuid(own(app, attacker).dropdowns["scenario"]), name)
    assert wait_for(lambda: notices(attacker))
    assert "is not one of" in notices(attacker)[0]
    assert not [p for p in OPENED if "pyproject" in p or "evil" in p or p.endswith("/x")]
    assert app.session.scenario.name != name


# ------------------------------------------------------------ relays and uploads
def test_form_dirty_relays_and_uploads_are_dropped_not_stored(app, victim, attacker):
    rss, dropped = rss_mb(), app.gate.stats.dropped
    for i in range(5000):
        attacker.send("GuiFormDirtyMessage", uuid=f"junk-{i}")
    slider = uuid(own(app, attacker).sliders["K_p"])
    try:  # 10 MB of uploads to a slider: past the byte budget the sender is cut off
        for i in range(200):
            attacker.send(
                "FileTransferStartUpload",
                source_component_uuid=slider,
                transfer_uuid=f"t{i}",
                filename="x.bin",
                mime_type="application/octet-stream",
                part_count=1,
                size_bytes=50_000,
            )
            attacker.send(
                "FileTransferPart",
                source_component_uuid=slider,
                transfer_uuid=f"t{i}",
                part_index=0,
                content=b"\0" * 50_000,
            )
    except websockets.exceptions.ConnectionClosed:
        pass
    assert wait_for(lambda: attacker.close_reason is not None)
    assert attacker.close_reason == receive_loop.FLOOD_REASON
    assert wait_for(lambda: app.gate.stats.dropped - dropped >= 5000 + MAX_OVER_BYTE_BUDGET)
    assert not [m for m in victim.messages() if m["type"] == "GuiFormDirtyMessage"]
    late = WireClient(f"ws://127.0.0.1:{app.port}", keep=True)
    try:
        assert wait_for(lambda: late.received > 5)
        assert not [m for m in late.messages() if m["type"] == "GuiFormDirtyMessage"]
    finally:
        late.close()
    assert rss_mb() - rss < 20


def test_scene_node_updates_clicks_and_share_requests_do_nothing(app, victim, attacker):
    shares = app.gate.stats.share_requests
    for _ in range(300):
        attacker.send("ShareUrlRequest")
        attacker.send("ShareUrlDisconnect")
    attacker.send("SceneNodeUpdateMessage", name="/goal", updates={"visible": False}, owner="")
    attacker.send("GuiButtonHoldMessage", uuid=uuid(own(app, attacker).play), frequency=1000)
    assert wait_for(lambda: app.gate.stats.share_requests >= shares + 300)
    assert app.server._share_tunnel is None


# ------------------------------------------------------------------- properties
@pytest.mark.parametrize(
    "updates",
    [
        {"update_cb": []},
        {"removed": True},
        {"value": 5.0, "disabled": True},
        {"visible": False},
        {"min": 0, "max": 1e9},
        {},
    ],
)
def test_only_the_value_of_a_control_may_change(app, attacker, updates):
    slider = own(app, attacker).sliders["k_pg"]
    attacker.send("GuiUpdateMessage", uuid=uuid(slider), updates=updates)
    assert wait_for(lambda: notices(attacker))
    assert "only a value may change" in notices(attacker)[0]
    assert slider._impl.update_cb and not slider._impl.removed
    attacker.set_gui(uuid(slider), 42.0)  # and it still works
    assert wait_for(lambda: app.session.scenario.k_pg == 42.0)


@pytest.mark.parametrize(
    ("control", "value", "reason"),
    [
        ("slowmo", math.nan, "not a finite number"),
        ("slowmo", math.inf, "not a finite number"),
        ("slowmo", 50.0, "outside"),
        ("K_p", -1.0, "outside"),
        ("K_p", "1e9", "not a number"),
        ("K_p", True, "not a number"),
        ("K_p", [1, 2], "not a number"),
        ("friction", "yes", "not true or false"),
        ("reset", False, "not a press"),
        ("ape", 7, "is not one of"),
    ],
)
def test_bad_values_are_refused_naming_the_control(app, attacker, control, value, reason):
    handles = {
        "slowmo": own(app, attacker).slowmo,
        "friction": own(app, attacker).toggles_friction,
        "reset": next(
            c.handle
            for c in app.gate._controls.values()
            if c.label == "Reset" and c.owner == attacker.client_id
        ),
        **own(app, attacker).sliders,
        **own(app, attacker).dropdowns,
    }
    handle = handles[control]
    before = handle.value
    resets = app.session.requested_resets  # the loop may restart the run meanwhile
    attacker.send("GuiUpdateMessage", uuid=uuid(handle), updates={"value": value})
    assert wait_for(lambda: notices(attacker))
    (body,) = notices(attacker)
    label = next(c.label for c in app.gate._controls.values() if c.handle is handle)
    assert handle.value == before
    assert body.startswith(f"{label}: ") and reason in body
    assert handle.value == before and app.session.requested_resets == resets
    # the sender's own control is put back to the server's value
    restore = [
        m
        for m in attacker.messages()
        if m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid(handle)
    ]
    assert restore and restore[-1]["updates"]["value"] == before


# ------------------------------------------------------------------------ goals
@pytest.mark.parametrize(
    "position",
    [(math.nan, 0.0, 0.0), (1e308, 1e308, 1e308), (math.inf, 0, 0), (0.0, 0.0, 1e6)],
)
def test_a_non_finite_or_absurd_goal_is_refused_and_never_relayed(app, victim, attacker, position):
    goal = app.session.latest().goal.copy()
    with dealt_with(app, attacker):
        attacker.move_gizmo("/goal", position)
    assert wait_for(lambda: notices(attacker))
    assert notices(attacker)[0].startswith("Goal: ")
    session_caught_up(app.session)
    assert np.allclose(app.session.latest().goal, goal)
    late = WireClient(f"ws://127.0.0.1:{app.port}", keep=True)
    try:
        assert wait_for(lambda: late.received > 5)
        assert all(non_finite_in(raw) == [] for raw in late.frames)
    finally:
        late.close()


def test_a_far_goal_is_clamped_onto_the_reach_and_nothing_diverges(app, victim, attacker):
    attacker.move_gizmo("/goal", (100.0, 100.0, 100.0))
    reach = app.session.latest().reach
    assert wait_for(lambda: not app.session.latest().reachable)
    goal = app.session.latest().goal
    assert np.linalg.norm(goal - reach.centre) == pytest.approx(reach.outer, rel=1e-6)
    gizmo = app.scene.gizmo_of(attacker.client_id)
    assert gizmo is not None and np.allclose(gizmo.position, goal, atol=1e-6)  # shown there
    t = app.session.latest().t
    assert wait_for(lambda: app.session.latest().t > t + 3.0)  # three seconds at the clamp
    assert app.session.latest().status == "running"
    attacker.move_gizmo("/goal", (-0.5, -0.5, 0.2))
    assert wait_for(lambda: app.session.latest().reachable)


def test_nan_camera_reports_are_dropped(app, attacker):
    refused = app.gate.stats.refused
    attacker.send("ViewerCameraMessage", **{**CAMERA, "position": [math.nan, 0.0, 0.0]})
    assert wait_for(lambda: app.gate.stats.refused > refused)
    assert notices(attacker) == []  # the camera is the client's own business


@pytest.mark.parametrize(
    "field, value",
    [("position", []), ("position", [1.0, 2.0]), ("wxyz", [1.0, 0.0, 0.0]), ("look_at", [0.0] * 9)],
)
def test_camera_vectors_of_the_wrong_length_are_dropped(app, attacker, field, value):
    refused = app.gate.stats.refused
    attacker.send("ViewerCameraMessage", **{**CAMERA, field: value})
    assert wait_for(lambda: app.gate.stats.refused > refused)  # before viser stores it
    assert notices(attacker) == []


# (viser's decoder coerces 1.5, "720" and True to whole numbers: those are sizes like any)
@pytest.mark.parametrize("size", [-1, 10**9, None, "wide", [720]])
def test_absurd_canvas_sizes_are_dropped_and_change_no_layout(app, attacker, size):
    assert wait_for(lambda: attacker.client_id in app.views.views)
    stats = app.gate.stats
    before = stats.refused + stats.dropped
    view = app.views.views[attacker.client_id]
    layout = view.layout
    with dealt_with(app, attacker):
        attacker.send("ViewerCameraMessage", **{**CAMERA, "image_width": size})
    # refused by the gate, or (a wrong type) already undecodable for viser
    assert stats.refused + stats.dropped > before
    assert view.layout == layout and notices(attacker) == []


def _victim_id(app: App, attacker: WireClient) -> int:
    (victim_id,) = set(app.server.get_clients()) - {attacker.client_id}  # type: ignore[attr-defined]
    return victim_id


def test_a_canvas_report_lays_out_only_its_own_client(app, victim, attacker):
    attacker.send("ViewerCameraMessage", **{**CAMERA, "image_width": 300, "image_height": 700})
    assert wait_for(lambda: app.views.views[attacker.client_id].layout == "one column")
    assert app.views.views[_victim_id(app, attacker)].layout == "side by side"


def test_shortcuts_fire_only_for_their_own_client(app, victim, attacker):
    """A client may trigger its own keyboard shortcuts, never another client's."""
    victims = app.classroom.panels[_victim_id(app, attacker)].commands
    reset = next(c for c in victims if c.label == "Reset")
    resets = app.session.requested_resets
    with dealt_with(app, attacker):
        attacker.send("CommandTriggerMessage", uuid=uuid(reset))  # the victim's Reset key
    session_caught_up(app.session)
    assert app.session.requested_resets == resets
    mine = next(c for c in app.classroom.panels[attacker.client_id].commands if c.label == "Reset")
    attacker.send("CommandTriggerMessage", uuid=uuid(mine))
    assert wait_for(lambda: app.session.resets > resets)


def _goal_key(app: App, client_id: int, label: str):
    return next(h for h in app.scene._goal_keys[client_id] if h.label.startswith(label))


def test_goal_keys_move_only_their_presenters_goal_and_stay_within_reach(app, victim, attacker):
    """A goal key is its presenter's own command; its move is clamped onto the reach."""
    moves = app.scene.key_moves
    with dealt_with(app, attacker):  # the victim's key, pressed by the attacker: refused
        attacker.send(
            "CommandTriggerMessage",
            uuid=uuid(_goal_key(app, _victim_id(app, attacker), "Goal right")),
        )
    assert app.scene.key_moves == moves
    before = app.session.latest().goal.copy()
    right = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)  # CAMERA looks from (2, -2, 1.5) at 0
    with dealt_with(app, attacker):
        attacker.send(
            "CommandTriggerMessage",
            uuid=uuid(_goal_key(app, attacker.client_id, "Goal right (1 cm")),
        )
    assert wait_for(lambda: not np.allclose(app.session.latest().goal, before, atol=1e-6))
    np.testing.assert_allclose(app.session.latest().goal - before, 0.01 * right, atol=1e-6)
    big = _goal_key(app, attacker.client_id, "Goal up (5 cm")
    with dealt_with(app, attacker, 60):
        for _ in range(60):  # 3 m up: far out of any arm's reach
            attacker.send("CommandTriggerMessage", uuid=uuid(big))
    # one view-restoring timer for the burst, not a thread per press
    restoring = [
        t
        for t in threading.enumerate()
        if isinstance(t, threading.Timer) and t.function == app.scene._restore_view
    ]
    assert len(restoring) <= 1, len(restoring)
    session_caught_up(app.session)
    snap = app.session.latest()
    assert snap.goal[2] > before[2] + 0.05  # it went up, as far as the reach lets it
    assert np.linalg.norm(snap.goal - snap.reach.centre) <= snap.reach.outer + 1e-6
    assert notices(victim) == []


# ------------------------------------------------------------------------ floods
def test_a_flood_of_bad_names_shows_a_few_notices_to_the_sender_only(app, victim, attacker):
    told, t0 = app.gate.stats.told, time.monotonic()
    with dealt_with(app, attacker, 1900):
        for i in range(1900):
            attacker.set_gui(uuid(own(app, attacker).dropdowns["scenario"]), f"no-such-{i}")
    assert app.gate.stats.refused > 1000 and wait_for(lambda: len(notices(attacker)) >= 2)
    # every one of them dealt with: the notices told are all there will be
    budget = budgets.REFUSAL_BURST + budgets.REFUSALS_PER_S * (time.monotonic() - t0) + 1
    assert 2 <= app.gate.stats.told - told <= budget
    assert notices(victim) == []


def test_a_flood_of_valid_values_is_coalesced_latest_wins(app, attacker):
    slider = own(app, attacker).sliders["k_pg"]
    admitted, t0 = app.gate.stats.admitted, time.monotonic()
    for i in range(3000):
        attacker.set_gui(uuid(slider), float(i % 250))
    attacker.set_gui(uuid(slider), 77.0)
    state = app.gate._clients.get(attacker.client_id)  # type: ignore[attr-defined]
    assert wait_for(lambda: app.session.scenario.k_pg == 77.0, timeout=30.0), (
        app.session.scenario.k_pg,
        slider.value,
        app.session.intent.pending_changes(),
        app.gate.stats,
        state and (list(state.held), state.release_scheduled, state.messages.tokens),
        list(app.session.errors)[-1:],
    )
    # the work done is bounded by the budget, whatever was sent; the last value won
    budget = budgets.BURST + budgets.MESSAGES_PER_S * (time.monotonic() - t0) + 5
    assert app.gate.stats.admitted - admitted <= budget


def test_thirty_thousand_reset_clicks_cost_a_bounded_number_of_resets(app, attacker):
    reset = next(
        c.handle
        for c in app.gate._controls.values()
        if c.label == "Reset" and c.owner == attacker.client_id
    )
    resets = app.session.resets
    t0 = time.monotonic()
    try:  # ~1.8 MB of clicks: past the byte budget the clicker is cut off
        for _ in range(30_000):
            attacker.set_gui(uuid(reset), True)
    except websockets.exceptions.ConnectionClosed:  # (the reader thread records why)
        assert wait_for(lambda: attacker.close_reason is not None)
        assert attacker.close_reason == receive_loop.FLOOD_REASON
    assert wait_for(lambda: app.session.resets > resets)
    session_caught_up(app.session)  # every reset asked for is applied
    budget = budgets.BURST + budgets.MESSAGES_PER_S * (time.monotonic() - t0) + 5
    assert app.session.resets - resets <= budget


def test_malformed_frames_are_dropped_and_the_connection_survives(app, attacker):
    dropped = app.gate.stats.dropped
    attacker.ws.send(b"\xc1\xff not msgpack")
    attacker.ws.send(encode("NoSuchMessage", uuid="x"))
    attacker.ws.send(msgspec.msgpack.encode([1, 2, 3]))
    attacker.ws.send("a text frame")
    assert wait_for(lambda: app.gate.stats.dropped >= dropped + 4)
    attacker.set_gui(uuid(own(app, attacker).sliders["k_pg"]), 33.0)
    assert wait_for(lambda: app.session.scenario.k_pg == 33.0)
    assert attacker.open


def test_wrong_field_types_are_dropped_without_a_traceback(app, attacker, capfd):
    dropped = app.gate.stats.dropped
    for bad in ([1, 2], {"a": 1}, 7, None):
        attacker.send("GuiUpdateMessage", uuid=bad, updates={"value": 1.0})
        attacker.send("TransformControlsDragStartMessage", name=bad, owner="")
        attacker.send(
            "TransformControlsUpdateMessage",
            name=bad,
            wxyz=[1.0, 0.0, 0.0, 0.0],
            position=[0.0, 0.0, 0.0],
            owner=bad,
        )
    assert wait_for(lambda: app.gate.stats.dropped >= dropped + 8)
    # a value sent after them is applied: the connection read on past every one
    attacker.set_gui(uuid(own(app, attacker).sliders["k_pg"]), 34.0)
    assert wait_for(lambda: app.session.scenario.k_pg == 34.0)
    assert attacker.open
    out, err = capfd.readouterr()
    assert "Traceback" not in out + err


def test_a_flood_of_valid_switches_costs_one_switch_a_second(app, attacker):
    from gyrodemo.app.live.intent import SWITCH_EVERY_S

    scenario = own(app, attacker).dropdowns["scenario"]
    version, t0 = app.session.version, time.monotonic()
    names = [TITLES[n] for n in ("line-2dof", "line-3dof", "wam7-gyro-axis")]
    for i in range(120):
        attacker.set_gui(uuid(scenario), names[i % 3])
        time.sleep(0.01)
    with dealt_with(app, attacker):
        attacker.set_gui(uuid(scenario), TITLES["wam7-gyro-axis"])
    assert wait_for(lambda: app.session.scenario.name == "wam7-gyro-axis", timeout=15)
    # past the switch pace, whatever was still held comes out: the latest request has won
    app.session.intent.clock = lambda: time.monotonic() + SWITCH_EVERY_S + 1.0
    session_caught_up(app.session)
    app.session.intent.clock = time.monotonic
    assert app.session.scenario.name == "wam7-gyro-axis"
    switches = app.session.version - version
    assert switches <= (time.monotonic() - t0) / SWITCH_EVERY_S + 1


def test_reconnect_churn_and_bare_tcp_probes_leave_nothing_behind(app, caplog, capfd):
    caplog.set_level(logging.DEBUG)
    for _ in range(50):
        WireClient(f"ws://127.0.0.1:{app.port}").close()
    for _ in range(20):
        with socket.create_connection(("127.0.0.1", app.port)):
            pass
    assert wait_for(lambda: len(app.server.get_clients()) <= 1, timeout=15)
    assert len(app.gate._clients) <= 1
    # nothing of a closed tab is kept, even of one that closed while its panel was built
    here = set(app.server.get_clients())
    assert wait_for(lambda: set(app.views.views) <= here and set(app.classroom.panels) <= here)
    assert set(app.scene._aspects) <= here
    assert wait_for(lambda: _client_handles_kept(app) <= here)
    assert not [r for r in caplog.records if r.exc_info or "handshake" in r.getMessage()]
    out, err = capfd.readouterr()
    assert "Traceback" not in out + err
    assert err.count("before a websocket handshake") <= 1


def test_tabs_opened_and_closed_leave_no_memory_behind(app):
    rounds = []
    for _ in range(3):
        for _ in range(50):
            WireClient(f"ws://127.0.0.1:{app.port}").close()
        assert wait_for(lambda: len(app.server.get_clients()) <= 1, timeout=15)
        assert wait_for(lambda: not _kept_of_gone(app)), _holders(_kept_of_gone(app))
        rounds.append(rss_mb())
    assert rounds[2] - rounds[1] < 5.0  # once warm, 50 more tabs keep nothing of theirs


def _client_handles_kept(app: App) -> set[int]:
    """Ids of every viser ClientHandle still alive in the process (panels, views, tables)."""
    gc.collect()
    return {o.client_id for o in gc.get_objects() if isinstance(o, viser.ClientHandle)}


def _kept_of_gone(app: App) -> set[int]:
    """Ids of the ClientHandles still alive whose tabs have gone."""
    return _client_handles_kept(app) - set(app.server.get_clients())


def _holders(client_ids: set[int]) -> str:
    """What still refers to the ClientHandles of ``client_ids``, two levels up."""
    lines = []
    for handle in [o for o in gc.get_objects() if isinstance(o, viser.ClientHandle)]:
        if handle.client_id not in client_ids:
            continue
        for ref in gc.get_referrers(handle):
            if ref is lines or type(ref).__name__ == "frame":
                continue
            owners = [type(r).__name__ for r in gc.get_referrers(ref)][:6]
            lines.append(f"client {handle.client_id}: {type(ref).__name__} <- {owners}")
    return "kept: " + "; ".join(lines[:12])


def test_memory_after_the_attacks_is_flat(app, victim, baseline):
    """Runs last in this module: RSS within +50 MB of before the first attack."""
    assert rss_mb() - baseline["rss_mb"] < 50


def test_handshake_noise_becomes_one_counted_line_every_ten_seconds():
    from gyrodemo.app.wire.quiet_logs import EVERY_S, HandshakeNoise

    now, lines = [0.0], []
    noise = HandshakeNoise(lines.append, clock=lambda: now[0])

    def record(message: str) -> logging.LogRecord:
        return logging.LogRecord("websockets.server", logging.ERROR, "", 0, message, (), None)

    assert noise.filter(record("connection rejected (500)"))  # other records pass
    for _ in range(50):
        assert not noise.filter(record("opening handshake failed"))
    assert len(lines) == 1 and "1 connection(s)" in lines[0]
    now[0] += EVERY_S
    assert not noise.filter(record("opening handshake failed"))
    assert len(lines) == 2 and "50 connection(s)" in lines[1]


# ------------------------------------------------------------------ uploads
def test_hostile_uploads_are_refused_to_their_sender_and_play_nothing(app, attacker):
    gate = app.gate
    button = attacker.uuid_of("Open demo")
    assert button is not None

    def start(transfer: str, size: int, parts: int = 1) -> None:
        attacker.send(
            "FileTransferStartUpload",
            source_component_uuid=button,
            transfer_uuid=transfer,
            filename="x.json",
            mime_type="application/json",
            part_count=parts,
            size_bytes=size,
        )

    def part(transfer: str, index: int, content: bytes) -> None:
        attacker.send(
            "FileTransferPart",
            source_component_uuid=button,
            transfer_uuid=transfer,
            part_index=index,
            content=content,
        )

    start("a", 10)
    part("a", 3, b"0123456789")  # out of order
    assert wait_for(lambda: any("out of order" in n for n in notices(attacker)))
    start("b", 10)
    part("b", 0, b"0" * 20)  # more than it said
    assert wait_for(lambda: any("larger than it said" in n for n in notices(attacker)))
    start("c", 10, parts=7)  # not how a browser cuts 10 bytes
    assert wait_for(lambda: any("is not how a browser sends it" in n for n in notices(attacker)))
    dropped = gate.stats.dropped
    part("nobody's", 0, b"{}")  # a part of no upload of this client
    attacker.send("GuiUpdateMessage", uuid=button, updates={"value": "z" * 100_000})  # big, no part
    assert wait_for(lambda: gate.stats.dropped >= dropped + 2)
    assert attacker.open  # dropped, not a reason to close
    for i in range(25):  # starting and abandoning uploads in a loop is cut off
        start(f"loop-{i}", 10)
        part(f"loop-{i}", 0, b"not json!!")
    assert wait_for(lambda: any("files per visit" in n for n in notices(attacker)), 20)
    assert app.session.playing is None  # nothing was played


def test_a_tab_that_never_reports_its_camera_is_counted_in_the_status_line(app):
    def clients() -> int:
        return int(re.search(r"clients = (\d+)", app.status_line()).group(1))

    before = clients()
    silent = WireClient(f"ws://127.0.0.1:{app.port}", camera=False)  # a script, not a browser
    try:
        assert wait_for(lambda: clients() == before + 1)
    finally:
        silent.close()
    assert wait_for(lambda: clients() == before)
