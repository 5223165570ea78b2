"""What a run changed from its preset, in the words of the app's controls.

A question's *Reveal*, a slider or ``--set`` can leave a setting other than the shipped
preset in force; a page titled "cup kept upright" that shows a 13° tilt must say why.
:func:`preset_changes` compares a scenario with its preset (``gd.scenario(name)``) and
:func:`changes_line` writes the result as the app, saved demos, published pages and
figures show it: ``k_o^g = 0 (preset 10)``, "" when nothing differs.

The display names are the app's: :data:`SLIDER_LABELS` is what each slider says (the app
builds its sliders from it), :data:`SHORT_NAMES` the symbol a line of changes uses.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from gyrodemo.params import declared
from gyrodemo.scenario import scenario, scenario_names
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_tables import SECTIONS, SETTABLE_FIELDS, SLIDERS, SYMBOLS, UNITS
from gyrodemo.tape import ChangeEvent, Tape

CHOICE_LABELS: dict[str, str] = {
    "ape": "APE shape",
    "orientation": "Orientation",
    "orientation_ape": "Orientation APE",
    "path": "Path",
    "k_pg_mode": "k_p^g schedule",
}
"""The dropdowns of the law's plug-ins, by scenario field."""

SLIDER_LABELS: dict[str, str] = {name: slider.label for name, slider in SLIDERS.items()}
"""What the app's slider of each setting says ("k_o^g gyro rot"), from the declarations."""

SHORT_NAMES: dict[str, str] = {
    **{name: label.split(" [")[0] for name, label in SLIDER_LABELS.items()},
    **SYMBOLS,
    **CHOICE_LABELS,
    "coulomb": "friction",
    "control_rate_hz": "control rate",
    "text": "word",
    "duration_s": "duration",
}
"""The name a line of changes gives each setting (else its flat name)."""

_UNITLESS = frozenset(("K_p", "C_d", "k_pg", "k_og", "lam", "gamma", "lam_o", "k_jg"))
"""Gains shown as their sliders show them, without their (long) SI units."""

SKIPPED_SECTIONS = frozenset({"about", "thesis"})
"""Names, notes and the thesis's numbers are not settings of the run."""


@dataclasses.dataclass(frozen=True)
class Change:
    """One setting that differs from the preset."""

    name: str
    """The flat name (``k_og``)."""
    value: Any
    preset: Any


def preset_of(sc: Scenario) -> Scenario | None:
    """The shipped preset ``sc`` was loaded from (None: ``sc.name`` is not a preset)."""
    return scenario(sc.name) if sc.name in scenario_names() else None


def preset_changes(sc: Scenario, preset: Scenario | None = None) -> tuple[Change, ...]:
    """The settings of ``sc`` that differ from ``preset`` (default: :func:`preset_of`)."""
    base = preset if preset is not None else preset_of(sc)
    if base is None:
        return ()
    names = (*SETTABLE_FIELDS, *(n for n in declared() if n not in SETTABLE_FIELDS))
    return tuple(
        Change(name, sc.value(name), base.value(name))
        for name in names
        if SECTIONS.get(name) not in SKIPPED_SECTIONS
        and not _same(sc.value(name), base.value(name))
    )


def changes_line(sc: Scenario, preset: Scenario | None = None) -> str:
    """``k_o^g = 0 (preset 10) · K_p = 5 (preset 10)``; "" when nothing differs."""
    return " · ".join(_text(c) for c in preset_changes(sc, preset))


def tape_changes_line(tape: Tape, most: int = 6) -> str:
    """:func:`changes_line` of a tape's start, then what it changed while it ran.

    ``k_o^g = 0 (preset 10); during the run: k_p^g = 60 from t = 1.70 s``; "" when the run
    starts from its preset and changes nothing.
    """
    start = changes_line(tape.scenario)
    later = [
        f"{_name(key)} = {_value(key, value)} from t = {event.step * tape.dt_s:.2f} s"
        for event in tape.events
        if isinstance(event, ChangeEvent)
        for key, value in event.changes.items()
    ]
    if len(later) > most:
        later = [*later[:most], f"… ({len(later) - most} more)"]
    during = f"during the run: {', '.join(later)}" if later else ""
    return "; ".join(part for part in (start, during) if part)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float | int) and isinstance(b, float | int) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def _name(key: str) -> str:
    return SHORT_NAMES.get(key, key)


def _value(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "on" if value else "off"
    if value is None:
        return "default"
    unit = "" if key in _UNITLESS else UNITS.get(key, "")
    if isinstance(value, float | int):
        return f"{value:.4g}" + (f" {unit}" if unit else "")
    if isinstance(value, tuple):
        if not value:
            return "default"
        if all(isinstance(v, float | int) for v in value):
            return "(" + ", ".join(f"{v:.3g}" for v in value) + ")" + (f" {unit}" if unit else "")
        return "(…)"
    return str(value)


def _text(change: Change) -> str:
    return (
        f"{_name(change.name)} = {_value(change.name, change.value)}"
        f" (preset {_value(change.name, change.preset)})"
    )
