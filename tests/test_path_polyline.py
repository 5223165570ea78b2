"""The polyline path: line segments through waypoints, with the active segment as state."""

from __future__ import annotations

import numpy as np
import pytest
from tools.settings import with_text

import gyrodemo as gd
from gyrodemo import paths
from gyrodemo.paths import polyline
from gyrodemo.paths.polyline import PolylinePath


def polyline_scenario(base: str = "line-3dof", **changes: object) -> gd.Scenario:
    return gd.with_changes(gd.scenario(base), path="polyline", **changes)


def test_the_polyline_is_registered_and_its_offsets_parse_from_text() -> None:
    assert paths.path_type("polyline") is PolylinePath
    sc = with_text(polyline_scenario(), polyline_offsets="0.3, 0.05, 0.7, -0.05")
    assert sc.value("polyline_offsets") == (0.3, 0.05, 0.7, -0.05)
    with pytest.raises(gd.InvalidScenario, match="polyline_offsets must have 2 or 4 or"):
        polyline_scenario(polyline_offsets=(0.5, 0.1, 0.9))
    with pytest.raises(gd.InvalidScenario, match=r"polyline_offsets=3.0 is out of range"):
        polyline_scenario(polyline_offsets=(0.5, 3.0))


def test_waypoints_sit_along_and_across_the_chord() -> None:
    offsets = (0.25, 0.1, 0.75, -0.05)
    anchor, goal = [0.1, 0.2], [0.5, 0.5]
    planar = PolylinePath.build(
        {"rho": 10.0, "polyline_offsets": offsets}, anchor, goal, planar=True
    )
    chord = np.subtract(goal, anchor)
    left = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
    assert np.allclose(planar.vertices[1], anchor + 0.25 * chord + 0.1 * left)
    assert np.allclose(planar.vertices[2], anchor + 0.75 * chord - 0.05 * left)
    assert np.allclose(planar.vertices[[0, -1]], [anchor, goal])
    spatial = PolylinePath.build(
        {"rho": 10.0, "polyline_offsets": (0.5, 0.1)},
        [0.4, 0.0, 0.3],
        [0.4, 0.4, 0.3],
        planar=False,
    )
    assert np.allclose(spatial.vertices[1], [0.4, 0.2, 0.4])  # up from the chord's middle
    pose = PolylinePath.build(
        {"rho": 10.0, "polyline_offsets": (0.5, 0.0)}, [0.0, 0.0, 1.0], [0.2, 0.0, 2.0], planar=True
    )
    assert np.allclose(pose.vertices[1], [0.1, 0.0, 1.5])  # θ goes with s


def test_the_field_moves_to_the_next_segment_once_past_a_corner_and_never_back() -> None:
    path = PolylinePath(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]), rho=10.0)
    # the line field of the first segment: (−u − ρ z⊥) / √(1 + ρ² ‖z⊥‖²), z⊥ = 0.05 ŷ
    assert np.allclose(path([0.5, 0.05]), np.array([1.0, -0.5]) / np.sqrt(1.25))
    assert path.active_segment == 0  # a query does not change the state
    out = np.zeros(3)
    polyline.velocity(path.params, np.array([1.02, 0.1, 0.0]), 2, out)  # past the corner
    assert path.active_segment == 1
    assert out[1] > 0.9  # up the second segment
    polyline.velocity(path.params, np.array([0.2, 0.0, 0.0]), 2, out)
    assert path.active_segment == 1  # back near the first segment: still the second


def test_the_deviation_is_the_distance_to_the_nearest_segment() -> None:
    vertices = np.array([[0.0, 0.0, 0.0], [0.3, 0.1, 0.0], [0.5, -0.2, 0.2], [0.6, 0.0, 0.4]])
    path = PolylinePath(vertices, rho=10.0)
    s = np.linspace(0.0, 1.0, 20_001)[:, None]
    dense = np.concatenate([a + s * (b - a) for a, b in zip(vertices, vertices[1:])])
    rng = np.random.default_rng(2)
    pts = rng.uniform(-0.3, 0.8, (200, 3))
    brute = np.min(np.linalg.norm(pts[:, None] - dense[None], axis=2), axis=1)
    found = path.deviation(pts)
    assert np.all(found <= brute + 1e-12)
    assert np.max(brute - found) < 1e-4
    assert np.max(path.deviation(vertices)) == 0.0
    assert path.desired_length(3) == pytest.approx(
        sum(np.linalg.norm(b - a) for a, b in zip(vertices, vertices[1:]))
    )


@pytest.mark.parametrize(("base", "k_pg"), [("line-3dof", 100.0), ("line-wam4", 50.0)])
def test_gyroscopic_steering_follows_the_corner_without_doing_work(base: str, k_pg: float) -> None:
    sc = polyline_scenario(base, polyline_offsets=(0.5, 0.08))
    steered = gd.simulate(gd.with_changes(sc, k_pg=k_pg))
    free = gd.simulate(gd.with_changes(sc, k_pg=0.0))
    # measured: planar3 2.0 cm against 10.2 cm; wam4 5.7 cm against 36.8 cm
    ratio = steered.metrics["max_path_deviation_m"] / free.metrics["max_path_deviation_m"]
    assert ratio < 0.3
    assert steered.metrics["max_gyro_power_w"] < 1e-9
    assert steered.metrics["energy_increase_j"] < 1e-9
    corner = gd.Controller(gd.load_robot(sc.robot), sc).path.polyline()[1]
    n = 2 if base == "line-3dof" else 3

    def closest(res: gd.Result) -> float:
        return float(np.min(np.linalg.norm(res.p[:, :n] - corner[:n], axis=1)))

    # the steered arm goes toward the corner; without k^g it cuts straight across
    # (measured: planar3 0.2 cm from it against 7.1 cm; wam4 5.6 cm against 33.5 cm)
    assert closest(steered) < 0.5 * closest(free)
