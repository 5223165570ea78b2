"""The interim while Numba compiles: the same law interpreted, to rounding, and the switch.

``gyrodemo serve`` and ``gyrodemo run`` on a fresh install run the kernels uncompiled
(:mod:`gyrodemo.law.kernel_mode`) while a child process compiles them; these tests hold that
the interpreted law is the compiled one on every shipped scenario (to the last bit for the
law's own loops; to rounding where the compiled loop computes the arm's dynamics itself and
the interpreted one asks Pinocchio), that nothing compiles in the program meanwhile, and
that a cold start moves the arm before the compile is over and then switches.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from numba.core import event
from tools.waits import free_port, wait_for
from tools.wire import CAMERA, WireClient

import gyrodemo as gd
from gyrodemo.app.wire.receive_loop import EARLY_CHECK_S
from gyrodemo.law import fused, interpreted, kernel_mode, kernels

STEPS = 120
"""Batched steps per scenario in the comparison (then a few unbatched ones)."""


@pytest.fixture
def compiles() -> Iterator[list[str]]:
    """The names of the functions Numba compiles while the test runs."""
    names: list[str] = []

    class Counter(event.Listener):
        def on_start(self, ev: event.Event) -> None:
            pass

        def on_end(self, ev: event.Event) -> None:
            names.append(ev.data["dispatcher"].py_func.__name__)

    counter = Counter()
    event.register("numba:compile", counter)
    try:
        yield names
    finally:
        event.unregister("numba:compile", counter)


def _run(sc: gd.Scenario) -> tuple[np.ndarray, ...]:
    robot = gd.load_robot(sc.robot, ee_frame=sc.ee_frame or None)
    sim = gd.Simulator(robot, sc)
    sim.advance(STEPS)
    for _ in range(3):
        sim.step()
    tau, _ = sim.controller.torque(sim.q, sim.v)
    return sim.q.copy(), sim.v.copy(), sim.tau_hold.copy(), tau


RTOL = 1e-9
"""The compiled loop's rigid-body algorithms (gyrodemo.law.chain) and Pinocchio's, which the
interpreted steps call, agree to rounding (1e-12 a state, tests/test_chain.py); over a run
the difference stays many digits below anything printed."""


@pytest.mark.slow
def test_the_interpreted_law_is_the_compiled_one_to_rounding(compiles):
    names = gd.scenario_names()
    compiled = {name: _run(gd.scenario(name)) for name in names}  # compiles, if it must
    compiles.clear()
    kernel_mode.interpret()
    try:
        assert kernel_mode.interpreting()
        interpreted_runs = {name: _run(gd.scenario(name)) for name in names}
    finally:
        kernel_mode.use_compiled()
    assert not kernel_mode.interpreting()
    assert compiles == []  # nothing compiled while interpreting: every kernel was swapped
    for name in names:
        for a, b in zip(compiled[name], interpreted_runs[name], strict=True):
            np.testing.assert_allclose(a, b, rtol=RTOL, atol=1e-12, err_msg=name)
    # and back to compiled: the dispatchers are in place again
    assert type(kernels.woodbury_step).__name__ == "CPUDispatcher"


@pytest.mark.parametrize("n", [1, 2, 6, 7, 9])
def test_the_interpreted_twins_of_the_hot_loops_equal_the_compiled_loops(n):
    rng = np.random.default_rng(n)
    k = 4
    for _ in range(20):
        A = rng.normal(size=(n, n))
        M = A @ A.T + 0.1 * np.eye(n)
        M_upper = np.triu(M) + np.tril(rng.normal(size=(n, n)), -1)  # as crba leaves it
        extra = rng.uniform(0.0, 0.2, n)
        U, V, r = rng.normal(size=(n, k)), rng.normal(size=(n, k)), rng.normal(size=n)
        dt = float(rng.uniform(1e-4, 1e-2))
        outs = [(np.zeros((n, n)), np.zeros(n)) for _ in range(2)]
        kernels.implicit_solve(M_upper, extra, (U, V), dt, r, *outs[0])
        interpreted.implicit_solve(M_upper, extra, (U, V), dt, r, *outs[1])
        for a, b in zip(*outs, strict=True):
            assert np.array_equal(a, b)
        Minv = np.linalg.inv(M)
        a0 = Minv @ r
        size = fused.woodbury_scratch_size(n, k)
        results = [(np.zeros(n), np.zeros(size)) for _ in range(2)]
        kernels.woodbury_step(Minv, U, V, a0, dt, *results[0])
        interpreted.woodbury_step(Minv, U, V, a0, dt, *results[1])
        for a, b in zip(*results, strict=True):
            assert np.array_equal(a, b)


def _cold_env(tmp_path: Path) -> dict[str, str]:
    kernels_dir, cache = tmp_path / "kernels", tmp_path / "numba"
    kernels_dir.mkdir()
    cache.mkdir()
    return dict(os.environ, GYRODEMO_KERNEL_DIR=str(kernels_dir), NUMBA_CACHE_DIR=str(cache))


@pytest.mark.slow
def test_a_cold_run_prints_what_a_warm_one_prints(tmp_path):
    env = _cold_env(tmp_path)
    cmd = [sys.executable, "-m", "gyrodemo", "run", "wam7-gyro-axis", "--json"]
    cold = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300, check=True)
    assert not list((tmp_path / "kernels").glob("*.ready"))  # over before the compile was
    warm = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=True)
    cold_run, warm_run = json.loads(cold.stdout), json.loads(warm.stdout)
    assert cold_run.keys() == warm_run.keys() and cold_run["scenario"] == warm_run["scenario"]
    assert cold_run["metrics"].keys() == warm_run["metrics"].keys()
    for name, value in warm_run["metrics"].items():
        # (an angle from arccos near 1, as the final tilt, keeps only ~1e-8 of rounding)
        assert cold_run["metrics"][name] == pytest.approx(value, rel=1e-6, abs=1e-6), name
    assert cold_run["metrics"]["max_gyro_power_w"] < 1e-9


STATUS = re.compile(r"t = <b>([0-9.]+) s</b>")


def _statuses(c: WireClient) -> list[str]:
    shown = []
    for m in c.messages():
        content = m.get("content") or (m.get("updates") or {}).get("content")
        if isinstance(content, str) and "gd-status" in content:
            shown.append(content)
    return shown


@pytest.mark.slow
@pytest.mark.live
def test_serve_on_a_cold_cache_moves_the_arm_while_compiling_then_switches(tmp_path):
    env = _cold_env(tmp_path)
    port = free_port()
    cmd = [sys.executable, "-m", "gyrodemo", "serve", "--port", str(port)]
    server = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        c = None

        def connected() -> bool:  # (one that came during the start-up is closed: again)
            nonlocal c
            try:
                c = WireClient(f"ws://127.0.0.1:{port}")
            except OSError:
                return False
            # served through the gate: not closed once the early connections were checked
            return not wait_for(lambda: c.close_reason is not None, EARLY_CHECK_S + 1.0)

        assert wait_for(connected, 60)
        assert c is not None
        c.send("ViewerCameraMessage", **CAMERA)

        def moving_while_compiling() -> bool:
            for content in _statuses(c):
                match = STATUS.search(content)
                if match and float(match.group(1)) > 0.5 and "preparing fast kernels" in content:
                    return True
            return False

        # the arm moves (its run past 0.5 s) while the kernels are still being compiled
        assert wait_for(moving_while_compiling, 60)
        percents = [
            int(m.group(1))
            for content in _statuses(c)
            if (m := re.search(r"preparing fast kernels, (\d+) %", content))
        ]
        assert percents == sorted(percents) and percents[-1] < 100
        # then the kernels are compiled: the readout says so no more, and they are cached
        assert wait_for(lambda: "preparing" not in _statuses(c)[-1], 240)
        assert wait_for(lambda: bool(list((tmp_path / "kernels").glob("*.ready"))))
        c.close()
    finally:
        server.terminate()
        server.wait(10)
    # a second launch finds them cached: compiled from the start, nothing prepared
    ready = subprocess.run(
        [
            sys.executable,
            "-c",
            "import gyrodemo as gd; from gyrodemo.law import kernel_mode as k, kernel_prep; "
            "p = kernel_prep.prepared_for(gd.scenario('wam7-gyro-axis')); "
            "print(k.interpreting(), p.fraction); p.close()",
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert ready.stdout.split() == ["False", "None"]


def test_a_run_in_this_process_leaves_the_kernels_compiled(capsys):
    from gyrodemo.cli import main

    assert main(["run", "line-2dof", "--set", "duration_s=0.05", "--json"]) == 0
    assert not kernel_mode.interpreting()
    assert type(kernels.woodbury_step).__name__ == "CPUDispatcher"


PRELOAD_CHECK = """
import gyrodemo as gd
from gyrodemo.law import kernel_mode
from gyrodemo.law.kernel_prep import _simulator, exercise

