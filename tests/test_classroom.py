"""The classroom over the websocket: presenters in charge, viewers read-only, guessing throttled."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest
from tools.waits import session_caught_up, wait_for
from tools.wire import WireClient

from gyrodemo.app.classroom import roles as roles_module
from gyrodemo.app.classroom.login import DOT, LOCAL_TEXT
from gyrodemo.app.classroom.roles import Roles
from gyrodemo.app.clients import announce, class_urls, is_loopback, qr_image
from gyrodemo.app.live import catalog
from gyrodemo.app.server import App
from gyrodemo.app.wire import viser_compat

PASSCODE = "24681357"
"""Where the tests' other devices connect from (127.0.0.1 is the server's own machine)."""


@pytest.fixture(scope="module")
def app(live_app_module):
    app = live_app_module.classroom()
    return app


_devices = itertools.count()


def new_device() -> str:
    """A loopback address no test client has used: another device to the server."""
    n = next(_devices)
    return f"127.0.{10 + n // 250}.{2 + n % 250}"


def connect(app: App, source: str | None | bool = True) -> WireClient:
    """A client from another device (``source``: its address; True: a device of its own, as a
    student's phone; None: the server's own machine)."""
    if source is True:
        source = new_device()
    assert source is not False
    before = set(app.server.get_clients())
    c = WireClient(f"ws://127.0.0.1:{app.port}", source=source)
    assert wait_for(lambda: set(app.server.get_clients()) - before)
    (c.client_id,) = set(app.server.get_clients()) - before  # type: ignore[attr-defined]
    assert wait_for(lambda: c.uuid_of("Present") is not None or c.uuid_of("Scenario"))
    return c


def keypad_keys(c: WireClient) -> dict[str, str]:
    """The uuid of the keypad row holding each key."""
    rows = {}
    for m in c.messages():
        if m["type"] == "GuiButtonGroupMessage":
            for key in m["props"]["options"]:
                rows[key] = m["uuid"]
    return rows


def shown_dots(c: WireClient) -> int | None:
    """How many dots the keypad's display shows now (None: no display)."""
    found = None
    for m in c.messages():
        content = m.get("props", {}).get("_markdown") or m.get("updates", {}).get("_markdown")
        if isinstance(content, str) and content.startswith("Passcode: "):
            found = content.count(DOT)
    return found


def log_in(app: App, c: WireClient, passcode: str = PASSCODE) -> None:
    """Type ``passcode`` on the keypad, one press at a time as a person does, then Present."""
    keys = keypad_keys(c)
    c.set_gui(keys["Clear"], "Clear")
    for n, digit in enumerate(passcode, start=1):
        c.set_gui(keys[digit], digit)
        assert wait_for(lambda n=n: shown_dots(c) == n), (n, shown_dots(c))
    c.set_gui(c.uuid_of("Present"), True)


def present(app: App) -> WireClient:
    c = connect(app)
    log_in(app, c)
    assert wait_for(lambda: c.client_id in app.classroom.panels)  # type: ignore[attr-defined]
    assert wait_for(lambda: c.uuid_of("k_p^g gyro pos") is not None and c.gizmo_owner())
    return c


def notices(c: WireClient) -> list[str]:
    """Every notification's text as shown, and as each was changed after (a "Preparing" one)."""
    kinds = {"NotificationShowMessage", "NotificationUpdateMessage"}
    return [m["props"]["body"] for m in c.messages() if m["type"] in kinds]


QR_BLOCKS = set("▀▄█")
"""What a QR code drawn in the terminal is made of."""


@pytest.mark.parametrize(
    ("host", "loopback"),
    [
        ("127.0.0.1", True),
        ("127.0.1.1", True),
        ("::1", True),
        ("[::1]", True),
        ("localhost", True),
        ("LocalHost", True),
        ("0.0.0.0", False),
        ("::", False),
        ("192.0.2.7", False),
    ],
)
def test_loopback_hosts_are_told_apart(host, loopback):
    assert is_loopback(host) is loopback
    if loopback:
        assert class_urls(host, 8080) == []  # no student can open it


