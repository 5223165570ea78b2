"""The obstacle in the app: drawn for everyone, dragged by a presenter, hostile drags refused."""

from __future__ import annotations

import numpy as np
import viser
from tools.waits import dealt_with, session_caught_up, wait_for
from tools.wire import WireClient


def test_a_presenter_s_gizmos_are_accepted_by_the_gate_before_they_are_sent(monkeypatch, live_app):
    """A browser may drag a gizmo the moment it arrives: the gate must know it by then.

    (It was registered just after; a drag in between was dropped as an unknown gizmo.)
    """
    apps: list = []
    known_when_sent: list[tuple[str, bool]] = []
    add = viser.SceneApi.add_transform_controls

    def add_and_check(self, name, *args, **kwargs):
        if apps:
            known = (self._owner_id, name) in apps[0].gate._gizmos
            known_when_sent.append((name, known))
        return add(self, name, *args, **kwargs)

    monkeypatch.setattr(viser.SceneApi, "add_transform_controls", add_and_check)
    app = live_app(scenario="obstacle-wam7")
    apps.append(app)
    try:
        c = WireClient(f"ws://127.0.0.1:{app.port}")
        assert wait_for(lambda: c.gizmo_owner("/obstacle_gizmo") is not None, 20)
        assert wait_for(lambda: c.gizmo_owner("/goal") is not None, 20)
        assert {name for name, _ in known_when_sent} == {"/goal", "/obstacle_gizmo"}
        assert all(known for _, known in known_when_sent), known_when_sent
    finally:
        app.server.stop()


def test_a_presenter_drags_the_obstacle_and_a_bad_pose_changes_nothing(live_app):
    app = live_app(scenario="obstacle-wam7")
    try:
        c = WireClient(f"ws://127.0.0.1:{app.port}")
        assert wait_for(lambda: c.gizmo_owner("/obstacle_gizmo") is not None, 20)

        def spheres() -> list[dict]:
            return [
                m
                for m in c.messages()
                if m.get("name") == "/obstacle" and m["type"] == "IcosphereMessage"
            ]

        assert wait_for(lambda: bool(spheres()), 20)  # (it may come after the gizmo)
        assert spheres()[-1]["props"]["radius"] == 0.08  # everyone sees the sphere
        before = app.session.scenario.obstacle
        assert before is not None
        c.move_gizmo("/obstacle_gizmo", (-0.3, 0.0, 0.1))
        assert wait_for(lambda: app.session.sim.controller.obstacle == (-0.3, 0.0, 0.1, 0.08), 10)
        assert app.session.scenario.obstacle == (-0.3, 0.0, 0.1, 0.08)  # the radius is kept
        for bad in ((np.nan, 0.0, 0.0), (1e9, 0.0, 0.0)):
            c.move_gizmo("/obstacle_gizmo", bad)
        c.move_gizmo("/goal", (-0.5, -0.5, 0.2))  # a later good message still goes through
        assert wait_for(
            lambda: np.allclose(app.session.sim.controller.goal_position, [-0.5, -0.5, 0.2])
        )
        assert app.session.scenario.obstacle == (-0.3, 0.0, 0.1, 0.08)
        assert np.isfinite(app.session.latest().main.ee).all()
    finally:
        app.server.stop()


def test_in_a_class_only_a_presenter_drags_the_obstacle_and_a_viewer_s_forgery_is_dropped(live_app):
    from test_classroom import connect, present

    app = live_app.classroom(scenario="obstacle-wam7")
    try:
        presenter, viewer = present(app), connect(app)
        assert wait_for(lambda: presenter.gizmo_owner("/obstacle_gizmo") is not None, 20)
        assert wait_for(lambda: any(m.get("name") == "/obstacle" for m in viewer.messages()))
        assert viewer.gizmo_owner("/obstacle_gizmo") is None  # a viewer sees, cannot drag
        before = app.session.scenario.obstacle
        owner = presenter.gizmo_owner("/obstacle_gizmo")
        with dealt_with(app, viewer, 2):
            viewer.move_gizmo("/obstacle_gizmo", (0.5, 0.5, 0.5), owner=owner)  # forged
            viewer.move_gizmo("/obstacle_gizmo", (0.5, 0.5, 0.5))
        session_caught_up(app.session)
        assert app.session.scenario.obstacle == before  # nothing a viewer sent took
        presenter.move_gizmo("/obstacle_gizmo", (-0.3, 0.0, 0.1))
        assert wait_for(lambda: app.session.scenario.obstacle == (-0.3, 0.0, 0.1, 0.08), 10)
        assert before != app.session.scenario.obstacle
        assert not any(
            m.get("name") == "/obstacle_gizmo" for m in viewer.messages() if "position" in m
        )  # the presenter's drag reached no viewer's gizmo (it has none)
    finally:
        app.stop()
