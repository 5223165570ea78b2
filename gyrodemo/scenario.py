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


def scenario_names() -> list[str]:
    """Names of every preset scenario (the thesis ids and their k^g = 0 twins)."""
    return sorted(p.stem for p in scenarios_dir().glob("*.toml"))


def scenario(name: str) -> Scenario:
    """Load the preset scenario ``name`` from the shipped ``assets/scenarios``.

    Only the names :func:`scenario_names` lists are accepted: a name is never turned into
    a path (use :func:`load_scenario_file` for a file of your own).

    Raises:
        InvalidScenario: No such scenario; the message lists the valid names.

    """
    names = scenario_names()
    if name not in names:
        raise InvalidScenario(
            f"unknown scenario {quote(name)}; valid scenarios: {', '.join(names)}"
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
        raise InvalidScenario(f"{path.name}: 'extends' must name a scenario in the same folder")
    base_path = path.with_name(f"{base}.toml")
    if not base_path.is_file():
        raise InvalidScenario(f"{path.name}: extends unknown scenario {base!r}")
    merged = _read_toml(base_path, depth + 1)
    for key in ("name", "thesis", "thesis_runs", "notes", "description"):
        merged.pop(key, None)
    merged.update(raw)
    return merged


def load_scenario_file(path: str | Path) -> Scenario:
    """Load a scenario from a TOML file (top-level keys = :class:`Scenario` fields).

    Raises:
        InvalidScenario: Unknown keys or invalid values, naming the file.

    """
    path = Path(path)
    raw = _read_toml(path)
    raw["name"] = raw.get("name", path.stem)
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
