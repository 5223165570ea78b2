"""A URDF read as a fixed-base serial arm, or refused with the reason; goals derived from it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import gyrodemo as gd
from gyrodemo import arm_goal
from gyrodemo.urdf_arm import InvalidArm, build_models, check_arm, normalised_urdf


def link(name: str, mass: float = 1.0) -> str:
    inertial = (
        f'<inertial><mass value="{mass}"/><origin xyz="0 0 0.1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
        if mass
        else ""
    )
    return f'<link name="{name}">{inertial}</link>'


def joint(name: str, parent: str, child: str, kind: str = "revolute") -> str:
    limit = '<limit lower="-2" upper="2" effort="10" velocity="1"/>' if kind == "revolute" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>{limit}</joint>'
    )


def write(tmp_path, body: str):
    path = tmp_path / "arm.urdf"
    path.write_text(f'<robot name="arm">{body}</robot>')
    return path


def two_links(kind: str = "revolute") -> str:
    return (
        link("base", 0)
        + link("a")
        + link("b")
        + joint("j1", "base", "a", kind)
        + joint("j2", "a", "b", kind)
    )


def test_a_serial_arm_loads_and_steers_its_last_frame(tmp_path) -> None:
    robot = gd.load_robot(urdf=write(tmp_path, two_links()), gravity=False)
    assert robot.nq == robot.nv == 2
    assert robot.ee_frame == "b"


def test_a_continuous_joint_is_one_angle_as_a_revolute_joint_without_limits(tmp_path) -> None:
    model, _ = build_models(write(tmp_path, two_links("continuous")), ())
    assert model.nq == model.nv == 2  # Pinocchio alone would give each joint (cos, sin)
    assert np.all(model.upperPositionLimit >= 4 * np.pi - 1e-9)


def test_a_joint_named_as_a_link_is_renamed_and_can_be_locked(tmp_path) -> None:
    body = two_links() + link("jaw") + joint("jaw", "b", "jaw")
    text, renamed = normalised_urdf(write(tmp_path, body).read_text())
    assert renamed == {"jaw": "jaw_joint"}
    model, _ = build_models(write(tmp_path, body), (), lock_joints=("jaw",))
    assert model.nq == 2 and list(model.names[1:]) == ["j1", "j2"]


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (link("base", 0) + link("a") + joint("j1", "base", "a", "floating"), "not a fixed-base"),
        (two_links() + link("c") + joint("j3", "a", "c"), "not a serial arm: joint 'j3' branches"),
        (link("base", 0) + link("a", 0) + joint("j1", "base", "a"), "has no mass"),
        (link("base", 0) + link("a") + joint("j1", "base", "a", "fixed"), "no moving joint"),
    ],
)
def test_what_is_not_a_steerable_arm_is_refused_with_the_reason(tmp_path, body, message) -> None:
    with pytest.raises(InvalidArm, match=message):
        gd.load_robot(urdf=write(tmp_path, body))


def test_a_frame_the_urdf_lacks_is_refused_naming_its_frames(tmp_path) -> None:
    with pytest.raises(ValueError, match="unknown end-effector frame 'hand'.*b"):
        gd.load_robot(urdf=write(tmp_path, two_links()), ee_frame="hand")


def test_a_file_that_is_not_a_urdf_is_refused(tmp_path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text("<robot><link")
    with pytest.raises(InvalidArm, match="does not parse"):
        build_models(path, ())


@pytest.mark.parametrize("name", ["ur3", "jaco2", "so100", "z1"])
def test_the_derived_goal_keeps_the_tool_axis_and_the_limits(name: str) -> None:
    robot = gd.load_robot(name)
    model, frame = robot.model, robot.ee_frame_id
    rng = np.random.default_rng(1)
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    for _ in range(5):
        start = np.clip(robot.q_home + rng.uniform(-0.2, 0.2, robot.nq), lower, upper)
        q_goal, goal = arm_goal.goal_keeping_axis(model, start, frame)
        data = model.createData()
        pin.framesForwardKinematics(model, data, start)
        axis = data.oMf[frame].rotation[:, 2].copy()
        pin.framesForwardKinematics(model, data, q_goal)
        assert np.allclose(data.oMf[frame].rotation[:, 2], axis, atol=1e-6)
        assert np.allclose(data.oMf[frame].translation, goal)
        assert np.all(q_goal >= lower) and np.all(q_goal <= upper)
        assert np.linalg.norm(goal - robot.ee_position(start)) > 0.03  # it moved


def test_the_scaled_gains_are_the_ur5_demo_s_on_the_ur5() -> None:
    ur5 = gd.load_robot("ur5")
    size = arm_goal.arm_size(ur5.model, ur5.q_home, ur5.ee_frame_id)
    assert size.mass_kg == pytest.approx(arm_goal.REFERENCE_MASS_KG, rel=1e-3)
    assert size.reach_m == pytest.approx(arm_goal.REFERENCE_REACH_M, rel=1e-3)
    sc = gd.scenario("ur5-gyro-axis")
    gains = arm_goal.scaled_gains(size)
    for key in ("K_p", "gamma", "C_d", "k_pg", "k_og"):
        assert gains[key] == pytest.approx(getattr(sc, key), rel=2e-3), key


def test_every_shipped_arm_passes_the_arm_checks() -> None:
    for name in gd.robot_names():
        check_arm(gd.load_robot(name).model, name)
