"""Each client's own view: layout by its canvas, presentation mode for it alone."""

from __future__ import annotations

import time

import pytest
from tools.waits import wait_for
from tools.wire import CAMERA, WireClient

from gyrodemo.app.gui.layouts import COMPACT, TOO_NARROW, WIDE, next_layout
from gyrodemo.app.live.commands import Switch


def test_auto_layout_switches_with_hysteresis():
    assert next_layout(WIDE, 0.84) == WIDE  # 1600x900 side by side
    assert next_layout(WIDE, 0.60) == COMPACT  # 1280x720
    assert next_layout(WIDE, 0.23) == COMPACT  # 1024x768
    assert next_layout(COMPACT, 1.24) == COMPACT  # 1280x720 in one column stays
    assert next_layout(COMPACT, 0.5) == COMPACT
    assert next_layout(COMPACT, 2.2) == WIDE  # a window made much wider goes back
    assert next_layout(WIDE, TOO_NARROW) == WIDE


@pytest.fixture(scope="module")
def app(live_app_module):
    return live_app_module()


def _styles(client: WireClient) -> list[str]:
    """The presentation-mode style sheets the client got (not the readout's pin, which
    every client has, nor a presenter's column split)."""
    return [
        str(m["props"]["content"])
        for m in client.messages()
        if m["type"] == "GuiHtmlMessage" and ".u-title" in str(m["props"].get("content", ""))
    ]


def test_presentation_mode_restyles_only_its_own_client(app):
    a = WireClient(f"ws://127.0.0.1:{app.port}")
    b = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: len(app.views.views) == 2 and len(app.classroom.panels) == 2)
        id_a, id_b = sorted(app.views.views)
        app.views.set_presentation(id_a, True)
        assert wait_for(lambda: _styles(a))
        assert "gd-readout" in _styles(a)[0]
        # b's own messages go on (the scene at 30 Hz): had it been sent a style, it came first
        received = b.received
        assert wait_for(lambda: b.received >= received + 10)
        assert _styles(b) == []  # the other client's text stays as it was
        assert app.views.presenting() == [id_a]
        # a presenter's panel shrinks to the essentials in presentation mode
        folders = {f.label: f.visible for f in app.classroom.panels[id_a].folders}
        assert folders["Simulation"] and folders["Gains"] and not folders["Display"]
        assert all(f.visible for f in app.classroom.panels[id_b].folders)
        order = {f.label: f.order for f in app.classroom.panels[id_a].folders}
        assert order["Gains"] < order["Simulation"]  # Gains first: Simulation has keys
        # off again within PRESENTATION_EVERY_S of on: applied when that time comes
        app.views.set_presentation(id_a, False)
        view = app.views.views[id_a]
        assert wait_for(lambda: not view.presentation_pending and not view.presentation)
        assert all(f.visible for f in app.classroom.panels[id_a].folders)
        order = {f.label: f.order for f in app.classroom.panels[id_a].folders}
        assert order["Scenario & robot"] < order["Simulation"] < order["Gains"]
        assert app.views.presenting() == []
    finally:
        a.close()
        b.close()


def _large_lessons(client: WireClient) -> dict[str, dict]:
    """uuid -> props of each large lesson (presentation mode's) the client was sent, with
    its later updates."""
    out: dict[str, dict] = {}
    for m in client.messages():
        content = str(m.get("props", {}).get("content", ""))
        large = "gd-lesson" in content and "font-size:22px" in content
        if m["type"] == "GuiHtmlMessage" and large and m["uuid"] not in out:
            out[m["uuid"]] = dict(m["props"])
        elif m["type"] == "GuiUpdateMessage" and m["uuid"] in out:
            out[m["uuid"]].update(m["updates"])
        elif m["type"] == "GuiRemoveMessage" and m["uuid"] in out:
            out[m["uuid"]]["removed"] = True
    return out


def test_presentation_mode_sends_its_large_lesson_once_and_a_new_one_after_a_switch(live_app):
    # the large lesson is ~70 kB: toggling hides and shows the client's copy; a scenario
    # switch while it is hidden drops it, so the next time shows the new scenario's lesson
    from gyrodemo.app.wire.viser_compat import handle_uuid

    app = live_app()
    a = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        # the first scene build is a rebuild too: toggling starts after it
        assert wait_for(lambda: len(app.views.views) == 1 and app.frames_drawn > 0)
        (cid,) = app.views.views
        view = app.views.views[cid]

        def apply(on: bool) -> None:
            app.views.set_presentation(cid, on)
            assert wait_for(lambda: view.presentation == on and not view.presentation_pending)

        for on in (True, False, True, False):
            apply(on)
        assert view.lesson is not None
        mine = handle_uuid(view.lesson)
        assert wait_for(lambda: _large_lessons(a).get(mine, {}).get("visible") is False)
        copies = _large_lessons(a)
        assert list(copies) == [mine]  # sent once for two presentations, hidden since
        first = copies[mine]["content"]
        app.session.intent.put(Switch("scenario", "line-2dof"))
        assert wait_for(lambda: view.lesson is None)  # the hidden old one dropped
        assert wait_for(lambda: _large_lessons(a)[mine].get("removed"))
        apply(True)
        assert view.lesson is not None
        new = handle_uuid(view.lesson)
        assert wait_for(lambda: new in _large_lessons(a))
        assert new != mine and _large_lessons(a)[new]["content"] != first
    finally:
        a.close()
        app.stop()


