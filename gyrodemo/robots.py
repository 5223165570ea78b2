"""Robot models: the thesis's arms shipped in ``assets/`` and arms from example-robot-data.

A :class:`Robot` bundles a Pinocchio model, its visual geometry, the end-effector frame
the controller acts on, a home configuration and a default goal. ``load_robot`` is the one
way to get one, by preset name or from any URDF.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from gyrodemo.messages import quote
from gyrodemo.resources import example_robot_data_dir, robots_dir
from gyrodemo.urdf_arm import build_models, check_arm


@dataclasses.dataclass(frozen=True)
class RobotSpec:
    """How to build one preset robot."""

    urdf: str
    """URDF path, relative to assets/robots or to example-robot-data's robots/ folder."""
    source: str
    """``"assets"``, ``"erd"`` (example-robot-data) or ``"file"`` (an operator's own URDF,
    ``urdf`` an absolute path; see :mod:`gyrodemo.own_arm`)."""
    ee_frames: tuple[str, ...]
    """Selectable end-effector frames; the first is the default."""
    q_home: tuple[float, ...]
    default_goal: tuple[float, ...]
    """Default goal position (world frame, metres)."""
    planar: bool = False
    gravity: bool = True
    lock_joints: tuple[str, ...] = ()
    description: str = ""
    label: str = ""
    """A short name for menus ("WAM 7"); '' = the preset's name."""
    package_dirs: tuple[str, ...] = ()
    """``"file"`` only: where ``package://`` mesh paths resolve."""


_PI = float(np.pi)

