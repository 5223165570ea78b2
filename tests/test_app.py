"""In-process tests of the browser app: a real server, driven the way a client drives it."""

from __future__ import annotations

import importlib
import math
import socket
import threading

import numpy as np
import pytest
from tools.waits import dealt_with, free_port, session_caught_up, wait_for
from tools.wire import WireClient

import gyrodemo as gd
from gyrodemo.app.gui.plots import UNITS, pick_unit
from gyrodemo.app.live import catalog
from gyrodemo.app.live.commands import MoveGoal, Reload, Reset, RestoreGoal, Switch
from gyrodemo.app.live.session import Session
from gyrodemo.app.scene import ASPECT, VFOV_RAD, camera_view
from gyrodemo.app.server import App, serve


@pytest.fixture(scope="module")
def app(live_app_module):
    return live_app_module()


@pytest.fixture(scope="module")
def client(app: App):
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    assert wait_for(lambda: len(app.server.get_clients()) == 1 and len(app.classroom.panels) == 1)
    assert wait_for(lambda: c.gizmo_owner() is not None)
    yield c
    c.close()


def panel(app: App):
    """The newest presenter's panel (on loopback every client presents)."""
    return app.panel_of(max(app.classroom.panels))


def test_defaults_show_the_effect(app: App):
    snap = app.session.latest()
    assert snap.robot.name == "wam7"
    assert snap.scenario.k_pg > 0 and snap.scenario.orientation == "axis"
    assert wait_for(lambda: app.session.latest().t > 0.3)
    assert wait_for(lambda: app.frames_drawn > 5)
    assert not app.draw_errors and not app.session.errors


def test_share_url_request_is_refused(app: App, client: WireClient):
    with dealt_with(app, client):
        client.send("ShareUrlRequest")
    assert app.gate.stats.share_requests >= 1
    assert app.server._share_tunnel is None


def test_dragging_the_goal_moves_the_eef_toward_it(app: App, client: WireClient):
    goal = np.array([-0.35, 0.45, 0.25])
    client.move_gizmo("/goal", tuple(goal))
    assert wait_for(lambda: np.allclose(app.session.sim.controller.goal_position, goal))
    d0 = np.linalg.norm(app.session.latest().main.ee - goal)
    assert wait_for(
        lambda: np.linalg.norm(app.session.latest().main.ee - goal) < 0.5 * d0, timeout=15.0
    )
    # the desired line was re-anchored and now ends at the new goal
    assert np.allclose(app.session.latest().path[-1], goal)


def test_a_gain_from_a_client_reaches_the_controller(app: App, client: WireClient):
    client.set_gui(panel(app).sliders["k_pg"]._impl.uuid, 55.0)
    assert wait_for(lambda: app.session.sim.controller.k_pg == 55.0)
    assert app.session.ghost.controller.k_pg == 0.0  # the ghost stays at k^g = 0


def test_per_joint_damping_is_scaled_not_flattened(app: App, client: WireClient):
    before = np.asarray(app.session.scenario.C_d, dtype=float)
    client.set_gui(panel(app).sliders["C_d"]._impl.uuid, 2.0 * before.max())
    assert wait_for(lambda: np.allclose(app.session.scenario.C_d, 2.0 * before))


def test_bad_values_are_refused_and_nothing_dies(app: App, client: WireClient):
    K_p = app.session.scenario.K_p
    with dealt_with(app, client, 3):
        client.set_gui(panel(app).sliders["K_p"]._impl.uuid, 1e9)  # beyond PARAM_RANGES
        client.set_gui(panel(app).dropdowns["orientation"]._impl.uuid, "planar")  # not a WAM's
        client.set_gui(panel(app).dropdowns["ape"]._impl.uuid, "bogus")
    session_caught_up(app.session)
    assert app.session.scenario.K_p == K_p
    assert app.session.scenario.orientation == "axis"
    assert wait_for(lambda: panel(app).sliders["K_p"].value == K_p)  # the slider snapped back
    with pytest.raises(ValueError, match="K_p"):
        app.session.propose(K_p=-1.0)
    t = app.session.latest().t
    assert app.session.alive and wait_for(lambda: app.session.latest().t > t)
    assert not app.session.errors


