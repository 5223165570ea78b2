"""The bench's C++ floor builds the arm it is given and times it; the runs benchmark runs."""

from __future__ import annotations

import numpy as np
import pytest

from gyrodemo import bench_runs, native_floor
from gyrodemo.robots import load_robot


@pytest.mark.slow
@pytest.mark.skipif(
    native_floor.unavailable_reason() is not None,
    reason=f"no C++ floor here: {native_floor.unavailable_reason()}",
)
def test_the_cpp_floor_times_the_same_arm_on_the_given_states() -> None:
    robot = load_robot("panda")
    rng = np.random.default_rng(3)
    n = robot.model.nv
    states = [(rng.uniform(-2, 2, n), rng.uniform(-1, 1, n)) for _ in range(200)]
    us = native_floor.floor_us(robot.model, robot.ee_frame_id, states, repeats=3)
    assert 0.05 < us < 1000.0
    other = load_robot("wam7")  # another arm's tables against this one's check: refused
    with pytest.raises(RuntimeError, match="another arm"):
        native_floor._check_same_arm(other.model, other.ee_frame_id, states[0], ["0"] * 38)


def test_the_floor_says_what_is_missing_when_it_cannot_build(monkeypatch) -> None:
    monkeypatch.setattr(native_floor, "_compiler", lambda: None)
    assert "compiler" in (native_floor.unavailable_reason() or "")
    with pytest.raises(RuntimeError, match="compiler"):
        native_floor.floor_us(load_robot("planar2").model, 0, [(np.zeros(2), np.zeros(2))])


@pytest.mark.slow
def test_the_runs_benchmark_counts_whole_runs() -> None:
    rates = bench_runs.runs_per_s(rounds=1, runs=4)
    assert rates["sequential"] > 0 and rates["pool_2"] > 0