ROBOT_SPECS: dict[str, RobotSpec] = {
    "planar2": RobotSpec(
        urdf="planar2.urdf",
        source="assets",
        ee_frames=("tip",),
        q_home=(-_PI / 2, _PI / 2),
        default_goal=(0.39, 0.204),
        planar=True,
        gravity=False,
        description="2-DoF horizontal planar arm of the thesis (Table 3.1)",
        label="2-DoF arm",
    ),
    "planar3": RobotSpec(
        urdf="planar3.urdf",
        source="assets",
        ee_frames=("tip",),
        q_home=(-_PI / 3, 2 * _PI / 3, -_PI / 3),
        default_goal=(0.0475, 0.3),
        planar=True,
        gravity=False,
        description="3-DoF horizontal planar arm of the thesis (link 3 = link 2)",
        label="3-DoF arm",
    ),
    "wam4": RobotSpec(
        urdf="wam4.urdf",
        source="assets",
        ee_frames=("tool",),
        q_home=(0.0, 0.52 * _PI, 0.0, 0.72 * _PI),
        default_goal=(0.2, -0.5, 0.5),
        description="4-DoF Barrett WAM, shoulder base frame, 0.35 m blank forearm tool",
        label="WAM 4",
    ),
    "wam7": RobotSpec(
        urdf="wam7.urdf",
        source="assets",
        ee_frames=("wrist_center", "flange", "pen"),
        q_home=(-3.11, 2.28, -1.44, 2.18, -0.91, 1.27, 2.10),
        default_goal=(-0.5, -0.5, 0.2),
        description="7-DoF Barrett WAM, shoulder base frame, end point at the wrist centre",
        label="WAM 7",
    ),
    "panda": RobotSpec(
        urdf="panda_description/urdf/panda.urdf",
        source="erd",
        ee_frames=("panda_hand_tcp", "panda_hand", "panda_link8"),
        q_home=(0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
        default_goal=(0.3, 0.4, 0.6),
        lock_joints=("panda_finger_joint1", "panda_finger_joint2"),
        description="Franka Emika Panda (example-robot-data meshes)",
        label="Panda",
    ),
    "ur5": RobotSpec(
        urdf="ur_description/urdf/ur5_robot.urdf",
        source="erd",
        ee_frames=("tool0", "ee_link"),
        q_home=(0.0, -1.571, 1.571, -1.571, -1.571, 0.0),
        default_goal=(0.5, 0.4, 0.5),
        description="Universal Robots UR5 (example-robot-data meshes)",
        label="UR5",
    ),
    "xarm7": RobotSpec(
        urdf="xarm_description/urdf/xarm7.urdf",
        source="erd",
        ee_frames=("link_eef",),
        q_home=(0.0, 0.0, 0.0, 0.8, 0.0, 0.8, 0.0),
        default_goal=(0.4, 0.35, 0.35),
        description="UFACTORY xArm7 (example-robot-data meshes)",
        label="xArm7",
    ),
    "ur3": RobotSpec(
        urdf="ur_description/urdf/ur3_robot.urdf",
        source="erd",
        ee_frames=("tool0", "ee_link"),
        q_home=(0.0, -1.571, 1.571, -1.571, -1.571, 0.0),
        default_goal=(0.149, 0.21, 0.253),
        description="Universal Robots UR3 (example-robot-data meshes)",
        label="UR3",
    ),
    "ur10": RobotSpec(
        urdf="ur_description/urdf/ur10_robot.urdf",
        source="erd",
        ee_frames=("tool0", "ee_link"),
        q_home=(0.0, -1.571, 1.571, -1.571, -1.571, 0.0),
        default_goal=(0.377, 0.393, 0.486),
        description="Universal Robots UR10 (example-robot-data meshes)",
        label="UR10",
    ),
    "jaco2": RobotSpec(
        urdf="kinova_description/robots/kinova.urdf",
        source="erd",
        ee_frames=("j2s6s200_end_effector", "j2s6s200_link_6"),
        q_home=(0.0, 2.9, 1.3, -2.07, 1.4, 0.0),
        default_goal=(-0.363, -0.226, 0.622),
        description="Kinova Jaco 2, 6-DoF (j2s6s200; example-robot-data meshes)",
        label="Jaco 2",
    ),
    "z1": RobotSpec(
        urdf="z1_description/urdf/z1.urdf",
        source="erd",
        ee_frames=("gripperStator", "link06"),
        q_home=(0.0, 1.5, -1.0, -0.5, 0.0, 0.0),
        default_goal=(0.227, 0.124, 0.329),
        lock_joints=("jointGripper",),
        description="Unitree Z1, gripper locked (example-robot-data meshes)",
        label="Z1",
    ),
    "so100": RobotSpec(
        urdf="so_arm_description/urdf/so100.urdf",
        source="erd",
        ee_frames=("gripper", "jaw"),
        q_home=(0.0, 1.6, -1.6, -0.342, 1.571),
        default_goal=(0.097, -0.222, 0.235),
        lock_joints=("gripper",),
        description="SO-ARM100 (SO-100), a low-cost teaching arm, jaw locked (example-robot-data)",
        label="SO-100",
    ),
    "so101": RobotSpec(
        urdf="so_arm_description/urdf/so101.urdf",
        source="erd",
        ee_frames=("gripper_frame_link", "gripper_link"),
        q_home=(0.0, 0.0, 0.0, 1.57, 0.0),
        default_goal=(0.189, -0.079, 0.045),
        lock_joints=("gripper",),
        description="SO-ARM101 (SO-101), the SO-100's successor, jaw locked (example-robot-data)",
        label="SO-101",
    ),
}


def robot_names() -> list[str]:
    """Names of every preset robot, in display order."""
    return list(ROBOT_SPECS)


@dataclasses.dataclass
class Robot:
    """A fixed-base arm: Pinocchio model, visual geometry and what the controller needs.

    Attributes:
        name: Preset name, or the URDF file stem for a custom robot.
        model: Pinocchio kinematic and dynamic model (gravity already set).
        visual_model: Visual geometry for drawing (may hold meshes or primitives).
        ee_frame: Name of the frame the controller steers.
        ee_frames: Every frame offered as an end effector.
        q_home: Home configuration (nq,).
        default_goal: Default goal position (2 for planar arms, else 3), world frame, metres.
        planar: True for the horizontal planar arms: the task is (x, y) [and θ].
        urdf_path: The URDF the model came from.
        package_dirs: Directories handed to Pinocchio to resolve ``package://`` meshes.
        description: One line for lists and the GUI.

    """

    name: str
    model: pin.Model
    visual_model: pin.GeometryModel
    ee_frame: str
    ee_frames: tuple[str, ...]
    q_home: np.ndarray
    default_goal: np.ndarray
    planar: bool
    urdf_path: Path
    package_dirs: tuple[str, ...]
    description: str = ""

    @property
    def ee_frame_id(self) -> int:
        """Pinocchio frame index of the end effector."""
        return self.model.getFrameId(self.ee_frame)

    @property
    def nq(self) -> int:
        """Configuration dimension."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Velocity (and torque) dimension."""
        return self.model.nv

    @property
    def task_dim(self) -> int:
        """Dimension of the position task: 2 for planar arms, else 3."""
        return 2 if self.planar else 3

    @property
    def has_gravity(self) -> bool:
        """True when the model's gravity is non-zero."""
        return bool(np.linalg.norm(self.model.gravity.linear) > 0.0)

    def ee_placement(self, q: np.ndarray) -> pin.SE3:
        """World placement of the end-effector frame at ``q`` (``T_world_ee``)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        return data.oMf[self.ee_frame_id].copy()

    def ee_position(self, q: np.ndarray) -> np.ndarray:
        """End-effector position at ``q``: (x, y) for planar arms, else (x, y, z)."""
        return self.ee_placement(q).translation[: self.task_dim].copy()

    def with_ee_frame(self, frame: str) -> Robot:
        """The same robot steering another frame (must be one of ``ee_frames``)."""
        _check_frame(self.model, frame, self.ee_frames)
        return dataclasses.replace(self, ee_frame=frame)


def _check_frame(model: pin.Model, frame: str, offered: Sequence[str]) -> None:
    valid = [f.name for f in model.frames]
    if frame not in valid:
        raise ValueError(
            f"unknown end-effector frame {quote(frame)}; offered frames: {', '.join(offered)}; "
            f"all frames of the model: {', '.join(valid)}"
        )


def load_robot(
    name: str | None = None,
    *,
    urdf: str | Path | None = None,
    ee_frame: str | None = None,
    package_dirs: Sequence[str | Path] = (),
    q_home: Sequence[float] | None = None,
    gravity: bool = True,
) -> Robot:
    """Load a preset robot by name, or any fixed-base arm from a URDF.

    Args:
        name: A preset (``gyrodemo.robot_names()``), e.g. ``"wam7"`` or ``"panda"``.
        urdf: Path to a URDF file instead of a preset.
        ee_frame: End-effector frame; for presets defaults to the first offered frame,
            for a URDF to the last frame of the model.
        package_dirs: Where to resolve ``package://`` mesh paths of a custom URDF.
        q_home: Home configuration of a custom URDF (default: Pinocchio's neutral).
        gravity: Custom URDF only: False models a horizontal arm (no gravity).

    Returns:
        The robot, with its end-effector frame, home configuration and default goal.

    Raises:
        ValueError: Unknown preset name or frame; the message lists the valid names.

    """
    if (name is None) == (urdf is None):
        raise ValueError("give exactly one of a preset name or urdf=PATH")
    if urdf is not None:
        return _load_custom(Path(urdf), ee_frame, package_dirs, q_home, gravity)
    if name not in ROBOT_SPECS:
        raise ValueError(f"unknown robot {quote(name)}; valid robots: {', '.join(ROBOT_SPECS)}")
    return _load_preset(name, ee_frame)


@functools.lru_cache(maxsize=32)
def _build_models(urdf_path: str, package_dirs: tuple[str, ...], lock: tuple[str, ...]):
    model, visual = build_models(Path(urdf_path), package_dirs, lock)
    check_arm(model, Path(urdf_path).name)
    return model, visual


def _load_preset(name: str, ee_frame: str | None) -> Robot:
    spec = ROBOT_SPECS[name]
    if spec.source == "assets":
        urdf_path = robots_dir() / spec.urdf
        package_dirs: tuple[str, ...] = (str(robots_dir()),)
    elif spec.source == "file":
        urdf_path = Path(spec.urdf)
        package_dirs = spec.package_dirs
    else:
        erd = example_robot_data_dir()
        urdf_path = erd / "robots" / spec.urdf
        package_dirs = (str(erd.parent),)
    model, visual = _build_models(str(urdf_path), package_dirs, spec.lock_joints)
    model = model.copy()
    if not spec.gravity:
        model.gravity.linear = np.zeros(3)
    frame = ee_frame or spec.ee_frames[0]
    _check_frame(model, frame, spec.ee_frames)
    if frame not in spec.ee_frames:
        raise ValueError(
            f"unknown end-effector frame {frame!r}; valid: {', '.join(spec.ee_frames)}"
        )
    robot = Robot(
        name=name,
        model=model,
        visual_model=visual,
        ee_frame=frame,
        ee_frames=spec.ee_frames,
        q_home=np.array(spec.q_home, dtype=float),
        default_goal=np.array(spec.default_goal, dtype=float),
        planar=spec.planar,
        urdf_path=urdf_path,
        package_dirs=package_dirs,
        description=spec.description,
    )
    return robot


def _load_custom(
    urdf_path: Path,
    ee_frame: str | None,
    package_dirs: Sequence[str | Path],
    q_home: Sequence[float] | None,
    gravity: bool,
) -> Robot:
    if not urdf_path.is_file():
        raise ValueError(f"URDF file not found: {urdf_path}")
    dirs = tuple(str(p) for p in package_dirs) or (str(urdf_path.parent),)
    model, visual = _build_models(str(urdf_path), dirs, ())
    model = model.copy()
    if not gravity:
        model.gravity.linear = np.zeros(3)
    frames = tuple(f.name for f in model.frames)
    frame = ee_frame or frames[-1]
    _check_frame(model, frame, frames)
    home = pin.neutral(model) if q_home is None else np.asarray(q_home, dtype=float)
    if home.shape != (model.nq,):
        raise ValueError(f"q_home must have {model.nq} entries, got {home.shape}")
    robot = Robot(
        name=urdf_path.stem,
        model=model,
        visual_model=visual,
        ee_frame=frame,
        ee_frames=(frame,),
        q_home=home,
        default_goal=np.zeros(3),
        planar=False,
        urdf_path=urdf_path,
        package_dirs=dirs,
        description=f"custom URDF {urdf_path.name}",
    )
    robot.default_goal = robot.ee_position(home) + np.array([0.1, 0.1, -0.1])
    return robot
