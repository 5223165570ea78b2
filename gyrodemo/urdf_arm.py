"""A URDF read as a fixed-base serial arm, or refused with the reason.

The controller steers chains of one-degree-of-freedom joints fixed to the world: what a
URDF says is turned into a Pinocchio model, and anything else is refused with a message
that names what is wrong (a floating or planar base, a branch, a frame the file lacks,
a link without mass). Two things a URDF may say are taken as the arm means them:

- a ``continuous`` joint (an unlimited revolute joint: Pinocchio would give it two
  coordinates, cos and sin) becomes a revolute joint without limits, one angle;
- a joint named as a link is renamed ``<name>_joint``, since Pinocchio finds frames by name
  and could not tell the two apart (the SO-ARM100's ``gripper``).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from gyrodemo.messages import quote

CONTINUOUS_LIMIT = 4.0 * np.pi
"""The range, either way, given to a continuous joint: no start pose comes near it."""

ONE_DOF_JOINTS = ("RX", "RY", "RZ", "RevoluteUnaligned", "PX", "PY", "PZ", "PrismaticUnaligned")
"""Pinocchio joint kinds (``JointModel`` + this) the law can steer."""

MIN_MASS_KG = 1e-6
"""A moving link lighter than this counts as massless (the mass matrix would be singular)."""


class InvalidArm(ValueError):
    """The URDF is not an arm the controller can steer; the message says why."""


def normalised_urdf(text: str) -> tuple[str, dict[str, str]]:
    """The URDF with continuous joints made revolute and clashing joint names changed.

    Returns:
        The new XML text, and each renamed joint's old name mapped to its new one.

    Raises:
        InvalidArm: The text is not XML, or not a ``<robot>``.

    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise InvalidArm(f"not a URDF: the XML does not parse ({err})") from None
    if root.tag != "robot":
        raise InvalidArm(f"not a URDF: the root element is <{root.tag}>, not <robot>")
    links = {link.get("name") for link in root.iter("link")}
    renamed: dict[str, str] = {}
    for joint in root.iter("joint"):
        name = joint.get("name", "")
        if name in links:
            renamed[name] = f"{name}_joint"
            joint.set("name", renamed[name])
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
            limit.set("lower", repr(-CONTINUOUS_LIMIT))
            limit.set("upper", repr(CONTINUOUS_LIMIT))
    for element in root.iter():  # a mimic or a transmission that names a renamed joint
        for key in ("joint",):
            if element.get(key) in renamed:
                element.set(key, renamed[element.get(key, "")])
        if element.tag == "joint" and element.text and element.text.strip() in renamed:
            element.text = renamed[element.text.strip()]
    return ET.tostring(root, encoding="unicode"), renamed


def build_models(
    urdf_path: Path, package_dirs: Sequence[str], lock_joints: Sequence[str] = ()
) -> tuple[pin.Model, pin.GeometryModel]:
    """The dynamic model and the visual geometry of a URDF, ``lock_joints`` held at zero.

    Raises:
        InvalidArm: The file does not parse, or a joint to lock is not in it.

    """
    text, renamed = normalised_urdf(urdf_path.read_text(encoding="utf-8"))
    try:
        model = pin.buildModelFromXML(text)
        visual = pin.buildGeomFromUrdfString(
            model, text, pin.GeometryType.VISUAL, package_dirs=list(package_dirs)
        )
    except (RuntimeError, ValueError) as err:
        mesh = re.search(r"Mesh (\S+) could not be found", str(err))
        if mesh:
            raise InvalidArm(
                f"{urdf_path.name}: its mesh {mesh.group(1)} is not found: give the folder "
                "that holds the mesh's package (--package-dir DIR, or package_dirs = [...] "
                "in a scenario file)"
            ) from None
        raise InvalidArm(f"{urdf_path.name}: Pinocchio cannot read it ({err})") from None
    if lock_joints:
        names = [renamed.get(j, j) for j in lock_joints]
        missing = [j for j in names if not model.existJointName(j)]
        if missing:
            raise InvalidArm(
                f"{urdf_path.name}: no joint {quote(missing[0])} to lock; its joints: "
                + ", ".join(model.names[1:])
            )
        ids = [model.getJointId(j) for j in names]
        model, visual = pin.buildReducedModel(model, visual, ids, pin.neutral(model))
    return model, visual


def check_arm(model: pin.Model, source: str) -> None:
    """Refuse a model that is not a fixed-base serial chain of massive 1-DoF joints.

    Args:
        model: The model, as :func:`build_models` made it.
        source: What to call it in a message (the file's name).

    Raises:
        InvalidArm: Not fixed to the world, branched, a joint of another kind, or a
            moving link without mass; the message names the joint.

    """
    if model.njoints < 2:
        raise InvalidArm(f"{source}: no moving joint (every joint is fixed)")
    for i in range(1, model.njoints):
        joint, name = model.joints[i], model.names[i]
        kind = joint.shortname().removeprefix("JointModel")
        if kind == "FreeFlyer" or kind.startswith("Planar"):
            raise InvalidArm(
                f"{source}: not a fixed-base arm: joint {quote(name)} is a {kind} base "
                "(the controller steers arms fixed to the world)"
            )
        if kind not in ONE_DOF_JOINTS:
            raise InvalidArm(
                f"{source}: joint {quote(name)} is {kind}; the arm's joints must each be "
                "revolute, continuous or prismatic"
            )
        if model.parents[i] != i - 1:
            raise InvalidArm(
                f"{source}: not a serial arm: joint {quote(name)} branches off "
                f"{quote(model.names[model.parents[i]])} (lock one branch's joints, e.g. a "
                "gripper's, to keep a single chain)"
            )
    for i in range(1, model.njoints):
        if model.inertias[i].mass < MIN_MASS_KG:
            raise InvalidArm(
                f"{source}: the link moved by joint {quote(model.names[i])} has no mass "
                "(give every link an <inertial>)"
            )
    data = model.createData()
    mass = pin.crba(model, data, pin.neutral(model))
    mass = np.triu(mass) + np.triu(mass, 1).T
    if np.linalg.eigvalsh(mass).min() <= 1e-12:
        raise InvalidArm(
            f"{source}: the mass matrix is singular: a joint moves no inertia (check the "
            "<inertial> of the links after each joint)"
        )
