"""Machine-checkable claims of a lesson's "try this" steps, and how to test them headless.

A claim is one or more conditions on a metric of a run: the scenario with the step's changes.
Each condition compares the metric with a number, with the same metric of the unchanged
scenario ("before") or with that of the ghost (the changed scenario with every gyroscopic
gain zero, as the app draws it: :func:`catalog.ghost_of`)::

    check = { metric = "max_tilt_deg", above_before = 2.0 }     # tilts > 2x as much as before
    check = [{ metric = "distance_to_ghost_m", below = 1e-9 },  # every condition must hold
             { metric = "max_gyro_power_w", below = 1e-9 }]
    check = "none"                                              # not machine-checkable

Metrics are the keys of :func:`gyrodemo.studies.metrics.compute_metrics`, those of :data:`DERIVED`
and :data:`GHOST_DISTANCE`. ``duration_s`` in any condition shortens every run of the check
(one value per check), for claims about the start of a motion.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

import gyrodemo as gd
from gyrodemo.measures import segment_deviation

from ..live import catalog

RELATIONS: dict[str, str] = {
    "below": "< {value:g}",
    "above": "> {value:g}",
    "below_before": "< {value:g} × the unchanged run's",
    "above_before": "> {value:g} × the unchanged run's",
    "below_ghost": "< {value:g} × the ghost's",
    "above_ghost": "> {value:g} × the ghost's",
}
"""How a condition compares its metric, and how a report words it."""


def _kinetic_energy_change(arm: gd.Result) -> float:
    kinetic = arm.kinetic_j
    if kinetic.size == 0 or kinetic[0] <= 0.0:
        return math.nan
    return float((np.max(kinetic) - np.min(kinetic)) / kinetic[0])


def _path_error(arm: gd.Result) -> float:
    m = arm.metrics
    return m.get("max_path_deviation_m", m.get("max_contour_error_m", math.nan))


def _line_and_goal(res: gd.Result) -> tuple[np.ndarray, np.ndarray, int]:
    """Deviation from the desired segment [m] (as the app's plot), distance to the goal [m].

    Also returns the first sample within the goal tolerance (the length if never).
    """
    dim = 2 if gd.load_robot(res.scenario.robot).planar else 3
    a, b, p = res.anchor[:dim], res.goal[:dim], res.x[:, :dim]
    to_goal = np.linalg.norm(p - b, axis=1)
    reached = np.nonzero(to_goal < res.scenario.goal_tolerance_m)[0]
    first = int(reached[0]) if reached.size else len(to_goal)
    return np.atleast_1d(segment_deviation(p, a, b)), to_goal, first


def _deviation_until_goal(arm: gd.Result) -> float:
    if arm.scenario.path != "line" or arm.t.size == 0:
        return math.nan
    deviation, _, first = _line_and_goal(arm)
    return float(np.max(deviation[: first + 1]))


def _overshoot(arm: gd.Result) -> float:
    if arm.scenario.path != "line" or arm.t.size == 0:
        return math.nan
    _, to_goal, first = _line_and_goal(arm)
    return float(np.max(to_goal[first:])) if first < len(to_goal) else math.nan


DERIVED: dict[str, Callable[[gd.Result], float]] = {
    "kinetic_energy_change_rel": _kinetic_energy_change,
    "max_path_error_m": _path_error,
    "max_deviation_until_goal_m": _deviation_until_goal,
    "overshoot_m": _overshoot,
}
"""Metrics of a run beyond the library's:

- kinetic_energy_change_rel: (max T − min T) / T(0);
- max_path_error_m: the largest deviation from the line or circle, whichever the path is [m];
- max_deviation_until_goal_m: the largest deviation from the line until the hand first
  comes within ``goal_tolerance_m`` of the goal [m];
- overshoot_m: the farthest the hand gets from the goal after that [m].

The last two are nan unless the path is a line.
"""

GHOST_DISTANCE = "distance_to_ghost_m"
"""The largest distance between the arm's and the ghost's EEF over the run [m]."""


@dataclasses.dataclass(frozen=True)
class Condition:
    """One comparison: ``metric`` of the changed run ``relation`` ``value``."""

    metric: str
    relation: str
    value: float

    def describe(self) -> str:
        """The condition in words, e.g. ``max_tilt_deg > 2 × the unchanged run's``."""
        return f"{self.metric} {RELATIONS[self.relation].format(value=self.value)}"


@dataclasses.dataclass(frozen=True)
class Check:
    """A step's machine-checkable claim: every condition must hold."""

    conditions: tuple[Condition, ...]
    duration_s: float | None = None
    """Simulated time of the runs [s] (None = the scenario's own duration)."""


@dataclasses.dataclass(frozen=True)
class Verdict:
    """A condition measured: the changed run's value, the reference it met or missed."""

    condition: Condition
    measured: float
    reference: float
    ok: bool

    def __str__(self) -> str:
        mark = "ok" if self.ok else "FAILED"
        return f"{self.condition.describe()}: {self.measured:.4g} vs {self.reference:.4g} {mark}"


def parse_check(raw: object, where: str) -> Check | None:
    """A check from a lesson file: ``"none"``, one condition table or a list of them.

    Args:
        raw: The TOML value of a step's ``check`` key.
        where: The file and step, for error messages.

    Returns:
        The check, or None for ``"none"`` (a step the student can only do by hand).

    Raises:
        ValueError: Anything else; the message names ``where`` and what is valid.

    """
    if raw == "none":
        return None
    items = raw if isinstance(raw, list) else [raw]
    tables: list[dict[str, Any]] = [t for t in items if isinstance(t, dict)]
    if not tables or len(tables) != len(items):
        raise ValueError(f'{where}: check must be "none", a table or a list of tables')
    durations = [t["duration_s"] for t in tables if "duration_s" in t]
    if not all(_is_number(d) and d > 0 for d in durations):
        raise ValueError(f"{where}: check duration_s must be a number > 0, got {durations!r}")
    if len(set(durations)) > 1:
        raise ValueError(f"{where}: one duration_s per check, got {durations}")
    duration = float(durations[0]) if durations else None
    conditions = tuple(_parse_condition(t, where) for t in tables)
    return Check(conditions, duration)


def _is_number(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _parse_condition(table: Mapping[str, Any], where: str) -> Condition:
    unknown = sorted(set(table) - {"metric", "duration_s", *RELATIONS})
    if unknown:
        raise ValueError(
            f"{where}: unknown check key {unknown[0]!r}; valid: metric, duration_s, "
            + ", ".join(RELATIONS)
        )
    metric = table.get("metric")
    if not isinstance(metric, str) or not metric:
        raise ValueError(f"{where}: check needs metric = a metric name (string)")
    relations = [r for r in RELATIONS if r in table]
    if len(relations) != 1:
        raise ValueError(f"{where}: check needs exactly one of {', '.join(RELATIONS)}")
    value = table[relations[0]]
    if not _is_number(value):
        raise ValueError(f"{where}: check {relations[0]} must be a number, got {value!r}")
    return Condition(metric, relations[0], float(value))


class Runs:
    """Simulations by scenario, each run once: steps of one lesson share their runs."""

    def __init__(self) -> None:
        self._done: dict[gd.Scenario, gd.Result] = {}

    def of(self, sc: gd.Scenario) -> gd.Result:
        """The run of ``sc`` (simulated on first use)."""
        if sc not in self._done:
            self._done[sc] = gd.simulate(sc)
        return self._done[sc]

    def measure(self, sc: gd.Scenario, metric: str) -> float:
        """``metric`` of the run of ``sc``.

        Raises:
            ValueError: The metric does not apply to this run; the message lists those that do.

        """
        res = self.of(sc)
        if metric == GHOST_DISTANCE:
            ghost = self.of(catalog.ghost_of(sc))
            n = min(len(res.t), len(ghost.t))
            return float(np.max(np.linalg.norm(res.x[:n] - ghost.x[:n], axis=1), initial=0.0))
        if metric in DERIVED:
            return DERIVED[metric](res)
        if metric not in res.metrics:
            valid = ", ".join([*sorted(res.metrics), *DERIVED, GHOST_DISTANCE])
            raise ValueError(f"metric {metric!r} does not apply to {sc.name}; valid: {valid}")
        return res.metrics[metric]


def evaluate(
    sc: gd.Scenario, changes: Mapping[str, Any], check: Check, runs: Runs | None = None
) -> list[Verdict]:
    """Carry out a step headless: ``sc`` with ``changes`` against the check's conditions.

    Args:
        sc: The scenario the lesson is shown for.
        changes: The step's scenario changes (field name to value).
        check: The step's claim.
        runs: Simulations to reuse across steps (a fresh cache if None).

    Returns:
        One verdict per condition, in order.

    """
    runs = runs or Runs()
    if check.duration_s is not None:
        sc = gd.with_changes(sc, duration_s=check.duration_s)
    changed = gd.with_changes(sc, **changes)
    verdicts = []
    for cond in check.conditions:
        measured = runs.measure(changed, cond.metric)
        if cond.relation.endswith("_before"):
            reference = cond.value * runs.measure(sc, cond.metric)
        elif cond.relation.endswith("_ghost"):
            reference = cond.value * runs.measure(catalog.ghost_of(changed), cond.metric)
        else:
            reference = cond.value
        ok = measured < reference if cond.relation.startswith("below") else measured > reference
        verdicts.append(Verdict(cond, measured, reference, ok))
    return verdicts