def test_a_loopback_classroom_warns_and_offers_no_students_url(capsys, live_app):
    app = live_app.classroom(print_status=True, urls=())
    try:
        out, err = capsys.readouterr()
        assert app.urls == ()
        assert "no other device" in err and "--host 0.0.0.0" in err
        assert "students open" not in out and not QR_BLOCKS & set(out)
        assert f"this machine only: open http://localhost:{app.port}" in out
        assert PASSCODE in out
        viewer = connect(app)
        try:
            assert wait_for(lambda: any("this machine only" in str(m) for m in viewer.messages()))
            assert not any(m["type"] == "GuiImageMessage" for m in viewer.messages())
        finally:
            viewer.close()
    finally:
        app.stop()


def test_a_network_classroom_prints_the_students_url_and_its_qr_code(capsys, live_app):
    app = live_app.classroom(print_status=True)
    try:
        out, err = capsys.readouterr()
        assert "students open http://192.0.2.7:8080" in out and QR_BLOCKS & set(out)
        assert "no other device" not in err
    finally:
        app.stop()


def test_a_viewer_sees_the_class_but_no_control_and_no_gizmo(app):
    viewer = connect(app)
    try:
        # the whole viewer page is sent: its plots and its keypad
        assert wait_for(lambda: "GuiUplotMessage" in {m["type"] for m in viewer.messages()})
        assert wait_for(lambda: set(keypad_keys(viewer)) >= set("0123456789"))
        for label in ("k_p^g gyro pos", "K_p stiffness", "Scenario", "Reset", "Lock class"):
            assert viewer.uuid_of(label) is None, label
        assert viewer.gizmo_owner() is None  # a passive marker only
        assert not app.roles.is_presenter(viewer.client_id)
    finally:
        viewer.close()


def test_the_passcode_grants_presenter_a_wrong_one_does_not(app):
    c = connect(app)
    try:
        log_in(app, c, "13579")
        assert wait_for(lambda: notices(c))
        assert "Wrong passcode" in notices(c)[0]
        assert c.client_id not in app.classroom.panels
        log_in(app, c)
        assert wait_for(lambda: c.client_id in app.classroom.panels)
        assert wait_for(lambda: c.uuid_of("k_p^g gyro pos") is not None)
        assert app.roles.is_presenter(c.client_id)
    finally:
        c.close()
    assert wait_for(lambda: c.client_id not in app.classroom.panels)
    assert not app.roles.is_presenter(c.client_id)


def test_a_viewer_replaying_a_presenters_messages_changes_nothing(app):
    presenter = present(app)
    viewer = connect(app)
    try:
        sc, goal = app.session.scenario, app.session.latest().goal.copy()
        resets, paused = app.session.requested_resets, app.session.intent.paused
        owner = presenter.gizmo_owner()
        processed = app.gate.processed(viewer.client_id)
        for label, value in (
            ("k_p^g gyro pos", 5.0),
            ("K_p stiffness", 50.0),
            ("Scenario", dict((n, t) for t, n in catalog.menu())["line-2dof"]),
            ("Robot", "planar2"),
            ("Reset", True),
            ("Pause", True),
            ("Lock class", True),
            ("Slow motion ×", 0.1),
        ):
            viewer.set_gui(presenter.uuid_of(label), value)
        viewer.move_gizmo("/goal", (-0.3, -0.5, 0.1), owner=owner)
        viewer.move_gizmo("/goal", (-0.3, -0.5, 0.1), owner="")
        assert wait_for(lambda: app.gate.processed(viewer.client_id) >= processed + 10)
        session_caught_up(app.session)
        assert app.session.scenario == sc
        assert np.allclose(app.session.latest().goal, goal)
        assert app.session.requested_resets == resets and app.session.intent.paused == paused
        assert app.session.intent.slowmo == 1.0 and not app.classroom.shared.locked
        refusals = [n for n in notices(presenter) + notices(viewer) if "drive the class" not in n]
        assert refusals == []  # dropped unseen
    finally:
        viewer.close()
        presenter.close()


