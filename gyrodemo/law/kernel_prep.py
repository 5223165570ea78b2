"""Compiling the law's kernels in a child process while the program runs them interpreted.

:mod:`gyrodemo.law.kernel_mode` swaps the compiled functions for their Python; a
:class:`Preparation` runs each run's kernels once in a spawned child (with the lifeline, so
it ends with the program) until Numba has cached them, reports its progress, and switches
the program back to compiled code between two steps. ``gyrodemo serve`` and ``gyrodemo
run`` use it; the library's default (compile in the foreground on first use) is unchanged.
"""

from __future__ import annotations

import multiprocessing
import threading
import time
import types
from collections.abc import Iterable, Sequence
from multiprocessing.connection import Connection
from typing import Any

from numba.core.dispatcher import Dispatcher

from gyrodemo.law.kernel_mode import (
    interpret,
    interpreting,
    is_ready,
    mark_ready,
    preload,
    use_compiled,
)
from gyrodemo.lifeline import hold_on, lifeline
from gyrodemo.robots import load_robot
from gyrodemo.scenario import with_changes
from gyrodemo.scenario_fields import Scenario
from gyrodemo.simulation import simulate
from gyrodemo.simulator import Simulator

EXIT_GRACE_S = 5.0
"""How long a child that said its last may take to exit before it is killed."""


def step_modules(sims: Iterable[Simulator]) -> list[str]:
    """The generated step modules the simulators' controllers run."""
    return sorted({sim.controller.kernel_module.__name__ for sim in sims})


# ---------------------------------------------------------------------- the preparation
class Preparation:
    """Compiles, in a child process, the kernels of the runs a program uses.

    The program interprets meanwhile. Call :meth:`need` with every new set of simulators
    (the start, a switch of scenario) and :meth:`poll` between steps, from the thread that
    steps them: the switch to compiled code happens there, between two steps.
    """

    def __init__(self) -> None:
        interpret()  # until :meth:`need` finds the kernels cached
        self._lock = threading.Lock()
        self._process: Any = None
        self._exiting: list[tuple[Any, float]] = []
        """Children that said their last, with when to kill them if still running."""
        self._conn: Connection | None = None
        self._wanted: dict[str, Scenario] = {}
        self._compiled: set[str] = set()
        self.done = 0
        """Compiled functions so far (of the child's current batch)."""
        self.total = 0
        """Compiled functions the child's current batch needs (known once it started)."""
        self.failure: str | None = None
        """Why compiling failed (the program then stays interpreted)."""
        self.closed = False
        self._loader: threading.Thread | None = None
        """Loads the cached code beside the interpreted run (see :func:`preload`)."""
        self._stop = threading.Event()

    @property
    def fraction(self) -> float | None:
        """How far compiling has come, 0..1; None once nothing is being compiled."""
        if not interpreting() or self.failure is not None:
            return None
        return min(self.done / self.total, 0.99) if self.total else 0.0

    def need(self, sims: Sequence[Simulator]) -> None:
        """The simulators about to run: compiled at once if cached, else interpreted."""
        modules = step_modules(sims)
        with self._lock:
            for sim, name in ((s, s.controller.kernel_module.__name__) for s in sims):
                if name not in self._compiled and not is_ready(name):
                    self._wanted.setdefault(name, sim.scenario)
            missing = [m for m in modules if m not in self._compiled and not is_ready(m)]
            if not missing:
                self._compiled.update(modules)
                if interpreting() and not self._wanted:
                    use_compiled()
                return
            interpret()
            if self._process is None and not self.closed and self.failure is None:
                self._start()

    def _start(self) -> None:
        context = multiprocessing.get_context("spawn")
        parent, child = context.Pipe(duplex=False)
        scenarios = dict(self._wanted)
        self.done, self.total = 0, 0
        process = context.Process(
            target=_compile_in_child,
            args=(list(scenarios.items()), child, lifeline()),
            name="gyrodemo-compile",
            daemon=True,
        )
        process.start()
        child.close()
        self._process, self._conn = process, parent

    def poll(self) -> bool:
        """Read the child's news; switch to compiled code once all wanted is cached.

        Once it is, a thread loads the cached code (:func:`gyrodemo.law.kernel_mode.preload`)
        while the run goes on interpreted, and a later call switches: loaded at the first
        call instead, it held the run up for about half a second.

        Returns:
            True if this call switched to compiled code.

        """
        with self._lock:
            if self._conn is not None:
                self._read()
            if self._exiting:
                self._join_exited()
            if self._wanted or not interpreting() or self.failure is not None or self.closed:
                return False
            if self._loader is None:  # all cached: load it beside the run, then switch
                self._loader = threading.Thread(
                    target=preload, args=(self._stop,), name="gyrodemo-load", daemon=True
                )
                self._loader.start()
            if self._loader.is_alive():
                return False
            self._loader = None
            use_compiled()
            return True

    def _read(self) -> None:
        conn = self._conn
        assert conn is not None
        finished = False
        try:
            while conn.poll():
                kind, *rest = conn.recv()
                if kind == "progress":
                    self.done, self.total = rest
                elif kind == "ready":
                    self._compiled.add(rest[0])
                    self._wanted.pop(rest[0], None)
                elif kind == "failed":
                    self.failure = rest[0]
                    finished = True
                elif kind == "end":
                    finished = True
        except (EOFError, OSError):
            finished = True
            if self._wanted and self.failure is None:
                self.failure = "the compiling process ended early"
        if finished:
            self._reap()
            if self._wanted and self.failure is None and not self.closed:
                self._start()  # wanted while it was busy: another round

    def _reap(self) -> None:
        """The child said its last: close its pipe, and join it once it has exited.

        Never waited for here (its exit takes about 0.3 s, which stalled the run's thread
        and cost the run a second at 0.85 of real time): a later poll joins it, or kills
        it after :data:`EXIT_GRACE_S`.
        """
        if self._conn is not None:
            self._conn.close()
        if self._process is not None:
            self._exiting.append((self._process, time.monotonic() + EXIT_GRACE_S))
        self._process, self._conn = None, None

    def _join_exited(self) -> None:
        """Join the children that have exited; kill those past their grace."""
        still = []
        for process, deadline in self._exiting:
            if process.is_alive() and time.monotonic() > deadline:
                process.kill()
            if process.is_alive():
                still.append((process, deadline))
            else:
                process.join()
        self._exiting = still

    def close(self) -> None:
        """Stop compiling, and put the compiled functions back for whatever runs next.

        What the child compiled so far stays in Numba's cache; a function not cached
        compiles on its next call, as without a preparation. The loader of cached code,
        if one runs, is stopped and joined first: nothing of this preparation outlives it.
        """
        with self._lock:
            self.closed = True  # (no poll starts a loader from now on)
            self._stop.set()
            loader, self._loader = self._loader, None
        if loader is not None:
            loader.join()  # (it stops between two functions: well under a second)
        with self._lock:
            if interpreting():
                use_compiled()
            if self._process is not None:
                self._process.kill()
                self._process.join(timeout=5.0)
                if self._conn is not None:
                    self._conn.close()
                self._process, self._conn = None, None
            for process, _ in self._exiting:
                process.join(timeout=EXIT_GRACE_S)
                if process.is_alive():
                    process.kill()
                    process.join()
            self._exiting = []


