"""Scenarios: every setting of one run, as a flat frozen dataclass loaded from TOML.

Each preset lives in ``assets/scenarios/<name>.toml`` (installed as ``gyrodemo.assets``). A
scenario names its robot, start, goal, the parts of the control law that are on and every
gain. Vary it with :func:`with_changes` (flat names, each change checked); text such as
``--set k_pg=50`` is parsed by :mod:`gyrodemo.settings_text`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal, TypeGuard, TypeVar, get_origin, get_type_hints

import numpy as np

from gyrodemo import ape, gains, orientations, params, paths
from gyrodemo.errors import InvalidScenario
from gyrodemo.messages import quote
from gyrodemo.params import Param, Slider
from gyrodemo.params import Value as ParamValue
from gyrodemo.resources import scenarios_dir
from gyrodemo.sections import (
    GoalSettings,
    LawSettings,
    PlantSettings,
    RunSettings,
    StartSettings,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

Vec = tuple[float, ...]
_REQUIRED: Any = object()
"""Marks a setting without a default."""
Orientation = str
"""A registered orientation mode (:func:`gyrodemo.orientations.orientation_kinds`)."""
ApeShape = str
"""A registered APE shape (:func:`gyrodemo.ape.ape_kinds`)."""
PathKind = str
GainSchedule = str
"""A registered gain schedule (:func:`gyrodemo.gains.gain_kinds`)."""
"""A registered path kind (:func:`gyrodemo.paths.path_kinds`)."""
Law = Literal["task", "joint"]


_T = TypeVar("_T")


def _view(sc: Any, cls: type[_T]) -> _T:
    """A section class filled from the scenario's flat fields of the same names."""
    return cls(**{f.name: getattr(sc, f.name) for f in dataclasses.fields(cls)})  # type: ignore[arg-type]