def test_two_presenters_panels_agree_after_either_changes_a_gain(app):
    a, b = present(app), present(app)
    try:
        a.set_gui(a.uuid_of("k_p^g gyro pos"), 123.0)
        assert wait_for(lambda: app.session.scenario.k_pg == 123.0)
        panel_b = app.panel_of(b.client_id)  # type: ignore[attr-defined]
        assert wait_for(lambda: panel_b.sliders["k_pg"].value == 123.0)
        # b's browser was sent the new value too
        assert wait_for(
            lambda: any(
                m["type"] == "GuiUpdateMessage"
                and m["uuid"] == b.uuid_of("k_p^g gyro pos")
                and m["updates"].get("value") == 123.0
                for m in b.messages()
            )
        )
        b.set_gui(b.uuid_of("Trails"), False)
        panel_a = app.panel_of(a.client_id)  # type: ignore[attr-defined]
        assert wait_for(lambda: panel_a.toggles["trails"].value is False), (
            app.classroom.shared.display,
            app.gate.stats,
            list(app.draw_errors)[-1:],
            list(app.classroom.panels),
        )
        assert app.classroom.shared.display.trails is False
        b.move_gizmo("/goal", (-0.45, -0.4, 0.3))
        assert wait_for(lambda: np.allclose(app.session.latest().goal, [-0.45, -0.4, 0.3])), (
            app.session.latest().goal,
            b.gizmo_owner(),
            app.gate.stats,
            list(app.draw_errors)[-1:],
        )
        gizmo_a = app.scene.gizmo_of(a.client_id)  # type: ignore[attr-defined]
        assert gizmo_a is not None
        assert wait_for(lambda: np.allclose(gizmo_a.position, [-0.45, -0.4, 0.3], atol=1e-4))
        a.set_gui(a.uuid_of("Lock class"), True)
        assert wait_for(lambda: app.classroom.shared.locked)
        assert wait_for(lambda: app.panel_of(b.client_id).lock.value is True)  # type: ignore
        a.set_gui(a.uuid_of("Lock class"), False)
        b.set_gui(b.uuid_of("Trails"), True)
    finally:
        a.close()
        b.close()


UUID = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")


def strings_in(c: WireClient) -> list[str]:
    """Every string in every message a client was sent, but the uuids (no one reads those)."""
    out: list[str] = []

    def walk(value) -> None:
        if isinstance(value, str):
            if not UUID.fullmatch(value):  # a container's or a tab's id, under another key
                out.append(value)
        elif isinstance(value, dict):
            for k, v in value.items():
                if not str(k).endswith("uuid"):
                    walk(v)
        elif isinstance(value, (list, tuple)):
            for v in value:
                walk(v)

    for m in c.messages():
        walk(m)
    return out


def test_the_keypad_shows_a_dot_per_digit_and_never_the_digits(app):
    typist, onlooker = connect(app), connect(app, source="127.0.0.3")
    try:
        keys = keypad_keys(typist)
        assert set(keys) == set("0123456789") | {"Clear", "⌫"}
        for n, digit in enumerate(PASSCODE[:5], start=1):
            typist.set_gui(keys[digit], digit)
            assert wait_for(lambda n=n: shown_dots(typist) == n)
        typist.set_gui(keys["⌫"], "⌫")  # a slip, taken back
        assert wait_for(lambda: shown_dots(typist) == 4)
        for n, digit in enumerate(PASSCODE[4:], start=5):
            typist.set_gui(keys[digit], digit)
            assert wait_for(lambda n=n: shown_dots(typist) == n)
        assert shown_dots(onlooker) == 0  # each device types on its own keypad
        typist.set_gui(typist.uuid_of("Present"), True)
        assert wait_for(lambda: typist.client_id in app.classroom.panels)
        for c in (typist, onlooker):  # no screen was sent the digits, whole or in part
            assert not [t for t in strings_in(c) if PASSCODE[:3] in t or PASSCODE[-3:] in t]
    finally:
        typist.close()
        onlooker.close()


