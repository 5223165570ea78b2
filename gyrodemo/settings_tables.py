"""What each setting is, read off its declaration: range, unit, section, slider and kind.

The tables here are built from the :class:`~gyrodemo.scenario_fields.Scenario` fields'
declarations and the plug-ins' :class:`~gyrodemo.params.Param` declarations: the flat names
a scenario file may set, each name's valid range, unit, section, slider and symbol, the
values a choice setting may take, and the kind of value each holds (which decides how it
is parsed and checked).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Literal, get_origin, get_type_hints

from gyrodemo import ape, gains, orientations, params, paths
from gyrodemo.params import Param, Slider
from gyrodemo.params import Value as ParamValue
from gyrodemo.scenario_fields import DATACLASS_FIELDS, Scenario, Vec

LAWS = ("task", "joint")

#: Valid ranges of the numeric fields: sliders use them, ``validate`` enforces them.
#: Valid ranges of the numeric settings, from their declarations (the fields' and the
#: paths'): sliders use them, validation enforces them.
PARAM_RANGES: dict[str, tuple[float, float]] = {
    f.name: f.metadata["range"] for f in dataclasses.fields(Scenario) if "range" in f.metadata
}

PARAM_RANGES.update({name: (p.low, p.high) for name, p in params.declared().items()})

#: The unit of each numeric setting, from its declaration ('' = dimensionless).
UNITS: dict[str, str] = {f.name: f.metadata.get("unit", "") for f in dataclasses.fields(Scenario)}
UNITS.update({name: p.unit for name, p in params.declared().items()})

#: Which part of the run each flat name sets: about (names and notes), run, start, goal,
#: law, orientation, path, plant (the sensing and actuation model) or thesis; a plug-in's
#: parameters are in the section its kind belongs to (a path's in "path", a gain
#: schedule's in "law").
SECTIONS: dict[str, str] = {f.name: f.metadata["section"] for f in dataclasses.fields(Scenario)}
SECTIONS.update({name: params.declared_section(name) for name in params.declared()})

#: How a panel shows each numeric setting it offers as a slider (label, ends, step), from
#: the declarations (the fields' and the plug-ins'): the presenter's panel and a student's
#: sandbox build their sliders from it.
SLIDERS: dict[str, Slider] = {
    f.name: f.metadata["slider"] for f in dataclasses.fields(Scenario) if "slider" in f.metadata
}
SLIDERS.update({name: p.slider for name, p in params.declared().items() if p.slider is not None})

#: What a line of changes calls a setting (``k_p^g``), where its declaration says.
SYMBOLS: dict[str, str] = {
    f.name: f.metadata["symbol"] for f in dataclasses.fields(Scenario) if "symbol" in f.metadata
}

_CHOICES: dict[str, tuple[str, ...]] = {
    "law": LAWS,
}


def choices(name: str) -> tuple[str, ...]:
    """The values a choice setting (``kind_of(name) == "choice"``) may take."""
    if name == "path":
        return paths.path_kinds()
    if name == "orientation":
        return orientations.orientation_kinds()
    if name in ("ape", "orientation_ape"):
        return ape.ape_kinds()
    if name == "k_pg_mode":
        return gains.gain_kinds()
    return _CHOICES[name]


_PATH_PARAM_NAMES: tuple[str, ...] = tuple(params.declared())
FIELD_NAMES: tuple[str, ...] = (
    *(f for f in DATACLASS_FIELDS if f != "plugin_params"),
    *_PATH_PARAM_NAMES,
)
"""Every flat name a scenario file may set: the fields and the registered path parameters."""
SETTABLE_FIELDS: tuple[str, ...] = tuple(
    f for f in FIELD_NAMES if f not in ("name", "thesis", "thesis_runs")
)
"""The flat names :func:`gyrodemo.scenario.with_changes` (and ``gyrodemo run --set``) may
change."""

Kind = Literal[
    "text",
    "choice",
    "number",
    "whole",
    "flag",
    "gain",
    "vector",
    "optional_vector",
    "rotation",
    "table",
    "tables",
    "params",
]
"""What a field holds, read off its annotation: it decides how a field is parsed and checked.

text: a string; choice: one of a few strings; number: one real number; whole: an integer;
flag: True or False; gain: one number or a tuple of them (one per axis or joint); vector: a
tuple of numbers (``()`` = the default); optional_vector: None or a tuple of numbers;
rotation: None or a 3x3 matrix as 3 rows; table: a mapping of metric names to numbers;
tables: variant name -> such a mapping;
params: the path parameters, checked by their own declarations.
"""

_KIND_OF_TYPE: dict[object, Kind] = {
    str: "text",
    float: "number",
    int: "whole",
    bool: "flag",
    float | Vec: "gain",
    Vec: "vector",
    Vec | None: "optional_vector",
    tuple[Vec, ...] | None: "rotation",
    Mapping[str, float]: "table",
    Mapping[str, Mapping[str, float]]: "tables",
    tuple[tuple[str, ParamValue], ...]: "params",
}


def _kind_of(name: str, hint: object) -> Kind:
    if name in ("path", "orientation", "ape", "orientation_ape", "k_pg_mode"):
        return "choice"
    if get_origin(hint) is Literal:
        return "choice"
    try:
        return _KIND_OF_TYPE[hint]
    except KeyError:
        raise TypeError(f"Scenario.{name}: no validation rule for type {hint}") from None


#: The kind of every field (a new field whose type has no rule fails at import).
FIELD_KINDS: dict[str, Kind] = {
    name: _kind_of(name, hint) for name, hint in get_type_hints(Scenario).items()
}


def _param_kind(param: Param) -> Kind:
    if param.is_text:
        return "text"
    if not param.is_vector:
        return "number"
    return "optional_vector" if param.optional else "vector"


def kind_of(name: str) -> Kind:
    """The kind of a flat name: a field's, or a path parameter's from its declaration."""
    param = params.declared().get(name)
    return FIELD_KINDS[name] if param is None else _param_kind(param)
