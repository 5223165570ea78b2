"""Scenarios: every setting of one run, as a flat frozen dataclass loaded from TOML.

Each preset lives in ``assets/scenarios/<name>.toml`` (installed as ``gyrodemo.assets``). A
scenario names its robot, start, goal, the parts of the control law that are on and every
gain. Use
``dataclasses.replace(sc, k_pg=0.0)`` (or :func:`with_changes`, which validates and parses
strings) to vary it.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from gyrodemo.paths import scenarios_dir

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

Vec = tuple[float, ...]
Orientation = Literal["none", "full", "axis", "planar"]
ApeShape = Literal["quadratic", "logcosh"]
PathKind = Literal["line", "circle", "none"]
Law = Literal["task", "joint"]


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One run of the gyroscopic controller: robot, start, goal, law and gains.

    Gains given as a float apply to every axis (or joint); a tuple gives one per axis.
    """

    name: str
    robot: str
    description: str = ""
    thesis_ref: str = ""
    notes: str = ""
    """The choices this scenario makes where the thesis is silent, and why."""
    ee_frame: str = ""
    """End-effector frame ('' = the robot's default)."""
    q0: Vec = ()
    """Start configuration ('()' = the robot's home)."""
    v0: Vec = ()
    """Start joint velocity ('()' = at rest)."""
    duration_s: float = 5.0
    law: Law = "task"
    """'task': Table 4.1's task-space law; 'joint': Appendix A's joint-space gyroscopic law."""
    goal_position: Vec = ()
    """Goal position: 2 entries for planar arms, 3 otherwise ('()' = the robot's default)."""
    goal_rotation: tuple[Vec, ...] | None = None
    """Goal rotation matrix, rows (None = the start orientation)."""
    goal_axis: Vec | None = None
    """Goal direction of the EEF z axis for one-axis orientation (None = world +z)."""
    goal_theta: float = 0.0
    """Goal planar orientation θ (rad), orientation='planar' only."""
    orientation: Orientation = "none"
    ape: ApeShape = "quadratic"
    K_p: float | Vec = 5.0
    """Position APE stiffness (N/m); for orientation='planar' the third entry acts on θ."""
    lam: float = 5.0
    """Log-cosh APE sharpness λ (1/m)."""
    gamma: float = 1.0
    """Orientation APE gain γ (N m)."""
    C_d: float | Vec = 0.5
    """Joint damping (N m s/rad)."""
    k_pg: float = 0.0
    """Position gyroscopic gain k_p^g (N s²/m² per unit field)."""
    k_og: float = 0.0
    """Orientation gyroscopic gain k_o^g."""
    path: PathKind = "line"
    rho: float = 100.0
    """Rectilinear field sharpness ρ: how hard the field points back at the line."""
    circle_center: Vec | None = None
    """Circle centre (None = the centre that puts start and goal on the circle, short arc)."""
    circle_radius: float = 0.18
    alpha: float = 100.0
    """Circle field pull onto the circle."""
    beta: float = 5.0
    """Circle field travel rate (sign = direction)."""
    circle_stretch: Vec = (1.0, 1.0)
    """Ellipse: stretch of the circle along its local x and y."""
    circle_angle_rad: float = 0.0
    """Ellipse: rotation of the stretch axes about the plane normal."""
    q_bar: Vec = ()
    """Joint-space desired velocity direction q̄ (law='joint')."""
    k_jg: float = 0.0
    """Joint-space gyroscopic gain k_g (law='joint')."""
    gravity_compensation: bool = True
    dt_s: float = 1e-3
    """Physics step (s)."""
    control_rate_hz: float = 0.0
    """Controller update rate, zero-order hold between updates (0 = every physics step)."""
    coulomb: float | Vec = 0.0
    """Coulomb friction per joint (N m), smoothed by tanh(v / coulomb_smoothing)."""
    coulomb_smoothing: float = 0.01
    """Velocity scale of the Coulomb smoothing (rad/s)."""
    viscous: float | Vec = 0.0
    """Viscous joint friction (N m s/rad)."""
    velocity_noise: float = 0.0
    """Standard deviation of the joint-velocity measurement noise (rad/s)."""
    velocity_filter_hz: float = 0.0
    """Cut-off of a first-order low-pass filter on measured velocity (0 = unfiltered)."""
    encoder_bits: int = 0
    """Encoder resolution: 0 = exact angles and velocity; N = angles quantised to 2π/2^N and
    velocity by backward difference of them over a control period (how the thesis's rigs
    measured it)."""
    control_delay_s: float = 0.0
    """Latency from measurement to applied torque (s), rounded to physics steps."""
    digital_damping: bool = False
    """False: the joint damping C_d acts like an analog damper (integrated implicitly, stable
    for any value). True: the controller computes −C_d q̇ from the measured velocity and holds
    it with the other terms, as a digital controller does (can chatter or go unstable)."""
    torque_limit: float | Vec = 0.0
    """Per-joint torque saturation (N m, 0 = none)."""
    seed: int = 0
    goal_tolerance_m: float = 0.01
    """Distance that counts as having reached the goal (time_to_goal_s)."""
    thesis: Mapping[str, float] = dataclasses.field(default_factory=dict, compare=False)
    """Numbers the thesis reports for this run (metric name -> value)."""
    twin_of: str = ""
    """For a k^g = 0 twin: the gyroscopic scenario it mirrors."""


