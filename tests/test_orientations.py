"""The orientation-mode contract: every registered mode meets it, whatever its module.

Each mode's compiled torque must be the negative gradient of its own potential, its ω̄
must lower that potential, a dragged gizmo frame must round-trip through the mode, and
the controller must refuse a mode the arm cannot take, naming the ones it can.
"""

from __future__ import annotations

import importlib

import numpy as np
import pinocchio as pin
import pytest

import gyrodemo as gd
from gyrodemo import orientations
from gyrodemo.law.compose import step_kernel
from gyrodemo.orientations.base import OrientationGoal

KINDS = orientations.orientation_kinds()


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    return pin.exp3(rng.normal(size=3))


def torque_and_omega_bar(kind: str, R: np.ndarray, goal: OrientationGoal, gamma: float):
    """The mode's compiled part, run alone: (APE torque, ω̄)."""
    module = importlib.import_module(type(orientations.orientation_mode(kind)).__module__)
    omega_bar, torque = np.zeros(3), np.zeros(3)
    module.orientation(
        gamma, goal.rotation.ravel(), goal.axis, np.ascontiguousarray(R), omega_bar, torque
    )
    return torque, omega_bar


@pytest.mark.parametrize("kind", KINDS)
def test_each_mode_s_torque_is_minus_the_gradient_of_its_potential(kind: str) -> None:
    # dÛ/dt = −τ·ω for R turning at ω (world frame): the torque does the potential's work
    mode = orientations.orientation_mode(kind)
    rng = np.random.default_rng(1)
    for _ in range(20):
        R, R_goal = random_rotation(rng), random_rotation(rng)
        axis = rng.normal(size=3)
        goal = OrientationGoal(R_goal, axis / np.linalg.norm(axis), 0.3)
        tau, _ = torque_and_omega_bar(kind, R, goal, gamma=2.5)
        omega = rng.normal(size=3)
        h = 1e-6
        rate = (
            mode.potential(pin.exp3(h * omega) @ R, goal, 2.5)
            - mode.potential(pin.exp3(-h * omega) @ R, goal, 2.5)
        ) / (2 * h)
        assert rate == pytest.approx(-tau @ omega, abs=1e-7)


@pytest.mark.parametrize("kind", [k for k in KINDS if orientations.orientation_mode(k).steers])
def test_turning_along_omega_bar_lowers_the_potential(kind: str) -> None:
    mode = orientations.orientation_mode(kind)
    rng = np.random.default_rng(2)
    for _ in range(20):
        R, R_goal = random_rotation(rng), random_rotation(rng)
        goal = OrientationGoal(R_goal, R_goal[:, 2].copy(), 0.0)
        _, omega_bar = torque_and_omega_bar(kind, R, goal, gamma=1.0)
        if np.linalg.norm(omega_bar) < 1e-6:
            continue
        before = mode.potential(R, goal, 1.0)
        after = mode.potential(pin.exp3(1e-4 * omega_bar) @ R, goal, 1.0)
        assert after < before


@pytest.mark.parametrize("kind", KINDS)
def test_a_dragged_frame_round_trips_through_the_mode(kind: str) -> None:
    mode = orientations.orientation_mode(kind)
    rng = np.random.default_rng(3)
    R_goal = random_rotation(rng)
    goal = OrientationGoal(R_goal, R_goal[:, 1].copy(), 0.7)
    frame = mode.frame(goal)
    assert np.allclose(frame.T @ frame, np.eye(3), atol=1e-12)
    set_by_drag = mode.from_frame(frame)
    if mode.goal_kind == "rotation":
        assert np.allclose(set_by_drag.rotation, R_goal)
    if mode.goal_kind == "axis":
        assert np.allclose(set_by_drag.axis, goal.axis)
    if mode.goal_kind == "angle":
        assert set_by_drag.theta == pytest.approx(0.7)
    if mode.goal_kind == "none":
        assert set_by_drag == type(set_by_drag)()


@pytest.mark.parametrize("kind", KINDS)
def test_an_arm_refuses_a_mode_it_cannot_take_and_names_those_it_can(kind: str) -> None:
    mode = orientations.orientation_mode(kind)
    for robot, takes in (("planar3", mode.planar_arms), ("wam7", mode.spatial_arms)):
        base = "circle-3dof" if robot == "planar3" else "wam7-gyro-axis"
        sc = gd.with_changes(gd.scenario(base), orientation=kind)
        if takes:
            gd.Controller(gd.load_robot(robot), sc)
        else:
            with pytest.raises(ValueError, match="orientation"):
                gd.Controller(gd.load_robot(robot), sc)
    assert kind in orientations.modes_for(planar=True) + orientations.modes_for(planar=False)


def test_every_combination_compiles_to_one_cached_step() -> None:
    parts = (
        "gyrodemo.paths.line",
        "gyrodemo.orientations.full",
        "gyrodemo.ape.quadratic",
        "gyrodemo.gains.constant",
    )
    first = step_kernel(*parts)
    assert step_kernel(*parts) is first
    other = step_kernel("gyrodemo.paths.circle", *parts[1:])
    assert other is not first


@pytest.mark.parametrize("kind", KINDS)
def test_each_mode_returns_its_squared_error_for_the_orientation_ape_s_shape(kind: str) -> None:
    # s² = 2Û_o/γ: what the law reshapes (gyrodemo.orientations.shape); −1 with no Û_o
    mode = orientations.orientation_mode(kind)
    module = importlib.import_module(type(mode).__module__)
    rng = np.random.default_rng(5)
    for _ in range(10):
        R, R_goal = random_rotation(rng), random_rotation(rng)
        axis = rng.normal(size=3)
        goal = OrientationGoal(R_goal, axis / np.linalg.norm(axis), 0.3)
        s2 = module.orientation(
            2.0, R_goal.ravel(), goal.axis, np.ascontiguousarray(R), np.zeros(3), np.zeros(3)
        )
        if mode.angle_in_task or not mode.steers:
            assert s2 == -1.0
        else:
            assert s2 == pytest.approx(2.0 * mode.potential(R, goal, 2.0) / 2.0, rel=1e-12)
            assert 0.0 <= s2 <= 4.0
