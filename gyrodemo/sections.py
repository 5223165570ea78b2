"""The parts of a scenario as typed, frozen values: what each consumer reads.

A :class:`~gyrodemo.scenario_fields.Scenario` stores its settings by flat name (the one public
address: TOML keys, ``--set``, :func:`gyrodemo.with_changes`); each setting declares the
section it belongs to. These classes are the nested view of those sections, built by
``sc.law_settings``, ``sc.plant_settings``, ...: the controller reads the law, the
simulator the plant and the run, without a 45-field scenario in hand. A test keeps each
class's fields equal to its section's declared settings. The path and the orientation are
plug-ins (``sc.path`` with ``sc.plugin_params``, ``sc.orientation``), described by their
registered classes.
"""

from __future__ import annotations

import dataclasses

Vec = tuple[float, ...]


@dataclasses.dataclass(frozen=True)
class RunSettings:
    """How long and how finely the run is simulated, and what counts as arriving."""

    duration_s: float
    dt_s: float
    seed: int
    goal_tolerance_m: float


@dataclasses.dataclass(frozen=True)
class StartSettings:
    """Which arm, where it starts, and which frame is its end effector."""

    robot: str
    ee_frame: str
    q0: Vec
    v0: Vec


@dataclasses.dataclass(frozen=True)
class GoalSettings:
    """The goal pose as the scenario sets it (the controller places it: gyrodemo.goal)."""

    goal_position: Vec
    goal_rotation: tuple[Vec, ...] | None
    goal_axis: Vec | None
    goal_theta: float


@dataclasses.dataclass(frozen=True)
class LawSettings:
    """The control law: which law, the APE, damping and the gyroscopic gains."""

    law: str
    ape: str
    K_p: float | Vec
    lam: float
    gamma: float
    orientation_ape: str
    lam_o: float
    C_d: float | Vec
    k_pg: float
    k_og: float
    k_pg_mode: str
    obstacle: Vec | None
    k_obs: float
    obstacle_margin: float
    k_repel: float
    repel_margin: float
    q_bar: Vec
    k_jg: float
    gravity_compensation: bool


@dataclasses.dataclass(frozen=True)
class PlantSettings:
    """The sensing and actuation model: sampling, friction, noise, encoders, latency."""

    control_rate_hz: float
    coulomb: float | Vec
    coulomb_smoothing: float
    viscous: float | Vec
    velocity_noise: float
    velocity_filter_hz: float
    encoder_bits: int
    control_delay_s: float
    digital_damping: bool
    torque_limit: float | Vec


SECTION_CLASSES: dict[str, type] = {
    "run": RunSettings,
    "start": StartSettings,
    "goal": GoalSettings,
    "law": LawSettings,
    "plant": PlantSettings,
}
"""The section each class views (the keys of ``gyrodemo.settings_tables.SECTIONS``' values)."""
