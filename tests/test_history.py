"""Scrubbing back through a run and forking there: the fork starts from the checkpoint."""

from __future__ import annotations

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app.live.commands import Change, Fork, Play, Scrub
from gyrodemo.app.live.history import EVERY_S, KEEP_S, History
from gyrodemo.app.live.session import Session


def test_scrub_shows_the_run_as_it_was_and_a_fork_goes_on_from_there_with_new_gains():
    sc = gd.scenario("wam7-gyro-axis")
    session = Session(sc)
    session.run_headless(2.0)
    end_t = session.latest().t
    session.intent.put(Scrub(0.83))
    snap = session.run_headless(0.0)  # applies the scrub (no step: it pauses there)
    moment = session.history.at(0.83)
    assert moment is not None and 0.83 - EVERY_S - 0.011 < moment.t <= 0.83  # the one before
    assert session.scrubbed_t == moment.t and session.intent.paused
    # the arm as it was: the same state a plain run has at that step
    plain = gd.Simulator(session.latest().robot, sc)
    plain.advance(moment.main.step_count)
    arm, ghost = session.checkpoint()
    np.testing.assert_array_equal(arm.q, plain.q)
    np.testing.assert_array_equal(arm.v, plain.v)
    # trails and plots end then
    assert snap.plots[-1, 0] <= moment.t + 1e-9 and snap.plots[-1, 0] > moment.t - 0.1
    assert len(snap.main.trail) < len(session.history.trails[0])
    # scrubbing again, later: the history beyond is still there
    session.intent.put(Scrub(1.5))
    session.run_headless(0.0)
    assert 1.5 - EVERY_S - 0.011 < session.scrubbed_t <= 1.5
    session.intent.put(Scrub(0.83))
    session.run_headless(0.0)
    # a new gain, then Fork here: the fork's first state is the checkpoint's
    session.intent.put(Change(dict(k_pg=0.0)))
    session.intent.put(Fork())
    session.intent.set_paused(False)
    session.run_headless(0.0)
    assert session.scrubbed_t is None
    arm, _ = session.checkpoint()
    np.testing.assert_array_equal(arm.q, moment.main.q)
    assert arm.step_count == moment.main.step_count and session.scenario.k_pg == 0.0
    assert session.history.span[1] <= moment.t + 1e-9  # the old future is gone
    session.run_headless(0.7)
    assert session.latest().t < end_t  # from 0.8 s on, not from where it had got to
    # the run's tape is the fork's: replayed, it gives the forked run, to 1e-9
    tape = session.tape()
    result = gd.replay(tape, robot=session.latest().robot)
    last = int(round(result.t[-1] / tape.dt_s))
    again = gd.Simulator(session.latest().robot, sc)
    from test_replay import apply_events

    apply_events(again, tape)
    again.advance(tape.steps - again.step_count)
    np.testing.assert_allclose(again.q, session.checkpoint()[0].q, rtol=0, atol=1e-9)
    assert last <= tape.steps


@pytest.mark.slow
def test_the_history_keeps_only_the_last_minute():
    sc = gd.scenario("line-2dof")
    session = Session(sc)
    session.run_headless(KEEP_S + 5.0)
    lo, hi = session.history.span
    assert hi - lo <= KEEP_S + 1e-6 and lo > 4.0
    assert len(session.history.moments) == round(KEEP_S / EVERY_S) + 1
    assert session.history.nbytes() < 10e6
    assert "keeps the last 60 s" in session.history.describe()


def test_an_empty_history_says_so():
    assert History().at(1.0) is None
    assert "nothing yet" in History().describe()


def test_scrubbing_after_a_gain_change_keeps_the_session_running(live_app):
    """Scrubbing back past a recorded change once killed the session thread."""
    from tools.waits import session_caught_up, wait_for
    from tools.wire import WireClient

    app = live_app()
    app.session.intent.set_loop(False)
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: len(app.classroom.panels) == 1, 30)
        assert wait_for(lambda: app.session.latest().t > 2.0, 30)
        c.set_gui(c.uuid_of("k_p^g gyro pos"), 55.0)
        assert wait_for(lambda: app.session.scenario.k_pg == 55.0)
        changed_t = app.session.latest().t
        assert wait_for(lambda: app.session.latest().t > changed_t + 0.3)  # it ran with it
        c.set_gui(c.uuid_of("Go back (s)"), 1.0)
        assert wait_for(lambda: app.session.scrubbed_t is not None)
        for _ in range(5):  # ticks while scrubbed: nothing may break
            session_caught_up(app.session)
        assert app.session.alive and not app.session.errors
        c.set_gui(c.uuid_of("Fork here"), True)
        assert wait_for(lambda: app.session.scrubbed_t is None)
        t = app.session.latest().t
        assert wait_for(lambda: app.session.latest().t > t + 0.3)
        assert app.session.alive and not app.session.errors
    finally:
        c.close()
        app.stop()


def test_a_scrub_does_not_drop_the_other_inputs_of_its_tick():
    session = Session(gd.scenario("wam7-gyro-axis"))
    session.run_headless(1.0)
    session.intent.put(Change(dict(k_pg=44.0)))  # another presenter's slider, the same tick
    session.intent.put(Scrub(0.5))
    session.run_headless(0.0)
    assert session.scrubbed_t is not None
    assert session.scenario.k_pg == 44.0  # kept; a fork goes on with it


def test_a_tape_that_does_not_fit_stops_playing_and_the_run_goes_on():
    import dataclasses

    from gyrodemo.tape import GoalEvent, TapeRecorder

    sc = gd.scenario("wam7-gyro-axis")
    session = Session(sc)
    rec = TapeRecorder(sc, "wam7", sc.dt_s)
    ctrl = gd.Controller(session.latest().robot, sc)
    rec.goal(0, ctrl.goal, ctrl.path.params)
    tape = rec.tape(2000)
    bad = dataclasses.replace(tape.events[0], path_params=np.zeros(99))  # not this path's
    tape = dataclasses.replace(tape, events=(tape.events[0], dataclasses.replace(bad, step=500)))
    assert isinstance(tape.events[1], GoalEvent)
    session.intent.put(Play(tape))
    session.run_headless(1.0)
    assert session.playing is None  # stopped at the event it could not apply
    assert len(session.errors) == 1  # once, not every tick
    t = session.latest().t
    session.run_headless(0.3)
    assert session.latest().t > t
