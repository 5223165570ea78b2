"""The arm's link poses are resent only when they moved enough to show."""

from __future__ import annotations

import math

import numpy as np

import gyrodemo as gd
from gyrodemo.app.live.kinematics import LinkPoser
from gyrodemo.app.scene.pose_deltas import POSE_STEP_M, POSE_STEP_RAD, SentPoses


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return 2.0 * np.arccos(np.clip(np.abs(np.sum(a * b, axis=1)), 0.0, 1.0))


def test_every_frame_is_sent_first_and_a_creeping_frame_once_it_has_moved_a_step() -> None:
    sent = SentPoses(2)
    wxyz = np.array([[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    position = np.zeros((2, 3))
    assert list(sent.due(wxyz, position)) == [0, 1]
    assert list(sent.due(wxyz, position)) == []
    creep = position.copy()
    sends = 0
    for _ in range(10):  # frame 1 creeps 0.3 steps a frame: resent at the 4th and 8th
        creep[1, 0] += 0.3 * POSE_STEP_M
        sends += len(sent.due(wxyz, creep))
        assert abs(sent.position[1, 0] - creep[1, 0]) <= POSE_STEP_M
    assert sends == 2
    half = POSE_STEP_RAD / 4.0  # a quaternion's angle is twice its half-angle
    turned = np.array([[math.cos(half), 0.0, 0.0, math.sin(half)], wxyz[1]])
    assert list(sent.due(turned, creep)) == []  # 0.5 step
    turned[0] = [math.cos(3 * half), 0.0, 0.0, math.sin(3 * half)]
    assert list(sent.due(turned, creep)) == [0]  # 1.5 steps


def test_a_wam_run_drawn_at_30_hz_stays_within_a_step_of_the_simulation() -> None:
    sc = gd.with_changes(gd.scenario("wam7-gyro-axis"), duration_s=6.0)
    robot = gd.load_robot(sc.robot)
    run = gd.simulate(sc, robot)
    poser = LinkPoser(robot)
    every = round(1.0 / 30.0 / sc.dt_s)
    sent, sends = None, []
    for q in run.q[::every]:
        wxyz, position = poser.poses(q)
        if sent is None:
            sent = SentPoses(len(wxyz))
        sends.append(len(sent.due(wxyz, position)))
        assert np.max(np.linalg.norm(sent.position - position, axis=1)) <= POSE_STEP_M
        assert np.max(_angle(sent.wxyz, wxyz)) <= POSE_STEP_RAD * (1 + 1e-9)
    assert sends[0] == len(wxyz)
    # the arm has settled by the last second: its frames need (almost) no messages
    assert run.metrics["time_to_goal_s"] < 4.0
    assert sum(sends[-30:]) <= 0.1 * 30 * len(wxyz)
