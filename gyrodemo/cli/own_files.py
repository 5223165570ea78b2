"""The operator's own files on the command line: ``--urdf`` arms and scenario files.

``serve``, ``run``, ``sweep`` and ``export`` take ``--urdf FILE --ee-frame NAME
[--package-dir DIR ...] [--home q1,q2,...] [--lock-joint NAME ...]``, and a scenario given
as a ``.toml`` path instead of a preset's name.
"""

from __future__ import annotations

import argparse
import dataclasses
import re
from pathlib import Path
from typing import Any

from gyrodemo import arm_demo, own_arm
from gyrodemo.errors import InvalidScenario
from gyrodemo.scenario import (
    ARM_BOUND_KEYS,
    load_scenario_file,
    register_scenario,
    scenario,
    with_changes,
)
from gyrodemo.scenario_fields import Scenario
from gyrodemo.urdf_arm import InvalidArm

_NUMBER = re.compile(r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*$")
MAX_HOME_TEXT = 2000
"""Longest ``--home`` text read (an arm has at most a few dozen joints)."""


def add_arm_options(parser: argparse.ArgumentParser) -> None:
    """``--urdf`` and the options that go with it."""
    parser.add_argument("--urdf", metavar="FILE", help="your own arm: a fixed-base serial URDF")
    parser.add_argument(
        "--ee-frame", metavar="NAME", help="--urdf: the frame to steer (default: the last)"
    )
    parser.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="--urdf: where package:// meshes resolve (repeatable; default: beside the URDF)",
    )
    parser.add_argument(
        "--home", metavar="q1,q2,...", help="--urdf: the start pose, one angle per joint"
    )
    parser.add_argument(
        "--lock-joint",
        action="append",
        default=[],
        metavar="NAME",
        help="--urdf: hold this joint at zero (repeatable; e.g. a gripper's)",
    )


def parse_home(text: str) -> tuple[float, ...]:
    """``"0,-1.57,1.57"`` as angles.

    Raises:
        ValueError: Not comma-separated numbers.

    """
    parts = text[: MAX_HOME_TEXT + 1].split(",")
    if len(text) > MAX_HOME_TEXT or not all(_NUMBER.match(p) for p in parts):
        raise ValueError("--home takes comma-separated angles in radians, e.g. 0,-1.57,1.57")
    return tuple(float(p) for p in parts)


def arm_from(args: argparse.Namespace) -> str | None:
    """Register ``--urdf``'s arm; its name, or None without ``--urdf``.

    Raises:
        ValueError: An arm option without ``--urdf``, or the arm refused (the message
            says why).

    """
    if args.urdf is None:
        if args.ee_frame or args.package_dir or args.home or args.lock_joint:
            raise ValueError(
                "--ee-frame, --package-dir, --home and --lock-joint go with --urdf FILE"
            )
        return None
    home = parse_home(args.home) if args.home else None
    try:
        return own_arm.register_arm(
            args.urdf,
            ee_frame=args.ee_frame,
            package_dirs=args.package_dir,
            home=home,
            lock_joints=args.lock_joint,
        )
    except InvalidArm as err:
        raise ValueError(f"--urdf: {err}") from None


def is_scenario_file(text: str) -> bool:
    """True when ``text`` names a scenario file rather than a preset."""
    return text.endswith(".toml") or "/" in text or Path(text).is_file()


def scenario_from(text: str) -> Scenario:
    """A preset by name, or the operator's scenario file (registered to be offered).

    Raises:
        InvalidScenario: No such preset or file, or a bad file (naming the key).

    """
    if not is_scenario_file(text):
        return scenario(text)
    path = Path(text).expanduser()
    if not path.is_file():
        raise InvalidScenario(f"scenario file not found: {path}")
    return register_scenario(load_scenario_file(path))


def on_arm(sc: Scenario, robot: str) -> Scenario:
    """``sc`` run by another arm: its start and goal from that arm, the law and gains kept."""
    if sc.robot == robot:
        return sc
    cleared: dict[str, Any] = {
        f.name: f.default for f in dataclasses.fields(Scenario) if f.name in ARM_BOUND_KEYS
    }
    moved = dataclasses.replace(sc, name=f"{sc.name}@{robot}", robot=robot, **cleared)
    return with_changes(moved)


def chosen_scenario(text: str | None, args: argparse.Namespace) -> Scenario | None:
    """The scenario the command runs: ``text`` (a name or a file) on ``--urdf``'s arm.

    None when neither is given. With ``--urdf`` alone, the arm's derived demo
    (:func:`gyrodemo.arm_demo.demo_scenario`).
    """
    arm = arm_from(args)
    if text is None:
        return arm_demo.demo_scenario(arm) if arm is not None else None
    sc = scenario_from(text)
    return on_arm(sc, arm) if arm is not None else sc
