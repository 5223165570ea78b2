"""Which of these trails: the candidates are real runs, the class run draws one, and the
class can tell them apart on a projector."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from tools.marks import slow_but

import gyrodemo as gd
from gyrodemo.app.classroom import trail_question
from gyrodemo.app.classroom.candidate_trails import dashed
from gyrodemo.app.live.session import Session
from gyrodemo.app.scene import VFOV_RAD, camera_view

SCREEN_CANVAS = (896, 720)
"""The 3-D canvas Chromium reports on a 1280×720 screen (the control panel docked right)."""
APART_PX = 8.0
APART_SHARE = 0.6
"""Two candidates are apart when each lies 8 px from the other along 60 % of its length."""
NO_QUESTION = {
    "jaco2-gyro-axis",
    "so100-gyro-axis",
    "so101-gyro-axis",
    "so101-gyro-axis-kg0",
    "panda-gyro-axis",
    "panda-gyro-axis-kg0",
    "ur5-gyro-axis",
    "xarm7-gyro-axis",
    "xarm7-gyro-axis-kg0",
}
"""Offered scenarios where every k_p^g draws much the same trail on that screen (the arm
follows the line closely even without gyroscopic steering): the button says so."""
OFFERED = [name for name in gd.scenario_names() if trail_question.steers(gd.scenario(name))]


def distance_to_curve(points: np.ndarray, curve: np.ndarray) -> np.ndarray:
    """Each point's distance to the polyline ``curve`` (its nearest vertex, densely cut)."""
    s = np.linspace(0.0, 1.0, 20 * len(curve))
    u = np.linspace(0.0, 1.0, len(curve))
    dense = np.stack([np.interp(s, u, curve[:, k]) for k in range(curve.shape[1])], axis=1)
    return np.min(np.linalg.norm(points[:, None, :] - dense[None, :, :], axis=2), axis=1)


def screen_of(sc: gd.Scenario):
    """Pixels of the class camera on a 1280×720 screen, as written out here: points -> px.

    The camera the scene frames for that canvas at the run's start; three.js's perspective
    with world +z up on the screen.
    """
    width, height = SCREEN_CANVAS
    look_at, eye = camera_view(Session(sc).run_headless(0.0), VFOV_RAD, width / height)
    ahead = (look_at - eye) / np.linalg.norm(look_at - eye)
    right = np.cross(ahead, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, ahead)
    focal = 0.5 * height / math.tan(0.5 * VFOV_RAD)

    def project(points: np.ndarray) -> np.ndarray:
        rel = points - eye
        depth = rel @ ahead
        assert np.all(depth > 0.0)
        x, y = (rel @ right) / depth, (rel @ up) / depth
        return np.stack([0.5 * width + focal * x, 0.5 * height - focal * y], axis=1)

    return project