def test_an_unreachable_goal_is_flagged_and_survived(app: App, client: WireClient):
    client.move_gizmo("/goal", (3.0, 3.0, 3.0))
    assert wait_for(lambda: not app.session.latest().reachable)
    session_caught_up(app.session)
    t = app.session.latest().t
    assert wait_for(lambda: app.session.latest().t > t + 0.3)  # it goes on running
    assert app.session.alive and app.session.latest().status == "running"
    client.move_gizmo("/goal", (-0.5, -0.5, 0.2))
    assert wait_for(lambda: app.session.latest().reachable)


def test_switching_robot_rebuilds_scene_and_keeps_running(app: App, client: WireClient):
    client.set_gui(panel(app).dropdowns["robot"]._impl.uuid, "planar2")
    assert wait_for(
        lambda: app.scene.version == app.session.version and app.session.robot.name == "planar2"
    )
    t = app.session.latest().t
    assert wait_for(lambda: app.session.latest().t > t + 0.2)
    titles = {name: title for title, name in catalog.menu()}
    assert wait_for(
        lambda: panel(app).dropdowns["scenario"].value == titles[app.session.scenario.name]
    )
    client.set_gui(panel(app).dropdowns["scenario"]._impl.uuid, titles["wam7-gyro-axis"])
    assert wait_for(
        lambda: app.session.robot.name == "wam7" and app.scene.version == app.session.version
    )
    assert not app.draw_errors and not app.session.errors


def _dropdown_options(c: WireClient, label: str) -> tuple[str, ...]:
    """The options the client's dropdown ``label`` shows now (its latest message)."""
    uuid, options = c.uuid_of(label), ()
    for m in c.messages():
        if m.get("uuid") == uuid and m["type"] == "GuiDropdownMessage":
            options = tuple(m["props"]["options"])
        elif m.get("uuid") == uuid and "options" in m.get("updates", {}):
            options = tuple(m["updates"]["options"])
    return options


def test_the_scenario_menu_reads_by_chapter_the_default_first_and_no_twins():
    entries = catalog.menu()
    titles = [title for title, _ in entries]
    names = [name for _, name in entries]
    assert entries[0] == ("Fig 4.6 · WAM 7 · cup upright on a line", "wam7-gyro-axis")
    assert names[0] == catalog.DEFAULT_SCENARIO
    assert set(names) == {n for n in gd.scenario_names() if not n.endswith("-kg0")}
    assert len(set(titles)) == len(titles) and all(len(t) <= 50 for t in titles)
    # each title is the scenario's own reference, robot and title
    for title, name in entries:
        sc = gd.scenario(name)
        ref, robot, what = title.split(" · ")
        assert sc.thesis_ref.replace("Ch. ", "Ch ").startswith(ref) or ref == "Other arm", title
        assert robot == gd.robots.ROBOT_SPECS[sc.robot].label and what == sc.title, title
    # after the default, the thesis's order: contiguous groups, figures by number
    groups = [t.split(" ")[0] for t in titles[1:]]
    order = ["Fig", "Remark", "Ch", "Table", "Other"]
    assert [g for i, g in enumerate(groups) if i == 0 or groups[i - 1] != g] == order
    figures = [tuple(map(int, t.split(" ")[1].split("."))) for t in titles[1:] if t[:4] == "Fig "]
    assert figures == sorted(figures) and figures[0] == (3, 2)


