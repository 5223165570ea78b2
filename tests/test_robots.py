"""Robot models: the thesis's arms match the thesis, presets load, errors list names."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import gyrodemo as gd
from gyrodemo import arm_goal

# Table 3.1 (link 3 = link 2)
L1, L2 = 0.32, 0.21
M1, M2, M3 = 9.244, 3.529, 3.529
R1, R2, R3 = 0.16, 0.046, 0.046
I1, I2, I3 = 0.2097, 0.0206, 0.0206


def appendix_b_mass_matrix(q: np.ndarray) -> np.ndarray:
    """M(q) of the 3-DoF arm transcribed from the thesis's Appendix B.1 (Matlab output)."""
    q1, q2, q3 = q
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    s123, c123 = np.sin(q1 + q2 + q3), np.cos(q1 + q2 + q3)
    m11 = (
        I1
        + I2
        + I3
        + L1**2 * M2
        + L1**2 * M3
        + L2**2 * M3
        + M2 * R2**2
        + M3 * R3**2
        + R1**2 * M1
        + 2 * L1 * s1 * s12 * M2 * R2
        + 2 * L1 * c1 * c123 * M3 * R3
        + 2 * L1 * c1 * c12 * M2 * R2
        + 2 * L2 * s123 * s12 * M3 * R3
        + 2 * L2 * c123 * c12 * M3 * R3
        + 2 * L1 * L2 * s1 * s12 * M3
        + 2 * L1 * L2 * c1 * c12 * M3
        + 2 * L1 * s1 * s123 * M3 * R3
    )
    m12 = (
        I2
        + I3
        + L2**2 * M3
        + M2 * R2**2
        + M3 * R3**2
        + L1 * c1 * c12 * M2 * R2
        + L1 * L2 * s1 * s12 * M3
        + L1 * L2 * c1 * c12 * M3
        + L1 * c1 * c123 * M3 * R3
        + 2 * L2 * s123 * s12 * M3 * R3
        + 2 * L2 * c123 * c12 * M3 * R3
        + L1 * s1 * s123 * M3 * R3
        + L1 * s1 * s12 * M2 * R2
    )
    m13 = (
        I3
        + M3 * R3**2
        + L1 * c1 * c123 * M3 * R3
        + L2 * s123 * s12 * M3 * R3
        + L2 * c123 * c12 * M3 * R3
        + L1 * s1 * s123 * M3 * R3
    )
    m22 = (
        I2
        + I3
        + 2 * L2 * s123 * s12 * M3 * R3
        + 2 * L2 * c123 * c12 * M3 * R3
        + L2**2 * M3
        + M2 * R2**2
        + M3 * R3**2
    )
    m23 = I3 + L2 * s123 * s12 * M3 * R3 + L2 * c123 * c12 * M3 * R3 + M3 * R3**2
    m33 = M3 * R3**2 + I3
    return np.array([[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]])


