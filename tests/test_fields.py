"""Desired velocity fields (3.14)-(3.17)."""

from __future__ import annotations

import numpy as np
import pytest

from gyrodemo.paths.circle import CirclePath as CircleField
from gyrodemo.paths.circle import circle_through
from gyrodemo.paths.line import LinePath as LineField


@pytest.mark.parametrize("dim", [2, 3])
def test_line_field_is_unit_and_points_along_the_line_to_the_goal(dim: int) -> None:
    start, goal = np.ones(dim), np.zeros(dim)
    field = LineField(start, goal, rho=50.0)
    on_line = 0.3 * start
    assert np.allclose(field(on_line), -start / np.linalg.norm(start))
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.normal(size=dim)
        assert np.linalg.norm(field(x)) == pytest.approx(1.0)


def test_line_field_turns_back_toward_the_line() -> None:
    field = LineField([1.0, 0.0], [0.0, 0.0], rho=100.0)
    above = field([0.5, 0.1])
    below = field([0.5, -0.1])
    assert above[1] < -0.9 and below[1] > 0.9  # nearly straight back at the line
    gentle = LineField([1.0, 0.0], [0.0, 0.0], rho=1.0)([0.5, 0.1])
    assert -0.2 < gentle[1] < 0.0 and gentle[0] < -0.9


def test_line_field_is_independent_of_the_rotation_choice() -> None:
    # v̄ = Qᵀ V̄(Q z) for any rotation Q with Q u = e1: check against an explicit Q in 3-D
    start, goal, rho = np.array([0.3, -0.2, 0.5]), np.array([-0.1, 0.4, 0.2]), 7.0
    L = np.linalg.norm(start - goal)
    u = (start - goal) / L
    a = np.cross(u, [1.0, 0.0, 0.0])
    Q = np.eye(3)
    if np.linalg.norm(a) > 1e-9:
        axis = a / np.linalg.norm(a)
        angle = np.arccos(np.clip(u[0], -1, 1))
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        Q = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    assert np.allclose(Q @ u, [1, 0, 0])
    field = LineField(start, goal, rho)
    for x in np.random.default_rng(1).normal(size=(10, 3)):
        y = Q @ (x - goal) / L
        norm = np.sqrt(1 + rho**2 * (y[1] ** 2 + y[2] ** 2))
        base = np.array([-1.0, -rho * y[1], -rho * y[2]]) / norm
        assert np.allclose(field(x), Q.T @ base)


def test_degenerate_line_gives_zero_field() -> None:
    assert np.allclose(LineField([1, 2], [1, 2], 10.0)([0.0, 0.0]), 0.0)


def test_line_deviation_is_distance_to_segment() -> None:
    field = LineField([0.0, 0.0], [1.0, 0.0], 1.0)
    d = field.deviation(np.array([[0.5, 0.2], [2.0, 0.0], [-1.0, 1.0]]))
    assert np.allclose(d, [0.2, 1.0, np.sqrt(2.0)])


def test_circle_field_is_tangent_on_the_circle_and_travels_with_beta() -> None:
    field = CircleField([0.0, 0.0], radius=0.2, alpha=100.0, beta=5.0)
    v = field([0.2, 0.0])
    assert np.allclose(v, [0.0, 1.0])  # counter-clockwise at speed β r
    assert np.allclose(CircleField([0, 0], 0.2, 100.0, -5.0)([0.2, 0.0]), [0.0, -1.0])
    assert field([0.3, 0.0])[0] < 0 and field([0.1, 0.0])[0] > 0  # pulled onto the circle
    assert np.allclose(field([0.0, 0.0]), 0.0)


def test_ellipse_stretch_keeps_the_ellipse_invariant() -> None:
    field = CircleField(
        [0.1, -0.1], radius=0.2, alpha=50.0, beta=3.0, stretch=(2.0, 0.5), angle_rad=0.4
    )
    pts = field.polyline(513)[:-1]
    assert np.allclose(field.contour_error(pts), 0.0, atol=1e-12)
    for i in range(len(pts)):
        v = field(pts[i])
        tangent = pts[(i + 1) % len(pts)] - pts[i - 1]
        cos = v @ tangent / (np.linalg.norm(v) * np.linalg.norm(tangent))
        assert cos > 0.9999


def test_circle_through_puts_start_and_goal_on_the_circle_short_arc() -> None:
    start, goal, r = [0.358, -0.468], [0.38, -0.14], 0.18
    c = np.array(circle_through(start, goal, r, beta=5.0))
    assert np.linalg.norm(start - c) == pytest.approx(r)
    assert np.linalg.norm(goal - c) == pytest.approx(r)
    assert np.allclose(c, [0.296, -0.299], atol=2e-3)
    # counter-clockwise from start, the field heads toward the goal side of the chord
    v = CircleField(c, r, 100.0, 5.0)(start)
    assert v @ (np.array(goal) - start) > 0