def test_choosing_a_title_switches_the_run_and_a_name_or_a_twin_is_refused(
    app: App, client: WireClient
):
    titles = {name: title for title, name in catalog.menu()}
    assert wait_for(lambda: _dropdown_options(client, "Scenario") == tuple(titles.values()))
    uuid = client.uuid_of("Scenario")
    with dealt_with(app, client, 3):
        for refused in ("line-3dof", "wam7-gyro-axis-kg0", f"{titles['line-3dof']} "):
            client.set_gui(uuid, refused)
    session_caught_up(app.session)
    assert app.session.scenario.name == "wam7-gyro-axis"
    client.set_gui(uuid, titles["line-3dof"])
    assert wait_for(lambda: app.session.scenario.name == "line-3dof", 20)
    assert wait_for(lambda: panel(app).dropdowns["scenario"].value == titles["line-3dof"])
    client.set_gui(uuid, titles["wam7-gyro-axis"])
    assert wait_for(
        lambda: (
            app.session.scenario.name == "wam7-gyro-axis"
            and app.scene.version == app.session.version
        ),
        20,
    )
    assert not app.draw_errors and not app.session.errors


def test_a_twin_served_from_the_command_line_shows_at_the_end_of_the_menu(live_app):
    app = live_app(scenario="wam7-gyro-axis-kg0")
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        twin = "Fig 4.6 · WAM 7 · cup upright on a line · k^g = 0"
        assert wait_for(lambda: _dropdown_options(c, "Scenario")[-1:] == (twin,), 20)
        assert wait_for(lambda: len(app.classroom.panels) == 1)
        assert app.session.scenario.name == "wam7-gyro-axis-kg0"
        assert panel(app).dropdowns["scenario"].value == twin
        with dealt_with(app, c):
            c.set_gui(c.uuid_of("Scenario"), twin)  # on offer: taken, and it stays
        session_caught_up(app.session)
        assert app.session.scenario.name == "wam7-gyro-axis-kg0"
    finally:
        c.close()


def _html_shown(c: WireClient, needle: str) -> bool:
    """The client's latest content of an HTML element holding ``needle`` is visible."""
    state: dict[str, tuple[str, bool]] = {}
    for m in c.messages():
        if m["type"] == "GuiHtmlMessage":
            state[m["uuid"]] = (m["props"]["content"], m["props"]["visible"])
        elif m["type"] == "GuiUpdateMessage" and m["uuid"] in state:
            content, visible = state[m["uuid"]]
            updates = m["updates"]
            state[m["uuid"]] = (updates.get("content", content), updates.get("visible", visible))
    return any(needle in content and visible for content, visible in state.values())


def test_a_change_from_the_preset_is_shown_to_everyone_until_reload_preset(
    app: App, client: WireClient
):
    preset = app.session.scenario.k_og
    assert app.readout.shown_changes == "" and not app.readout.changes.visible
    viewer = WireClient(f"ws://127.0.0.1:{app.port}")  # a second tab: what everyone sees
    try:
        app.session.propose(k_og=0.0)  # what Reveal of the k_o^g question does
        line = f"k_o^g = 0 (preset {preset:g})"
        assert wait_for(lambda: app.readout.shown_changes == line and app.readout.changes.visible)
        assert wait_for(lambda: all(_html_shown(c, line) for c in (client, viewer)))
        changed = panel(app).changed
        assert changed is not None
        assert wait_for(lambda: changed.visible and "Reload preset" in changed.content)
        app.session.intent.put(Reload())
        assert wait_for(lambda: app.session.scenario.k_og == preset)
        assert wait_for(lambda: not app.readout.changes.visible and not changed.visible)
        assert wait_for(lambda: not _html_shown(viewer, line))
    finally:
        viewer.close()


def test_a_diverging_run_pauses_notifies_and_resets(live_app):
    app = live_app()
    notes: list[str] = []
    app.session.notify = lambda title, body, color: notes.append(title)
    real_advance = app.session.sim.advance

    def blow_up(n: int, log: object = None) -> int:
        raise gd.SimulationDiverged("joint speed 999 rad/s > 100 rad/s", time_s=0.0)

    app.session.sim.advance = blow_up  # type: ignore[method-assign]
    assert wait_for(lambda: app.session.latest().status == "diverged")
    assert notes == ["Simulation diverged"]
    t = app.session.latest().t
    session_caught_up(app.session)
    assert app.session.alive and app.session.latest().paused
    assert app.session.latest().t == t  # paused, last good state kept
    app.session.sim.advance = real_advance  # type: ignore[method-assign]
    app.session.intent.put(Reset())
    assert wait_for(
        lambda: app.session.latest().status == "running" and app.session.latest().t > 0.1
    )