sc = gd.scenario("line-2dof")
kernel_mode.interpret()
sim = _simulator(sc)  # its step module loads, and is swapped, while interpreting
loaded = kernel_mode.preload()
dispatchers = list(kernel_mode._saved.values())
kernel_mode.use_compiled()
def loads():  # versions loaded from Numba's cache so far
    return sum(sum(d._cache_hits.values()) for d in dispatchers)
before = loads()
exercise(sc, sim)
print(loaded, loads() - before)
"""


@pytest.mark.slow
def test_preloading_leaves_nothing_to_load_at_the_switch(tmp_path):
    # the kernels in a fresh cache, by a run in another process (as the compiling child does)
    env = _cold_env(tmp_path)
    warm = (
        "import gyrodemo as gd\n"
        "from gyrodemo.law.kernel_prep import _simulator, exercise\n"
        "sc = gd.scenario('line-2dof'); exercise(sc, _simulator(sc))"
    )
    subprocess.run(
        [sys.executable, "-c", warm], env=env, capture_output=True, timeout=300, check=True
    )
    done = subprocess.run(
        [sys.executable, "-c", PRELOAD_CHECK],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    loaded, loaded_at_switch = (int(x) for x in done.stdout.split()[-2:])
    assert loaded > 0
    assert loaded_at_switch == 0  # every function the run calls was loaded beforehand


NOTHING_CACHED_CHECK = """
import threading
from numba.core import event
import gyrodemo as gd
from gyrodemo.law import kernel_mode
from gyrodemo.law.kernel_prep import _simulator

