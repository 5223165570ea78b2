"""Settings written as text, as ``gyrodemo run --set NAME=VALUE`` takes them.

Each value is parsed by the kind of its setting (:func:`gyrodemo.settings_tables.kind_of`):
``k_pg=50``, ``C_d=1,2,3`` (one per joint), ``q0=none`` (back to the default),
``goal_rotation=1,0,0,0,1,0,0,0,1`` (rows), ``digital_damping=true``. The library itself
takes typed values only; this module is where text becomes them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from gyrodemo.errors import InvalidScenario
from gyrodemo.messages import quote
from gyrodemo.settings_checks import entry_counts, range_text
from gyrodemo.settings_tables import PARAM_RANGES, SETTABLE_FIELDS, Kind, kind_of

_NONE_WORDS = ("none", "")


def parse_value(name: str, text: str) -> Any:
    """The typed value of setting ``name`` written as ``text``.

    Raises:
        InvalidScenario: An unknown name, or text that does not parse; the message names
            the setting and says what it may be.

    """
    try:
        kind = kind_of(name)
    except KeyError:
        raise InvalidScenario(
            f"unknown scenario field {quote(name)}; valid fields: {', '.join(SETTABLE_FIELDS)}"
        ) from None
    return _parse_text(name, kind, text)


def parse_assignments(pairs: Sequence[str]) -> dict[str, Any]:
    """``["k_pg=50", "C_d=1,2"]`` as typed changes for :func:`gyrodemo.with_changes`.

    Raises:
        InvalidScenario: A pair without ``=``, an unknown name or a value that does not parse.

    """
    changes: dict[str, Any] = {}
    for pair in pairs:
        if "=" not in pair:
            raise InvalidScenario(f"--set needs KEY=VALUE, got {quote(pair)}")
        key, value = pair.split("=", 1)
        changes[key.strip()] = parse_value(key.strip(), value)
    return changes


def _valid_text(key: str, kind: Kind) -> str:
    """What a ``--set`` value of this field may be, for an error message."""
    if kind == "number":
        return f"a number in {range_text(key)}"
    if kind == "whole":
        return (
            f"a whole number in {range_text(key)}" if key in PARAM_RANGES else "a whole number >= 0"
        )
    if kind == "gain":
        return f"a number in {range_text(key)} or comma-separated numbers (one per axis or joint)"
    if kind == "rotation":
        return "none or 9 comma-separated numbers (a 3x3 rotation matrix, by rows)"
    lengths = entry_counts(key)
    count = f" ({' or '.join(str(n) for n in lengths if n)} of them)" if lengths else ""
    if kind == "optional_vector":
        return f"none or comma-separated numbers{count}"
    if lengths is not None and 0 not in lengths:
        return f"comma-separated numbers{count}"
    return f"none (the default) or comma-separated numbers{count}"


def _not_valid(key: str, kind: Kind, text: str) -> InvalidScenario:
    what = {"number": "a number", "whole": "a whole number", "gain": "a number"}.get(
        kind, "a list of numbers"
    )
    return InvalidScenario(f"{key}={quote(text)} is not {what}; give {_valid_text(key, kind)}")


def _parse_float(key: str, kind: Kind, text: str, whole: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise _not_valid(key, kind, whole) from None


def _parse_floats(key: str, kind: Kind, text: str) -> tuple[float, ...]:
    parts = [p.strip() for p in text.split(",")]
    if any(not p for p in parts):
        raise InvalidScenario(
            f"{key}={quote(text)} has an empty entry; give {_valid_text(key, kind)}"
        )
    return tuple(_parse_float(key, kind, p, text) for p in parts)


def _parse_text(key: str, kind: Kind, value: str) -> Any:
    """Parse a ``--set`` string by the kind of its field."""
    text = value.strip()
    if kind in ("text", "choice"):
        return text
    if kind == "flag":
        if text.lower() in ("1", "true", "yes", "on"):
            return True
        if text.lower() in ("0", "false", "no", "off"):
            return False
        raise InvalidScenario(f"{key} must be true or false, got {quote(value)}")
    if kind == "number":
        if "," in text:
            raise InvalidScenario(
                f"{key} takes one number, got {quote(value)}; give {_valid_text(key, kind)}"
            )
        return _parse_float(key, kind, text, value)
    if kind == "whole":
        try:
            return int(text)
        except ValueError:
            number = _parse_float(key, kind, text, value)
            if not number.is_integer():
                raise _not_valid(key, kind, value) from None
            return int(number)
    none = text.lower() in _NONE_WORDS
    if kind == "gain":
        if none:
            raise _not_valid(key, kind, value)
        entries = _parse_floats(key, kind, text)
        return entries[0] if len(entries) == 1 else entries
    if kind == "vector":
        return () if none else _parse_floats(key, kind, text)
    if kind == "optional_vector":
        return None if none else _parse_floats(key, kind, text)
    if kind == "rotation":
        if none:
            return None
        entries = _parse_floats(key, kind, text)
        if len(entries) != 9:
            raise InvalidScenario(
                f"{key}={quote(value)} has {len(entries)} numbers; give {_valid_text(key, kind)}"
            )
        return (entries[0:3], entries[3:6], entries[6:9])
    raise InvalidScenario(f"{key} cannot be set from text")