@pytest.mark.parametrize("change", ["switch", "gain", "goal"])
def test_any_change_after_a_divergence_resumes_a_sane_run(change, live_app):
    app = live_app()
    app.session.notify = lambda title, body, color: None
    real_advance = app.session.sim.advance

    def blow_up(n: int, log: object = None) -> int:
        raise gd.SimulationDiverged("joint speed 999 rad/s > 100 rad/s", time_s=0.0)

    app.session.sim.advance = blow_up  # type: ignore[method-assign]
    assert wait_for(lambda: app.session.latest().status == "diverged")
    app.session.sim.advance = real_advance  # type: ignore[method-assign]
    if change == "switch":
        app.session.intent.put(Switch("scenario", "line-2dof"))
    elif change == "gain":
        app.session.propose(k_pg=20.0)
    else:
        app.session.intent.put(MoveGoal(np.array([-0.45, -0.4, 0.3])))
    assert wait_for(
        lambda: (
            app.session.latest().status == "running"
            and not app.session.latest().paused
            and app.session.latest().t > 0.3
        )
    )
    assert "running" in app.status_line() and "diverged" not in app.status_line()
    assert np.isfinite(app.session.latest().main.ee).all()


def test_stop_releases_the_port(live_app):
    port = free_port()
    app = serve(port=port, block=False, print_status=False)
    c = WireClient(f"ws://127.0.0.1:{port}")
    assert wait_for(lambda: len(app.classroom.panels) == 1)  # connected and served
    c.close()
    app.stop()
    assert not app.session.alive
    with socket.socket() as s:
        # SO_REUSEADDR, as every server sets: only a socket still listening blocks the bind
        # (the closed client connection may linger in TIME_WAIT, which is harmless)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))
        s.listen()
    again = live_app(port=port)
    assert again.port == port


def test_unknown_names_fail_before_binding():
    with pytest.raises(ValueError, match="valid robots"):
        serve(robot="r2d2", block=False, print_status=False)
    with pytest.raises(ValueError, match="valid scenarios"):
        serve(scenario="nope", block=False, print_status=False)


def test_the_first_viewer_sees_the_run_from_the_start(live_app):
    app = live_app()
    assert wait_for(lambda: app.session.latest().t > 1.0)
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    assert wait_for(lambda: app.session.resets == 1)
    assert app.session.last_run_s > 1.0  # it had run a while: the viewer sees it anew
    second = WireClient(f"ws://127.0.0.1:{app.port}")  # not the first: no restart
    assert wait_for(lambda: len(app.classroom.panels) == 2)  # its arrival was handled
    session_caught_up(app.session)
    assert app.session.resets == 1
    second.close()
    c.close()


@pytest.mark.slow
def test_the_loop_replays_after_the_motion_and_keeps_the_dragged_goal():
    sc = gd.with_changes(gd.scenario("wam7-gyro-axis"), duration_s=1.0)
    session = Session(sc)
    session.start()
    try:
        assert wait_for(lambda: session.latest().t > 0.5)
        goal = np.array([-0.45, -0.4, 0.3])
        session.intent.put(MoveGoal(goal))
        assert wait_for(lambda: np.allclose(session.sim.controller.goal_position, goal))
        t_goal = session.sim.t
        assert wait_for(lambda: session.resets >= 1, timeout=10.0)
        # the drag started a new motion: the loop waited a full duration after it
        assert session.last_run_s >= t_goal + 1.0 - 1e-9
        assert np.allclose(session.sim.controller.goal_position, goal)  # goal kept
        start = session.robot.ee_placement(session.sim.controller.q0).translation
        # re-anchored (the snapshot after the reset may still be on its way)
        assert wait_for(lambda: np.allclose(session.latest().path[0], start, atol=1e-6))
        assert np.allclose(session.latest().path[-1], goal)
        session.intent.set_loop(False)
        n = session.resets
        # past the end of the motion and a settled second, where a loop would replay
        assert wait_for(lambda: session.latest().t > 2.5, 20)
        assert session.resets == n
        assert not session.errors
    finally:
        session.stop()


