"""The 3-D scene without a browser: ghost duplicates, joint-law goal, framing, goal marker."""

from __future__ import annotations

import math

import numpy as np
import pytest
import viser
from tools.waits import free_port, wait_for
from tools.wire import WireClient

import gyrodemo as gd
from gyrodemo.app.live.catalog import ghost_of
from gyrodemo.app.live.session import Session
from gyrodemo.app.scene.arm_surface import arm_surface, hidden_share, wrist_radius
from gyrodemo.app.scene.draw import GHOST_INFLATE_M, Display, Scene, ghost_duplicates_arm
from gyrodemo.app.scene.framing import (
    FRAME_FILL,
    FRAME_MID_Y,
    PHONE_ASPECT,
    PHONE_SHOWN,
    VFOV_RAD,
    camera_view,
    fit_view,
    view_direction,
)
from gyrodemo.app.scene.meshes import inflated, visual_parts


def _ndc(look_at: np.ndarray, eye: np.ndarray, points: np.ndarray, aspect: float, fov: float):
    """Normalised device coordinates (x, y) and depth of ``points`` in the camera's view."""
    fwd = (look_at - eye) / np.linalg.norm(look_at - eye)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    rel = points - eye
    depth = rel @ fwd
    tan_v = math.tan(fov / 2)
    return (rel @ right) / depth / (tan_v * aspect), (rel @ up) / depth / tan_v, depth


@pytest.fixture(scope="module")
def scene_server():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    yield server
    server.stop()


def _scene(server: viser.ViserServer, name: str) -> tuple[Scene, Session]:
    session = Session(gd.scenario(name))
    scene = Scene(server, on_goal=lambda goal, rotation: None)
    scene.build(session.latest())
    return scene, session


# ------------------------------------------------------------------ the lights
def test_the_scene_is_lit_without_an_environment_map(live_app):
    """A browser gets plain lights and no HDRI to pre-filter (seconds on a software GPU)."""
    app = live_app()
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:

        def last(kind: str) -> dict | None:
            found = [m for m in c.messages() if m["type"] == kind]
            return found[-1] if found else None

        assert wait_for(lambda: last("HemisphereLightMessage") is not None, 30)
        assert wait_for(lambda: last("AmbientLightMessage") is not None, 30)
        environment = last("EnvironmentMapMessage")
        assert environment is not None and environment["hdri_data"] is None
        lights = last("EnableLightsMessage")
        assert lights is not None and lights["enabled"] and not lights["cast_shadow"]
    finally:
        c.close()


# ------------------------------------------------------------------ the ghost
@pytest.mark.parametrize("name", ["wam7-gyro-axis-kg0", "line-2dof-kg0", "xarm7-gyro-axis-kg0"])
@pytest.mark.live
def test_a_kg0_twin_hides_its_ghost_and_shows_it_once_a_gain_differs(scene_server, name):
    session = Session(gd.scenario(name))
    session.start()
    try:
        scene = Scene(scene_server, on_goal=lambda goal, rotation: None)
        scene.build(session.latest())
        assert wait_for(lambda: session.latest().t > 0.3)
        snap = session.latest()
        assert ghost_of(snap.scenario) == snap.scenario and ghost_duplicates_arm(snap)
        scene.draw(snap, Display())
        assert not scene.ghost_shown
        assert not any(f.visible for f in scene._frames["ghost"])
        assert not scene.trail_ghost.visible

        session.propose(k_pg=50.0)  # the arm is gyroscopic again, the ghost is not
        assert wait_for(lambda: session.latest().scenario.k_pg == 50.0)
        assert wait_for(lambda: not ghost_duplicates_arm(session.latest()), timeout=20)
        scene.draw(session.latest(), Display())
        assert scene.ghost_shown and all(f.visible for f in scene._frames["ghost"])
        assert scene.trail_ghost.visible

        scene.draw(session.latest(), Display(ghost=False))  # the panel's toggle still rules
        assert not scene.ghost_shown and not any(f.visible for f in scene._frames["ghost"])
    finally:
        session.stop()


