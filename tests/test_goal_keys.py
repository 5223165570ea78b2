"""The goal moved by keys: steps along the view, turns of the goal, the plane's arm kept in it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gyrodemo.app.scene.goal_keys import BIG_STEP_M, KEYS, STEP_M, View, moved

VIEW = View(position=np.array([-2.0, 0.0, 1.0]), look_at=np.zeros(3))  # looking along +x
GOAL = np.array([0.4, 0.1, 0.5])


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.acos(np.clip((np.trace(a.T @ b) - 1.0) / 2.0, -1.0, 1.0)))


@pytest.mark.parametrize(
    ("key", "direction"),
    [
        ("arrowright", (0.0, -1.0, 0.0)),  # looking along +x, the right is −y
        ("arrowleft", (0.0, 1.0, 0.0)),
        ("arrowup", (1.0, 0.0, 0.0)),  # away from the viewer, flat on the ground
        ("arrowdown", (-1.0, 0.0, 0.0)),
        ("pageup", (0.0, 0.0, 1.0)),
        ("pagedown", (0.0, 0.0, -1.0)),
    ],
)
def test_a_press_moves_the_goal_a_centimetre_along_the_view_and_shift_five(key, direction):
    for shift, step in ((False, STEP_M), (True, BIG_STEP_M)):
        goal, rotation = moved(GOAL, np.eye(3), key, shift, False, VIEW, "axis", planar=False)
        np.testing.assert_allclose(goal - GOAL, step * np.array(direction), atol=1e-12)
        np.testing.assert_array_equal(rotation, np.eye(3))


def test_the_view_from_above_and_behind_still_moves_the_goal_flat():
    view = View(position=np.array([1.0, 1.0, 3.0]), look_at=np.array([0.0, 0.0, 0.0]))
    goal, _ = moved(GOAL, np.eye(3), "arrowup", False, False, view, "axis", planar=False)
    step = goal - GOAL
    assert step[2] == 0.0 and np.linalg.norm(step) == pytest.approx(STEP_M)
    np.testing.assert_allclose(step / STEP_M, [-math.sqrt(0.5), -math.sqrt(0.5), 0.0])


def test_every_key_undoes_its_opposite():
    for a, b in (("arrowleft", "arrowright"), ("arrowup", "arrowdown"), ("pageup", "pagedown")):
        for turning in (False, True):
            pose = moved(GOAL, np.eye(3), a, True, turning, VIEW, "axis", planar=False)
            back = moved(*pose, b, True, turning, VIEW, "axis", planar=False)
            np.testing.assert_allclose(back[0], GOAL, atol=1e-12)
            np.testing.assert_allclose(back[1], np.eye(3), atol=1e-12)


def test_turning_turns_the_goal_five_degrees_a_press_and_fifteen_with_shift():
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    start = q * np.sign(np.linalg.det(q))
    for key in KEYS:
        for shift, degrees in ((False, 5.0), (True, 15.0)):
            goal, rotation = moved(GOAL, start, key, shift, True, VIEW, "axis", planar=False)
            np.testing.assert_array_equal(goal, GOAL)  # turning never moves it
            np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
            assert np.linalg.det(rotation) == pytest.approx(1.0)
            assert angle_deg(start, rotation) == pytest.approx(degrees)


def test_a_planar_arm_keeps_its_goal_in_its_plane_and_turns_only_about_its_normal():
    for key in ("pageup", "pagedown"):
        goal, _ = moved(GOAL, np.eye(3), key, False, False, VIEW, "angle", planar=True)
        np.testing.assert_array_equal(goal, GOAL)
    _, rotation = moved(GOAL, np.eye(3), "arrowright", False, True, VIEW, "angle", planar=True)
    np.testing.assert_allclose(rotation[:, 2], [0.0, 0.0, 1.0], atol=1e-12)  # still upright
    assert angle_deg(np.eye(3), rotation) == pytest.approx(5.0)
    for key in ("arrowup", "pageup"):  # no tilt for a planar pose
        _, rotation = moved(GOAL, np.eye(3), key, False, True, VIEW, "angle", planar=True)
        np.testing.assert_array_equal(rotation, np.eye(3))


def test_a_point_goal_has_nothing_to_turn():
    for key in KEYS:
        goal, rotation = moved(GOAL, np.eye(3), key, False, True, VIEW, "none", planar=False)
        np.testing.assert_array_equal(goal, GOAL)
        np.testing.assert_array_equal(rotation, np.eye(3))
