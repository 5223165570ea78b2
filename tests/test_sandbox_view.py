"""What a student with their own experiment sees and may do, as their browser receives it.

The scene is rebuilt from every message the student's websocket got (tools.scene_tree:
viser's display rule of server- and client-scoped nodes), so "what shows" here is what a
browser draws, not what the server meant to send.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_classroom import connect, notices, present
from test_sandbox_app import fork
from tools.scene_tree import Following, SceneTree
from tools.waits import wait_for

import gyrodemo as gd
from gyrodemo.app.live.probe import COL
from gyrodemo.app.sandbox.owned import SANDBOX_SLIDERS

NEUTRAL = {"/ground"}
"""Nodes no run owns: the floor."""
SLIDERS = [label for _, label, *_ in SANDBOX_SLIDERS]
LOCKED = "The presenter locked the class"
"""What every student is told, and what a locked student's panel says."""


@pytest.fixture(scope="module")
def app(live_app_module):
    app = live_app_module.classroom()
    assert wait_for(lambda: app.scene.version >= 0, 60)  # the class scene is up
    return app


def tree(c) -> SceneTree:
    return SceneTree(c.messages_with_arrays())


def not_mine(scene: SceneTree, me: str) -> list[str]:
    """Shown nodes that are not the sandbox's: neither its own (client-scoped), nor placed by
    one of its nodes (the arm's meshes on its link frames, the goal ball on its gizmo), nor
    the floor."""
    return sorted(
        name
        for name, v in scene.visible().items()
        if v.owner != me and name not in NEUTRAL and not scene.placed_by(name, me)
    )


