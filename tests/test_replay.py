"""A recorded tape replays its run exactly, and with other gains differs where it should."""

from __future__ import annotations

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app.live.commands import Change, MoveGoal, Play
from gyrodemo.replay import place_goal, replay
from gyrodemo.tape import ChangeEvent, GoalEvent, TapeRecorder


def drive(sc: gd.Scenario, robot: gd.Robot):
    """A run with a goal drag and a gain change mid-way, recorded; (tape, q at each step)."""
    sim = gd.Simulator(robot, sc)
    rec = TapeRecorder(sc, robot.name, sim.dt)
    ctrl = sim.controller
    rec.goal(0, ctrl.goal, ctrl.path.params)
    qs = []
    for step in range(3000):
        if step == 800:  # a drag: the goal moves 10 cm sideways
            ctrl.set_goal(
                np.asarray(ctrl.goal_position)
                + np.array([0.0, 0.1, 0.0])[: len(ctrl.goal_position)]
            )
            rec.goal(step, ctrl.goal, ctrl.path.params)
        if step == 1700:  # a slider
            sim.apply_changes(k_pg=2 * sc.k_pg, C_d=1.5)
            rec.change(step, {"k_pg": 2 * sc.k_pg, "C_d": 1.5})
        sim.step()
        qs.append(sim.q.copy())
    return rec.tape(sim.step_count), np.array(qs)


def apply_events(sim: gd.Simulator, tape) -> None:
    """Step ``sim`` to each of the tape's events and apply it, by hand (not gd.replay)."""
    for event in tape.events:
        sim.advance(event.step - sim.step_count)
        if isinstance(event, GoalEvent):
            place_goal(sim.controller, event)
        elif isinstance(event, ChangeEvent):
            sim.apply_changes(**event.changes)


@pytest.mark.parametrize("name", ["wam7-gyro-axis", "line-2dof"])
def test_a_tape_replays_its_run_to_1e_9(name):
    sc = gd.scenario(name)
    robot = gd.load_robot(sc.robot)
    tape, qs = drive(sc, robot)
    assert [type(e) for e in tape.events] == [GoalEvent, GoalEvent, ChangeEvent]
    result = replay(tape, robot=robot)
    # a sample at time t is the state after round(t / dt) steps, qs[i] the one after i + 1
    steps = np.round(result.t / tape.dt_s).astype(int)
    logged = steps >= 1
    assert logged.sum() > 500 and steps.max() >= 2990
    np.testing.assert_allclose(result.q[logged], qs[steps[logged] - 1], rtol=0, atol=1e-9)


def test_replaying_without_gyroscopic_steering_bows_like_the_ghost():
    sc = gd.scenario("wam7-gyro-axis")
    robot = gd.load_robot(sc.robot)
    tape, _ = drive(sc, robot)
    exact = replay(tape, robot=robot)
    free = replay(tape, {"k_pg": 0.0, "k_og": 0.0}, robot=robot)
    # the same hand motion: both head for the dragged goal
    goal = tape.events[1].position
    assert np.linalg.norm(free.x[-1] - goal) < 0.5 * np.linalg.norm(free.x[0] - goal)
    # and the gyroscopic gains, held at zero despite the tape's own k_pg change, steer
    # less: before the drag, the hand strays farther off the line to the first goal
    start, end = tape.events[0].anchor, tape.events[0].position

    def off_line(result):
        u = (end - start) / np.linalg.norm(end - start)
        rel = result.x[result.t < 0.8] - start
        return float(np.max(np.linalg.norm(rel - np.outer(rel @ u, u), axis=1)))

    assert off_line(free) > 2 * off_line(exact)
    ghost = gd.simulate(gd.with_changes(sc, k_pg=0.0, k_og=0.0, duration_s=0.8), robot)
    # before the drag, the k^g = 0 replay is the ghost's run
    n = len(ghost.t) - 1
    np.testing.assert_allclose(free.q[:n], ghost.q[:n], rtol=0, atol=1e-9)


def test_a_tape_is_for_its_own_arm():
    sc = gd.scenario("line-2dof")
    tape, _ = drive(sc, gd.load_robot(sc.robot))
    with pytest.raises(ValueError, match="recorded on"):
        replay(tape, robot=gd.load_robot("wam7"))


def test_the_apps_session_records_a_tape_its_run_replays_exactly():
    from gyrodemo.app.live.session import Session

    sc = gd.scenario("wam7-gyro-axis")
    session = Session(sc)
    session.run_headless(0.6)
    goal = session.latest().goal + np.array([0.0, 0.12, -0.05])
    session.intent.put(MoveGoal(goal))  # a drag, as the gizmo sends it
    session.run_headless(0.7)
    session.intent.put(Change(dict(k_pg=55.0, K_p=14.0)))  # two sliders
    session.run_headless(0.9)
    tape = session.tape()
    kinds = [type(e).__name__ for e in tape.events]
    assert kinds == ["GoalEvent", "GoalEvent", "ChangeEvent"], kinds
    arm, _ = session.checkpoint()
    assert arm.step_count == tape.steps > 0
    result = replay(tape, robot=session.latest().robot)
    last = int(round(result.t[-1] / tape.dt_s))  # the step of the replay's last sample
    assert 0 <= tape.steps - last <= 10
    # the live run's inputs applied at their steps in a plain simulator: the live state
    sim = gd.Simulator(session.latest().robot, sc)
    apply_events(sim, tape)
    sim.advance(last - sim.step_count)
    np.testing.assert_allclose(result.q[-1], sim.q, rtol=0, atol=1e-9)  # replay() agrees
    sim.advance(tape.steps - sim.step_count)
    np.testing.assert_allclose(sim.q, arm.q, rtol=0, atol=1e-9)  # and so does the live run
    np.testing.assert_allclose(sim.v, arm.v, rtol=0, atol=1e-9)


def test_the_session_plays_a_tape_exactly_loops_it_and_hands_over_on_a_drag():
    from gyrodemo.app.live.session import Session

    sc = gd.scenario("line-2dof")
    robot = gd.load_robot(sc.robot)
    tape, qs = drive(sc, robot)  # 3000 steps: a drag at 800, sliders at 1700
    session = Session(gd.scenario("wam7-gyro-axis"))  # another scenario: play switches
    session.intent.put(Play(tape))
    session.run_headless(1.0)  # 2000 steps of 0.5 ms: past the drag and the sliders
    arm, _ = session.checkpoint()
    assert session.playing is tape and session.scenario.k_pg == 2 * sc.k_pg
    np.testing.assert_allclose(arm.q, qs[arm.step_count - 1], rtol=0, atol=1e-9)
    session.run_headless(0.6)  # past the tape's end: it starts again
    arm, _ = session.checkpoint()
    assert arm.step_count < 3000 and session.resets >= 2
    np.testing.assert_allclose(arm.q, qs[arm.step_count - 1], rtol=0, atol=1e-9)
    # a drag takes over: no more playing, and the run goes on from where it was
    session.intent.put(MoveGoal(np.array([0.3, 0.3, 0.0])))
    session.run_headless(0.1)
    assert session.playing is None
    later = session.tape()
    assert later.steps > arm.step_count and isinstance(later.events[-1], GoalEvent)
