"""Scenarios: load a preset or a TOML file, change it by flat names, validate it.

Each preset lives in ``assets/scenarios/<name>.toml`` (installed as ``gyrodemo.assets``). A
scenario names its robot, start, goal, the parts of the control law that are on and every
gain (the :class:`~gyrodemo.scenario_fields.Scenario` dataclass). Vary it with
:func:`with_changes` (flat names, each change checked); text such as ``--set k_pg=50`` is
parsed by :mod:`gyrodemo.settings_text`.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gyrodemo import params
from gyrodemo.errors import InvalidScenario
from gyrodemo.messages import quote
from gyrodemo.resources import scenarios_dir
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_checks import check_field
from gyrodemo.settings_tables import FIELD_KINDS, FIELD_NAMES, SETTABLE_FIELDS, Kind, kind_of

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def _with_plugin_params(sc: Scenario, changes: Mapping[str, Any]) -> Scenario:
    """``sc`` with the path parameters in ``changes`` set (checked; defaults dropped)."""
    declared = params.declared()
    merged = dict(sc.plugin_params)
    for name, item in changes.items():
        param = declared[name]
        checked = param.check(item)
        if checked == param.default:
            merged.pop(name, None)
        else:
            merged[name] = checked
    return dataclasses.replace(sc, plugin_params=tuple(sorted(merged.items())))


def validate(sc: Scenario) -> Scenario:
    """Check every field of ``sc``; return it unchanged when valid.

    Each field must have its annotated type (a float field takes any real number but not
    a bool, None, a string, a tuple or a dict), be finite, lie in
    :data:`~gyrodemo.settings_tables.PARAM_RANGES` and be one of its choices. Entry counts
    that depend on the robot (q0, v0, per-joint gains) are checked when the
    :class:`~gyrodemo.law.control.Controller` is built.

    Raises:
        InvalidScenario: A field has the wrong type, is out of its range, not finite, or not one
            of its choices. The message names the field and what is valid, and quotes at
            most 40 characters of the bad value.

    """
    for name in FIELD_KINDS:
        check_field(sc, name)
    return sc


def with_changes(sc: Scenario, **changes: Any) -> Scenario:
    """``dataclasses.replace`` that parses strings, checks names and validates the changes.

    Only the changed fields are checked (each by its own rule, once): ``sc`` is taken to
    be valid already, as every scenario from :func:`scenario`, :func:`load_scenario_file`
    and this function is. Check a hand-built one with :func:`validate`.

    Args:
        sc: The scenario to change.
        **changes: Flat name to new value, typed (text from a command line is parsed by
            :mod:`gyrodemo.settings_text` first). Lists and numpy arrays become tuples; a
            whole float (``16.0``) for an int field becomes an int.

    Raises:
        InvalidScenario: Unknown field (the message lists the valid ones) or an invalid
            value (see :func:`validate`).

    """
    parsed: dict[str, Any] = {}
    path_changes: dict[str, Any] = {}
    declared = params.declared()
    for key, value in changes.items():
        if key not in SETTABLE_FIELDS and key not in declared:
            raise InvalidScenario(
                f"unknown scenario field {quote(key)}; valid fields: {', '.join(SETTABLE_FIELDS)}"
            )
        converted = _convert(kind_of(key), value)
        (path_changes if key in declared else parsed)[key] = converted
    changed = dataclasses.replace(sc, **parsed) if parsed else sc
    for key in parsed:
        check_field(changed, key)
    return _with_plugin_params(changed, path_changes) if path_changes else changed


def _convert(kind: Kind, value: Any) -> Any:
    """A library value in the form the dataclass holds: tuples, not lists or arrays."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    value = _freeze(value)
    if kind == "whole" and isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def _freeze(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_freeze(v) for v in value)
    return value


ARM_BOUND_KEYS = ("ee_frame", "q0", "v0", "goal_position", "goal_rotation", "q_bar")
"""What a scenario file does not take from the one it ``extends`` when it names another arm."""

_OWN: dict[str, Scenario] = {}
"""Scenarios loaded from the operator's own files (:func:`register_scenario`), by name."""


def shipped_scenario_names() -> list[str]:
    """Names of the shipped presets (the thesis ids and their k^g = 0 twins)."""
    return sorted(p.stem for p in scenarios_dir().glob("*.toml"))


def scenario_names() -> list[str]:
    """Names of every preset scenario: the shipped ones, then the operator's own."""
    return shipped_scenario_names() + sorted(_OWN)


def own_scenario_names() -> list[str]:
    """Names of the scenarios registered from the operator's files, in this process."""
    return sorted(_OWN)


def register_scenario(sc: Scenario) -> Scenario:
    """Offer ``sc`` (from the operator's own file) as a preset, beside the shipped ones.

    Raises:
        InvalidScenario: A shipped preset has that name (name yours differently).

    """
    if sc.name in shipped_scenario_names():
        raise InvalidScenario(
            f"your scenario is named {quote(sc.name)}, as a shipped one: give it a name of "
            'its own (name = "..." in the file, or rename the file)'
        )
    _OWN[sc.name] = sc
    return sc


def forget_scenario(name: str) -> None:
    """Withdraw an operator's scenario (tests)."""
    _OWN.pop(name, None)


def scenario(name: str) -> Scenario:
    """Load the preset scenario ``name`` from the shipped ``assets/scenarios``.

    Only the names :func:`scenario_names` lists are accepted: a name is never turned into
    a path (use :func:`load_scenario_file` for a file of your own).

    Raises:
        InvalidScenario: No such scenario; the message lists the valid names.

    """
    if name in _OWN:
        return _OWN[name]
    names = shipped_scenario_names()
    if name not in names:
        raise InvalidScenario(
            f"unknown scenario {quote(name)}; valid scenarios: {', '.join(scenario_names())}"
        )
    return load_scenario_file(scenarios_dir() / f"{name}.toml")


