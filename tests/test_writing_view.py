"""The word a writing run writes can be read: nothing of either arm hides the ink, and the
goal marker's colour is not the ink's under any colour-vision deficiency."""

from __future__ import annotations

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app.live.session import Session
from gyrodemo.app.scene import draw, framing, goal, trail_look
from gyrodemo.app.scene.meshes import tool
from gyrodemo.app.scene.occlusion import arm_triangles, hidden

CANVASES = {"1280x720": (940, 720), "1280x720 wide": (896, 720), "1024x768": (684, 768)}
"""The 3-D canvas of a window (one column of controls at 340 px; before that, 384 px)."""
MOST_HIDDEN = 0.05


def test_the_ray_cast_finds_what_a_triangle_hides():
    tri = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], dtype=float)
    eye = np.array([0.2, 0.2, 1.0])
    points = np.array([[0.2, 0.2, -1.0], [3.0, 3.0, -1.0], [0.2, 0.2, 0.5], [0.25, 0.25, -0.001]])
    assert hidden(points, tri, eye).tolist() == [True, False, False, False]  # last: on it
    rng = np.random.default_rng(0)
    tris, pts, eye = (
        rng.normal(size=(40, 3, 3)),
        2 * rng.normal(size=(30, 3)),
        np.array([0, 0, 5.0]),
    )
    one_by_one = [any(hidden(p[None], tris[j : j + 1], eye)[0] for j in range(40)) for p in pts]
    assert hidden(pts, tris, eye).tolist() == one_by_one


def test_the_wam_writes_with_a_pen_the_scene_draws_beyond_the_hand():
    robot = gd.load_robot("wam7", ee_frame="pen")
    pen = tool(robot)
    assert pen is not None and pen.length_m == pytest.approx(0.20, abs=1e-6)
    tip = pen.position + gd.rotations.matrix_from_wxyz(pen.wxyz) @ [0, 0, pen.length_m / 2]
    frame = robot.model.frames[robot.ee_frame_id]
    assert pen.joint_id == frame.parentJoint
    assert np.allclose(tip, frame.placement.translation, atol=1e-9)  # its tip is the end point
    assert tool(gd.load_robot("wam7")) is None  # the wrist centre: inside the wrist
    assert tool(gd.load_robot("panda")) is None  # a hand the description draws


@pytest.mark.parametrize("name", ["write", "write-kg0"])
@pytest.mark.slow
def test_from_the_class_camera_the_arms_hide_almost_none_of_the_ink(name):
    session = Session(gd.scenario(name))
    snap = session.run_headless(0.0)
    poses = framing._poses_on_the_way(snap)
    view = framing.view_direction(snap, poses)
    way = np.vstack([position for _, position in poses])
    eyes = {
        k: framing.camera_view(snap, framing.VFOV_RAD, w / h, view=view, way=way)[1]
        for k, (w, h) in CANVASES.items()
    }
    seen = []
    while snap.t < 8.0:
        snap = session.run_headless(1.0)
        ink = snap.main.trail[snap.main.trail[:, 3] >= 0, :3]
        occluders = np.concatenate(
            [
                arm_triangles(snap.robot, snap.main),
                arm_triangles(snap.robot, snap.ghost, draw.GHOST_INFLATE_M),
            ]
        )
        for canvas, eye in eyes.items():
            share = float(hidden(ink, occluders, eye).mean())
            seen.append(share)
            assert share <= MOST_HIDDEN, f"t = {snap.t:.1f} s on {canvas}: {share:.0%} hidden"
    assert len(seen) >= 3 * len(CANVASES)


def test_the_goal_marker_is_never_the_inks_colour_nor_the_paths():
    colorspacious = pytest.importorskip("colorspacious")
    vision = [None] + [
        {"name": "sRGB1+CVD", "cvd_type": kind, "severity": 100}
        for kind in ("protanomaly", "deuteranomaly", "tritanomaly")
    ]

    def seen(rgb, cvd) -> np.ndarray:
        x = np.asarray(rgb, dtype=float) / 255.0
        return x if cvd is None else np.clip(colorspacious.cspace_convert(x, cvd, "sRGB1"), 0, 1)

    ink = trail_look._deviation_colors(np.linspace(0.0, trail_look.TRAIL_DEV_RED_M, 5))
    for other in [*ink, draw.PATH_RGB]:
        for cvd in vision:
            difference = colorspacious.deltaE(
                seen(goal.GOAL_RGB, cvd), seen(other, cvd), input_space="sRGB1"
            )
            assert difference >= 20, (tuple(other), cvd and cvd["cvd_type"], difference)