def along(curve: np.ndarray, n: int = 200) -> np.ndarray:
    """``n`` points evenly spaced along the length of the polyline ``curve``."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(curve, axis=0), axis=1))])
    at = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(at, s, curve[:, k]) for k in range(curve.shape[1])], axis=1)


@pytest.mark.parametrize("name", slow_but(OFFERED, "line-2dof", "wam7-gyro-axis"))
def test_every_offered_question_has_candidates_apart_on_a_1280x720_screen(name):
    sc = gd.scenario(name)
    if name in NO_QUESTION:
        with pytest.raises(trail_question.NoTrailQuestion, match="1280×720"):
            trail_question.candidates(sc)
        return
    found = trail_question.candidates(sc, rng=random.Random(0))
    assert len(found) >= 2
    project = screen_of(sc)
    screens = [project(c.trail) for c in found]
    width, height = SCREEN_CANVAS
    for i, a in enumerate(screens):
        for j, b in enumerate(screens):
            if i == j:
                continue
            samples = along(a)
            seen = (samples >= 0).all(axis=1) & (samples <= (width, height)).all(axis=1)
            apart = seen & (distance_to_curve(samples, b) >= APART_PX)
            share = float(np.mean(apart))
            assert share >= APART_SHARE, (found[i].k_pg, found[j].k_pg, share)


def test_the_writing_scenarios_offer_no_trail_question():
    for name in ("write", "write-planar"):
        assert not trail_question.steers(gd.scenario(name))
        with pytest.raises(trail_question.NoTrailQuestion, match="same word"):
            trail_question.candidates(gd.scenario(name))


def test_the_camera_projects_as_a_pinhole_with_z_up():
    camera = trail_question.Camera(np.zeros(3), np.array([-2.0, 0.0, 0.0]), VFOV_RAD, 896, 720)
    focal = 360.0 / math.tan(0.5 * VFOV_RAD)
    px = camera.project(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.0, -0.1, 0.0]]))
    assert np.allclose(px[0], (448.0, 360.0))
    assert np.allclose(px[1], (448.0, 360.0 - focal * 0.05))  # up is up on the screen
    assert np.allclose(px[2], (448.0 + focal * 0.05, 360.0))  # -y is to the right, seen from -x
    assert np.isnan(camera.project(np.array([[-3.0, 0.0, 0.0]]))).all()  # behind the eye


def test_separation_is_the_screen_distance_to_the_other_curve():
    camera = trail_question.Camera(np.zeros(3), np.array([-2.0, 0.0, 0.0]), VFOV_RAD, 896, 720)
    focal = 360.0 / math.tan(0.5 * VFOV_RAD)
    y = np.linspace(-0.2, 0.2, 50)
    low = np.column_stack([np.zeros(50), y, np.zeros(50)])
    high = low + [0.0, 0.0, 0.02]  # 0.02 m above, at 2 m: focal / 100 px
    sep = trail_question.separation_px([low, high], camera, points=40)
    assert set(sep) == {(0, 1), (1, 0)} and sep[(0, 1)].shape == (40,)
    assert np.allclose(sep[(0, 1)], focal * 0.01) and np.allclose(sep[(1, 0)], focal * 0.01)
    assert trail_question.apart(low, high, camera) == (focal * 0.01 >= trail_question.APART_PX)
    # a curve on the other along its first half, 0.05 m above it along the second
    bent = low.copy()
    bent[25:, 2] = 0.05
    d = trail_question.separation_px([low, bent], camera, points=41)[(0, 1)]
    assert np.allclose(d[:20], 0.0) and np.allclose(d[25:], focal * 0.025)
    assert trail_question.apart_share(low, bent, camera) < trail_question.APART_SHARE


@pytest.mark.parametrize("name", slow_but(["line-2dof", "wam7-gyro-axis"], "line-2dof"))
def test_the_class_run_draws_the_right_trail_and_not_the_others(name):
    sc = gd.scenario(name)
    found = trail_question.candidates(sc, rng=random.Random(3))
    question = trail_question.question(sc, found)
    assert 2 <= len(found) <= 3 and [c.label for c in found] == list("ABC")[: len(found)]
    assert question.answers == tuple(f"Trail {c.label}" for c in found)
    right = found[question.correct]
    assert right.k_pg == sc.k_pg
    # the live session's run from the start (as Reveal plays it) lies on the right curve
    session = Session(sc)
    trail = session.run_headless(trail_question.RUN_S).main.trail[:, :3]
    assert np.max(distance_to_curve(trail, right.trail)) < 2e-3
    camera = trail_question.class_camera(sc)
    for other in found:
        if other is not right:
            assert trail_question.apart(trail, other.trail, camera)


def test_more_gyroscopic_steering_keeps_the_trail_nearer_the_path():
    sc = gd.scenario("circle-3dof")
    found = trail_question.candidates(sc)
    path = Session(sc).run_headless(0.1).path

    def worst(c):
        return float(np.max(distance_to_curve(c.trail, path)))

    by_gain = sorted(found, key=lambda c: c.k_pg)
    assert [c.k_pg for c in by_gain] == [0.0, sc.k_pg / 4, sc.k_pg]  # the nearest apart
    # the more gyroscopic steering, the closer to the path: the lesson's answer
    deviations = [worst(c) for c in by_gain]
    assert deviations[0] > deviations[1] > 1.5 * deviations[2]


def test_a_scenario_without_a_path_has_no_trail_question():
    with pytest.raises(trail_question.NoTrailQuestion, match="follows no path"):
        trail_question.candidates(gd.scenario("joint-gyro"))


@pytest.mark.slow
def test_the_shuffle_moves_the_right_answer():
    sc = gd.scenario("line-2dof")
    camera = trail_question.class_camera(sc)
    places: set[int] = set()
    for seed in range(8):  # (each seed runs the candidates: stop once it has moved)
        found = trail_question.candidates(sc, rng=random.Random(seed), camera=camera)
        places.add(trail_question.question(sc, found).correct)
        if len(places) > 1:
            break
    assert len(places) > 1


def test_dashes_follow_the_curve_with_gaps_between_them():
    curve = np.column_stack([np.linspace(0, 0.24, 50), np.zeros(50), np.zeros(50)])
    segments = dashed(curve, dash_m=0.03, gap_m=0.02)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    assert np.allclose(lengths, 0.03) and len(segments) == 5
    assert np.allclose(segments[1, 0, 0] - segments[0, 1, 0], 0.02)  # a gap between dashes
    assert np.allclose(segments[:, :, 1:], 0.0)  # on the curve
