"""What a student with their own experiment sees and may do, as their browser receives it.

The scene is rebuilt from every message the student's websocket got (tools.scene_tree:
viser's display rule of server- and client-scoped nodes), so "what shows" here is what a
browser draws, not what the server meant to send.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest
from test_classroom import connect, serve_classroom
from test_sandbox_app import fork
from tools.scene_tree import Following, SceneTree
from tools.waits import wait_for

import gyrodemo as gd

NEUTRAL = {"/ground"}
"""Nodes no run owns: the floor."""


@pytest.fixture(scope="module")
def app():
    app = serve_classroom()
    assert wait_for(lambda: app.scene.version >= 0, 60)  # the class scene is up
    yield app
    app.stop()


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
        time.sleep(0.5)
        scene = tree(mine)
        assert not_mine(scene, me) == []
        # the cup rides on the sandbox's hand, there at its goal
        frame = sandboxes.pool.latest(sid)
        cup = np.asarray(scene.effective("/cup").props["position"])
        assert np.linalg.norm(cup - (frame.ee + frame.R[:, 2] * 0.06)) < 1e-3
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
        time.sleep(0.3)  # the last trail update (10 Hz)
        pts = theirs(mine)
        assert near(pts, new).max() < 0.002  # the new gain's run...
        assert near(pts, old).max() > 0.02  # ...visibly not the class gain's
    finally:
        mine.close()
