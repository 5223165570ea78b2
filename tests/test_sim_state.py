"""A checkpoint restores a run exactly: the same steps, bit for bit, in a new simulator."""

from __future__ import annotations

import numpy as np
import pytest

import gyrodemo as gd


@pytest.mark.parametrize(
    ("name", "changes"),
    [
        ("wam7-gyro-axis", {}),  # the batched path
        # a sampled-data controller with everything that has memory: a noisy, filtered,
        # delayed velocity, friction, and a polyline path that keeps its active segment
        (
            "line-2dof",
            {
                "control_rate_hz": 200.0,
                "velocity_noise": 0.02,
                "velocity_filter_hz": 40.0,
                "control_delay_s": 0.003,
                "coulomb": 0.05,
                "path": "polyline",
            },
        ),
        ("circle-3dof", {"encoder_bits": 14, "control_rate_hz": 200.0}),
    ],
)
def test_a_restored_checkpoint_continues_exactly_as_the_original(name: str, changes: dict) -> None:
    sc = gd.with_changes(gd.scenario(name), dt_s=1e-3, **changes)
    robot = gd.load_robot(sc.robot)
    original = gd.Simulator(robot, sc)
    original.advance(157)  # mid-way between control steps, torques in the delay queue
    checkpoint = original.state()
    original.advance(250)
    twin = gd.Simulator(robot, gd.scenario(name))  # other settings: restore brings them
    twin.advance(40)
    twin.restore(checkpoint)
    assert twin.scenario == sc and twin.t == checkpoint.t
    twin.advance(250)
    assert np.array_equal(twin.q, original.q) and np.array_equal(twin.v, original.v)
    assert np.array_equal(twin.tau, original.tau)
    assert twin.t == original.t and twin.step_count == original.step_count == 407
    # and the checkpoint is a value: the runs after it did not change it
    again = gd.Simulator(robot, sc)
    again.restore(checkpoint)
    again.advance(250)
    assert np.array_equal(again.q, original.q)


def test_a_checkpoint_of_another_arm_is_refused_and_changes_nothing() -> None:
    wam = gd.Simulator(gd.load_robot("wam7"), gd.scenario("wam7-gyro-axis"))
    planar = gd.Simulator(gd.load_robot("planar2"), gd.scenario("line-2dof"))
    planar.advance(10)
    q = planar.q.copy()
    with pytest.raises(ValueError, match="wam7"):
        planar.restore(wam.state())
    assert np.array_equal(planar.q, q) and planar.scenario.robot == "planar2"


def test_a_checkpoint_is_small() -> None:
    sim = gd.Simulator(gd.load_robot("wam7"), gd.scenario("wam7-gyro-axis"))
    sim.advance(100)
    assert sim.state().nbytes < 4096
