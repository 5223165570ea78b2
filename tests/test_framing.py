"""Every shipped scenario is framed whole on every screen of a class, computed headless.

The same check as the browser's (``test_browser_framing.py``), on the camera the scene
computes for each canvas: the arm's surface at its start and on its way to the goal (a
desk arm's long jaws included), the goal and
the desired path lie inside a projector's, a laptop's and a phone's canvas (on a phone,
above viser's control sheet). The browser test confirms, for one scenario of each kind,
that the camera a real page reports is this one.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_scene import _ndc

import gyrodemo as gd
from gyrodemo.app.live.session import Session
from gyrodemo.app.scene.framing import (
    PHONE_ASPECT,
    PHONE_SHOWN,
    VFOV_RAD,
    _poses_on_the_way,
    _reach_points,
    arm_on_the_way,
    camera_view,
    goal_matters,
    view_direction,
)
from gyrodemo.palette import STANDARD

CANVASES = {
    "phone 390x844": 390 / 844,
    "phone 360x740": 360 / 740,
    "tablet upright": 0.75,
    "projector between docked panels": 0.83,
    "laptop 1280x720 panel collapsed": 1280 / 720,
    "wide": 2.2,
}
"""Canvas width / height of the screens a class brings."""
MARGIN = 0.01
"""Points this close to a canvas edge (a fraction of it) count as cut off."""


def shipped() -> list[str]:
    """The shipped scenarios, without the k^g = 0 twins (the ghost draws those)."""
    return [name for name in gd.scenario_names() if not gd.scenario(name).twin_of]


def canvas_coordinates(
    look_at: np.ndarray, eye: np.ndarray, points: np.ndarray, aspect: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u, v, depth): fractions of the canvas from its top-left corner, and metres ahead."""
    x, y, depth = _ndc(look_at, eye, points, aspect, VFOV_RAD)
    return 0.5 + 0.5 * x, 0.5 - 0.5 * y, depth


@pytest.mark.parametrize("name", shipped())
def test_every_canvas_of_a_class_holds_the_whole_workspace(name):
    snap = Session(gd.scenario(name)).latest()
    if goal_matters(snap.scenario):
        poses = _poses_on_the_way(snap)  # as the scene builds its view
        view, way = view_direction(snap, poses), arm_on_the_way(snap, poses)
        # the whole arm as drawn (its moving links' surface), now and on its way
        must_show = np.vstack([way, snap.goal[None], snap.path.reshape(-1, 3)])
    else:
        view, way = view_direction(snap), None
        must_show = np.vstack([snap.main.joint_position, _reach_points(snap)])
    failures = []
    for canvas, aspect in CANVASES.items():
        look_at, eye = camera_view(snap, VFOV_RAD, aspect, view=view, way=way)
        u, v, depth = canvas_coordinates(look_at, eye, must_show, aspect)
        bottom = PHONE_SHOWN if aspect < PHONE_ASPECT else 1.0
        off = (depth <= 0) | (u < MARGIN) | (u > 1 - MARGIN) | (v < MARGIN)
        off |= v > bottom - MARGIN
        if off.any():
            failures.append(
                f"{canvas}: {int(off.sum())} of {len(u)} points off, u {u.min():.2f}.."
                f"{u.max():.2f}, v {v.min():.2f}..{v.max():.2f} (free above {bottom:.2f})"
            )
        # and it fills the canvas: no speck in the middle of a projector's screen
        assert max(np.ptp(u), np.ptp(v) / bottom) > 0.3, canvas
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("desk", ["so100-gyro-axis", "so101-gyro-axis"])
def test_a_desk_arm_is_drawn_to_its_own_scale_not_a_metre_arms(desk):
    from gyrodemo.app.scene.framing import CUP_RADIUS_M, cup_size, gizmo_size, workspace
    from gyrodemo.app.scene.trail_look import TRAIL_DEV_RED_M, _deviation_colors, trail_red_m

    small, large = (Session(gd.scenario(name)).latest() for name in (desk, "wam7-gyro-axis"))
    # the trail turns red, and the gizmo is as long, at the same share of the view
    assert trail_red_m(large) == TRAIL_DEV_RED_M
    assert trail_red_m(small) < TRAIL_DEV_RED_M
    share = trail_red_m(small) / workspace(small)[1]
    assert share == pytest.approx(0.15) and share >= trail_red_m(large) / workspace(large)[1]
    assert gizmo_size(small) < 0.1 <= gizmo_size(large)
    assert gizmo_size(small) / workspace(small)[1] == pytest.approx(0.25)
    # the held cup is the desk arm's size, a metre arm's keeps 7 cm across
    assert cup_size(large)[0] == CUP_RADIUS_M and cup_size(small)[0] < 0.6 * CUP_RADIUS_M
    # a trail at the desk arm's red threshold is fully red
    red = _deviation_colors(np.array([trail_red_m(small)]), red_m=trail_red_m(small))
    assert tuple(red[0]) == STANDARD.trail_off


def test_the_view_search_runs_once_per_scene_and_again_when_the_goal_moves(monkeypatch):
    from gyrodemo.app.scene import framing

    searched = []
    search = framing._least_hiding_view

    def counted(snap, poses):
        searched.append(snap.goal.copy())
        return search(snap, poses)

    monkeypatch.setattr(framing, "_least_hiding_view", counted)
    monkeypatch.setattr(framing, "_VIEWS", {})
    snap = Session(gd.scenario("wam7-gyro-axis")).latest()
    first = view_direction(snap)
    again = view_direction(snap)  # a second build of the same scene (another tab, a reset)
    assert len(searched) == 1 and np.array_equal(first, again)
    again[:] = 0.0  # the caller's copy: the remembered view stays
    assert np.array_equal(view_direction(snap), first)
    moved = Session(gd.with_changes(gd.scenario("wam7-gyro-axis"), goal_position=(0.3, 0.3, 0.6)))
    view_direction(moved.latest())
    assert len(searched) == 2  # another goal: searched anew
    assert np.array_equal(view_direction(snap), first) and len(searched) == 2