def test_small_plot_values_get_a_smaller_unit():
    units = UNITS["energy"]
    assert pick_unit(units, 0, 4.7) == 0
    assert pick_unit(units, 0, 2e-4) == 1  # 0.2 mJ, not "0 J"
    assert pick_unit(units, 0, 5e-7) == 2
    assert pick_unit(units, 1, 0.5) == 1  # 500 mJ: stays (no flicker)
    assert pick_unit(units, 1, 3.0) == 0
    assert pick_unit(units, 2, float("nan")) == 2


def test_the_camera_frames_the_workspace_closely():
    tan_v = math.tan(VFOV_RAD / 2)
    for name in ("wam7-gyro-axis", "line-2dof", "line-wam4"):
        snap = Session(gd.scenario(name)).latest()
        look_at, eye = camera_view(snap)
        fwd = (look_at - eye) / np.linalg.norm(look_at - eye)
        right = np.cross(fwd, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, fwd)
        rel = np.vstack([snap.main.joint_position, snap.goal[None], snap.path]) - eye
        x = (rel @ right) / (rel @ fwd) / (tan_v * ASPECT)
        y = (rel @ up) / (rel @ fwd) / tan_v
        assert np.abs(x).max() < 0.8 and -0.9 < y.min() and y.max() < 0.7  # all in view
        assert max(np.ptp(x), np.ptp(y)) > 0.9  # and filling it, not a speck
        if snap.robot.planar:
            assert -fwd[2] > 0.5  # from above at an angle


def test_turning_the_planar_gizmo_sets_the_goal_theta(live_app):
    app = live_app(scenario="se2-3dof")
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    assert wait_for(lambda: len(app.server.get_clients()) == 1)
    assert wait_for(lambda: app.session.resets == 1)  # the first viewer's replay is done
    assert wait_for(lambda: c.gizmo_owner() is not None)  # its own gizmo arrived
    theta = 0.6
    wxyz = (np.cos(theta / 2), 0.0, 0.0, np.sin(theta / 2))
    c.move_gizmo("/goal", (0.1, 0.35, 0.0), wxyz)
    ctrl = app.session.sim.controller
    ghost = app.session.ghost.controller
    # one tick places the goal on the arm, then on the ghost: wait for both
    assert wait_for(
        lambda: max(abs(k.goal_theta - theta) for k in (ctrl, ghost)) < 1e-9, timeout=20
    )
    assert np.allclose(ctrl.goal_position, [0.1, 0.35])
    assert np.allclose(ghost.goal_position, [0.1, 0.35])

    # the arm turns its end effector toward the new θ
    def ee_theta() -> float:
        R = app.session.latest().main.R
        return float(np.arctan2(R[1, 0], R[0, 0]))

    assert abs(ee_theta() - theta) > 0.3
    assert wait_for(lambda: abs(ee_theta() - theta) < 0.05, timeout=25)
    c.close()


def _far_goals(reach) -> list[np.ndarray]:
    c = reach.centre
    goals = [c + 100.0 * np.array(d) for d in np.vstack([np.eye(3), -np.eye(3)])]
    goals += [np.array([100.0, 100.0, 100.0]), c.copy()]  # beyond every axis; into the base
    return [reach.clamp(g) for g in goals]


@pytest.mark.slow
@pytest.mark.parametrize("name", gd.scenario_names())
def test_no_drag_makes_a_preset_diverge(name):
    """A goal dragged anywhere, clamped onto the reach, runs 1.5 s without diverging."""
    from gyrodemo.app.live.kinematics import reach_estimate

    sc = gd.scenario(name)
    robot = gd.load_robot(sc.robot, ee_frame=sc.ee_frame or None)
    reach = reach_estimate(robot)
    for goal in _far_goals(reach):
        sim = gd.Simulator(robot, sc)
        sim.advance(int(0.3 / sim.dt))
        if sc.law == "task":
            sim.controller.set_goal(goal[:2] if robot.planar else goal)
        sim.advance(int(1.5 / sim.dt))  # raises SimulationDiverged
        assert np.isfinite(sim.q).all() and np.isfinite(sim.v).all()