def test_planar3_mass_matrix_is_appendix_b() -> None:
    robot = gd.load_robot("planar3")
    data = robot.model.createData()
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 3)
        M = pin.crba(robot.model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        assert np.allclose(M, appendix_b_mass_matrix(q), atol=1e-7)


def test_planar2_matches_table_3_1_and_has_no_gravity() -> None:
    robot = gd.load_robot("planar2")
    assert np.allclose(robot.ee_position(robot.q_home), [0.21, -0.32])
    data = robot.model.createData()
    q = np.array([0.3, -1.1])
    M = pin.crba(robot.model, data, q)
    m22 = I2 + M2 * R2**2
    m11 = I1 + I2 + M1 * R1**2 + M2 * (L1**2 + R2**2) + 2 * M2 * L1 * R2 * np.cos(q[1])
    assert M[1, 1] == pytest.approx(m22, abs=1e-7)
    assert M[0, 0] == pytest.approx(m11, abs=1e-7)
    assert np.allclose(pin.computeGeneralizedGravity(robot.model, data, q), 0.0)


def test_planar3_se2_start_pose() -> None:
    robot = gd.load_robot("planar3")
    q = np.array([-np.pi / 3, 2 * np.pi / 3, -np.pi / 3])
    pose = robot.ee_placement(q)
    assert np.allclose(pose.translation[:2], [0.475, -0.0953], atol=1e-3)
    assert np.arctan2(pose.rotation[1, 0], pose.rotation[0, 0]) == pytest.approx(0.0, abs=1e-9)


def test_wam7_reproduces_the_thesis_start_pose() -> None:
    robot = gd.load_robot("wam7")
    pose = robot.ee_placement(np.array([-3.11, 2.28, -1.44, 2.18, -0.91, 1.27, 2.10]))
    assert np.allclose(pose.translation, [-0.30, 0.30, -0.30], atol=0.006)
    angle = np.degrees(np.linalg.norm(pin.log3(pose.rotation)))
    assert angle < 0.5


def test_wam7_flange_is_60mm_beyond_the_wrist_centre() -> None:
    wrist = gd.load_robot("wam7")
    flange = wrist.with_ee_frame("flange")
    q = wrist.q_home
    d = flange.ee_placement(q).translation - wrist.ee_placement(q).translation
    assert np.linalg.norm(d) == pytest.approx(0.06, abs=1e-9)
    assert np.allclose(d / 0.06, wrist.ee_placement(q).rotation[:, 2])


def test_wam4_tool_point() -> None:
    robot = gd.load_robot("wam4")
    assert np.allclose(robot.ee_position(robot.q_home), [0.3393, 0.0, -0.3654], atol=1e-3)


@pytest.mark.parametrize("name", gd.robot_names())
def test_every_robot_loads_with_home_goal_and_geometry(name: str) -> None:
    robot = gd.load_robot(name)
    assert robot.q_home.shape == (robot.nq,)
    assert robot.default_goal.shape == (robot.task_dim,)
    assert len(robot.visual_model.geometryObjects) > 0
    # the default goal is not where the arm already is: 10 cm away, or on a desk arm
    # (the SO-ARM's chain is half a metre) an eighth of its reach
    reach = arm_goal.chain_length(robot.model, robot.q_home, robot.ee_frame_id)
    moved = np.linalg.norm(robot.ee_position(robot.q_home) - robot.default_goal)
    assert moved > min(0.1, reach / 8), (moved, reach)
    if gd.robots.ROBOT_SPECS[name].source == "assets":
        return  # the thesis's own start poses (the WAM's q0 lies past its URDF's limits)
    # an arm from example-robot-data starts inside its joint limits
    assert np.all(robot.q_home >= robot.model.lowerPositionLimit)
    assert np.all(robot.q_home <= robot.model.upperPositionLimit)


def test_example_robot_data_arms_have_meshes() -> None:
    for name in ("panda", "ur5", "xarm7"):
        robot = gd.load_robot(name)
        files = [g.meshPath for g in robot.visual_model.geometryObjects if g.meshPath]
        assert files, name
        assert all(f.endswith((".dae", ".stl", ".obj", ".STL", ".ply")) for f in files)


def test_panda_fingers_are_locked() -> None:
    assert gd.load_robot("panda").nq == 7


def test_unknown_robot_lists_valid_names() -> None:
    with pytest.raises(ValueError, match="valid robots: planar2, planar3, wam4, wam7"):
        gd.load_robot("nope")


def test_unknown_frame_lists_valid_frames() -> None:
    with pytest.raises(ValueError, match="wrist_center, flange"):
        gd.load_robot("wam7", ee_frame="hand")


def test_custom_urdf_loads() -> None:
    path = gd.load_robot("planar2").urdf_path
    robot = gd.load_robot(urdf=path, ee_frame="tip", gravity=False)
    assert robot.nq == 2 and robot.ee_frame == "tip"
    with pytest.raises(ValueError, match="not found"):
        gd.load_robot(urdf="/nonexistent.urdf")