def test_this_machines_browser_presents_without_a_passcode(app):
    here = connect(app, source=None)
    try:
        assert LOCAL_TEXT in strings_in(here) and not keypad_keys(here)
        here.set_gui(here.uuid_of("Present"), True)
        assert wait_for(lambda: here.client_id in app.classroom.panels)
        assert wait_for(lambda: here.uuid_of("k_p^g gyro pos") is not None)
    finally:
        here.close()


def test_behind_a_proxy_this_machine_types_the_passcode_too(live_app):
    app = live_app.classroom(local_presenter=False)
    try:
        here = connect(app, source=None)
        assert LOCAL_TEXT not in strings_in(here) and keypad_keys(here)
        here.set_gui(here.uuid_of("Present"), True)  # nothing typed: refused
        assert wait_for(lambda: bool(notices(here)))
        assert "Wrong passcode" in notices(here)[0] and not app.roles.is_presenter(here.client_id)
        log_in(app, here)
        assert wait_for(lambda: here.client_id in app.classroom.panels)
        here.close()
    finally:
        app.stop()


def test_guessing_is_throttled_per_device_and_never_locks_out_another(app):
    wrong_before = app.roles.wrong_guesses
    guesser_device = new_device()
    outcomes: list[str] = []
    for _ in range(roles_module.GUESSES_BURST + 4):
        guesser = connect(app, guesser_device)  # a new connection each time: a new client id
        log_in(app, guesser, "1111")
        assert wait_for(lambda c=guesser: bool(notices(c)))
        outcomes.append(notices(guesser)[0])
        guesser.close()
    assert app.roles.wrong_guesses - wrong_before <= roles_module.GUESSES_BURST + 2
    assert any("Too many attempts" in o for o in outcomes)
    assert app.roles.retry_in_s(guesser_device) > 0.0  # that device waits...
    # ...and the lecturer, on another device, gets in at once: the budget is the guesser's
    lecturer = present(app)
    lecturer.close()


def test_roles_budget_and_passcodes():
    now = [0.0]
    roles = Roles(classroom=True, passcode="4321", clock=lambda: now[0])
    results = [roles.try_passcode(i, "0000", "laptop") for i in range(8)]  # 8 tabs, one device
    assert results[: roles_module.GUESSES_BURST] == ["wrong"] * roles_module.GUESSES_BURST
    assert set(results[roles_module.GUESSES_BURST :]) == {"throttled"}
    assert roles.try_passcode(99, "4321", "laptop") == "throttled"  # even the right one waits
    assert roles.retry_in_s("laptop") == pytest.approx(roles_module.GUESS_EVERY_S)
    assert roles.try_passcode(98, "4321", "phone") == "presenter"  # another device: at once
    assert roles.retry_in_s("phone") == 0.0
    now[0] += roles_module.GUESS_EVERY_S
    assert roles.try_passcode(99, "4321", "laptop") == "presenter" and roles.is_presenter(99)
    random_code = Roles(classroom=True).passcode  # random by default, typed on the keypad
    assert len(random_code) == roles_module.PASSCODE_DIGITS and random_code.isdigit()
    with pytest.raises(ValueError, match="4 to 12 digits"):
        Roles(classroom=True, passcode="12")
    with pytest.raises(ValueError, match="keypad"):
        Roles(classroom=True, passcode="correct-horse")
    assert Roles(classroom=False).joined(3)  # on loopback everyone presents


