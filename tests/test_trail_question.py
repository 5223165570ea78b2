"""Which of these trails: the candidates are real runs, and the class run draws one."""

from __future__ import annotations

import random

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app import trail_question
from gyrodemo.app.candidate_trails import dashed
from gyrodemo.app.session import Session


def distance_to_curve(points: np.ndarray, curve: np.ndarray) -> np.ndarray:
    """Each point's distance to the polyline ``curve`` (its nearest vertex, densely cut)."""
    s = np.linspace(0.0, 1.0, 20 * len(curve))
    u = np.linspace(0.0, 1.0, len(curve))
    dense = np.stack([np.interp(s, u, curve[:, k]) for k in range(3)], axis=1)
    return np.min(np.linalg.norm(points[:, None, :] - dense[None, :, :], axis=2), axis=1)


@pytest.mark.parametrize("name", ["line-2dof", "wam7-gyro-axis"])
def test_the_class_run_draws_the_right_trail_and_not_the_others(name):
    sc = gd.scenario(name)
    found = trail_question.candidates(sc, rng=random.Random(3))
    question = trail_question.question(sc, found)
    assert 2 <= len(found) <= 3 and [c.label for c in found] == list("ABC")[: len(found)]
    assert question.answers == tuple(f"Trail {c.label}" for c in found)
    right = found[question.correct]
    assert right.k_pg == sc.k_pg
    # the live session's run from the start (as Reveal plays it) lies on the right curve
    session = Session(sc)
    trail = session.run_headless(trail_question.RUN_S).main.trail[:, :3]
    assert np.max(distance_to_curve(trail, right.trail)) < 2e-3
    for other in found:
        if other is not right:
            assert np.max(distance_to_curve(trail, other.trail)) > trail_question.ALIKE_M


def test_more_gyroscopic_steering_keeps_the_trail_nearer_the_path():
    sc = gd.scenario("line-2dof")
    found = trail_question.candidates(sc)
    path = Session(sc).run_headless(0.1).path

    def worst(c):
        return float(np.max(distance_to_curve(c.trail, path)))

    by_gain = sorted(found, key=lambda c: c.k_pg)
    assert [c.k_pg for c in by_gain] == [0.0, sc.k_pg / 4, sc.k_pg]
    # the more gyroscopic steering, the closer to the path: the lesson's answer
    deviations = [worst(c) for c in by_gain]
    assert deviations[0] > deviations[1] > 1.5 * deviations[2]


def test_a_scenario_without_a_path_has_no_trail_question():
    with pytest.raises(trail_question.NoTrailQuestion, match="follows no path"):
        trail_question.candidates(gd.scenario("joint-gyro"))


def test_the_shuffle_moves_the_right_answer():
    sc = gd.scenario("line-2dof")
    places = {
        trail_question.question(sc, trail_question.candidates(sc, rng=random.Random(seed))).correct
        for seed in range(8)
    }
    assert len(places) > 1


def test_dashes_are_every_other_piece_of_the_curve():
    curve = np.column_stack([np.linspace(0, 0.24, 50), np.zeros(50), np.zeros(50)])
    segments = dashed(curve, dash_m=0.012)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    assert np.allclose(lengths, 0.012) and len(segments) == 10
    assert np.allclose(segments[1, 0, 0] - segments[0, 0, 0], 0.024)  # a gap between dashes