def test_reach_clamp_projects_onto_the_ball_or_the_annulus():
    from gyrodemo.app.live.kinematics import Reach

    ball = Reach(np.array([0.0, 0.0, 0.5]), 1.0, 0.0, planar=False)
    inside = np.array([0.3, -0.2, 0.7])
    assert np.array_equal(ball.clamp(inside), inside)
    far = ball.clamp(np.array([0.0, 30.0, 0.5]))
    assert np.allclose(far, [0.0, 1.0, 0.5])
    ring = Reach(np.zeros(3), 0.5, 0.2, planar=True)
    assert np.allclose(ring.clamp(np.array([3.0, 4.0, 0.0])), [0.3, 0.4, 0.0])
    assert np.allclose(ring.clamp(np.array([0.0, 0.1, 0.0])), [0.0, 0.2, 0.0])  # out of the hole
    assert np.linalg.norm(ring.clamp(np.zeros(3))[:2]) == pytest.approx(0.2)
    with pytest.raises(ValueError, match="finite"):
        ball.clamp(np.array([np.nan, 0.0, 0.0]))


def test_switches_are_held_to_one_a_second_the_latest_winning():
    from gyrodemo.app.live.intent import SWITCH_EVERY_S, Intent

    now = [100.0]
    intent = Intent(clock=lambda: now[0])
    intent.put(Switch("scenario", "line-2dof"))
    assert intent.take().commands == (Switch("scenario", "line-2dof"),)
    intent.put(Switch("scenario", "line-3dof"))
    intent.put(Switch("robot", "planar2"))
    assert intent.take().commands == ()  # too soon: held
    now[0] += SWITCH_EVERY_S
    assert intent.take().commands == (Switch("robot", "planar2"),)  # the latest request
    assert intent.take().commands == ()


def test_reset_goal_and_reload_preset_restore_what_the_scenario_sets():
    sc = gd.scenario("wam7-gyro-axis")
    session = Session(sc)
    session.run_headless(0.2)
    preset = np.array(session.sim.controller.goal_position, dtype=float)
    session.intent.put(MoveGoal(preset + np.array([0.1, -0.1, 0.05])))
    session.propose(k_pg=5.0)
    session.run_headless(0.3)
    assert not np.allclose(session.sim.controller.goal_position, preset)
    # Reset goal: the goal comes back, the gains and the motion stay
    session.intent.put(RestoreGoal())
    t = session.run_headless(0.1).t
    for sim in (session.sim, session.ghost):
        assert np.allclose(sim.controller.goal_position, preset)
    assert session.scenario.k_pg == 5.0 and t > 0.5
    # Reload preset: gains, goal and start as shipped (re-selecting the dropdown fires nothing)
    session.intent.put(MoveGoal(preset + np.array([0.0, 0.1, 0.0])))
    session.run_headless(0.1)
    session.intent.put(Reload())
    snap = session.run_headless(0.05)
    assert session.scenario == sc and snap.t < 0.1
    assert np.allclose(session.sim.controller.goal_position, preset)
    assert not session.errors


def test_slow_motion_reads_as_playback_speed_not_as_falling_behind():
    session = Session(gd.scenario("line-2dof"))
    session.intent.set_slowmo(0.1)
    session.start()
    try:
        # the first window that measured the speed (the readout says "speed x0.10")
        assert wait_for(lambda: 0.05 < session.latest().playback < 0.15, 10.0)
        snap = session.latest()
        assert snap.rtf > 0.5  # keeping up: slow motion is not lag (it read "x1.00" before)
    finally:
        session.stop()