@pytest.mark.live
def test_a_gain_set_back_to_zero_keeps_the_ghost_until_the_arms_agree(scene_server):
    sc = gd.with_changes(gd.scenario("line-2dof"), k_pg=0.0)  # as if a user zeroed k_p^g
    snap = Session(sc).latest()
    assert ghost_duplicates_arm(snap)  # at the start both arms are the same
    moved = snap.main.joint_position + 0.01
    apart = type(snap.main)(**{**snap.main.__dict__, "joint_position": moved})
    snap_apart = type(snap)(**{**snap.__dict__, "main": apart})
    assert not ghost_duplicates_arm(snap_apart)  # same gains, but the arm is elsewhere


@pytest.mark.live
def test_gyroscopic_scenarios_always_show_the_ghost(scene_server):
    scene, session = _scene(scene_server, "wam7-gyro-axis")
    snap = session.latest()  # at t = 0 both arms coincide, yet the ghost is a different run
    assert not ghost_duplicates_arm(snap)
    scene.draw(snap, Display())
    assert scene.ghost_shown and scene.trail_ghost.visible


@pytest.mark.live
def test_the_trail_off_the_path_is_drawn_wide_and_the_key_says_so(scene_server):
    from gyrodemo.app.scene.trail_look import key_html, off_path

    scene, session = _scene(scene_server, "line-3dof-kg0")  # the transpose Jacobian alone
    try:
        snap = session.run_headless(4.0)
        for _ in range(3):  # trails are sent every third frame
            scene.draw(snap, Display())
        off = snap.main.trail[:, 3] >= off_path(snap).from_m
        assert off.sum() > 10 and scene.trail.wide >= int((off[:-1] & off[1:]).sum()) - 1
        assert "wide" in key_html(snap) and "2.5 cm off" in key_html(snap)
        assert "pen up" not in key_html(snap) and "pen up" in key_html(
            Session(gd.scenario("write")).latest()
        )
    finally:
        session.stop()


GHOST_APART = 15.0
"""Least colour difference (CAM02-UCS) between an arm's part and its ghost as seen over the
ground: the WAM's light links are 16.9 from it and read apart in every screenshot."""


@pytest.mark.parametrize("robot", gd.robot_names())
def test_every_arm_is_drawn_in_colours_apart_from_its_ghost(robot):
    colorspacious = pytest.importorskip("colorspacious")
    from gyrodemo.app.scene import draw

    ground = np.array(draw.GROUND_RGB, dtype=float)
    opacity = draw.GHOST_OPACITY
    ghost = (np.array(draw.GHOST_RGB) * opacity + ground * (1 - opacity)) / 255.0
    for part in visual_parts(gd.load_robot(robot).visual_model):
        if part.textured:
            continue  # drawn with its own materials (the UR and Panda meshes: grey)
        own = tuple(int(255 * c) for c in part.rgba[:3])
        drawn = np.array(draw.apart_from_ghost(own)) / 255.0
        difference = colorspacious.deltaE(drawn, ghost, input_space="sRGB1")
        assert difference >= GHOST_APART, (part.name, own, difference)
    # a colour already apart from the ghost is the URDF's own
    assert draw.apart_from_ghost((255, 209, 30)) == (255, 209, 30)


def test_the_ghost_shell_lies_just_outside_the_arm():
    robot = gd.load_robot("xarm7")
    for part in visual_parts(robot.visual_model)[-3:]:
        shell = inflated(part.mesh, GHOST_INFLATE_M)
        assert shell.faces.shape == part.mesh.faces.shape
        moved = np.linalg.norm(shell.vertices - part.mesh.vertices, axis=1)
        assert np.mean(np.isclose(moved, GHOST_INFLATE_M)) > 0.99  # apart: no z-fighting
        outward = np.einsum(
            "ij,ij->i", shell.vertices - part.mesh.vertices, part.mesh.vertex_normals
        )
        assert np.mean(outward > 0) > 0.95  # outward, as the faces' own normals say


