"""The session's pacing: simulated time keeps to the wall clock through a hitch."""

from __future__ import annotations

import pytest

from gyrodemo.app.live.pacing import CATCH_UP_S, MAX_BATCH_S, Pacer

DT = 0.001
TICK = 1.0 / 60.0


def test_steady_ticks_step_the_wall_time_and_slow_motion_scales_it():
    pacer = Pacer()
    steps = sum(pacer.due(TICK, 1.0, DT) for _ in range(600))  # ten seconds of ticks
    assert steps * DT == pytest.approx(10.0, abs=DT)
    steps = sum(pacer.due(TICK, 0.25, DT) for _ in range(600))
    assert steps * DT == pytest.approx(2.5, abs=DT)


def test_a_hitch_is_caught_up_over_the_next_ticks_in_batches():
    pacer = Pacer()
    for _ in range(60):
        pacer.due(TICK, 1.0, DT)
    late = pacer.due(0.6, 1.0, DT)  # a tick 0.6 s late: the kernels were loading
    assert late * DT == pytest.approx(MAX_BATCH_S)
    steps = [pacer.due(TICK, 1.0, DT) for _ in range(60)]
    assert max(steps) * DT <= MAX_BATCH_S + 1e-12
    # one second after the hitch the run has stepped all the wall time since: real time
    assert (late + sum(steps)) * DT == pytest.approx(0.6 + 60 * TICK, abs=2 * DT)
    assert steps[-1] * DT == pytest.approx(TICK, abs=DT)  # and is back to one tick's worth


def test_a_hitch_longer_than_the_catch_up_is_dropped_and_a_new_run_owes_nothing():
    pacer = Pacer()
    paid = pacer.due(5.0, 1.0, DT) + sum(pacer.due(TICK, 1.0, DT) for _ in range(120))
    assert paid * DT == pytest.approx(CATCH_UP_S + 120 * TICK, abs=2 * DT)  # not the 5 s
    pacer.due(0.5, 1.0, DT)
    pacer.forgive()  # a reset while behind: the new run starts at its beginning
    assert pacer.due(TICK, 1.0, DT) * DT == pytest.approx(TICK, abs=DT)