def test_exact_values_are_typed_as_text_and_refused_by_their_label(app: App):
    from gyrodemo.app.gui.setting_controls import EXACT_LABEL

    # a device of its own: its budget of notices is its own, whatever other tests spent
    client = WireClient(f"ws://127.0.0.1:{app.port}", source="127.0.7.3")
    assert wait_for(lambda: client.uuid_of(EXACT_LABEL) is not None)
    box = client.uuid_of(EXACT_LABEL)
    assert box is not None
    slider = panel(app).sliders["k_pg"]
    client.set_gui(box, "k_p^g gyro pos = 1e3")  # what a slider's number box turns into 13
    assert wait_for(lambda: app.session.sim.controller.k_pg == 1000.0)
    assert wait_for(lambda: slider.max >= 1000.0 and slider.value == 1000.0)  # widened to it

    def notice_after(seen: int) -> str:
        bodies = [
            m["props"]["body"]
            for m in client.messages()[seen:]
            if m["type"] == "NotificationShowMessage" and "Exact value" in m["props"]["body"]
        ]
        return bodies[0] if bodies else ""

    for text, says in (("k_pg = 1e9", "out of range"), ("nonsense = 3", "not a slider")):
        seen = len(client.messages())
        client.set_gui(box, text)
        assert wait_for(lambda s=seen, w=says: w in notice_after(s)), text
        assert "k_pg=" not in notice_after(seen)  # in the student's words
    session_caught_up(app.session)
    assert app.session.sim.controller.k_pg == 1000.0
    client.set_gui(box, "k_pg = 30")
    assert wait_for(lambda: app.session.sim.controller.k_pg == 30.0)
    client.close()


def test_parse_exact_reads_names_labels_and_scientific_notation():
    from gyrodemo.app.gui.setting_controls import in_labels, parse_exact

    assert parse_exact("k_pg = 1000") == ("k_pg", 1000.0)
    assert parse_exact("  RHO   FIELD=2.5e1") == ("rho", 25.0)
    assert parse_exact("control [Hz] 0=all = 400")[0] == "control_rate_hz"
    for bad, says in (
        ("k_pg", "NAME = NUMBER"),
        ("x = 1", "not a slider"),
        ("rho = abc", "not a number"),
        ("rho = inf", "finite"),
    ):
        with pytest.raises(ValueError, match=says):
            parse_exact(bad)
    assert in_labels("k_pg=1e9 is out of range; valid range is [0, 1000]") == (
        "1e9 is out of range; valid range is [0, 1000]"
    )


def test_a_slider_event_checks_its_one_field_once_per_hop(monkeypatch):
    scenario_module = importlib.import_module("gyrodemo.settings_checks")
    checked: list[str] = []
    check = scenario_module._check_field
    here = threading.get_ident()

    def counting(name, kind, value):
        if threading.get_ident() == here:  # not the module's running app, in its threads
            checked.append(name)
        check(name, kind, value)

    session = Session(gd.scenario("wam7-gyro-axis"))
    path = session.sim.controller.path
    monkeypatch.setattr(scenario_module, "_check_field", counting)
    session.propose(k_pg=60.0)  # what the panel's slider callback calls
    session.run_headless(0.02)  # the session thread applies it
    # checked once when proposed, once when applied; the ghost's k^g stays 0 untouched
    assert checked == ["k_pg", "k_pg"]
    assert session.sim.controller.k_pg == 60.0 and session.ghost.controller.k_pg == 0.0
    assert session.sim.controller.path is path


def test_the_live_plots_receive_the_run_in_a_local_app(live_app):
    """The charts get each new window (a regression once left them blank outside a class)."""
    app = live_app()
    client = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: any(m["type"] == "GuiUplotMessage" for m in client.messages()))
        uuid = [
            m["uuid"]
            for m in client.messages()
            if m["type"] == "GuiUplotMessage" and m["props"]["title"] == "Path deviation"
        ][-1]

        def latest_t() -> float:
            data = [
                m["updates"]["data"]
                for m in client.messages_with_arrays()
                if m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid and "data" in m["updates"]
            ]
            return float(np.asarray(data[-1][0])[-1]) if data else -1.0

        assert wait_for(lambda: latest_t() > 0.3, 20)
        t = latest_t()
        assert wait_for(lambda: latest_t() > t, 20)  # and keep coming
    finally:
        client.close()
        app.stop()