# ------------------------------------------------------------------ the goal
@pytest.mark.parametrize("name", ["joint-gyro", "joint-gyro-kg0"])
def test_the_joint_law_draws_no_goal_no_path_and_no_gizmo(name, live_app):
    app = live_app(scenario=name)
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    assert wait_for(lambda: len(app.classroom.panels) == 1)
    assert wait_for(lambda: app.scene.version == app.session.version and app.frames_drawn > 3)
    client_id = next(iter(app.classroom.panels))
    assert app.scene.gizmo_of(client_id) is None
    assert c.gizmo_owner() is None  # nothing to drag arrived
    assert not app.scene.goal_shown
    assert not app.scene.marker.visible and not app.scene.path.visible
    c.close()


@pytest.mark.live
def test_a_task_law_scenario_keeps_marker_ring_tag_and_gizmo(scene_server):
    scene, session = _scene(scene_server, "wam7-gyro-axis")
    snap = session.latest()
    scene.draw(snap, Display())
    assert scene.goal_shown and scene.marker.visible and scene.path.visible
    assert scene.badge.visible and scene.badge.text == "goal"
    assert scene.badge.depth_test is False  # drawn on top of the wrist
    # the ring clears the wrist, so part of it shows when the arm sits on the goal
    assert scene.ring_radius > wrist_radius(snap.robot, snap.main) > 0.03


# ------------------------------------------------------------------ the camera
SCENARIOS = ["wam7-gyro-axis", "ur5-gyro-axis", "xarm7-gyro-axis", "line-2dof", "joint-gyro"]


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("aspect", [0.45, 0.83, 1.33, 2.2])
def test_the_camera_keeps_the_workspace_in_any_canvas(name, aspect):
    snap = Session(gd.scenario(name)).latest()
    view = view_direction(snap)
    look_at, eye = camera_view(snap, VFOV_RAD, aspect, view=view)
    pts = np.vstack([snap.main.joint_position, snap.main.ee[None]])
    if snap.scenario.law != "joint":
        pts = np.vstack([pts, snap.goal[None], snap.path])
    else:  # the end effector may go anywhere it reaches
        a = np.linspace(0, 2 * np.pi, 12)
        pts = np.vstack(
            [pts, snap.reach.centre + snap.reach.outer * np.c_[np.cos(a), np.sin(a), 0 * a]]
        )
    x, y, depth = _ndc(look_at, eye, pts, aspect, VFOV_RAD)
    assert (depth > 0.05).all()
    assert np.abs(x).max() < 0.9 and np.abs(y).max() < 0.9  # inside the frustum, with margin
    assert max(np.ptp(x), np.ptp(y)) > 0.5  # and filling it, not a speck
    if aspect < PHONE_ASPECT:
        # a phone: viser's control sheet covers the lower half, so all of it is above that
        assert y.min() > 1.0 - 2.0 * PHONE_SHOWN


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(("aspect", "shown"), [(0.46, PHONE_SHOWN), (0.83, 1.0), (1.78, 1.0)])
def test_a_camera_fit_fills_one_extent_exactly_and_centres_the_other(seed, aspect, shown):
    # tall, flat and scattered sets seen from any side: the fit is solved, not iterated (an
    # iteration that overshot left some phones framed for a shifted band, by chance)
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(40, 3)) * rng.uniform(0.05, 1.0, size=3) + rng.normal(size=3)
    view = rng.normal(size=3)
    view /= np.linalg.norm(view)
    look_at, eye = fit_view(points, view, VFOV_RAD, aspect, shown)
    assert np.allclose((eye - look_at) / np.linalg.norm(eye - look_at), view)
    x, y, depth = _ndc(look_at, eye, points, aspect, VFOV_RAD)
    assert (depth > 0).all()
    mid = 1.0 - shown * (1.0 - (FRAME_MID_Y if shown >= 1.0 else 0.0))
    half = (0.5 * np.ptp(x), 0.5 * np.ptp(y) / shown)
    assert max(half) == pytest.approx(FRAME_FILL, abs=1e-9)  # the larger extent fills
    assert 0.5 * (x.max() + x.min()) == pytest.approx(0.0, abs=1e-9)  # both are centred
    assert 0.5 * (y.max() + y.min()) == pytest.approx(mid, abs=1e-9)