ORIENTATIONS = ("none", "full", "axis", "planar")
APE_SHAPES = ("quadratic", "logcosh")
PATH_KINDS = ("line", "circle", "none")
LAWS = ("task", "joint")

#: Valid ranges of the numeric fields: sliders use them, ``validate`` enforces them.
PARAM_RANGES: dict[str, tuple[float, float]] = {
    "duration_s": (0.001, 600.0),
    "goal_theta": (-math.pi, math.pi),
    "K_p": (0.0, 2000.0),
    "lam": (0.1, 500.0),
    "gamma": (0.0, 100.0),
    "C_d": (0.0, 50.0),
    "k_pg": (0.0, 1000.0),
    "k_og": (0.0, 1000.0),
    "rho": (0.0, 1000.0),
    "circle_radius": (0.01, 2.0),
    "alpha": (0.0, 1000.0),
    "beta": (-50.0, 50.0),
    "circle_stretch": (0.1, 10.0),
    "circle_angle_rad": (-math.pi, math.pi),
    "k_jg": (0.0, 1000.0),
    "dt_s": (1e-5, 0.01),
    "control_rate_hz": (0.0, 100_000.0),
    "coulomb": (0.0, 50.0),
    "coulomb_smoothing": (1e-4, 1.0),
    "viscous": (0.0, 50.0),
    "velocity_noise": (0.0, 10.0),
    "velocity_filter_hz": (0.0, 10_000.0),
    "encoder_bits": (0, 32),
    "control_delay_s": (0.0, 0.1),
    "torque_limit": (0.0, 10_000.0),
    "goal_tolerance_m": (1e-5, 1.0),
}

_CHOICES: dict[str, tuple[str, ...]] = {
    "orientation": ORIENTATIONS,
    "ape": APE_SHAPES,
    "path": PATH_KINDS,
    "law": LAWS,
}

FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Scenario))


def _numbers(value: Any) -> list[float]:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return [float(value)]
    if isinstance(value, (tuple, list)):
        out: list[float] = []
        for item in value:
            out.extend(_numbers(item))
        return out
    return []


def validate(sc: Scenario) -> Scenario:
    """Check every field of ``sc``; return it unchanged when valid.

    Raises:
        ValueError: A field is out of its range, not finite, or not one of its choices.
            The message names the field and what is valid.

    """
    for name, choices in _CHOICES.items():
        if getattr(sc, name) not in choices:
            raise ValueError(
                f"{name}={getattr(sc, name)!r} is not valid; choose one of {', '.join(choices)}"
            )
    for name, (lo, hi) in PARAM_RANGES.items():
        for x in _numbers(getattr(sc, name)):
            if not math.isfinite(x) or not lo <= x <= hi:
                raise ValueError(f"{name}={x!r} is out of range; valid range is [{lo:g}, {hi:g}]")
    for name in ("q0", "v0", "goal_position", "goal_axis", "circle_center", "q_bar"):
        for x in _numbers(getattr(sc, name)):
            if not math.isfinite(x):
                raise ValueError(f"{name} must be finite numbers, got {getattr(sc, name)!r}")
    for x in _numbers(sc.goal_position):
        if abs(x) > 10.0:
            raise ValueError(f"goal_position {sc.goal_position} is out of range; |x_i| <= 10 m")
    if sc.goal_rotation is not None:
        rot = sc.goal_rotation
        if len(rot) != 3 or any(len(r) != 3 for r in rot):
            raise ValueError("goal_rotation must be a 3x3 rotation matrix (3 rows of 3)")
    if sc.goal_axis is not None and len(sc.goal_axis) != 3:
        raise ValueError("goal_axis must have 3 entries")
    return sc