def setting(
    default: _T = _REQUIRED,
    *,
    section: str,
    range: tuple[float, float] | None = None,  # noqa: A002 - the word the declarations read
    unit: str = "",
    slider: Slider | None = None,
    symbol: str = "",
) -> _T:
    """A Scenario field declared with its section, valid range and unit.

    The range and unit live with the field; :data:`PARAM_RANGES`, :data:`UNITS` and
    :data:`SECTIONS` are read from these declarations. ``slider``: how a panel shows it (its
    label, the slider's ends within the range, the step; :data:`SLIDERS`); ``symbol``: what a
    line of changes calls it (``k_p^g``).
    """
    metadata: dict[str, Any] = {"section": section, "unit": unit}
    if range is not None:
        metadata["range"] = range
    if slider is not None:
        metadata["slider"] = slider
    if symbol:
        metadata["symbol"] = symbol
    if default is _REQUIRED:
        return dataclasses.field(metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One run of the gyroscopic controller: robot, start, goal, law and gains.

    Gains given as a float apply to every axis (or joint); a tuple gives one per axis.
    """

    name: str = setting(section="about")
    robot: str = setting(section="start")
    description: str = setting("", section="about")
    thesis_ref: str = setting("", section="about")
    title: str = setting("", section="about")
    """What the run shows in a few words, for menus: "cup upright on a line" (the app's
    scenario list puts the thesis reference and the robot before it)."""
    notes: str = setting("", section="about")
    """The choices this scenario makes where the thesis is silent, and why."""
    ee_frame: str = setting("", section="start")
    """End-effector frame ('' = the robot's default)."""
    q0: Vec = setting((), section="start", unit="rad")
    """Start configuration ('()' = the robot's home)."""
    v0: Vec = setting((), section="start", unit="rad/s")
    """Start joint velocity ('()' = at rest)."""
    duration_s: float = setting(5.0, section="run", range=(0.001, 600.0), unit="s")
    law: Law = setting("task", section="law")
    """'task': Table 4.1's task-space law; 'joint': Appendix A's joint-space gyroscopic law."""
    goal_position: Vec = setting((), section="goal", unit="m")
    """Goal position: 2 entries for planar arms, 3 otherwise ('()' = the robot's default)."""
    goal_rotation: tuple[Vec, ...] | None = setting(None, section="goal")
    """Goal rotation matrix, rows (None = the start orientation)."""
    goal_axis: Vec | None = setting(None, section="goal")
    """Goal direction of the EEF z axis for one-axis orientation (None = world +z)."""
    goal_theta: float = setting(0.0, section="goal", range=(-math.pi, math.pi), unit="rad")
    """Goal planar orientation θ (rad), orientation='planar' only."""
    orientation: Orientation = setting("none", section="orientation")
    ape: ApeShape = setting("quadratic", section="law")
    K_p: float | Vec = setting(
        5.0,
        section="law",
        range=(0.0, 2000.0),
        unit="N/m",
        slider=Slider("K_p stiffness", 0.0, 100.0, 0.5),
        symbol="K_p",
    )
    """Position APE stiffness (N/m); for orientation='planar' the third entry acts on θ."""
    lam: float = setting(
        5.0,
        section="law",
        range=(0.1, 500.0),
        unit="1/m",
        slider=Slider("lambda logcosh", 0.5, 100.0, 0.5),
        symbol="lambda",
    )
    """Log-cosh APE sharpness λ (1/m)."""
    gamma: float = setting(
        1.0,
        section="law",
        range=(0.0, 100.0),
        unit="N m",
        slider=Slider("gamma rot APE", 0.0, 20.0, 0.1),
        symbol="gamma",
    )
    """Orientation APE gain γ (N m)."""
    orientation_ape: ApeShape = setting("quadratic", section="law")
    """Shape of the orientation APE over s = √(2Û_o/γ) (``quadratic`` is the thesis's
    (4.9)/(4.12); ``logcosh``: γ/λ_o log cosh(λ_o s)); any kind in :mod:`gyrodemo.ape`."""
    lam_o: float = setting(
        10.0,
        section="law",
        range=(0.1, 500.0),
        unit="",
        slider=Slider("lambda_o rot logcosh", 0.5, 100.0, 0.5),
        symbol="lambda_o",
    )
    """Sharpness λ_o of a log-cosh orientation APE (s is dimensionless: 2 sin(φ/2))."""
    C_d: float | Vec = setting(
        0.5,
        section="law",
        range=(0.0, 50.0),
        unit="N m s/rad",
        slider=Slider("C_d damping", 0.0, 10.0, 0.05),
        symbol="C_d",
    )
    """Joint damping (N m s/rad)."""
    k_pg: float = setting(
        0.0,
        section="law",
        range=(0.0, 1000.0),
        unit="N s²/m²",
        slider=Slider("k_p^g gyro pos", 0.0, 300.0, 1.0),
        symbol="k_p^g",
    )
    """Position gyroscopic gain k_p^g (N s²/m² per unit field)."""
    k_og: float = setting(
        0.0,
        section="law",
        range=(0.0, 1000.0),
        unit="N m s²",
        slider=Slider("k_o^g gyro rot", 0.0, 100.0, 0.5),
        symbol="k_o^g",
    )
    """Orientation gyroscopic gain k_o^g."""
    k_pg_mode: GainSchedule = setting("constant", section="law")
    """How k_p^g is scheduled: a kind registered in :mod:`gyrodemo.gains` (constant, ...)."""
    obstacle: Vec | None = setting(None, section="law", range=(-5.0, 5.0), unit="m")
    """A spherical obstacle for the end effector: (x, y, z, radius), or (x, y, radius) for a
    planar arm (a circle in its plane); None: none. Only the end effector avoids it."""
    k_obs: float = setting(0.0, section="law", range=(0.0, 10000.0), unit="N s²/m²")
    """Gyroscopic steering away from the obstacle (work-free), within obstacle_margin."""
    obstacle_margin: float = setting(0.1, section="law", range=(0.001, 2.0), unit="m")
    """Clearance within which the steering acts, fading as (1 − d/margin)²."""
    k_repel: float = setting(0.0, section="law", range=(0.0, 100000.0), unit="N/m")
    """Stiffness of the repelling potential ½ k_repel (repel_margin − d)² near the surface."""
    repel_margin: float = setting(0.02, section="law", range=(0.0, 1.0), unit="m")
    """Clearance within which the repelling potential acts."""
    path: PathKind = setting("line", section="path")
    """The desired path: a kind registered in :mod:`gyrodemo.paths` (line, circle, none, ...)."""
    plugin_params: tuple[tuple[str, ParamValue], ...] = setting((), section="plugins")
    """The plug-ins' parameters (of paths, gain schedules, ...) this scenario sets, as
    sorted (flat name, value) pairs; the rest take their declared defaults. Read one with
    :meth:`value`; set them by their flat names (``rho``, ``circle_radius``, ...) in TOML,
    ``--set`` or :func:`with_changes`."""
    q_bar: Vec = setting((), section="law")
    """Joint-space desired velocity direction q̄ (law='joint')."""
    k_jg: float = setting(
        0.0,
        section="law",
        range=(0.0, 1000.0),
        unit="N m s²",
        slider=Slider("k_g joint gyro", 0.0, 50.0, 0.5),
        symbol="k_g",
    )
    """Joint-space gyroscopic gain k_g (law='joint')."""
    gravity_compensation: bool = setting(True, section="law")
    dt_s: float = setting(1e-3, section="run", range=(1e-5, 0.01), unit="s")
    """Physics step (s)."""
    control_rate_hz: float = setting(
        0.0,
        section="plant",
        range=(0.0, 100_000.0),
        unit="Hz",
        slider=Slider("control [Hz] 0=all", 0.0, 2000.0, 10.0),
        symbol="control",
    )
    """Controller update rate, zero-order hold between updates (0 = every physics step)."""
    coulomb: float | Vec = setting(0.0, section="plant", range=(0.0, 50.0), unit="N m")
    """Coulomb friction per joint (N m), smoothed by tanh(v / coulomb_smoothing)."""
    coulomb_smoothing: float = setting(0.01, section="plant", range=(1e-4, 1.0), unit="rad/s")
    """Velocity scale of the Coulomb smoothing (rad/s)."""
    viscous: float | Vec = setting(0.0, section="plant", range=(0.0, 50.0), unit="N m s/rad")
    """Viscous joint friction (N m s/rad)."""
    velocity_noise: float = setting(
        0.0,
        section="plant",
        range=(0.0, 10.0),
        unit="rad/s",
        slider=Slider("vel. noise [rad/s]", 0.0, 0.5, 0.005),
        symbol="vel. noise",
    )
    """Standard deviation of the joint-velocity measurement noise (rad/s)."""
    velocity_filter_hz: float = setting(0.0, section="plant", range=(0.0, 10_000.0), unit="Hz")
    """Cut-off of a first-order low-pass filter on measured velocity (0 = unfiltered)."""
    encoder_bits: int = setting(0, section="plant", range=(0, 32), unit="bit")
    """Encoder resolution: 0 = exact angles and velocity; N = angles quantised to 2π/2^N and
    velocity by backward difference of them over a control period (how the thesis's rigs
    measured it)."""
    control_delay_s: float = setting(0.0, section="plant", range=(0.0, 0.1), unit="s")
    """Latency from measurement to applied torque (s), rounded to physics steps."""
    digital_damping: bool = setting(False, section="plant")
    """False: the joint damping C_d acts like an analog damper (integrated implicitly, stable
    for any value). True: the controller computes −C_d q̇ from the measured velocity and holds
    it with the other terms, as a digital controller does (can chatter or go unstable)."""
    torque_limit: float | Vec = setting(0.0, section="plant", range=(0.0, 10_000.0), unit="N m")
    """Per-joint torque saturation (N m, 0 = none)."""
    seed: int = setting(0, section="run")
    goal_tolerance_m: float = setting(0.01, section="run", range=(1e-5, 1.0), unit="m")
    """Distance that counts as having reached the goal (time_to_goal_s)."""
    thesis: Mapping[str, float] = dataclasses.field(
        default_factory=dict, compare=False, metadata={"section": "thesis"}
    )
    """Numbers the thesis reports for this run (metric name -> value)."""
    thesis_runs: Mapping[str, Mapping[str, float]] = dataclasses.field(
        default_factory=dict, compare=False, metadata={"section": "thesis"}
    )
    """Numbers the thesis reports for variants of this run: variant (the part after '/' of
    a report run id, e.g. 'k_jg=0.5' or 'quadratic') -> metric name -> value. In TOML,
    ``[thesis_runs."k_jg=0.5"]`` tables."""
    twin_of: str = setting("", section="about")
    """For a k^g = 0 twin: the gyroscopic scenario it mirrors."""

    @property
    def run_settings(self) -> RunSettings:
        """The run section (duration, step, seed, goal tolerance)."""
        return _view(self, RunSettings)

    @property
    def start_settings(self) -> StartSettings:
        """The start section (q0, v0, end-effector frame)."""
        return _view(self, StartSettings)

    @property
    def goal_settings(self) -> GoalSettings:
        """The goal section (position, rotation, axis, θ)."""
        return _view(self, GoalSettings)

    @property
    def law_settings(self) -> LawSettings:
        """The law section (law, APE, damping, gyroscopic gains)."""
        return _view(self, LawSettings)

    @property
    def plant_settings(self) -> PlantSettings:
        """The plant section (sampling, friction, noise, encoders, latency, saturation)."""
        return _view(self, PlantSettings)

    def value(self, name: str) -> Any:
        """The value of the field or path parameter with flat name ``name``.

        Raises:
            InvalidScenario: No field or path parameter has that name.

        """
        if name in _DATACLASS_FIELDS:
            return getattr(self, name)
        param = params.declared().get(name)
        if param is None:
            raise InvalidScenario(f"unknown scenario field {quote(name)}")
        return dict(self.plugin_params).get(name, param.default)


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


_DATACLASS_FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Scenario))
_PATH_PARAM_NAMES: tuple[str, ...] = tuple(params.declared())
FIELD_NAMES: tuple[str, ...] = (
    *(f for f in _DATACLASS_FIELDS if f != "plugin_params"),
    *_PATH_PARAM_NAMES,
)
"""Every flat name a scenario file may set: the fields and the registered path parameters."""
SETTABLE_FIELDS: tuple[str, ...] = tuple(
    f for f in FIELD_NAMES if f not in ("name", "thesis", "thesis_runs")
)
"""The flat names :func:`with_changes` (and ``gyrodemo run --set``) may change."""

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
    a bool, None, a string, a tuple or a dict), be finite, lie in :data:`PARAM_RANGES`
    and be one of its choices. Entry counts that depend on the robot (q0, v0, per-joint
    gains) are checked when the :class:`~gyrodemo.control.Controller` is built.

    Raises:
        InvalidScenario: A field has the wrong type, is out of its range, not finite, or not one
            of its choices. The message names the field and what is valid, and quotes at
            most 40 characters of the bad value.

    """
    for name in FIELD_KINDS:
        check_field(sc, name)
    return sc


def check_field(sc: Scenario, name: str) -> None:
    """Check one field of ``sc`` (a dataclass field, not a path parameter).

    Raises:
        InvalidScenario: As :func:`validate`, for this field.

    """
    _check_field(name, FIELD_KINDS[name], getattr(sc, name))
    if name == "goal_position" and any(abs(x) > _GOAL_POSITION_LIMIT_M for x in sc.goal_position):
        raise InvalidScenario(
            f"goal_position {quote(sc.goal_position)} is out of range;"
            f" |x_i| <= {_GOAL_POSITION_LIMIT_M:g} m"
        )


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