def test_a_narrow_canvas_gets_one_column_and_a_chosen_layout_sticks(app):
    before = set(app.views.views)  # (an earlier test's client may not be gone yet)
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: set(app.views.views) - before)
        (cid,) = set(app.views.views) - before
        view = app.views.views[cid]
        c.send("ViewerCameraMessage", **{**CAMERA, "image_width": 420, "image_height": 720})
        assert wait_for(lambda: view.layout == COMPACT)
        app.views.choose_layout(cid, WIDE)  # the View folder's choice beats "auto"
        c.send("ViewerCameraMessage", **{**CAMERA, "image_width": 400, "image_height": 720})
        assert wait_for(lambda: abs(view.aspect - 400 / 720) < 1e-9)  # the report was taken
        assert view.layout == WIDE
        app.views.choose_layout(cid, "auto")
        assert view.layout == COMPACT
    finally:
        c.close()


def test_tabs_toggling_presentation_mode_fast_cost_a_few_restyles_and_end_as_last_asked(app, capfd):
    from gyrodemo.app.gui.views import PRESENTATION_EVERY_S

    before = set(app.views.views)
    tabs = [WireClient(f"ws://127.0.0.1:{app.port}") for _ in range(6)]
    try:
        assert wait_for(lambda: len(set(app.views.views) - before) == len(tabs))
        boxes = []
        for t in tabs:
            assert wait_for(lambda t=t: t.uuid_of("Presentation mode") is not None)
            boxes.append(t.uuid_of("Presentation mode"))
        restyles, admitted = app.views.restyles, app.gate.stats.admitted
        started = time.monotonic()
        presses = 40
        for i in range(presses):  # every tab at once, as fast as the socket takes them
            for t, box in zip(tabs, boxes, strict=True):
                t.set_gui(box, i % 2 == 0)
        last = (presses - 1) % 2 == 0
        # every press handled (admitted by the gate, held or not), then the last wish applied
        assert wait_for(lambda: app.gate.stats.admitted - admitted >= len(tabs) * 2)
        ids = sorted(set(app.views.views) - before)
        assert wait_for(lambda: all(app.views.views[i].presentation == last for i in ids), 60)
        assert wait_for(lambda: not any(app.views.views[i].presentation_pending for i in ids))
        spent = time.monotonic() - started
        per_tab = spent / PRESENTATION_EVERY_S + 2
        assert app.views.restyles - restyles <= len(tabs) * per_tab
        assert not app.views.errors
        assert "already active as a context" not in capfd.readouterr().err
    finally:
        for t in tabs:
            t.close()


def test_a_box_and_a_key_that_cancel_out_leave_the_box_showing_the_mode(app, monkeypatch):
    # the box is unticked and P pressed within one interval: no restyle is due, but the
    # box must not keep showing "off" while the mode stays on
    from gyrodemo.app.gui import views

    monkeypatch.setattr(views, "PRESENTATION_EVERY_S", 2.0)  # both surely within one
    before = set(app.views.views)
    tab = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: len(set(app.views.views) - before) == 1)
        (cid,) = set(app.views.views) - before
        view = app.views.views[cid]
        assert wait_for(lambda: tab.uuid_of("Presentation mode") is not None)
        app.views.set_presentation(cid, True)  # on, at once
        assert wait_for(lambda: view.presentation and view.presentation_box.value is True)
        tab.set_gui(tab.uuid_of("Presentation mode"), False)  # unticked: held, the interval
        assert wait_for(lambda: view.wanted is False)
        app.views.set_presentation(cid, not view.wanted)  # what the P key does
        assert wait_for(lambda: not view.presentation_pending)
        assert view.presentation is True
        assert view.presentation_box.value is True
        assert not app.views.errors
    finally:
        tab.close()


def test_a_presentation_press_acts_on_the_value_its_tab_sent_not_the_box_s_value_now(app):
    # viser runs a tab's callbacks on a thread pool, and the server may have written the box
    # since (an earlier wish being applied): the press must act on what the tab last sent
    import viser
    from viser import _messages

    before = set(app.views.views)
    tab = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: len(set(app.views.views) - before) == 1)
        (cid,) = set(app.views.views) - before
        view = app.views.views[cid]
        assert wait_for(lambda: tab.uuid_of("Presentation mode") is not None)
        box = view.presentation_box
        sent = _messages.GuiUpdateMessage(tab.uuid_of("Presentation mode"), {"value": False})
        assert app.gate.admit(cid, sent) is not None  # the tab's last word: off
        box.value = True  # a stale application wrote the box meanwhile
        (callback,) = box._impl.update_cb
        callback(viser.GuiEvent(view.client, cid, box))  # that press's callback runs now
        assert view.wanted is False
        assert wait_for(lambda: view.presentation is False and not view.presentation_pending)
    finally:
        tab.close()
