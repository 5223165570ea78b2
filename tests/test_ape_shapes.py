"""The APE-shape contract: every registered shape's force is its potential's slope."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo import ape

KINDS = ape.ape_kinds()


def compiled_force(kind: str):
    return importlib.import_module(type(ape.ape_shape(kind)).__module__).force


@pytest.mark.parametrize("kind", KINDS)
def test_the_force_is_the_slope_of_the_potential_and_pulls_toward_the_goal(kind: str) -> None:
    # f = −∂U/∂x = dU/de with e = x̄ − x: the compiled force against finite differences
    shape, force = ape.ape_shape(kind), compiled_force(kind)
    rng = np.random.default_rng(4)
    for _ in range(50):
        e, k, lam = rng.normal(0.0, 0.3), rng.uniform(0.5, 50.0), rng.uniform(0.5, 50.0)
        h = 1e-6
        slope = (shape.potential(e + h, k, lam) - shape.potential(e - h, k, lam)) / (2 * h)
        assert force(e, k, lam) == pytest.approx(slope, rel=1e-5, abs=1e-7)
        assert force(e, k, lam) * e >= 0.0  # restoring
        assert shape.potential(e, k, lam) >= 0.0
    assert shape.potential(0.0, 3.0, 5.0) == 0.0


@pytest.mark.parametrize("kind", KINDS)
def test_a_run_with_every_shape_reaches_the_goal_without_gaining_energy(kind: str) -> None:
    sc = gd.with_changes(gd.scenario("line-3dof"), ape=kind, duration_s=10.0)
    metrics = gd.simulate(sc).metrics
    assert metrics["energy_increase_j"] < 1e-9
    assert metrics["final_position_error_m"] < 0.01  # measured: 2.4 mm and 1.3 mm


def test_a_scenario_names_only_a_registered_shape() -> None:
    with pytest.raises(gd.InvalidScenario, match="choose one of quadratic, logcosh"):
        gd.with_changes(gd.scenario("line-2dof"), ape="cubic")
