"""Students' own experiments over the websocket: private, forked from the class, ended."""

from __future__ import annotations

import time

import numpy as np
import pytest
from test_classroom import connect, notices, present
from tools.waits import dealt_with, wait_for

from gyrodemo.app.sandbox.owned import FORK_EVERY_S


@pytest.fixture(scope="module")
def app(live_app_module):
    app = live_app_module.classroom()
    assert wait_for(lambda: app.scene.version >= 0, 60)  # forks wait for the class scene
    return app


def frames_named(c, prefix: str, since: int = 0) -> set[str]:
    """Names of the scene frames ``c`` was sent (from its ``since``-th message on)."""
    return {
        m["name"]
        for m in c.messages()[since:]
        if m["type"] == "FrameMessage" and str(m.get("name", "")).startswith(prefix)
    }


class PaceClock:
    """The sandboxes' clock, which each test fork moves on past the fork pace (a device may
    fork once every ``FORK_EVERY_S``; that pace has its own test)."""

    def __init__(self) -> None:
        self.shift = 0.0

    def __call__(self) -> float:
        return time.monotonic() + self.shift


def fork(app, c) -> int:
    sandboxes = app.classroom.sandboxes
    if not isinstance(sandboxes.clock, PaceClock):
        sandboxes.clock = PaceClock()
    sandboxes.clock.shift += FORK_EVERY_S
    assert wait_for(lambda: c.uuid_of("Try it yourself") is not None)
    c.set_gui(c.uuid_of("Try it yourself"), True)
    assert wait_for(lambda: app.classroom.sandboxes.sandbox_of(c.client_id) is not None, 30)
    sid = app.classroom.sandboxes.sandbox_of(c.client_id)
    assert wait_for(lambda: app.classroom.sandboxes.pool.latest(sid) is not None, 60)
    assert wait_for(lambda: c.uuid_of("Back to class") is not None)  # its panel arrived
    return sid


def test_a_sandbox_shadows_the_class_arm_for_its_owner_and_takes_only_its_sliders(app):
    sandboxes = app.classroom.sandboxes
    mine, other = connect(app), connect(app)
    try:
        class_k_pg = app.session.scenario.k_pg
        assert wait_for(lambda: mine.uuid_of("Try it yourself") is not None)
        seen = len(mine.messages()), len(other.messages())
        sid = fork(app, mine)
        # its owner got frames named like the class arm's links; the other viewer did not
        links = set(app.scene.link_frame_names())
        ghost_links = set(app.scene.link_frame_names("ghost"))
        assert wait_for(lambda: links <= frames_named(mine, "/arm/", seen[0]))
        assert wait_for(lambda: ghost_links <= frames_named(mine, "/ghost/", seen[0]))
        assert not frames_named(other, "/arm/", seen[1]) & links
        assert sandboxes.pool.latest(sid).ghost_q is not None  # the sandbox has its ghost
        # a sandbox slider changes that sandbox only: not the class, not another sandbox
        other_sid = fork(app, other)
        slider = mine.uuid_of("My k_p^g gyro pos")
        assert slider is not None and other.uuid_of("My k_p^g gyro pos") != slider
        with dealt_with(app, mine):
            mine.set_gui(slider, 0.0)
        owned = sandboxes._owned
        assert wait_for(lambda: owned[mine.client_id].scenario.k_pg == 0.0)
        assert owned[other.client_id].scenario.k_pg == class_k_pg
        assert app.session.scenario.k_pg == class_k_pg
        # the other viewer replays my slider's uuid: not its control, nothing changes
        with dealt_with(app, other):
            other.set_gui(slider, 77.0)
        assert owned[mine.client_id].scenario.k_pg == 0.0
        # the sandbox runs on in its worker
        t = sandboxes.pool.latest(sid).t
        assert wait_for(lambda: sandboxes.pool.latest(sid).t > t + 0.3)
        # back to class: the sandbox ends; the other one runs on
        mine.set_gui(mine.uuid_of("Back to class"), True)
        assert wait_for(lambda: sandboxes.sandbox_of(mine.client_id) is None)
        assert sandboxes.pool.sandboxes() == [other_sid]
    finally:
        mine.close()
        other.close()
    assert wait_for(lambda: not sandboxes.pool.sandboxes())  # gone with their viewers


