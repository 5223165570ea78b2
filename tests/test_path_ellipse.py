"""The ellipse path: the circle's field made first-class on stretched, rotated axes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tools.settings import with_text

import gyrodemo as gd
from gyrodemo import paths
from gyrodemo.paths.circle import CirclePath
from gyrodemo.paths.ellipse import EllipsePath


def circle_3dof_as_ellipse(a: float = 0.2, b: float = 0.12) -> gd.Scenario:
    """circle-3dof's start and goal on an ellipse whose long axis is along the chord."""
    return gd.with_changes(gd.scenario("circle-3dof"), path="ellipse", ellipse_a=a, ellipse_b=b)


def test_the_ellipse_is_registered_and_set_by_its_flat_names() -> None:
    assert paths.path_type("ellipse") is EllipsePath
    sc = with_text(gd.scenario("circle-3dof"), path="ellipse", ellipse_a="0.3")
    assert sc.value("ellipse_a") == 0.3
    with pytest.raises(gd.InvalidScenario, match=r"ellipse_b=0 is out of range"):
        gd.with_changes(sc, ellipse_b=0)


def test_with_equal_axes_the_ellipse_is_the_circle() -> None:
    rng = np.random.default_rng(5)
    center, r = [0.1, -0.2], 0.15
    ellipse = EllipsePath(center, r, r, angle_rad=0.7, alpha=80.0, beta=-4.0)
    circle = CirclePath(center, r, alpha=80.0, beta=-4.0)
    pts = np.asarray(center) + rng.uniform(-0.4, 0.4, (50, 2))
    for p in pts:
        assert np.allclose(ellipse(p), circle(p), rtol=1e-12, atol=1e-12)
    assert np.allclose(ellipse.deviation(pts), circle.deviation(pts), rtol=0, atol=1e-12)


def test_the_ellipse_passes_through_the_start_and_the_goal_along_the_chord() -> None:
    ctrl = gd.Controller(gd.load_robot("planar3"), circle_3dof_as_ellipse())
    ends = np.array([ctrl.anchor[:2], ctrl.goal_task[:2]])
    assert np.max(ctrl.path.deviation(ends)) < 1e-12
    chord = ends[1] - ends[0]
    assert ctrl.path.cos_a * chord[1] - ctrl.path.sin_a * chord[0] == pytest.approx(0.0, abs=1e-12)
    turned = gd.Controller(
        gd.load_robot("planar3"), gd.with_changes(circle_3dof_as_ellipse(), ellipse_angle_rad=0.3)
    )
    assert math.atan2(turned.path.sin_a, turned.path.cos_a) == pytest.approx(
        math.atan2(chord[1], chord[0]) + 0.3
    )


@pytest.mark.parametrize("beta", [5.0, -5.0])
def test_on_the_curve_the_field_is_tangent_and_travels_the_way_beta_says(beta: float) -> None:
    ellipse = EllipsePath([0.3, 0.1], 0.25, 0.1, angle_rad=-0.4, alpha=100.0, beta=beta)
    for p in ellipse.polyline(37)[:-1]:
        u, w = ellipse._local(p[None])
        normal_local = np.array([u[0] / 0.25**2, w[0] / 0.1**2])  # ∇((u/a)² + (w/b)²) / 2
        c, s = ellipse.cos_a, ellipse.sin_a
        normal = np.array(
            [c * normal_local[0] - s * normal_local[1], s * normal_local[0] + c * normal_local[1]]
        )
        v = ellipse(p)
        assert abs(v @ normal) < 1e-9 * np.linalg.norm(v) * np.linalg.norm(normal)
        offset = p - np.asarray(ellipse.center)
        assert np.sign(offset[0] * v[1] - offset[1] * v[0]) == np.sign(beta)


@pytest.mark.slow
def test_the_deviation_is_the_distance_to_the_nearest_point_of_the_ellipse() -> None:
    ellipse = EllipsePath([0.0, 0.0, 0.5], 0.3, 0.08, angle_rad=1.1, alpha=50.0, beta=2.0)
    dense = ellipse.polyline(200_001)
    rng = np.random.default_rng(9)
    pts = rng.uniform(-0.5, 0.5, (300, 3)) + [0.0, 0.0, 0.5]
    brute = np.concatenate(  # ten points at a time: 300 x 200001 distances at once is 1 GB
        [
            np.min(np.linalg.norm(chunk[:, None, :2] - dense[None, :, :2], axis=2), axis=1)
            for chunk in np.split(pts, 30)
        ]
    )
    brute = np.hypot(brute, pts[:, 2] - 0.5)
    found = ellipse.deviation(pts)
    assert np.all(found <= brute + 1e-12)
    assert np.max(brute - found) < 1e-7  # the dense samples are 1e-5 m apart at most
    # along the long axis the nearest point is the vertex: an exact distance
    vertex = np.array([0.3 * ellipse.cos_a, 0.3 * ellipse.sin_a, 0.5])
    assert ellipse.deviation((1.5 * vertex - [0.0, 0.0, 0.25])[None])[0] == pytest.approx(0.15)


def test_gyroscopic_steering_keeps_the_arm_on_the_ellipse_without_doing_work() -> None:
    sc = circle_3dof_as_ellipse()
    steered = gd.simulate(gd.with_changes(sc, k_pg=100.0)).metrics
    free = gd.simulate(gd.with_changes(sc, k_pg=0.0)).metrics
    # measured: 1.8 cm with k^g = 100 against 7.7 cm without
    assert steered["max_contour_error_m"] < 0.4 * free["max_contour_error_m"]
    assert steered["max_gyro_power_w"] < 1e-9
    assert steered["energy_increase_j"] < 1e-9
    assert steered["final_position_error_m"] < 0.005