def with_changes(sc: Scenario, **changes: Any) -> Scenario:
    """``dataclasses.replace`` that parses strings, checks names and validates the result.

    Args:
        sc: The scenario to change.
        **changes: Field name to new value. Strings are parsed as numbers, comma-separated
            tuples or choices, so CLI ``--set k_pg=50`` and ``--set C_d=1,2,3`` work.

    Raises:
        ValueError: Unknown field (the message lists the valid ones) or invalid value.

    """
    parsed: dict[str, Any] = {}
    for key, value in changes.items():
        if key not in FIELD_NAMES or key in ("name", "thesis"):
            settable = [f for f in FIELD_NAMES if f not in ("name", "thesis")]
            raise ValueError(f"unknown scenario field {key!r}; valid fields: {', '.join(settable)}")
        parsed[key] = _parse_value(key, value, getattr(sc, key))
    return validate(dataclasses.replace(sc, **parsed))


def _parse_value(key: str, value: Any, current: Any) -> Any:
    if not isinstance(value, str):
        return _freeze(value)
    text = value.strip()
    if key in _CHOICES or isinstance(current, str):
        return text
    if isinstance(current, bool):
        if text.lower() in ("1", "true", "yes", "on"):
            return True
        if text.lower() in ("0", "false", "no", "off"):
            return False
        raise ValueError(f"{key} must be true or false, got {value!r}")
    try:
        if text.lower() in ("none", ""):
            return None if current is None or key.startswith("goal_") else ()
        if "," in text:
            return tuple(float(p) for p in text.split(",") if p.strip())
        if isinstance(current, int):
            return int(text)
        return float(text)
    except ValueError:
        raise ValueError(f"{key}={value!r} is not a number (or comma-separated numbers)") from None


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
        ValueError: No such scenario; the message lists the valid names.

    """
    names = scenario_names()
    if name not in names:
        shown = name if len(name) <= 40 else name[:40] + "..."
        raise ValueError(f"unknown scenario {shown!r}; valid scenarios: {', '.join(names)}")
    return load_scenario_file(scenarios_dir() / f"{name}.toml")


def _read_toml(path: Path, depth: int = 0) -> dict[str, Any]:
    """Read a scenario file; ``extends = "other"`` starts from another preset's keys."""
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    base = raw.pop("extends", None)
    if base is None:
        return raw
    if depth > 4:
        raise ValueError(f"{path.name}: 'extends' chain too deep")
    if not isinstance(base, str) or not base.replace("-", "").replace("_", "").isalnum():
        raise ValueError(f"{path.name}: 'extends' must name a scenario in the same folder")
    base_path = path.with_name(f"{base}.toml")
    if not base_path.is_file():
        raise ValueError(f"{path.name}: extends unknown scenario {base!r}")
    merged = _read_toml(base_path, depth + 1)
    for key in ("name", "thesis", "notes", "description"):
        merged.pop(key, None)
    merged.update(raw)
    return merged


def load_scenario_file(path: str | Path) -> Scenario:
    """Load a scenario from a TOML file (top-level keys = :class:`Scenario` fields).

    Raises:
        ValueError: Unknown keys or invalid values, naming the file.

    """
    path = Path(path)
    raw = _read_toml(path)
    raw["name"] = raw.get("name", path.stem)
    unknown = sorted(set(raw) - set(FIELD_NAMES))
    if unknown:
        raise ValueError(
            f"{path.name}: unknown keys {unknown}; valid keys: {', '.join(FIELD_NAMES)}"
        )
    fields: dict[str, Any] = {k: (dict(v) if k == "thesis" else _freeze(v)) for k, v in raw.items()}
    try:
        return validate(Scenario(**fields))
    except ValueError as err:
        raise ValueError(f"{path.name}: {err}") from None
