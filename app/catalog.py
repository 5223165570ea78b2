"""Which scenario to run: defaults, a scenario for any robot, and the k^g = 0 ghost."""

from __future__ import annotations

import dataclasses

import gyrodemo as gd
from gyrodemo import orientations

DEFAULT_SCENARIO = "wam7-gyro-axis"
"""The 7-DoF WAM carrying a 'cup' along a straight line: the ghost (k^g = 0) visibly
bows off the line and tilts the cup by ~20°, the gyroscopic arm stays within ~2 cm and
~2° (thesis Fig 4.4 vs 4.6). The effect shows in the first second, in 3-D."""
FALLBACK_SCENARIO = "line-2dof"

PREFERRED = {
    "wam7": "wam7-gyro-axis",
    "wam4": "line-wam4",
    "planar2": "line-2dof",
    "planar3": "line-3dof",
}


def default_scenario() -> str:
    """The scenario the app opens with."""
    names = gd.scenario_names()
    return DEFAULT_SCENARIO if DEFAULT_SCENARIO in names else FALLBACK_SCENARIO


def _max(value: float | tuple[float, ...]) -> float:
    return float(max(value)) if isinstance(value, tuple) else float(value)


def adapt(sc: gd.Scenario, robot: str) -> gd.Scenario:
    """The same law and gains on another robot: its home start, default goal, scalar gains."""
    if sc.robot == robot:
        return sc
    spec = gd.load_robot(robot)
    takes = orientations.modes_for(planar=spec.planar)
    orientation = sc.orientation if sc.orientation in takes else "none"
    return gd.with_changes(
        dataclasses.replace(
            sc,
            name=f"{sc.name}@{robot}",
            robot=robot,
            ee_frame="",
            q0=(),
            v0=(),
            goal_position=(),
            goal_rotation=None,
            orientation=orientation,
            K_p=_max(sc.K_p),
            C_d=_max(sc.C_d),
            coulomb=0.0,
            viscous=0.0,
            torque_limit=0.0,
            q_bar=(),
            law="task",
        ),
        circle_center=None,  # the start moved: put the circle through the new one
    )


def scenario_for_robot(robot: str) -> gd.Scenario:
    """A preset for ``robot`` (its thesis scenario if any), else a generic line task."""
    names = gd.scenario_names()
    if PREFERRED.get(robot) in names:
        return gd.scenario(PREFERRED[robot])
    for name in names:
        sc = gd.scenario(name)
        if sc.robot == robot and not name.endswith("-kg0"):
            return sc
    line = gd.Scenario(
        name=f"{robot}-line",
        robot=robot,
        description=f"{robot}: straight line to the default goal with gyroscopic steering",
        K_p=10.0,
        C_d=1.0,
        k_pg=30.0,
        duration_s=10.0,
        dt_s=1e-3,
    )
    return gd.with_changes(line, rho=50.0)


GHOST_ZEROS = {"k_pg": 0.0, "k_og": 0.0, "k_jg": 0.0, "k_obs": 0.0}
"""What the ghost changes: every gyroscopic gain to zero."""


def ghost_of(sc: gd.Scenario) -> gd.Scenario:
    """The same run with every gyroscopic gain zero."""
    return gd.with_changes(sc, **GHOST_ZEROS)


def ghost_changes(changes: dict[str, object]) -> dict[str, object]:
    """A change of the class run as the ghost takes it: its gyroscopic gains stay zero."""
    return {k: v for k, v in changes.items() if k not in GHOST_ZEROS}


def choose(robot: str | None, scenario: str | None) -> gd.Scenario:
    """The scenario for ``serve(robot, scenario)``.

    Raises:
        ValueError: Unknown robot or scenario; the message lists the valid names.

    """
    if robot is not None and robot not in gd.robot_names():
        raise ValueError(f"unknown robot {robot!r}; valid robots: {', '.join(gd.robot_names())}")
    if scenario is not None:
        sc = gd.scenario(scenario)
        return adapt(sc, robot) if robot is not None else sc
    if robot is not None:
        return scenario_for_robot(robot)
    return gd.scenario(default_scenario())