_CALLED_FROM_PYTHON = (
    ("all_finite", "plant_torque", "woodbury_step", "euler_update", "task_gyro_factors"),
    ("work_size", "work_views", "controller_views", "log_row"),
)
"""Compiled functions of :mod:`gyrodemo.law.kernels` and :mod:`gyrodemo.law.fused` a task-law run
calls from Python (besides the step kernels): counted in the progress's total."""


def prepared_for(sc: Scenario) -> Preparation:
    """A preparation for one run of ``sc``: compiled if cached, else interpreted meanwhile.

    The run itself does not switch on the way (it is over before a compile would be); what
    the child compiled until :meth:`Preparation.close` stays in Numba's cache for the next.
    """
    prep = Preparation()
    prep.need([_simulator(sc)])
    return prep


def _reachable(roots: Iterable[Dispatcher]) -> set[int]:
    """The compiled functions a compile of ``roots`` types: a walk of their global names."""
    seen: dict[int, Dispatcher] = {}
    todo = list(roots)
    while todo:
        d = todo.pop()
        if id(d) in seen:
            continue
        seen[id(d)] = d
        fn = d.py_func
        names = fn.__code__.co_names
        for name in names:
            value = fn.__globals__.get(name)
            if isinstance(value, Dispatcher):
                todo.append(value)
            elif isinstance(value, types.ModuleType):
                for other in names:
                    found = getattr(value, other, None)
                    if isinstance(found, Dispatcher):
                        todo.append(found)
    return set(seen)


def _compile_in_child(
    scenarios: list[tuple[str, Scenario]], conn: Connection, line: Connection
) -> None:
    """The child: run each scenario's kernels once, compiled; say so as they are cached."""
    hold_on(line)
    try:
        from numba.core import event

        compiled: set[int] = set()
        totals = [0]

        class _Counter(event.Listener):
            def on_start(self, ev: event.Event) -> None:
                pass

            def on_end(self, ev: event.Event) -> None:
                compiled.add(id(ev.data["dispatcher"]))
                if totals[0]:  # (none before the total is known: it would read 100 %)
                    totals[0] = max(totals[0], len(compiled))
                    conn.send(("progress", len(compiled), totals[0]))

        event.register("numba:compile", _Counter())
        sims = [_simulator(sc) for _, sc in scenarios]
        roots: list[Dispatcher] = []
        for sim in sims:
            module = sim.controller.kernel_module
            roots += [module.task_step, module.advance_step, module.advance_steps]
        from gyrodemo.law import fused, kernels

        roots += [getattr(kernels, name) for name in _CALLED_FROM_PYTHON[0]]
        roots += [getattr(fused, name) for name in _CALLED_FROM_PYTHON[1]]
        totals[0] = max(len(_reachable(roots)), len(compiled) + 1)
        conn.send(("progress", len(compiled), totals[0]))
        for (name, sc), sim in zip(scenarios, sims, strict=True):
            exercise(sc, sim)
            mark_ready(name)
            conn.send(("ready", name))
        conn.send(("end",))
    except Exception as err:  # noqa: BLE001 - reported to the parent, which interprets on
        conn.send(("failed", f"{type(err).__name__}: {err}"))
    finally:
        conn.close()


def _simulator(sc: Scenario) -> Simulator:
    robot = load_robot(sc.robot)
    if sc.ee_frame:
        robot = robot.with_ee_frame(sc.ee_frame)
    return Simulator(robot, sc)


def exercise(sc: Scenario, sim: Simulator) -> None:
    """Call every compiled function a run of ``sc`` calls: batched, logged, stepped, checked."""
    short = with_changes(sc, duration_s=0.02)
    simulate(short)
    sim.advance(20)
    sim.step()
    sim.controller.torque(sim.q, sim.v)
    sim.energies()