def test_lock_pauses_sandboxes_and_bring_back_ends_them(app):
    sandboxes = app.classroom.sandboxes
    presenter, a, b = present(app), connect(app), connect(app)
    try:
        sid_a, sid_b = fork(app, a), fork(app, b)
        presenter.set_gui(presenter.uuid_of("Lock class"), True)
        assert wait_for(lambda: sandboxes.pool.latest(sid_a).paused)
        t, seen = sandboxes.pool.latest(sid_a).t, sandboxes.pool.frames_seen(sid_a)
        assert wait_for(lambda: sandboxes.pool.frames_seen(sid_a) >= seen + 5)  # it runs on
        assert sandboxes.pool.latest(sid_a).t == t  # paused where it was
        presenter.set_gui(presenter.uuid_of("Lock class"), False)
        assert wait_for(lambda: sandboxes.pool.latest(sid_a).t > t + 0.2)  # resumes there
        presenter.set_gui(presenter.uuid_of("Bring everyone back"), True)
        assert wait_for(lambda: sandboxes.sandbox_of(a.client_id) is None)
        assert sandboxes.sandbox_of(b.client_id) is None
        assert sid_b not in sandboxes.pool.sandboxes()
        assert wait_for(lambda: a.uuid_of("Try it yourself") is not None)  # may fork again
    finally:
        for c in (presenter, a, b):
            c.close()


def test_send_my_setup_reforks_every_sandbox_from_the_class(app):
    sandboxes = app.classroom.sandboxes
    presenter, a = present(app), connect(app)
    try:
        sid = fork(app, a)
        a.set_gui(a.uuid_of("My k_p^g gyro pos"), 0.0)
        owned = sandboxes._owned[a.client_id]
        assert wait_for(lambda: owned.scenario.k_pg == 0.0)
        presenter.set_gui(presenter.uuid_of("Send my setup to everyone"), True)
        assert wait_for(lambda: sandboxes.sandbox_of(a.client_id) not in (None, sid))
        assert owned.scenario.k_pg == app.session.scenario.k_pg != 0.0
        new = sandboxes.sandbox_of(a.client_id)
        assert wait_for(lambda: sandboxes.pool.latest(new) is not None, 30)
        assert wait_for(lambda: any("presenter's setup" in n for n in notices(a)))
    finally:
        presenter.close()
        a.close()


def test_a_sandbox_has_its_own_goal_gizmo_that_moves_only_its_goal(app):
    sandboxes = app.classroom.sandboxes
    mine, other = connect(app), connect(app)
    try:
        assert other.gizmo_owner() is None  # a viewer has no gizmo until it forks
        sid = fork(app, mine)
        assert wait_for(lambda: mine.gizmo_owner() is not None)
        class_goal = app.session.latest().goal.copy()
        target = (float(class_goal[0]) + 0.1, float(class_goal[1]) - 0.1, float(class_goal[2]))
        other.move_gizmo("/goal", target)  # not its gizmo: nothing moves
        mine.move_gizmo("/goal", target)
        owned = sandboxes._owned[mine.client_id]
        assert wait_for(lambda: owned.goal is not None and abs(owned.goal[0][0] - target[0]) < 1e-9)
        # the sandbox's hand heads for its own goal; the class goal stays
        assert wait_for(
            lambda: np.linalg.norm(sandboxes.pool.latest(sid).ee - np.array(target)) < 0.02, 20
        )
        assert np.allclose(app.session.latest().goal, class_goal)
    finally:
        mine.close()
        other.close()


def test_a_killed_worker_tells_its_students_and_leaves_the_rest_running(app):
    import os
    import signal

    sandboxes = app.classroom.sandboxes
    a, b = connect(app), connect(app)
    try:
        sid_a, sid_b = fork(app, a), fork(app, b)
        pool = sandboxes.pool
        if pool.worker_of(sid_a) == pool.worker_of(sid_b):
            pytest.skip("both sandboxes landed on one worker (a one-core machine)")
        t_class = app.session.latest().t
        os.kill(pool.worker_of(sid_a), signal.SIGKILL)
        assert wait_for(lambda: any("worker died" in n for n in titles(a)), 15)
        assert sandboxes.sandbox_of(a.client_id) is None
        assert wait_for(lambda: a.uuid_of("Try it yourself") is not None)  # may fork again
        assert not any("worker died" in n for n in titles(b))
        t = pool.latest(sid_b).t
        assert wait_for(lambda: pool.latest(sid_b).t > t + 0.3)  # the other one runs on
        assert wait_for(lambda: app.session.latest().t > t_class + 0.3)  # and the class
        fork(app, a)  # on the replacement worker
    finally:
        a.close()
        b.close()


def titles(c) -> list[str]:
    return [m["props"]["title"] for m in c.messages() if m["type"] == "NotificationShowMessage"]


def charts_in(c, folder_label: str) -> dict[str, str]:
    """{chart title: uuid} of the charts ``c`` was sent inside the folder ``folder_label``."""
    folder = c.uuid_of(folder_label)
    return {
        m["props"]["title"]: m["uuid"]
        for m in c.messages()
        if m["type"] == "GuiUplotMessage" and folder and m.get("container_uuid") == folder
    }


