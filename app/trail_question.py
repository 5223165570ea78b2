"""Which of these trails: candidate runs simulated headless, one of them the class's.

The presenter asks over the class setup as it is: the hand's trail under its k_p^g, and
under other k_p^g values (none, and a much larger or smaller one). Each candidate is a
headless run of the class scenario from its start (:func:`gyrodemo.simulate`); the
candidates are shuffled and labelled A, B, C, so the right answer's place tells nothing.
Revealing plays the class run from its start, whose trail then lies on the right curve.
"""

from __future__ import annotations

import dataclasses
import random

import numpy as np

import gyrodemo as gd

from .questions import Question

LABELS = ("A", "B", "C")
RUN_S = 6.0
"""Longest candidate run (s): the motion of every preset settles within it."""
POINTS = 300
"""Points each candidate trail is drawn with."""
ALIKE_M = 0.01
"""Two trails closer than this everywhere look alike: one of them is dropped."""
NO_GYRO_GAIN = 30.0
"""k_p^g of the steered candidate when the class runs with none."""


class NoTrailQuestion(ValueError):
    """The class setup makes no trail question; the message says why."""


@dataclasses.dataclass(frozen=True)
class Candidate:
    """One labelled candidate run: the gain it used and its hand's trail."""

    label: str
    k_pg: float
    trail: np.ndarray
    """End-effector positions (POINTS, 3), world frame, evenly spaced in time."""


def candidate_gains(k_pg: float) -> tuple[float, ...]:
    """The k_p^g of each candidate: the class's first, then the alternatives."""
    if k_pg <= 0.0:
        return (0.0, NO_GYRO_GAIN, 4 * NO_GYRO_GAIN)
    return (k_pg, 0.0, k_pg / 4 if k_pg >= 40.0 else 4 * k_pg)


def steers(sc: gd.Scenario) -> bool:
    """The scenario's hand follows a path (what a trail question is about)."""
    return sc.law != "joint" and gd.path_type(sc.path).steers


def candidates(
    sc: gd.Scenario, robot: gd.Robot | None = None, rng: random.Random | None = None
) -> list[Candidate]:
    """Candidate runs of ``sc`` under :func:`candidate_gains`, shuffled and labelled.

    Candidates that diverge, or whose trail is within :data:`ALIKE_M` of an earlier one
    everywhere, are left out; the class's own run is always kept.

    Raises:
        NoTrailQuestion: The scenario follows no path, or fewer than two distinct trails.

    """
    if not steers(sc):
        raise NoTrailQuestion("this scenario's hand follows no path: there is no trail to guess")
    run = gd.with_changes(sc, duration_s=min(sc.duration_s, RUN_S))
    robot = robot or gd.load_robot(sc.robot)  # once for every candidate
    trails: list[tuple[float, np.ndarray]] = []
    for gain in candidate_gains(sc.k_pg):
        try:
            result = gd.simulate(gd.with_changes(run, k_pg=gain), robot)
        except gd.SimulationDiverged:
            if not trails:
                raise NoTrailQuestion("the class run diverges: press Reset first") from None
            continue
        trail = _resampled(result.x)
        if all(np.max(np.linalg.norm(trail - other, axis=1)) >= ALIKE_M for _, other in trails):
            trails.append((gain, trail))
    if len(trails) < 2:
        raise NoTrailQuestion(
            "the candidate trails would look alike: change the gains or the goal first"
        )
    (rng or random.Random()).shuffle(trails)
    return [Candidate(label, gain, trail) for label, (gain, trail) in zip(LABELS, trails)]


def question(sc: gd.Scenario, found: list[Candidate]) -> Question:
    """The question over ``found``: which trail the class's k_p^g draws."""
    correct = next(i for i, c in enumerate(found) if c.k_pg == sc.k_pg)
    return Question(
        text=f"With k_p^g = {sc.k_pg:g} (the class's gains), which dashed trail will the hand"
        " draw?",
        answers=tuple(f"Trail {c.label}" for c in found),
        correct=correct,
        changes={},
        check=None,
    )


def label_points(found: list[Candidate]) -> list[np.ndarray]:
    """Where each trail's label goes: where it is farthest from the others' mean."""
    stack = np.stack([c.trail for c in found])
    out = []
    for i, c in enumerate(found):
        others = np.delete(stack, i, axis=0).mean(axis=0)
        out.append(c.trail[int(np.argmax(np.linalg.norm(c.trail - others, axis=1)))])
    return out


def _resampled(x: np.ndarray, points: int = POINTS) -> np.ndarray:
    """``points`` rows of ``x`` evenly spaced in time, its first and last included."""
    idx = np.linspace(0, len(x) - 1, points).round().astype(int)
    return np.asarray(x[idx], dtype=float)
