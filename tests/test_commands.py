"""The run takes commands: one queue, applied in the order they came, merged and paced.

The queue's own rules (:mod:`app.live.intent`) and what the session does with a batch of
them (:meth:`app.live.session.Session._apply`, through ``run_headless``).
"""

from __future__ import annotations

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app.live.commands import (
    Change,
    Fork,
    MoveGoal,
    Play,
    Reload,
    Reset,
    RestoreGoal,
    Scrub,
    Step,
    Switch,
)
from gyrodemo.app.live.intent import MAX_QUEUED, SWITCH_EVERY_S, Intent
from gyrodemo.app.live.session import Session


def test_commands_come_out_in_the_order_they_went_in() -> None:
    intent = Intent()
    commands = [Change({"k_pg": 1.0}), Reset(), Step(3), RestoreGoal(), Scrub(0.5), Fork()]
    for command in commands:
        intent.put(command)
    assert intent.take().commands == tuple(commands)
    assert intent.take().commands == ()  # taken once


def test_a_command_like_the_one_before_it_merges_into_it() -> None:
    intent = Intent()
    for k in range(30):  # a slider dragged through thirty values between two ticks
        intent.put(Change({"k_pg": float(k)}))
    intent.put(Change({"K_p": 9.0}))
    intent.put(Step(2))
    intent.put(Step(3))
    intent.put(Reset())
    intent.put(Reset(then_pause=True))
    for x in (0.1, 0.2, 0.3):
        intent.put(MoveGoal(np.array([x, 0.0, 0.5])))
    batch = intent.take()
    assert batch.commands[:3] == (
        Change({"k_pg": 29.0, "K_p": 9.0}),
        Step(5),
        Reset(then_pause=True),
    )
    (goal,) = batch.commands[3:]
    assert isinstance(goal, MoveGoal) and goal.position[0] == 0.3  # the latest drag wins
    assert batch.steps == 5


def test_commands_of_other_kinds_between_keep_their_order() -> None:
    intent = Intent()
    intent.put(Change({"k_pg": 1.0}))
    intent.put(MoveGoal(np.zeros(3)))
    intent.put(Change({"k_pg": 2.0}))
    kinds = [type(c) for c in intent.take().commands]
    assert kinds == [Change, MoveGoal, Change]


def test_a_load_drops_what_was_asked_of_the_run_it_replaces() -> None:
    intent = Intent()
    intent.put(Change({"k_pg": 1.0}))
    intent.put(MoveGoal(np.zeros(3)))
    intent.put(Step(1))
    intent.put(Switch("scenario", "line-3dof"))
    intent.put(Reload())  # the latest load wins
    assert intent.pending_changes() == {}
    intent.put(Change({"K_p": 3.0}))  # asked after the load
    assert intent.pending_changes() == {"K_p": 3.0}
    assert intent.take().commands == (Step(1), Reload(), Change({"K_p": 3.0}))


def test_a_held_switch_holds_the_commands_after_it() -> None:
    now = [50.0]
    intent = Intent(clock=lambda: now[0])
    intent.put(Switch("scenario", "line-2dof"))
    intent.take()
    intent.put(Step(1))
    intent.put(Switch("scenario", "line-3dof"))
    intent.put(Scrub(0.2))
    assert intent.take().commands == (Step(1),)  # what came before the held switch
    assert intent.take().commands == ()
    now[0] += SWITCH_EVERY_S
    assert intent.take().commands == (Switch("scenario", "line-3dof"), Scrub(0.2))


def test_a_flood_of_commands_stays_bounded() -> None:
    intent = Intent()
    for i in range(20 * MAX_QUEUED):  # two kinds alternating: nothing merges next door
        intent.put(Change({"k_pg": float(i)}) if i % 2 else MoveGoal(np.full(3, float(i))))
    commands = intent.take().commands
    assert len(commands) <= MAX_QUEUED
    last_change = [c for c in commands if isinstance(c, Change)][-1]
    assert last_change.changes == {"k_pg": float(20 * MAX_QUEUED - 1)}  # nothing lost


def test_a_goal_that_is_not_finite_is_refused_before_it_is_queued() -> None:
    intent = Intent()
    with pytest.raises(ValueError, match="3 finite coordinates"):
        intent.put(MoveGoal(np.array([np.nan, 0.0, 0.0])))
    with pytest.raises(ValueError, match="finite 3x3"):
        intent.put(MoveGoal(np.zeros(3), np.eye(2)))
    assert intent.take().commands == ()


def test_the_levels_come_with_each_batch() -> None:
    intent = Intent()
    intent.set_paused(True)
    intent.set_slowmo(5.0)  # clipped
    intent.set_loop(False)
    levels = intent.take().levels
    assert (levels.paused, levels.slowmo, levels.loop) == (True, 1.0, False)
    intent.set_slowmo(0.001)
    assert intent.slowmo == 0.01


def test_the_session_applies_a_batch_in_order() -> None:
    # A change then a reset: the reset run has the change; a goal then a goal reset: the
    # scenario's own goal wins; while paused, steps come in the order asked.
    sc = gd.scenario("line-3dof")
    session = Session(sc)
    session.run_headless(0.3)
    preset_goal = session.sim.controller.goal_position.copy()
    session.intent.put(Change({"k_pg": 42.0}))
    session.intent.put(Reset())
    session.intent.put(MoveGoal(np.array([0.5, 0.5, 0.0])))
    session.intent.put(RestoreGoal())
    session.run_headless(0.0)
    assert session.scenario.k_pg == 42.0 and session.sim.t == 0.0
    np.testing.assert_allclose(session.sim.controller.goal_position, preset_goal)
    session.intent.set_paused(True)
    session.intent.put(Step(7))
    session.run_headless(0.0)
    assert session.sim.step_count == 7
    assert session.tape().events[-1].paused  # the pause was recorded before the steps


def test_a_switch_skips_what_came_with_it_for_the_old_run() -> None:
    session = Session(gd.scenario("line-3dof"))
    session.intent.put(Switch("scenario", "line-2dof"))
    session.intent.put(Change({"k_pg": 7.0}))  # asked of the old run: line-3dof's panel
    session.run_headless(0.0)
    assert session.scenario.name == "line-2dof"
    assert session.scenario.k_pg == gd.scenario("line-2dof").k_pg


def test_a_failing_command_does_not_lose_the_ones_after_it() -> None:
    notices: list[str] = []
    session = Session(
        gd.scenario("line-3dof"), notify=lambda title, body, color: notices.append(body)
    )
    session.run_headless(0.2)
    session.intent.put(Switch("scenario", "no-such-scenario"))  # the catalog refuses it
    session.intent.put(Play(session.tape()))
    session.run_headless(0.0)
    assert any("no-such-scenario" in n for n in notices)
    assert session.playing is not None
