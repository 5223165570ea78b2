"""The orientation APE's shape: its potential, peak torque and the friction scenarios."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo import ape
from gyrodemo.orientations.shape import peak_torque, shaped_potential


def test_the_quadratic_shape_is_the_thesis_s_potential_and_log_cosh_saturates() -> None:
    quadratic = np.linspace(0.0, 4.0, 9)  # ½ γ s² for γ = 2: s ∈ [0, 2]
    assert np.allclose(shaped_potential(ape.ape_shape("quadratic"), quadratic, 2.0, 7.0), quadratic)
    s = np.sqrt(quadratic)  # γ = 2
    lc = shaped_potential(ape.ape_shape("logcosh"), quadratic, 2.0, 10.0)
    assert np.allclose(lc, 2.0 / 10.0 * np.log(np.cosh(10.0 * s)))
    assert np.all(shaped_potential(ape.ape_shape("logcosh"), quadratic, 0.0, 10.0) == 0.0)


def test_peak_restoring_torques() -> None:
    # quadratic: γ sin φ, largest at 90°; log-cosh: γ tanh(2λ sin(φ/2)) cos(φ/2) < γ
    assert peak_torque(ape.ape_shape("quadratic"), 1.5, 3.0) == pytest.approx(1.5, rel=1e-6)
    lc = peak_torque(ape.ape_shape("logcosh"), 1.0, 10.0)
    phi = np.linspace(0.0, math.pi, 200001)
    exact = np.max(np.tanh(20.0 * np.sin(phi / 2)) * np.cos(phi / 2))
    assert lc == pytest.approx(exact, rel=1e-5) and lc < 1.0


def test_the_friction_pair_asks_the_same_peak_torque_of_the_motors() -> None:
    quad = gd.scenario("wam7-friction-orientation-quadratic")
    lc = gd.scenario("wam7-friction-orientation-logcosh")
    peaks = [
        peak_torque(ape.ape_shape(sc.orientation_ape), sc.gamma, sc.lam_o) for sc in (quad, lc)
    ]
    assert peaks[0] == pytest.approx(peaks[1], rel=2e-3)
    assert (quad.orientation_ape, lc.orientation_ape) == ("quadratic", "logcosh")
    assert quad.coulomb == lc.coulomb > 0.0


def test_under_friction_the_log_cosh_wrist_stops_far_closer_to_its_goal() -> None:
    runs = {
        kind: gd.simulate(
            gd.with_changes(gd.scenario(f"wam7-friction-orientation-{kind}"), duration_s=4.0)
        )
        for kind in ("quadratic", "logcosh")
    }
    quad, lc = (runs[k].metrics["final_orientation_error_deg"] for k in ("quadratic", "logcosh"))
    assert quad > 5.0 and lc < quad / 4.0
    for res in runs.values():  # friction and damping only take energy away
        assert res.metrics["energy_increase_j"] < 1e-9
        assert np.max(np.diff(res.energy_j)) < 1e-9
