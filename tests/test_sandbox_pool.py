"""Sandboxes in worker processes: forks of a class state, private, and robust to a crash."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest
from tools.waits import wait_for

import gyrodemo as gd
from gyrodemo.app.sandbox.pool import PoolFull, SandboxPool
from gyrodemo.sim_state import SimState


@pytest.fixture
def pool():
    notices = []
    p = SandboxPool(workers=2, max_sandboxes=3, on_notice=notices.append)
    p.notices = notices  # type: ignore[attr-defined]
    yield p
    p.close()


def _class_run(t_s: float = 0.3) -> gd.Simulator:
    sc = gd.scenario("wam7-gyro-axis")
    sim = gd.Simulator(gd.load_robot(sc.robot), sc)
    sim.advance(round(t_s / sim.dt))
    return sim


def _class_state(t_s: float = 0.3) -> SimState:
    return _class_run(t_s).state()


@pytest.mark.slow
def test_a_fork_continues_the_class_run(pool: SandboxPool) -> None:
    run = _class_run()
    state = run.state()
    sid = pool.fork(state)
    assert wait_for(lambda: pool.latest(sid) is not None, timeout=60)
    first = pool.latest(sid)
    assert first is not None and first.t >= state.t
    # the sandbox is the class run continued: the class run, stepped on to the same time,
    # is where the sandbox's first frame says it is
    run.advance(round((first.t - state.t) / run.dt))
    assert run.t == pytest.approx(first.t)
    assert np.allclose(first.q, run.q, rtol=0, atol=1e-9)
    # it reports its real-time factor once a second has passed (the load test measures it)
    assert wait_for(lambda: pool.latest(sid).rtf > 0, timeout=10)


@pytest.mark.slow
def test_a_change_reaches_only_its_own_sandbox(pool: SandboxPool) -> None:
    state = _class_state()
    mine, theirs = pool.fork(state), pool.fork(state)
    assert wait_for(lambda: pool.latest(mine) and pool.latest(theirs), timeout=60)
    pool.change(mine, k_pg=0.0, K_p=40.0)
    t = pool.latest(mine).t
    assert wait_for(lambda: pool.latest(mine).t > t + 1.0 and pool.latest(theirs).t > t + 1.0)
    # the same start, different gains: the arms part ways
    a, b = pool.latest(mine), pool.latest(theirs)
    assert np.abs(a.ee - b.ee).max() > 1e-3


@pytest.mark.slow
def test_pause_keeps_a_sandbox_where_it_was_and_resume_continues(pool: SandboxPool) -> None:
    sid = pool.fork(_class_state())
    assert wait_for(lambda: pool.latest(sid) is not None, timeout=60)
    pool.pause_all()
    assert wait_for(lambda: pool.latest(sid).paused)
    t, seen = pool.latest(sid).t, pool.frames_seen(sid)
    assert wait_for(lambda: pool.frames_seen(sid) >= seen + 5)  # its worker publishes on
    assert pool.latest(sid).t == t
    pool.resume_all()
    assert wait_for(lambda: pool.latest(sid).t > t + 0.2)


@pytest.mark.slow
def test_a_full_pool_refuses_a_fork_and_bring_back_empties_it(pool: SandboxPool) -> None:
    state = _class_state()
    for _ in range(3):
        pool.fork(state)
    with pytest.raises(PoolFull, match="all 3 sandboxes"):
        pool.fork(state)
    pool.drop_all()
    assert pool.sandboxes() == []
    pool.fork(state)


@pytest.mark.slow
def test_a_killed_worker_takes_only_its_own_sandboxes(pool: SandboxPool) -> None:
    state = _class_state()
    a, b = pool.fork(state), pool.fork(state)
    assert pool.worker_of(a) != pool.worker_of(b)  # one on each worker
    assert wait_for(lambda: pool.latest(a) and pool.latest(b), timeout=60)
    os.kill(pool.worker_of(a), signal.SIGKILL)
    assert wait_for(lambda: any(n.sandbox == a for n in pool.notices), timeout=10)
    notice = next(n for n in pool.notices if n.sandbox == a)
    assert notice.kind == "worker died" and "fork again" in notice.message
    assert pool.sandboxes() == [b]
    t = pool.latest(b).t
    assert wait_for(lambda: pool.latest(b).t > t + 0.5)  # the other one runs on
    again = pool.fork(state)  # on the replacement worker
    assert wait_for(lambda: pool.latest(again) is not None, timeout=60)


@pytest.mark.slow
def test_a_forked_ghost_continues_the_class_ghost_and_keeps_its_gains(pool: SandboxPool) -> None:
    from gyrodemo.app.live.catalog import ghost_of

    run = _class_run()
    ghost = gd.Simulator(run.robot, ghost_of(run.scenario))
    ghost.advance(run.step_count)
    sid = pool.fork(run.state(), ghost.state())
    assert wait_for(lambda: pool.latest(sid) is not None, timeout=60)
    first = pool.latest(sid)
    ghost.advance(round((first.t - run.t) / run.dt))
    assert first.ghost_q is not None
    assert np.allclose(first.ghost_q, ghost.q, rtol=0, atol=1e-9)


@pytest.mark.slow
def test_a_writing_sandbox_sends_its_ink_and_marks_the_pen_up_rows(pool: SandboxPool) -> None:
    """Its trail, as the class's: on the strokes, the pen-up rows marked (drawn faint)."""
    from gyrodemo.app.live.arms import PEN_UP

    sc = gd.scenario("write")
    sim = gd.Simulator(gd.load_robot(sc.robot, ee_frame=sc.ee_frame or None), sc)
    sid = pool.fork(sim.state())

    def some_of_both() -> bool:
        drawn = pool.trails(sid)
        dev = np.zeros(0) if drawn is None else drawn.main[:, 3]
        return bool((dev == PEN_UP).any() and (dev >= 0.0).sum() > 20)

    assert wait_for(some_of_both, timeout=60)
    drawn = pool.trails(sid)
    assert drawn is not None and drawn.main_count >= len(drawn.main) > 0
    assert len(drawn.path) > 10  # the strokes it writes, for its owner's /path
    ink = drawn.main[drawn.main[:, 3] >= 0.0]
    assert ink[:, 3].max() < 0.03  # the ink lies on the strokes
