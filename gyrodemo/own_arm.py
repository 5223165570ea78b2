"""The operator's own arm: a URDF given on the command line or in a scenario file.

:func:`register_arm` checks the file (:mod:`gyrodemo.urdf_arm`), derives a start inside the
joint limits and a goal (:mod:`gyrodemo.arm_goal`), and adds the arm to the presets under
a name of its own, so that a scenario names it as it names a shipped arm. Registration is
per process: a worker process started afterwards takes the registered arms with it
(:func:`registered` in the parent, :func:`adopt` in the worker).

The files are trusted: they come from whoever starts the program, never from a client.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from gyrodemo import arm_goal
from gyrodemo.messages import quote
from gyrodemo.robots import ROBOT_SPECS, RobotSpec
from gyrodemo.urdf_arm import InvalidArm, build_models, check_arm

_lock = threading.Lock()
_SHIPPED = frozenset(ROBOT_SPECS)


def _name_for(urdf: Path, name: str | None) -> str:
    base = name or urdf.stem
    base = re.sub(r"[^A-Za-z0-9_-]+", "-", base).strip("-")[:40] or "arm"
    return f"{base}-own" if base in _SHIPPED else base


def register_arm(
    urdf: str | Path,
    *,
    ee_frame: str | None = None,
    package_dirs: Sequence[str | Path] = (),
    home: Sequence[float] | None = None,
    lock_joints: Sequence[str] = (),
    gravity: bool = True,
    name: str | None = None,
) -> str:
    """Check a URDF as an arm and add it to the robots; return the name it goes by.

    Args:
        urdf: The URDF file.
        ee_frame: The frame to steer (default: the model's last frame).
        package_dirs: Where ``package://`` mesh paths resolve (default: the URDF's folder
            and the one above it).
        home: The start configuration (default: zero, moved into the joint limits).
        lock_joints: Joints held at zero (a gripper's, to keep one chain).
        gravity: False for an arm on a horizontal plane (no gravity).
        name: The name to go by (default: the file's stem; ``-own`` is added when a
            shipped arm has that name).

    Raises:
        InvalidArm: The file is missing, not a fixed-base serial arm, or lacks masses; the
            frame is not in it; the home pose has the wrong length or lies outside the
            joint limits. The message says which.

    """
    path = Path(urdf).expanduser().resolve()
    if not path.is_file():
        raise InvalidArm(f"URDF file not found: {path}")
    dirs = tuple(str(Path(d).expanduser().resolve()) for d in package_dirs) or (
        str(path.parent),
        str(path.parent.parent),
    )
    model, _ = build_models(path, dirs, tuple(lock_joints))
    check_arm(model, path.name)
    frames = [f.name for f in model.frames]
    frame = ee_frame or frames[-1]
    if frame not in frames:
        raise InvalidArm(
            f"{path.name}: no frame {quote(frame)} to steer; its frames: {', '.join(frames[1:])}"
        )
    q_home = _checked_home(model, home, path.name)
    frame_id = model.getFrameId(frame)
    _, goal = arm_goal.goal_keeping_axis(model, q_home, frame_id)
    label = _name_for(path, name)
    spec = RobotSpec(
        urdf=str(path),
        source="file",
        ee_frames=(frame,),
        q_home=tuple(float(v) for v in q_home),
        default_goal=tuple(float(v) for v in goal),
        gravity=gravity,
        lock_joints=tuple(lock_joints),
        description=f"your arm: {path.name}",
        label=label,
        package_dirs=dirs,
    )
    with _lock:
        ROBOT_SPECS[label] = spec
    return label


def _checked_home(model: pin.Model, home: Sequence[float] | None, source: str) -> np.ndarray:
    q = arm_goal.start_within_limits(model, None if home is None else np.asarray(home, float))
    if q.shape != (model.nq,):
        raise InvalidArm(f"{source}: the home pose needs {model.nq} angles (one per joint)")
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    for i in range(model.nq):
        if not lower[i] <= q[i] <= upper[i]:
            raise InvalidArm(
                f"{source}: home angle {q[i]:g} of joint {quote(model.names[i + 1])} lies "
                f"outside its limits [{lower[i]:g}, {upper[i]:g}]"
            )
    return q


def registered() -> dict[str, RobotSpec]:
    """The arms registered in this process (to hand to a worker process)."""
    with _lock:
        return {k: v for k, v in ROBOT_SPECS.items() if v.source == "file"}


def adopt(specs: Mapping[str, RobotSpec]) -> None:
    """In a worker process: take the arms its parent registered."""
    with _lock:
        for name, spec in specs.items():
            if name not in _SHIPPED:
                ROBOT_SPECS[name] = spec


def forget(name: str) -> None:
    """Remove a registered arm (tests; a shipped arm cannot be removed)."""
    with _lock:
        if name not in _SHIPPED:
            ROBOT_SPECS.pop(name, None)
