"""One read model: the display draws what the law computed for the physics, never re-runs it.

The plots, the arrows and the readout read the simulator's last control step (``ControlStep``
and the Jacobian it used); the law runs once per control step, for the physics only.
"""

from __future__ import annotations

import collections
import dataclasses
from collections.abc import Iterator

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app.live import probe
from gyrodemo.app.live.session import Session
from gyrodemo.law import diagnostics
from gyrodemo.law.control import Controller
from gyrodemo.simulator import Simulator

#: (scenario, changes): the batched path, the general path (friction: control every step),
#: sampled control (a held torque), a planar pose task, and the joint law (Appendix A).
CASES = {
    "batched": ("wam7-gyro-full", {}),
    "friction": ("wam7-gyro-full", {"coulomb": 0.2}),
    "sampled": ("line-3dof", {"control_rate_hz": 250.0}),
    "planar": ("se2-3dof", {}),
    "joint": ("joint-gyro", {}),
}
BATCHED = {"batched", "planar"}
"""The cases on the batched path: one compiled call takes each physics step."""


def scenario_of(case: str) -> gd.Scenario:
    name, changes = CASES[case]
    sc = gd.scenario(name)
    return gd.with_changes(sc, **changes) if changes else sc


@pytest.fixture
def law_calls(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, collections.Counter]]:
    """Counts, per controller, every evaluation of the law and every physics control step."""
    calls: dict[str, collections.Counter] = {"law": collections.Counter()}
    calls["control"] = collections.Counter()
    compute, control = Controller.compute, Simulator._control

    def counted_compute(self: Controller, *args: object, **kw: object) -> object:
        calls["law"][id(self)] += 1
        return compute(self, *args, **kw)  # type: ignore[arg-type]

    def counted_control(self: Simulator) -> None:
        calls["control"][id(self.controller)] += 1
        control(self)

    monkeypatch.setattr(Controller, "compute", counted_compute)
    monkeypatch.setattr(Simulator, "_control", counted_control)
    yield calls


@pytest.mark.parametrize("case", list(CASES))
def test_the_law_runs_once_per_control_step_while_the_display_draws(
    case: str, law_calls: dict[str, collections.Counter]
) -> None:
    session = Session(scenario_of(case))
    assert session.sim.controller.joint_law == (case == "joint")
    law_calls["law"].clear()
    law_calls["control"].clear()
    snap = session.run_headless(0.6)
    # the display drew plots and arrows all along ...
    assert snap.serial > 10
    assert len(snap.plots) > 10
    assert set(snap.forces) >= {"velocity", "v_bar", "ape", "gyro", "damping"}
    # ... and the law ran only for the physics: once per control step of each arm
    for sim in (session.sim, session.ghost):
        ctrl = id(sim.controller)
        # (on the batched path the compiled step evaluates the law itself: neither counts)
        assert (law_calls["control"][ctrl] > 0) == (case not in BATCHED)
        assert law_calls["law"][ctrl] == law_calls["control"][ctrl]


def fresh_evaluation(sim: gd.Simulator) -> tuple[Controller, np.ndarray, np.ndarray]:
    """The law evaluated anew, by another controller, at the state the last step measured.

    Returns the controller and that state (q, q̇ measured).
    """
    fresh = Controller(sim.robot, sim.scenario)
    fresh.restore_goal(sim.controller.goal, sim.controller.path.params)
    q, v = np.array(sim.q_before), np.array(sim.v_measured)
    fresh.torque(q, v)
    return fresh, q, v


@pytest.mark.parametrize("case", ["batched", "friction", "planar"])
def test_the_drawn_forces_and_powers_are_the_last_steps_own(case: str) -> None:
    # Controlled every step: the last control step measured (q_before, v_measured), and the
    # law evaluated afresh there by another controller is the oracle.
    sim = gd.Simulator(gd.load_robot(scenario_of(case).robot), scenario_of(case))
    sim.advance(137)
    fresh, q, v = fresh_evaluation(sim)
    drawn = diagnostics.step_forces(sim.controller, v, q)
    expected = diagnostics.task_forces(fresh, q, v)
    for key in ("velocity", "v_bar", "ape", "gyro", "damping"):
        np.testing.assert_allclose(drawn[key], expected[key], rtol=1e-9, atol=1e-12)
    # the APE power of the plot row: q̇ᵀ τ_APE with the torques that step computed and the
    # velocity now, against the terms of the fresh evaluation
    _, terms = fresh.torque(q, v)
    tau_ape = terms["ape_position"] + terms["ape_orientation"]
    row = probe.plot_row(sim, None)
    assert row[probe.COL["p_ape"]] == pytest.approx(float(sim.v @ tau_ape), rel=1e-9, abs=1e-12)
    assert abs(row[probe.COL["p_ape"]]) > 1e-6  # the arm moves: the check has teeth
    # and at the state the step measured it is the power of the potential's force, −dÛ/dt
    assert diagnostics.step_ape_power(sim.controller, v) == pytest.approx(
        float(v @ tau_ape), rel=1e-9
    )


def test_a_held_step_is_drawn_until_the_next_control_step() -> None:
    # Sampled control: between control steps the plant holds the last step's torques, and
    # the arrows show those, not the law at the state now.
    sc = scenario_of("sampled")
    sim = gd.Simulator(gd.load_robot(sc.robot), sc)
    assert sim.steps_per_control > 1
    sim.advance(sim.steps_per_control * 20 + 1)  # one step past a control step
    held = diagnostics.step_forces(sim.controller, sim.v, sim.q)
    sim.advance(sim.steps_per_control - 2)  # still before the next control step
    again = diagnostics.step_forces(sim.controller, sim.v, sim.q)
    for key in ("ape", "gyro", "v_bar"):
        np.testing.assert_array_equal(again[key], held[key])
    now = diagnostics.task_forces(Controller(sim.robot, sim.scenario), sim.q, sim.v)
    assert not np.allclose(now["ape"], held["ape"], rtol=0, atol=1e-9)


@pytest.mark.parametrize("case", ["batched", "friction"])
def test_a_restored_checkpoint_draws_the_step_it_was_taken_after(case: str) -> None:
    # Scrubbing the history restores a checkpoint: what is drawn then is that moment's
    # step, its Jacobian included (the general step's lives outside the law's arena).
    sc = scenario_of(case)
    sim = gd.Simulator(gd.load_robot(sc.robot), sc)
    sim.advance(90)
    at = sim.state()
    before = diagnostics.step_forces(sim.controller, sim.v, sim.q)
    power = diagnostics.step_ape_power(sim.controller, sim.v)
    sim.advance(400)
    sim.restore(dataclasses.replace(at))
    after = diagnostics.step_forces(sim.controller, sim.v, sim.q)
    for key in before:
        np.testing.assert_allclose(after[key], before[key], rtol=1e-12, atol=1e-14)
    assert diagnostics.step_ape_power(sim.controller, sim.v) == pytest.approx(power, rel=1e-12)