compiles = []
class Count(event.Listener):
    def on_start(self, ev): compiles.append(ev.data["dispatcher"])
    def on_end(self, ev): pass
event.register("numba:compile", Count())
kernel_mode.interpret()
sim = _simulator(gd.scenario("line-2dof"))
print(kernel_mode.preload(), len(compiles), kernel_mode.interpreting())
"""


@pytest.mark.slow
def test_preloading_an_empty_cache_compiles_nothing_and_switches_nothing(tmp_path):
    # the loader runs beside an interpreted run: it may load, never compile or switch
    done = subprocess.run(
        [sys.executable, "-c", NOTHING_CACHED_CHECK],
        env=_cold_env(tmp_path),
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    loaded, compiled, interpreting = done.stdout.split()[-3:]
    assert (loaded, compiled, interpreting) == ("0", "0", "True")


def test_a_compiling_child_that_said_its_last_is_joined_later_never_waited_for():
    # its exit took 0.3 s after its last word, in the thread that steps the run: a dip
    import multiprocessing

    from gyrodemo.law.kernel_prep import Preparation

    context = multiprocessing.get_context("spawn")
    may_exit = context.Event()
    child = context.Process(target=may_exit.wait, daemon=True)  # slow to exit, until told
    child.start()
    parent_end, child_end = context.Pipe(duplex=False)
    prep = Preparation()
    try:
        child_end.send(("end",))
        prep._process, prep._conn = child, parent_end
        prep.poll()  # reads its last word and returns, the child still running
        assert child.is_alive() and prep._process is None
        may_exit.set()
        assert wait_for(lambda: not child.is_alive(), 30)
        prep.poll()
        assert child.exitcode == 0 and not prep._exiting  # joined
    finally:
        prep.close()
        if child.is_alive():  # (a killed waiter may leave the event's lock held)
            may_exit.set()
        child.join(5)
    assert not kernel_mode.interpreting()