def test_frame_for_fits_one_clients_canvas_and_remembers_it(live_app):
    app = live_app(scenario="ur5-gyro-axis")
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    assert wait_for(lambda: len(app.server.get_clients()) == 1)
    assert wait_for(lambda: app.scene.version == app.session.version)
    client = next(iter(app.server.get_clients().values()))
    # a camera report, as a browser sends it (the first one opens the camera handle)
    c.send(
        "ViewerCameraMessage",
        wxyz=(1.0, 0.0, 0.0, 0.0),
        position=(1.0, 1.0, 1.0),
        image_height=768,
        image_width=400,
        look_at=(0.0, 0.0, 0.0),
        up_direction=(0.0, 0.0, 1.0),
        fov=VFOV_RAD,
        near=0.01,
        far=1000.0,
    )
    assert wait_for(lambda: client.camera._state.update_timestamp != 0.0)
    # the framing the report asks for (a moment later) is done before we frame it ourselves
    view = app.views.views[client.client_id]
    assert wait_for(lambda: view.framed_aspect == 400 / 768 and not view.reframe_pending)
    assert wait_for(lambda: app.scene._aspects.get(client.client_id) == 400 / 768)
    for aspect in (0.5, 1.6):
        app.scene.frame_for(client, aspect)
        snap = app.scene._snap  # the run as framed (the latest drawn: the session runs on)
        eye, look_at = client.camera.position, client.camera.look_at
        pts = np.vstack([snap.main.joint_position, snap.goal[None], snap.path])
        pts = np.vstack([pts, snap.main.trail[:, :3], snap.ghost.trail[:, :3]])
        x, y, _ = _ndc(look_at, eye, pts, aspect, VFOV_RAD)
        assert np.abs(x).max() < 0.95 and np.abs(y).max() < 0.95
    assert app.scene._aspects[client.client_id] == 1.6
    with pytest.raises(ValueError, match="aspect"):
        app.scene.frame_for(client, float("nan"))
    c.close()
    assert wait_for(lambda: client.client_id not in app.scene._aspects)


def test_the_ur5_camera_sees_the_path_past_the_arm():
    snap = Session(gd.scenario("ur5-gyro-axis")).latest()
    view = view_direction(snap)
    arm = arm_surface(snap.robot, snap.main.joint_wxyz, snap.main.joint_position)
    along = np.linspace(snap.path[0], snap.path[-1], 20)
    assert hidden_share(along, arm, view[None])[0] <= 0.15
    # and the share is a real test: from behind the arm, most of the path is hidden
    behind = snap.main.joint_position[3] - snap.path.mean(axis=0)
    behind = behind / np.linalg.norm(behind)
    assert hidden_share(along, arm, behind[None])[0] > 0.3


def test_hidden_share_counts_what_is_behind():
    wall = np.stack(np.meshgrid(np.linspace(-1, 1, 101), np.linspace(-1, 1, 101)), -1)
    wall = np.c_[wall.reshape(-1, 2), np.zeros(101 * 101)]  # the plane z = 0
    targets = np.array([[0.0, 0.0, -0.5], [0.0, 0.0, 0.5], [3.0, 0.0, -0.5]])
    down, up = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0])
    assert hidden_share(targets, wall, np.stack([down, up])) == pytest.approx([1 / 3, 1 / 3])