def test_the_join_panel_shows_the_url_and_a_qr_code(app):
    viewer = connect(app)
    try:
        assert wait_for(lambda: viewer.received > 10)
        texts = [str(m.get("props", "")) for m in viewer.messages()]
        assert any("http://192.0.2.7:8080" in t for t in texts)
        assert any(m["type"] == "GuiImageMessage" for m in viewer.messages())
    finally:
        viewer.close()
    image = qr_image("http://192.0.2.7:8080")
    assert (
        image.ndim == 3 and image.shape[0] == image.shape[1] and set(np.unique(image)) == {0, 255}
    )
    text = announce(["http://192.0.2.7:8080"], "s3cret")
    assert "http://192.0.2.7:8080" in text and "s3cret" in text and "localhost" not in text
    assert class_urls("192.0.2.9", 8080) == ["http://192.0.2.9:8080"]
    assert all("127.0.0.1" not in u and "localhost" not in u for u in class_urls("0.0.0.0", 80))


def test_one_device_holds_at_most_four_connections_and_this_machine_any(app):
    from gyrodemo.app.wire.admission import PER_DEVICE

    device = new_device()
    refused_before = app.admission.refused
    tabs = [connect(app, device) for _ in range(PER_DEVICE)]
    try:
        extra = WireClient(f"ws://127.0.0.1:{app.port}", source=device)
        assert wait_for(lambda: extra.close_reason is not None)
        assert "this device has 4 connections to the class already" in extra.close_reason
        assert app.admission.refused == refused_before + 1
        assert all(t.close_reason is None for t in tabs)  # the four go on
        other = connect(app)  # another device is let in
        local = [connect(app, None) for _ in range(PER_DEVICE + 1)]  # this machine: any number
        for c in (other, *local):
            c.close()
        tabs.pop().close()  # a tab closed: room for one more from that device
        assert wait_for(
            lambda: (
                sum(
                    viser_compat.remote_host(app.server, cid) == device
                    for cid in app.server.get_clients()
                )
                == PER_DEVICE - 1
            )
        )
        tabs.append(connect(app, device))
    finally:
        for t in tabs:
            t.close()


def test_a_devices_socket_flood_is_refused_before_its_handshakes(app):
    # refused after the handshake, each socket cost a viser client and its producers:
    # 500 at once starved every honest viewer; refused before it, an HTTP response each
    import concurrent.futures

    from tools.wire import _Refused

    device = new_device()
    honest = connect(app)
    received = honest.received
    with concurrent.futures.ThreadPoolExecutor(16) as pool:
        flood = list(
            pool.map(lambda _: WireClient(f"ws://127.0.0.1:{app.port}", source=device), range(60))
        )
    try:
        refused = [c for c in flood if c.close_reason is not None]
        assert len(refused) >= 56  # four may stay: its cap
        assert sum(isinstance(c.ws, _Refused) for c in flood) >= 50  # before the handshake
        assert wait_for(lambda: honest.received > received + 10)  # the class goes on
        assert honest.close_reason is None
    finally:
        for c in (*flood, honest):
            c.close()


def test_a_device_that_reconnects_in_a_loop_is_refused_and_no_other(app):
    # each join sends the whole scene again: a reconnect loop is the device's bytes out
    from gyrodemo.app.wire.admission import JOINS_BURST

    device = new_device()
    refused_before = app.admission.refused
    for _ in range(JOINS_BURST):
        connect(app, device).close()
    extra = WireClient(f"ws://127.0.0.1:{app.port}", source=device)
    assert wait_for(lambda: extra.close_reason is not None)
    assert extra.close_reason.startswith("this device reconnected too often: try again in")
    assert app.admission.refused == refused_before + 1
    other = connect(app)  # another device is let in
    local = [connect(app, None) for _ in range(JOINS_BURST + 1)]  # this machine: always
    for c in (other, *local):
        assert c.close_reason is None
        c.close()


def test_a_full_class_refuses_the_next_device_but_never_this_machine(live_app):
    app = live_app.classroom(max_clients=2)
    try:
        students = [connect(app), connect(app)]
        extra = WireClient(f"ws://127.0.0.1:{app.port}", source=new_device())
        assert wait_for(lambda: extra.close_reason is not None)
        assert extra.close_reason == "the class is full (2 connections)"
        lecturer = connect(app, None)  # the server's own machine is never refused
        assert lecturer.close_reason is None
        for c in (*students, lecturer):
            c.close()
    finally:
        app.stop()
