"""Checks of one setting's value by its kind, each failure naming what is valid.

:func:`check_field` checks one field of a scenario; the helpers here check a value against
its kind (:data:`gyrodemo.settings_tables.FIELD_KINDS`), its range
(:data:`gyrodemo.settings_tables.PARAM_RANGES`) and its allowed entry counts. The messages
quote at most 40 characters of a bad value.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from typing import TypeGuard

import numpy as np

from gyrodemo import params
from gyrodemo.errors import InvalidScenario
from gyrodemo.messages import quote
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_tables import FIELD_KINDS, PARAM_RANGES, Kind, choices

#: Allowed entry counts of the vector fields whose length does not depend on the robot.
_LENGTHS: dict[str, tuple[int, ...]] = {
    "goal_position": (0, 2, 3),
    "goal_axis": (3,),
    "obstacle": (3, 4),
}
_LENGTHS.update({n: p.lengths for n, p in params.declared().items() if p.is_vector})


def entry_counts(name: str) -> tuple[int, ...] | None:
    """The allowed entry counts of a vector setting whose length is fixed (0 = default)."""
    return _LENGTHS.get(name)


_GOAL_POSITION_LIMIT_M = 10.0


def _is_number(x: object) -> TypeGuard[float]:
    """A real number (int, float, numpy scalar) but not a bool."""
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _is_finite(x: float) -> bool:
    # math.isfinite overflows on a huge int; every int is finite
    return isinstance(x, numbers.Integral) or math.isfinite(x)


def _is_numbers(value: object) -> TypeGuard[Sequence[float]]:
    """A tuple or list of real numbers (not a string, array or mapping)."""
    return isinstance(value, (tuple, list)) and all(_is_number(x) for x in value)


def range_text(name: str) -> str:
    """The valid range of a numeric setting as ``[low, high]``."""
    lo, hi = PARAM_RANGES[name]
    return f"[{lo:g}, {hi:g}]"


def _check_range(name: str, x: float) -> None:
    lo, hi = PARAM_RANGES[name]
    if not _is_finite(x) or not lo <= x <= hi:
        raise InvalidScenario(
            f"{name}={quote(x)} is out of range; valid range is {range_text(name)}"
        )


def _check_lengths(name: str, value: Sequence[float]) -> None:
    lengths = _LENGTHS.get(name)
    if lengths is not None and len(value) not in lengths:
        want = " or ".join(str(n) for n in lengths if n)
        default = " (or none, for the default)" if 0 in lengths else ""
        raise InvalidScenario(f"{name} must have {want} entries{default}, got {len(value)}")


def _check_vector(name: str, value: object, optional: bool) -> None:
    if value is None and optional:
        return
    if not _is_numbers(value):
        what = "None or a tuple" if optional else "a tuple"
        raise InvalidScenario(f"{name} must be {what} of finite numbers, got {quote(value)}")
    _check_lengths(name, value)
    if name in PARAM_RANGES:
        for x in value:
            _check_range(name, x)
    elif not all(_is_finite(x) for x in value):
        raise InvalidScenario(f"{name} must be finite numbers, got {quote(value)}")


def _check_field(name: str, kind: Kind, value: object) -> None:
    """Raise InvalidScenario naming ``name`` and what is valid unless ``value`` fits ``kind``."""
    if kind == "text":
        if not isinstance(value, str):
            raise InvalidScenario(f"{name} must be a string, got {quote(value)}")
    elif kind == "choice":
        allowed = choices(name)
        if not isinstance(value, str) or value not in allowed:
            raise InvalidScenario(
                f"{name}={quote(value)} is not valid; choose one of {', '.join(allowed)}"
            )
    elif kind == "flag":
        if not isinstance(value, (bool, np.bool_)):
            raise InvalidScenario(f"{name} must be True or False, got {quote(value)}")
    elif kind == "number":
        if not _is_number(value):
            raise InvalidScenario(
                f"{name} must be a number in {range_text(name)}, got {quote(value)}"
            )
        _check_range(name, value)
    elif kind == "whole":
        if not isinstance(value, numbers.Integral) or isinstance(value, bool):
            valid = f"in {range_text(name)}" if name in PARAM_RANGES else ">= 0"
            raise InvalidScenario(f"{name} must be a whole number {valid}, got {quote(value)}")
        if name in PARAM_RANGES:
            _check_range(name, int(value))
        elif int(value) < 0:
            raise InvalidScenario(
                f"{name}={quote(value)} is out of range; valid: a whole number >= 0"
            )
    elif kind == "gain":
        if _is_number(value):
            _check_range(name, value)
        elif _is_numbers(value) and len(value) > 0:
            for x in value:
                _check_range(name, x)
        else:
            raise InvalidScenario(
                f"{name} must be a number in {range_text(name)} or a non-empty tuple of"
                f" them (one per axis or joint), got {quote(value)}"
            )
    elif kind in ("vector", "optional_vector"):
        _check_vector(name, value, optional=kind == "optional_vector")
    elif kind == "rotation":
        if value is None:
            return
        if (
            not isinstance(value, (tuple, list))
            or len(value) != 3
            or not all(_is_numbers(row) and len(row) == 3 for row in value)
            or not all(_is_finite(x) for row in value for x in row)
        ):
            raise InvalidScenario(
                f"{name} must be None or a 3x3 rotation matrix (3 rows of 3 finite numbers),"
                f" got {quote(value)}"
            )
    elif kind == "table":
        if not isinstance(value, Mapping):
            raise InvalidScenario(
                f"{name} must be a mapping of metric name to number, got {quote(value)}"
            )
    elif kind == "tables":
        if not isinstance(value, Mapping) or not all(
            isinstance(k, str) and isinstance(v, Mapping) for k, v in value.items()
        ):
            raise InvalidScenario(
                f"{name} must map variant names to tables of metric numbers, got {quote(value)}"
            )
    elif kind == "params":
        _check_plugin_params(value)


def _check_plugin_params(value: object) -> None:
    declared = params.declared()
    if not isinstance(value, tuple) or not all(
        isinstance(pair, tuple) and len(pair) == 2 and isinstance(pair[0], str) for pair in value
    ):
        raise InvalidScenario(
            f"plugin_params must be (name, value) pairs, got {quote(value)}; set plug-in"
            " parameters by their own names"
        )
    for name, item in value:
        param = declared.get(name)
        if param is None:
            raise InvalidScenario(
                f"unknown path parameter {quote(name)}; valid: {', '.join(declared)}"
            )
        param.check(item)


def check_field(sc: Scenario, name: str) -> None:
    """Check one field of ``sc`` (a dataclass field, not a path parameter).

    Raises:
        InvalidScenario: As :func:`gyrodemo.scenario.validate`, for this field.

    """
    _check_field(name, FIELD_KINDS[name], getattr(sc, name))
    if name == "goal_position" and any(abs(x) > _GOAL_POSITION_LIMIT_M for x in sc.goal_position):
        raise InvalidScenario(
            f"goal_position {quote(sc.goal_position)} is out of range;"
            f" |x_i| <= {_GOAL_POSITION_LIMIT_M:g} m"
        )
