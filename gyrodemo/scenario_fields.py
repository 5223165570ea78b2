"""The Scenario dataclass: every setting of one run, each field declared with its section.

A field is declared with :func:`setting`: its section, valid range, unit, slider and symbol
live with it, and :mod:`gyrodemo.settings_tables` reads its tables (ranges, units, sections,
sliders, kinds) from these declarations. Load, change and validate scenarios with
:mod:`gyrodemo.scenario`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, Literal, TypeVar

from gyrodemo import params
from gyrodemo.errors import InvalidScenario
from gyrodemo.messages import quote
from gyrodemo.params import Slider
from gyrodemo.params import Value as ParamValue
from gyrodemo.sections import (
    GoalSettings,
    LawSettings,
    PlantSettings,
    RunSettings,
    StartSettings,
)

Vec = tuple[float, ...]
_REQUIRED: Any = object()
"""Marks a setting without a default."""
Orientation = str
"""A registered orientation mode (:func:`gyrodemo.orientations.orientation_kinds`)."""
ApeShape = str
"""A registered APE shape (:func:`gyrodemo.ape.ape_kinds`)."""
PathKind = str
"""A registered path kind (:func:`gyrodemo.paths.path_kinds`)."""
GainSchedule = str
"""A registered gain schedule (:func:`gyrodemo.gains.gain_kinds`)."""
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

    The range and unit live with the field; :data:`~gyrodemo.settings_tables.PARAM_RANGES`,
    :data:`~gyrodemo.settings_tables.UNITS` and :data:`~gyrodemo.settings_tables.SECTIONS` are
    read from these declarations. ``slider``: how a panel shows it (its label, the slider's
    ends within the range, the step; :data:`~gyrodemo.settings_tables.SLIDERS`); ``symbol``:
    what a line of changes calls it (``k_p^g``).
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
    ``--set`` or :func:`gyrodemo.scenario.with_changes`."""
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
        if name in DATACLASS_FIELDS:
            return getattr(self, name)
        param = params.declared().get(name)
        if param is None:
            raise InvalidScenario(f"unknown scenario field {quote(name)}")
        return dict(self.plugin_params).get(name, param.default)


DATACLASS_FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Scenario))
"""The names of the dataclass's fields, in declaration order (``plugin_params`` among them)."""