def _read_toml(path: Path, depth: int = 0) -> dict[str, Any]:
    """Read a scenario file; ``extends = "other"`` starts from another preset's keys."""
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    base = raw.pop("extends", None)
    if base is None:
        return raw
    if depth > 4:
        raise InvalidScenario(f"{path.name}: 'extends' chain too deep")
    if not isinstance(base, str) or not base.replace("-", "").replace("_", "").isalnum():
        raise InvalidScenario(
            f"{path.name}: 'extends' must name a scenario: one in the same folder or a "
            "shipped one (gyrodemo list)"
        )
    base_path = path.with_name(f"{base}.toml")  # a file beside it, else a shipped preset
    if not base_path.is_file():
        base_path = scenarios_dir() / f"{base}.toml"
    if not base_path.is_file():
        raise InvalidScenario(
            f"{path.name}: extends unknown scenario {base!r}; shipped scenarios: "
            + ", ".join(shipped_scenario_names())
        )
    merged = _read_toml(base_path, depth + 1)
    for key in ("name", "thesis", "thesis_runs", "notes", "description"):
        merged.pop(key, None)
    if "robot" in raw and raw["robot"] != merged.get("robot"):
        for key in ARM_BOUND_KEYS:  # the base's poses and per-joint values fit its own arm
            merged.pop(key, None)
    merged.update(raw)
    return merged


def load_scenario_file(path: str | Path) -> Scenario:
    """Load a scenario from a TOML file (top-level keys = :class:`Scenario` fields).

    Raises:
        InvalidScenario: Unknown keys or invalid values, naming the file.

    """
    path = Path(path)
    try:
        raw = _read_toml(path)
    except tomllib.TOMLDecodeError as err:
        raise InvalidScenario(f"{path.name}: not TOML ({err})") from None
    raw["name"] = raw.get("name", path.stem)
    if "robot" not in raw:
        raise InvalidScenario(
            f'{path.name}: no robot: give robot = "wam7" (gyrodemo list), robot = {{ urdf = '
            '"arm.urdf", ee_frame = "tool" }, or extends = "a shipped scenario"'
        )
    if isinstance(raw.get("robot"), dict):  # the operator's own arm, paths from the file
        raw["robot"] = _own_robot(path, raw["robot"])
    declared = params.declared()
    unknown = sorted(set(raw) - set(FIELD_NAMES) - set(declared))
    if unknown:
        raise InvalidScenario(
            f"{path.name}: unknown keys {unknown}; valid keys: {', '.join(FIELD_NAMES)}"
        )
    fields: dict[str, Any] = {
        k: (dict(v) if isinstance(v, dict) else _convert(FIELD_KINDS[k], v))
        for k, v in raw.items()
        if k not in declared
    }
    path_values = {k: _convert(kind_of(k), v) for k, v in raw.items() if k in declared}
    try:
        return validate(_with_plugin_params(Scenario(**fields), path_values))
    except ValueError as err:
        raise InvalidScenario(f"{path.name}: {err}") from None


ROBOT_TABLE_KEYS = ("urdf", "ee_frame", "package_dirs", "home", "lock_joints", "gravity", "name")
"""What ``robot = { ... }`` in a scenario file may say (:func:`gyrodemo.own_arm.register_arm`)."""


def _own_robot(path: Path, table: dict[str, Any]) -> str:
    """Register the arm a scenario file describes; its paths are relative to the file."""
    from gyrodemo import own_arm  # (own_arm builds scenarios: imported when needed)
    from gyrodemo.urdf_arm import InvalidArm

    unknown = sorted(set(table) - set(ROBOT_TABLE_KEYS))
    if unknown or "urdf" not in table:
        raise InvalidScenario(
            f"{path.name}: robot = {{ ... }} takes {', '.join(ROBOT_TABLE_KEYS)} (urdf "
            f"required); got {', '.join(map(repr, unknown)) or 'no urdf'}"
        )
    here = path.parent

    def rel(p: Any, key: str) -> Path:
        if not isinstance(p, str) or not p:
            raise InvalidScenario(f"{path.name}: robot.{key} must be a path (text)")
        return (here / p).expanduser()

    dirs = table.get("package_dirs", [])
    if not isinstance(dirs, list):
        raise InvalidScenario(f"{path.name}: robot.package_dirs must be a list of folders")
    home = table.get("home")
    if home is not None and not (
        isinstance(home, list)
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in home)
    ):
        raise InvalidScenario(f"{path.name}: robot.home must be a list of angles (radians)")
    locks = table.get("lock_joints", [])
    if not isinstance(locks, list) or not all(isinstance(j, str) for j in locks):
        raise InvalidScenario(f"{path.name}: robot.lock_joints must be a list of joint names")
    gravity = table.get("gravity", True)
    if not isinstance(gravity, bool):
        raise InvalidScenario(f"{path.name}: robot.gravity must be true or false")
    for key in ("ee_frame", "name"):
        if key in table and not isinstance(table[key], str):
            raise InvalidScenario(f"{path.name}: robot.{key} must be text")
    try:
        return own_arm.register_arm(
            rel(table["urdf"], "urdf"),
            ee_frame=table.get("ee_frame"),
            package_dirs=[rel(d, "package_dirs") for d in dirs],
            home=home,
            lock_joints=locks,
            gravity=gravity,
            name=table.get("name"),
        )
    except InvalidArm as err:
        raise InvalidScenario(f"{path.name}: robot: {err}") from None
