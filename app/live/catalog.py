"""Which scenario to run: defaults, the presenter's menu, a scenario for any robot, the ghost.

The menu (:func:`menu`) is the "Scenario" dropdown: one human title per shipped scenario but
the ``-kg0`` twins (the ghost arm runs the twin beside every run), the default first, then
in the thesis's order, so the list reads grouped by chapter and figure. A title is made of
the scenario file's own metadata: its ``thesis_ref`` (shortened to "Fig 4.6", "Remark 5",
"Ch 5", "Table A.1"; "Other arm" for a demo on an arm the thesis did not use), its robot's
``label`` and its ``title``, e.g. "Fig 4.6 · WAM 7 · cup upright on a line".
"""

from __future__ import annotations

import dataclasses
import functools
import re

import gyrodemo as gd
from gyrodemo import arm_demo, orientations, own_arm
from gyrodemo.preset_changes import changes_line, preset_of
from gyrodemo.robots import ROBOT_SPECS
from gyrodemo.scenario import own_scenario_names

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


MENU_SEPARATOR = " · "
_REF = re.compile(r"^(Figs?|Table|Remark|Ch\.?)\s*(?:([A-Z])\.)?(\d+)(?:\.(\d+))?")
"""The head of a ``thesis_ref``: its kind and number ("Fig 3.7", "Table A.1", "Ch. 5")."""


def _ref(thesis_ref: str) -> tuple[str, tuple[int, ...]]:
    """A reference's short label and where it sorts (the thesis's order).

    Figures of Ch. 3 and 4 by number, then remarks (their reference names no chapter),
    then Ch. 5's future work, the appendix, and last demos on other arms.
    """
    m = _REF.match(thesis_ref.strip())
    if m is None:
        other = thesis_ref.strip().lower().startswith("demo")
        return ("Other arm" if other else ""), (6 if other else 7,)
    kind, appendix, major, minor = m.group(1), m.group(2), int(m.group(3)), m.group(4)
    kind = {"Figs": "Fig", "Ch.": "Ch"}.get(kind, kind)
    number = (f"{appendix}." if appendix else "") + str(major) + (f".{minor}" if minor else "")
    label = f"{kind} {number}"
    if appendix:
        return label, (5, ord(appendix), major, int(minor or 0))
    if kind == "Remark":
        return label, (3, major)
    if kind == "Ch":
        return label, (4, major)
    return label, (2, major, int(minor or 0))


def _robot_label(robot: str) -> str:
    spec = ROBOT_SPECS.get(robot)
    return spec.label if spec is not None and spec.label else robot


OWN_LABEL = "Yours"
"""What an operator's own scenario (``serve --scenario FILE.toml``) shows in place of a
thesis reference."""


def _own(name: str) -> bool:
    return name in own_scenario_names()


def scenario_title(sc: gd.Scenario) -> str:
    """A scenario's title in the menu: "Fig 4.6 · WAM 7 · cup upright on a line".

    A ``-kg0`` twin ends in "· k^g = 0"; a scenario with no ``title`` gives its name; an
    operator's own starts with "Yours" and ends with its name.
    """
    if _own(sc.name):
        label = sc.title if sc.title and sc.title != sc.name else ""
        parts = [OWN_LABEL, _robot_label(sc.robot), f"{label} ({sc.name})" if label else sc.name]
        return MENU_SEPARATOR.join(parts)
    parts = [_ref(sc.thesis_ref)[0], _robot_label(sc.robot), sc.title or sc.name]
    if sc.twin_of:
        parts.append("k^g = 0")
    return MENU_SEPARATOR.join(p for p in parts if p)


def menu() -> tuple[tuple[str, str], ...]:
    """The scenario dropdown's entries: (title, scenario name).

    The operator's own scenarios first (``serve --scenario FILE.toml``), then the default,
    then in the thesis's order; every shipped scenario but the ``-kg0`` twins.

    Raises:
        ValueError: Two scenarios would get the same title (give one a ``title`` of its own).

    """
    return _menu(tuple(own_scenario_names()))


@functools.lru_cache(maxsize=4)
def _menu(own: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    robots = gd.robot_names()
    first = default_scenario()
    entries = []
    for name in gd.scenario_names():
        sc = gd.scenario(name)
        if sc.twin_of:
            continue
        robot = robots.index(sc.robot) if sc.robot in robots else len(robots)
        order = (-1,) if name in own else (0,) if name == first else _ref(sc.thesis_ref)[1]
        entries.append((order, robot, name, scenario_title(sc)))
    entries.sort()
    titles = [title for *_, title in entries]
    twice = sorted({t for t in titles if titles.count(t) > 1})
    if twice:
        raise ValueError(f"scenarios share a menu title: {', '.join(twice)}")
    return tuple((title, name) for _, _, name, title in entries)


def menu_for(sc: gd.Scenario) -> tuple[tuple[str, str], ...]:
    """The menu while ``sc`` runs.

    A scenario not in it (a twin given to ``serve``, an arm it was adapted to) is added at
    the end, so the dropdown can show it.
    """
    entries = menu()
    if any(name == sc.name for _, name in entries):
        return entries
    title = scenario_title(sc)
    if any(t == title for t, _ in entries):
        title = f"{title} ({sc.name})"
    return (*entries, (title, sc.name))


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
    if robot in own_arm.registered():  # the operator's arm: a demo derived from it
        return arm_demo.demo_scenario(robot)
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


def preset_for(sc: gd.Scenario) -> gd.Scenario | None:
    """The preset ``sc`` started from: the shipped one, or one adapted to another arm."""
    base, at, robot = sc.name.rpartition("@")
    if at and base in gd.scenario_names() and robot in gd.robot_names():
        return adapt(gd.scenario(base), robot)
    return preset_of(sc)


@functools.lru_cache(maxsize=64)
def changed_from_preset(sc: gd.Scenario) -> str:
    """``k_o^g = 0 (preset 10)``: what the run changed from its preset; "" for nothing.

    Cached by the (frozen, hashable) scenario: the readout and panels ask a few times a
    second, the scenario changes only when someone changes it.
    """
    return changes_line(sc, preset_for(sc))