def near(points: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Distance of each of ``points`` to the nearest of ``reference`` [m]."""
    return np.min(np.linalg.norm(points[:, None, :] - reference[None, :, :], axis=2), axis=1)


def test_a_forked_student_sees_their_own_run_and_nothing_of_the_class(app):
    sandboxes = app.classroom.sandboxes
    mine = connect(app)
    me = str(mine.client_id)
    try:
        sid = fork(app, mine)
        # the sandbox's trail reached its owner
        assert wait_for(lambda: len(tree(mine).points("/sandbox/trail/main", me)) > 20, 30)
        scene = tree(mine)
        assert not_mine(scene, me) == []
        shown = scene.visible()
        # its own arm and ghost (link frames placing the class's meshes), cup, path, goal
        for name in app.scene.link_frame_names("arm") + app.scene.link_frame_names("ghost"):
            assert scene.effective(name).owner == me, name
        assert any(n.startswith("/arm/") and scene.placed_by(n, me) for n in shown)
        assert any(n.startswith("/ghost/") and scene.placed_by(n, me) for n in shown)
        for name in ("/path", "/cup", "/goal", "/goal/badge"):
            assert name in shown and shown[name].owner == me, name
        assert scene.placed_by("/goal/ball", me) and "/goal/ball" in shown
        # the class's trails, path and cup are there but hidden for this student
        assert any(n.startswith("/trail/main/") for n in scene.variants)
        assert not any(n.startswith(("/trail/", "/arrows/")) for n in shown)
        # the trail the student sees is the sandbox's: every point one its worker sent
        drawn = sandboxes.pool.trails(sid)
        seen = scene.points("/sandbox/trail/main", me)
        assert near(seen, drawn.main[:, :3]).max() < 1e-4
        assert len(scene.points("/sandbox/trail/ghost", me)) > 0  # and its ghost's

        # the student moves their goal: their desired line re-anchors there, the class's stays
        class_path = app.session.latest().path.copy()
        class_goal = app.session.latest().goal.copy()
        target = class_goal + np.array([0.08, -0.08, 0.0])
        mine.move_gizmo("/goal", tuple(float(c) for c in target))

        def path_ends_at_target() -> bool:
            pts = tree(mine).points("/path", me)
            return len(pts) > 0 and np.linalg.norm(pts[-1] - target) < 0.01

        assert wait_for(path_ends_at_target, 15)
        assert np.allclose(app.session.latest().path, class_path)
        assert np.allclose(app.session.latest().goal, class_goal)
        assert wait_for(lambda: np.linalg.norm(sandboxes.pool.latest(sid).ee - target) < 0.01, 20)
        sandboxes.pool.pause(sid)  # a still hand, to compare the cup with
        assert wait_for(lambda: sandboxes.pool.latest(sid).paused)
        draws = sandboxes.draws
        assert wait_for(lambda: sandboxes.draws >= draws + 2)  # drawn paused, a whole pass
        scene = tree(mine)
        assert not_mine(scene, me) == []
        # the cup rides on the sandbox's hand, there at its goal (the draw's message may still
        # be on its way to this client on a loaded machine: wait for it, not for a time)
        frame = sandboxes.pool.latest(sid)

        def cup_off_hand() -> float:
            cup = np.asarray(tree(mine).effective("/cup").props["position"])
            return float(np.linalg.norm(cup - (frame.ee + frame.R[:, 2] * 0.06)))

        assert wait_for(lambda: cup_off_hand() < 1e-3, 10), cup_off_hand()
        sandboxes.pool.resume(sid)

        # back to class: everything of the class shows again, nothing of the sandbox remains
        mine.set_gui(mine.uuid_of("Back to class"), True)
        assert wait_for(lambda: sandboxes.sandbox_of(mine.client_id) is None)

        def all_class() -> bool:
            scene = tree(mine)
            shown = scene.visible()
            return not scene.owned_by(me) and all(
                n in shown and shown[n].owner == "" for n in ("/path", "/cup", "/goal/ball")
            )

        assert wait_for(all_class, 10), tree(mine).owned_by(me)
        assert wait_for(lambda: any(n.startswith("/trail/main/") for n in tree(mine).visible()))
    finally:
        mine.close()


def test_the_class_questions_curves_stay_out_of_a_sandbox(app):
    """*Which trail?* draws candidates of the class run; a forked student's view is their own
    run, so the curves are hidden there, while the question still reaches their panel."""
    presenter, mine = present(app), connect(app)
    me = str(mine.client_id)
    try:
        fork(app, mine)
        assert wait_for(lambda: presenter.uuid_of("Which trail?") is not None)
        presenter.set_gui(presenter.uuid_of("Which trail?"), True)
        quiz = app.classroom.shared.quiz
        assert wait_for(lambda: quiz.state().question is not None, 60)
        assert wait_for(lambda: "/quiz/trails/A" in tree(mine).variants, 30)
        assert wait_for(lambda: mine.uuid_of("1. Trail A") is not None, 10)
        scene = tree(mine)
        assert not [n for n in scene.visible() if n.startswith("/quiz/")]
        assert not_mine(scene, me) == []
        # and the student is told where the curves are
        assert wait_for(lambda: any("Back to class" in t for t in texts_in(mine, "Question")), 10)
        presenter.set_gui(presenter.uuid_of("End question"), True)
        assert wait_for(lambda: quiz.state().question is None)
    finally:
        presenter.close()
        mine.close()


def test_my_k_pg_shows_in_my_trail_within_a_second(app):
    """Setting *My k_p^g* starts the sandbox over; its owner's trail shows the new gain.

    The trail points the student receives lie on the run with the new gain (simulated here
    the same way) and off the run with the class's, and they come within the first second
    of the sandbox's new run.
    """
    sandboxes = app.classroom.sandboxes
    mine = connect(app)
    me = str(mine.client_id)
    try:
        sid = fork(app, mine)
        assert wait_for(lambda: len(tree(mine).points("/sandbox/trail/main", me)) > 5, 30)
        owned = sandboxes._owned[mine.client_id]
        sc = owned.scenario
        assert sc.k_pg > 0.0
        new = gd.simulate(dataclasses.replace(sc, k_pg=0.0, duration_s=1.5)).x
        old = gd.simulate(dataclasses.replace(sc, duration_s=1.5)).x
        following = Following(mine)

        def theirs(c) -> np.ndarray:
            return following.now().points("/sandbox/trail/main", me)

        theirs(mine)  # decoded so far: from now on each look decodes only what is new
        epoch = sandboxes.pool.latest(sid).epoch
        mine.set_gui(mine.uuid_of("My k_p^g gyro pos"), 0.0)
        assert wait_for(lambda: sandboxes.pool.latest(sid).epoch != epoch)

        def on_the_new_run() -> bool:
            pts = theirs(mine)
            return len(pts) >= 10 and near(pts, new).max() < 0.002

        assert wait_for(on_the_new_run, 20)
        assert sandboxes.pool.latest(sid).t <= 1.0  # within the new run's first second
        assert wait_for(lambda: sandboxes.pool.latest(sid).t >= 1.0, 20)
        draws = sandboxes.draws
        assert wait_for(lambda: sandboxes.draws >= draws + 4)  # the trails' next update (10 Hz)
        pts = theirs(mine)
        assert near(pts, new).max() < 0.002  # the new gain's run...
        assert near(pts, old).max() > 0.02  # ...visibly not the class gain's
        # its charts began again with it: their time runs from the new start, forward
        rows, _ = sandboxes.pool.plot_rows(sid)
        t = rows[:, COL["t"]]
        assert t[0] < 0.2 and np.all(np.diff(t) > 0), t
    finally:
        mine.close()


# ---------------------------------------------------------------------- the lock
def gui_props(c, uuid: str) -> dict:
    """The props a client holds for the GUI element ``uuid`` (creation, then updates)."""
    props: dict = {}
    for m in c.messages():
        if m.get("uuid") != uuid:
            continue
        if m["type"] == "GuiUpdateMessage":
            props.update(m["updates"])
        elif m["type"].startswith("Gui") and "props" in m:
            props = dict(m["props"])
    return props


def texts_in(c, folder_label: str) -> list[str]:
    """The markdown a client shows in the folder ``folder_label`` now."""
    folder = c.uuid_of(folder_label)
    shown: dict[str, str] = {}
    for m in c.messages():
        if m["type"] == "GuiMarkdownMessage" and m.get("container_uuid") == folder:
            shown[m["uuid"]] = m["props"]["_markdown"]
        elif m["type"] == "GuiUpdateMessage" and m["uuid"] in shown:
            shown[m["uuid"]] = m["updates"].get("_markdown", shown[m["uuid"]])
        elif m["type"] == "GuiRemoveMessage":
            shown.pop(m.get("uuid"), None)
    return list(shown.values())


def titles(c) -> list[str]:
    return [m["props"]["title"] for m in c.messages() if m["type"] == "NotificationShowMessage"]


def test_a_locked_student_is_told_their_controls_are_off_and_a_slider_is_refused(app):
    sandboxes = app.classroom.sandboxes
    presenter, student, other = present(app), connect(app), connect(app)
    try:
        sid = fork(app, student)
        owned = sandboxes._owned[student.client_id]
        controls = {label: student.uuid_of(label) for label in [*SLIDERS, "Back to class"]}
        assert all(controls.values())
        assert not any(gui_props(student, u).get("disabled") for u in controls.values())
        k_pg = owned.scenario.k_pg
        lock = presenter.uuid_of("Lock class")
        presenter.set_gui(lock, True)

        # every student is told; the one with a sandbox, and the one without
        for c in (student, other):
            assert wait_for(lambda c=c: any(LOCKED in n for n in notices(c)), 10)
        assert not any(LOCKED in n for n in notices(presenter))
        # the sandbox's controls are disabled, and the panel says why
        assert wait_for(
            lambda: all(gui_props(student, u).get("disabled") for u in controls.values())
        )
        texts = texts_in(student, "My own experiment")
        assert any(LOCKED in t for t in texts), texts
        assert not any("these sliders move only it" in t for t in texts), texts
        try_button = other.uuid_of("Try it yourself")
        assert wait_for(lambda: gui_props(other, try_button).get("disabled") is True)
        assert any(LOCKED in t for t in texts_in(other, "My own experiment"))
        assert wait_for(lambda: sandboxes.pool.latest(sid).paused)

        # a slider moved anyway (a browser would not let it) is refused, to that student alone
        epoch, t = sandboxes.pool.latest(sid).epoch, sandboxes.pool.latest(sid).t
        before = {c: len(notices(c)) for c in (presenter, student, other)}
        student.set_gui(controls["My k_p^g gyro pos"], 0.0)
        refusal = "My k_p^g gyro pos: the presenter locked the class"
        assert wait_for(lambda: any(refusal in n for n in notices(student)[before[student] :]))
        assert "Not applied" in titles(student)
        seen = sandboxes.pool.frames_seen(sid)
        assert wait_for(lambda: sandboxes.pool.frames_seen(sid) >= seen + 5)  # it publishes on
        assert owned.scenario.k_pg == k_pg
        frame = sandboxes.pool.latest(sid)
        assert (frame.epoch, frame.t) == (epoch, t)  # neither started over nor moved on
        for c in (presenter, other):
            assert not any(refusal in n for n in notices(c)[before[c] :])

        # unlocked: the controls are back, the panel too, the sandbox goes on where it was
        presenter.set_gui(lock, False)
        assert wait_for(
            lambda: not any(gui_props(student, u).get("disabled") for u in controls.values())
        )
        assert wait_for(
            lambda: any(
                "these sliders move only it" in t for t in texts_in(student, "My own experiment")
            )
        )
        assert not any(LOCKED in t for t in texts_in(student, "My own experiment"))
        assert wait_for(lambda: gui_props(other, try_button).get("disabled") is False)
        assert "Class unlocked" in titles(student)
        assert wait_for(lambda: sandboxes.pool.latest(sid).t != t)
        moving = sandboxes.pool.latest(sid)
        assert moving.epoch == epoch and moving.t > t  # resumed, not started over
        assert wait_for(lambda: sandboxes.pool.latest(sid).t > t + 0.2)
        student.set_gui(controls["My k_p^g gyro pos"], 0.0)  # and a slider works again
        assert wait_for(lambda: owned.scenario.k_pg == 0.0)
    finally:
        if app.classroom.shared.locked:
            app.classroom.shared.locked = False
        for c in (presenter, student, other):
            c.close()


class _HalfCompiled:
    """A kernel preparation 40 % of the way (what ``Session.compiling`` reads)."""

    fraction = 0.4

    def need(self, sims: object) -> None:
        pass

    def poll(self) -> bool:
        return False

    def close(self) -> None:
        pass


def test_a_student_who_tries_while_the_kernels_compile_is_told_to_wait(app):
    student = connect(app)
    session, saved = app.session, app.session.kernels
    try:
        session.kernels = _HalfCompiled()  # as on a fresh install, in its first seconds
        assert wait_for(lambda: student.uuid_of("Try it yourself") is not None)
        before = len(notices(student))
        student.set_gui(student.uuid_of("Try it yourself"), True)
        wait = "The fast kernels are still being prepared (40 %): try again in a few seconds."
        assert wait_for(lambda: wait in notices(student)[before:])
        assert app.classroom.sandboxes.sandbox_of(student.client_id) is None  # no worker
        session.kernels = saved  # compiled: the same button forks
        assert fork(app, student) is not None
    finally:
        session.kernels = saved
        student.close()


def test_one_device_runs_one_experiment_whatever_its_tabs(app):
    from test_classroom import new_device

    laptop = new_device()
    first, second = connect(app, laptop), connect(app, laptop)
    try:
        fork(app, first)
        assert wait_for(lambda: second.uuid_of("Try it yourself") is not None)
        before = len(notices(second))
        second.set_gui(second.uuid_of("Try it yourself"), True)
        assert wait_for(lambda: any("One experiment per device" in t or "Another tab" in t
                                    for t in notices(second)[before:]))  # fmt: skip
        assert app.classroom.sandboxes.sandbox_of(second.client_id) is None
        other = connect(app)  # another device forks as usual
        assert fork(app, other) is not None
        other.close()
    finally:
        first.close()
        second.close()


def test_try_before_the_class_scene_is_built_is_told_to_wait_and_forks_nothing(
    monkeypatch, live_app
):
    import threading

    from gyrodemo.app.scene import Scene

    go = threading.Event()
    build = Scene.build

    def held_build(self, snap):  # the first build waits, as on a slow start
        go.wait(60)
        return build(self, snap)

    monkeypatch.setattr(Scene, "build", held_build)
    early = live_app.classroom()
    try:
        student = connect(early)
        assert wait_for(lambda: student.uuid_of("Try it yourself") is not None)
        assert early.scene.version < 0  # not built yet
        student.set_gui(student.uuid_of("Try it yourself"), True)
        wait = "The class scene is still loading: try again."
        assert wait_for(lambda: wait in notices(student))
        assert early.classroom.sandboxes.sandbox_of(student.client_id) is None
        go.set()  # built: the same button forks, and its arm has its link frames
        assert wait_for(lambda: early.scene.version >= 0, 60)
        assert fork(early, student) is not None
        assert not early.draw_errors
        student.close()
    finally:
        go.set()
        early.stop()
