"""gyrodemo serve --demo: the demo plays, loops, and a drag or a slider takes over."""

from __future__ import annotations

import numpy as np
from test_replay import drive
from tools.waits import free_port, wait_for
from tools.wire import WireClient

import gyrodemo as gd
from gyrodemo import demo_file
from gyrodemo.app.server import serve


def test_a_served_demo_plays_until_someone_drags_the_goal(tmp_path):
    sc = gd.scenario("wam7-gyro-axis")
    tape, qs = drive(sc, gd.load_robot(sc.robot))
    path = tmp_path / "demo.json"
    demo_file.save(demo_file.Demo(tape), str(path))
    app = serve(port=free_port(), block=False, print_status=False, demo=str(path))
    try:
        assert app.session.playing is not None
        c = WireClient(f"ws://127.0.0.1:{app.port}")
        try:
            assert wait_for(lambda: app.session.latest().t > 1.0, 30)
            assert app.session.playing is not None  # the first viewer restarted it, playing
            arm, _ = app.session.checkpoint()
            assert np.allclose(arm.q, qs[arm.step_count - 1], rtol=0, atol=1e-9)  # the demo's run
            assert wait_for(lambda: c.gizmo_owner("/goal") is not None, 30)
            goal = app.session.latest().goal + np.array([0.0, -0.1, 0.0])
            c.move_gizmo("/goal", tuple(goal))
            assert wait_for(lambda: app.session.playing is None, 10)  # taken over
            assert wait_for(lambda: np.linalg.norm(app.session.latest().goal - goal) < 0.03)
        finally:
            c.close()
        assert not app.session.errors and not app.draw_errors
    finally:
        app.stop()


def test_serve_refuses_a_bad_demo_file_before_starting(tmp_path):
    path = tmp_path / "demo.json"
    path.write_text('{"format": "gyrodemo-demo", "version": 1}')
    try:
        serve(port=free_port(), block=False, print_status=False, demo=str(path))
    except ValueError as err:
        assert "missing key" in str(err)
    else:
        raise AssertionError("a bad demo file was served")
