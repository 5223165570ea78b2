"""The step kernels run without Numba's reference counting: they must hold no array for good.

``gyrodemo/law/step_template.py`` compiles the step with ``_nrt=False`` (see its module
docs). Were a function in it to take a reference it never gives back, the arenas would
outlive their simulator (a few kilobytes per run of a sweep, for ever); were it to give back
one it never took, an arena would be freed under its simulator. Both show here: the
reference counts of every buffer the step reads and writes are the same after a thousand
steps as before, and every buffer goes with its simulator.
"""

from __future__ import annotations

import gc
import sys
import weakref

import pytest

from gyrodemo.bench import bench_scenario
from gyrodemo.robots import load_robot
from gyrodemo.run_log import RunLog
from gyrodemo.simulator import Simulator


def _buffers(sim: Simulator) -> dict[str, object]:
    """Every array the compiled step gets from the simulator and its controller."""
    _, arena, params, g, _ = sim.controller.batched_operands()
    M, b, Jw, x, R = sim._pin_views
    out = {"arena": arena, "params": params, "g": g, "work": sim._work}
    return out | {"M": M, "b": b, "Jw": Jw, "x": x, "R": R}


@pytest.mark.parametrize("name", ["planar3", "wam7"])
@pytest.mark.parametrize("logged", [False, True])
def test_a_thousand_compiled_steps_leave_every_reference_count_as_it_was(name, logged):
    sc = bench_scenario(name)
    sim = Simulator(load_robot(sc.robot), sc)
    model, dim = sim.model, len(sim.controller.goal_task)
    log = RunLog(2000, model.nq, model.nv, dim) if logged else None
    sim.advance(10, log)
    assert sim._arm is not None, "the whole loop is compiled for this arm"
    buffers = _buffers(sim) | ({"log": log.array} if log is not None else {})
    before = {k: sys.getrefcount(v) for k, v in buffers.items()}
    sim.advance(1000, log)
    after = {k: sys.getrefcount(v) for k, v in buffers.items()}
    assert after == before


@pytest.mark.parametrize("name", ["planar3", "wam7"])
def test_every_buffer_of_the_step_goes_with_its_simulator(name):
    sc = bench_scenario(name)
    sim = Simulator(load_robot(sc.robot), sc)
    sim.advance(500)
    refs = {k: weakref.ref(v) for k, v in _buffers(sim).items()}
    del sim
    gc.collect()
    kept = sorted(k for k, r in refs.items() if r() is not None)
    assert not kept, f"still held after the simulator went: {kept}"