def chart_data(c, uuid: str) -> list[np.ndarray]:
    """The latest data arrays ``c`` was sent for the chart ``uuid``."""
    data: list[np.ndarray] = []
    for m in c.messages_with_arrays():
        if m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid and "data" in m["updates"]:
            data = [np.asarray(a) for a in m["updates"]["data"]]
    return data


def test_a_sandbox_plots_its_own_run_for_its_owner_only(app):
    sandboxes = app.classroom.sandboxes
    presenter, mine, other = present(app), connect(app), connect(app)
    try:
        presenter.set_gui(presenter.uuid_of("Pause"), True)  # the class run stands still
        assert wait_for(lambda: app.session.latest().paused)
        class_t = app.session.latest().t
        sid = fork(app, mine)
        assert wait_for(lambda: "Path deviation" in charts_in(mine, "My run: live plots"), 30)
        assert not charts_in(other, "My run: live plots")  # only its owner has them
        uuid = charts_in(mine, "My run: live plots")["Path deviation"]
        # its charts follow the sandbox's time, past the paused class's
        assert wait_for(lambda: len(d := chart_data(mine, uuid)) and d[0][-1] > class_t + 1.0, 30)
        t, gyro, ghost = chart_data(mine, uuid)[:3]
        frame_t = sandboxes.pool.latest(sid).t
        assert frame_t - 1.0 < t[-1] <= frame_t + 1e-6
        assert np.all(np.diff(t) > 0) and np.isfinite(gyro).all() and np.isfinite(ghost).all()
        assert app.session.latest().t == class_t
    finally:
        for c in (presenter, mine, other):
            c.close()


def test_forking_in_a_loop_is_refused_to_that_viewer_alone(app, monkeypatch):
    from gyrodemo.app.sandbox import views

    sandboxes = app.classroom.sandboxes
    mine, other = connect(app), connect(app)
    try:
        first_button = mine.uuid_of("Try it yourself")
        fork(app, mine)
        mine.set_gui(mine.uuid_of("Back to class"), True)
        assert wait_for(lambda: sandboxes.sandbox_of(mine.client_id) is None)
        # back in class, the button is a new one (the first went with the fork)
        assert wait_for(lambda: mine.uuid_of("Try it yourself") not in (None, first_button))
        # "at once": however slow this machine was to fork, the last fork is recent
        monkeypatch.setattr(views, "FORK_EVERY_S", 600.0)
        mine.set_gui(mine.uuid_of("Try it yourself"), True)  # again
        assert wait_for(lambda: any("A new experiment every" in n for n in notices(mine)))
        assert sandboxes.sandbox_of(mine.client_id) is None
        assert not any("A new experiment every" in n for n in notices(other))
        other.set_gui(other.uuid_of("Try it yourself"), True)  # another viewer meanwhile
        assert wait_for(lambda: sandboxes.sandbox_of(other.client_id) is not None, 30)
        monkeypatch.setattr(views, "FORK_EVERY_S", 0.0)  # the interval over: I may again
        fork(app, mine)
    finally:
        mine.close()
        other.close()


def test_a_tab_closed_while_its_sandbox_is_drawn_stops_only_its_drawing(app, monkeypatch):
    """viser removes a closed tab's handles before its disconnect withdraws the sandbox:
    the drawing passes in between skip it, and still raise for a tab that is open."""
    sandboxes = app.classroom.sandboxes
    mine, other = connect(app), connect(app)
    withdrawn: list[int] = []
    try:
        fork(app, mine)
        fork(app, other)
        owned = sandboxes._owned[mine.client_id]
        assert wait_for(lambda: owned.charts is not None and owned.rows_drawn > 0, 30)
        errors = len(app.draw_errors)
        monkeypatch.setattr(sandboxes, "withdraw", withdrawn.append)  # the disconnect, later
        mine.close()
        assert wait_for(lambda: withdrawn == [mine.client_id], 10)
        assert mine.client_id not in app.server.get_clients()
        with sandboxes._lock:  # the render thread's passes wait meanwhile
            owned.rows_drawn = -1  # its charts are due again
            owned.shown_t = -1.0  # and its arm
        sandboxes.update_plots()
        sandboxes.draw()  # the closed tab's handles are removed: skipped without a word
        assert len(app.draw_errors) == errors
        # an error while the tab is open is not hidden
        theirs = sandboxes._owned[other.client_id]
        with pytest.raises(RuntimeError, match="removed"):
            with sandboxes.owner_may_leave(theirs):
                raise RuntimeError("Cannot assign to 'content' on a removed GuiHtmlHandle.")
    finally:
        monkeypatch.undo()
        for c in (mine, other):
            c.close()
        for client_id in withdrawn:
            sandboxes.withdraw(client_id)
