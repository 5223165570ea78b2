"""Measures of a run whose APE goal steps from waypoint to waypoint (writing).

The contour error counts only the inked strokes: each sample taken while an inked segment is
active is measured against that segment and its neighbours (the corner it is rounding); the
pen-up moves are measured apart. Each switch of waypoint moves the APE's goal, which changes
the potential energy at once by a jump Û(x; new goal) − Û(x; old goal): the switch's work.
The energy minus those jumps is what must never rise (damping and friction only take energy
away, the gyroscopic force does no work).
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from gyrodemo.law.control import Controller
from gyrodemo.measures import energy_increase
from gyrodemo.scenario_fields import Scenario


class Samples(Protocol):
    """What :func:`waypoint_metrics` reads of a run (a :class:`~gyrodemo.simulation.Result`)."""

    scenario: Scenario
    t: np.ndarray
    p: np.ndarray
    energy_j: np.ndarray


def _position_potential(ctrl: Controller, goal: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Û_p of each sample toward its goal (J): goal and p (N, dim)."""
    e = goal - p
    total = np.zeros(len(p))
    for i, k in enumerate(ctrl.K):
        total += ctrl.ape.potential(e[:, i], k, ctrl.lam)
    return total


COVERAGE_RADIUS_M = 0.003
"""A point of a stroke counts as written when the pen passed within this distance of it."""


def ink_coverage(path: Any, pen: np.ndarray, spacing_m: float = 0.001) -> float:
    """The fraction of the strokes' length the pen passed within :data:`COVERAGE_RADIUS_M`.

    The contour error says how far the pen strayed; this says how much of the word it
    drew (a pen that cuts a corner or stops short of a stem's top strays little but misses
    ink).

    Args:
        path: A path with ``strokes`` (the inked polylines).
        pen: The pen's positions while inking (N, dim).
        spacing_m: Spacing of the points checked along the strokes.

    """
    points = []
    for stroke in path.strokes(per_segment=64):
        steps = np.linalg.norm(np.diff(stroke, axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(steps)])
        at = np.arange(0.0, s[-1] + 1e-12, spacing_m)
        points.append(
            np.column_stack([np.interp(at, s, stroke[:, k]) for k in range(stroke.shape[1])])
        )
    if not points or len(pen) == 0:
        return 0.0
    checked = np.vstack(points)
    covered = np.zeros(len(checked), dtype=bool)
    for chunk in range(0, len(pen), 2000):  # bounded memory: 2000 x points at a time
        d = np.linalg.norm(checked[:, None, :] - pen[None, chunk : chunk + 2000, :], axis=2)
        covered |= d.min(axis=1) <= COVERAGE_RADIUS_M
    return float(np.mean(covered))


def waypoint_metrics(res: Samples, ctrl: Controller) -> dict[str, float]:
    """The writing's measures: time, the ink's error and coverage, the switches' work.

    time_s, the ink's max and RMS contour error and its coverage, the pen-up moves' error
    (all up to time_s, when the pen stops), the switches' work and the energy rise net of it.

    Args:
        res: The run, sampled at every control step (the switching is replayed on it).
        ctrl: Its controller, whose path moves the APE goal (``moves_goal``).

    """
    path: Any = ctrl.path
    dim = path.dim
    p = res.p[:, :dim]
    active = path.active_series(p)
    ink = path.ink()
    count = len(ink)
    error = np.full(len(p), np.inf)
    for index in np.unique(active):
        rows = active == index
        for neighbour in (index - 1, index, index + 1):
            if 0 <= neighbour < count and (ink[neighbour] or neighbour == index):
                error[rows] = np.minimum(error[rows], path.segment_deviation(p[rows], neighbour))
    end = np.asarray(path.segments[-1][3], dtype=float)
    done = (active == count - 1) & (
        np.linalg.norm(p - end, axis=1) <= res.scenario.goal_tolerance_m
    )
    writing = np.arange(len(p)) <= (np.argmax(done) if done.any() else len(p))
    inked = ink[active] & writing  # the pen at rest on the last stroke's end is not writing
    m: dict[str, float] = {}
    m["max_contour_error_m"] = float(np.max(error[inked])) if inked.any() else math.nan
    m["rms_contour_error_m"] = (
        float(np.sqrt(np.mean(error[inked] ** 2))) if inked.any() else math.nan
    )
    travel = ~ink[active] & writing
    m["max_travel_error_m"] = float(np.max(error[travel])) if travel.any() else 0.0
    m["time_s"] = float(res.t[np.argmax(done)]) if done.any() else math.nan
    m["waypoints_reached"] = float(active[-1] + 1) / count
    m["ink_coverage"] = ink_coverage(path, p[inked])
    targets = path.targets(p)
    switched = np.nonzero(np.diff(active))[0] + 1
    jumps = np.zeros(len(p))
    if switched.size:
        before = _position_potential(ctrl, targets[switched - 1], p[switched])
        after = _position_potential(ctrl, targets[switched], p[switched])
        jumps[switched] = after - before
    m["switch_work_j"] = float(np.sum(jumps))
    m["energy_increase_j"] = energy_increase(res.energy_j - np.cumsum(jumps))
    return m
