"""Compiled kernels, or the very same code interpreted while Numba compiles it elsewhere.

On a fresh install Numba compiles the law's kernels the first time they run: about 12
CPU-seconds, during which ``gyrodemo serve`` would show a frozen arm and ``gyrodemo run``
would wait. :func:`interpret` makes every compiled function of the loaded gyrodemo modules
run as the Python it is written in (each dispatcher's ``py_func``: the same operations in
the same order, so the results are bit for bit those of the compiled code; a test checks
it on every shipped scenario), about 100x slower per step but fast enough for one arm in
real time. A :class:`Preparation` compiles the kernels of the runs in use in a child
process meanwhile (the other core) and, once it reports them cached, :func:`use_compiled`
puts the compiled functions back; each then loads from Numba's cache on its first call.

The switch is process-wide (module attributes are swapped), so only programs that opt in
use it: ``gyrodemo serve`` and ``gyrodemo run``. The library's default is unchanged:
compiled, compiling in the foreground on first use.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import types
from collections.abc import Iterable, Sequence
from multiprocessing.connection import Connection
from pathlib import Path
from typing import TYPE_CHECKING, Any

from numba.core.dispatcher import Dispatcher

from gyrodemo.lifeline import hold_on, lifeline

if TYPE_CHECKING:
    from gyrodemo.scenario import Scenario
    from gyrodemo.simulation import Simulator

_PREFIXES = ("gyrodemo.", "gyrodemo_step_")
"""Modules whose compiled functions are swapped: the package's, and the generated steps."""

_lock = threading.RLock()
_interpreting = False
_saved: dict[tuple[str, str], Dispatcher] = {}


def interpreting() -> bool:
    """True while the compiled functions run as plain Python (see :func:`interpret`)."""
    return _interpreting


def interpret() -> None:
    """From now on every compiled function of gyrodemo runs uncompiled, as Python.

    Modules loaded later (a generated step kernel of another combination) are swapped as
    they load (:func:`adopt`). Undone by :func:`use_compiled`.
    """
    global _interpreting
    import gyrodemo  # noqa: F401 - every module with compiled functions loaded, to be swapped

    with _lock:
        _interpreting = True
        for module in _kernel_modules():
            _swap(module)


def adopt(module: types.ModuleType) -> None:
    """A module just loaded: swap its compiled functions too while interpreting."""
    with _lock:
        if _interpreting:
            for other in _kernel_modules():  # and whatever it imported
                _swap(other)
            _swap(module)


def use_compiled() -> None:
    """Put every compiled function back (each loads from Numba's cache on its first call)."""
    global _interpreting
    with _lock:
        _interpreting = False
        for (name, attr), dispatcher in _saved.items():
            module = sys.modules.get(name)
            if module is not None:
                setattr(module, attr, dispatcher)
        _saved.clear()


def _kernel_modules() -> list[types.ModuleType]:
    return [
        m
        for name, m in list(sys.modules.items())
        if isinstance(m, types.ModuleType) and name.startswith(_PREFIXES)
    ]


def _swap(module: types.ModuleType) -> None:
    from gyrodemo.interpreted import TWINS

    for attr, value in list(vars(module).items()):
        if isinstance(value, Dispatcher):
            _saved.setdefault((module.__name__, attr), value)
            twin = TWINS.get(value.py_func.__module__, {}).get(value.py_func.__name__)
            setattr(module, attr, twin or value.py_func)


# ---------------------------------------------------------------------- ready stamps
def _stamp_text() -> str:
    import numba

    cache = os.environ.get("NUMBA_CACHE_DIR", "")
    return f"numba {numba.__version__}\npython {sys.version}\ncache {cache}\n"


def stamp_path(step_module: str) -> Path:
    """The file that says a generated step module and all it calls are in Numba's cache."""
    from gyrodemo import compose

    return compose.kernel_dir() / f"{step_module}.ready"


def is_ready(step_module: str) -> bool:
    """True when ``step_module``'s kernels are in Numba's cache for this setup.

    Either a :class:`Preparation` compiled them (its stamp), or a program compiled them in
    the foreground (both step kernels have an entry in Numba's cache index).
    """
    try:
        if stamp_path(step_module).read_text() == _stamp_text():
            return True
    except OSError:
        pass
    module = sys.modules.get(step_module)
    return module is not None and all(
        _cached(module, attr) for attr in ("task_step", "advance_step")
    )


def _cached(module: types.ModuleType, attr: str) -> bool:
    found = getattr(module, attr, None)
    dispatcher: Any = (
        found if isinstance(found, Dispatcher) else _saved.get((module.__name__, attr))
    )
    try:  # numba's cache index, as it loads it (empty when the source changed)
        return bool(dispatcher is not None and dispatcher._cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - another numba's layout: not known to be cached
        return False


def _mark_ready(step_module: str) -> None:
    path = stamp_path(step_module)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(_stamp_text())
    os.replace(tmp, path)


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

    @property
    def fraction(self) -> float | None:
        """How far compiling has come, 0..1; None once nothing is being compiled."""
        if not _interpreting or self.failure is not None:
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
                if _interpreting and not self._wanted:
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

        Each compiled function then loads from Numba's cache on its first call (about half
        a second for a whole step, at the next step: one real-time window falls short).

        Returns:
            True if this call switched to compiled code.

        """
        with self._lock:
            if self._conn is not None:
                self._read()
            if self._wanted or not _interpreting or self.failure is not None or self.closed:
                return False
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
        if self._conn is not None:
            self._conn.close()
        if self._process is not None:
            self._process.join(timeout=5.0)
            if self._process.is_alive():
                self._process.kill()
                self._process.join()
        self._process, self._conn = None, None

    def close(self) -> None:
        """Stop compiling, and put the compiled functions back for whatever runs next.

        What the child compiled so far stays in Numba's cache; a function not cached
        compiles on its next call, as without a preparation.
        """
        with self._lock:
            self.closed = True
            if _interpreting:
                use_compiled()
            if self._process is not None:
                self._process.kill()
                self._process.join(timeout=5.0)
                if self._conn is not None:
                    self._conn.close()
                self._process, self._conn = None, None


_CALLED_FROM_PYTHON = (
    ("all_finite", "plant_torque", "woodbury_step", "euler_update", "task_gyro_factors"),
    ("work_size", "work_views", "controller_views", "log_row"),
)
"""Compiled functions of :mod:`gyrodemo.kernels` and :mod:`gyrodemo.fused` a task-law run
calls from Python (besides the step kernels): counted in the progress's total."""


def prepared_for(sc: Scenario) -> Preparation:
    """A preparation for one run of ``sc``: compiled if cached, else interpreted meanwhile.

    The run itself does not switch on the way (it is over before a compile would be); what
    the child compiled until :meth:`Preparation.close` stays in Numba's cache for the next.
    """
    import gyrodemo as gd

    prep = Preparation()
    prep.need([_simulator(gd, sc)])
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

        import gyrodemo as gd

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
        sims = [_simulator(gd, sc) for _, sc in scenarios]
        roots: list[Dispatcher] = []
        for sim in sims:
            module = sim.controller.kernel_module
            roots += [module.task_step, module.advance_step]
        from gyrodemo import fused, kernels

        roots += [getattr(kernels, name) for name in _CALLED_FROM_PYTHON[0]]
        roots += [getattr(fused, name) for name in _CALLED_FROM_PYTHON[1]]
        totals[0] = max(len(_reachable(roots)), len(compiled) + 1)
        conn.send(("progress", len(compiled), totals[0]))
        for (name, sc), sim in zip(scenarios, sims, strict=True):
            exercise(gd, sc, sim)
            _mark_ready(name)
            conn.send(("ready", name))
        conn.send(("end",))
    except Exception as err:  # noqa: BLE001 - reported to the parent, which interprets on
        conn.send(("failed", f"{type(err).__name__}: {err}"))
    finally:
        conn.close()


def _simulator(gd: Any, sc: Scenario) -> Simulator:
    robot = gd.load_robot(sc.robot)
    if sc.ee_frame:
        robot = robot.with_ee_frame(sc.ee_frame)
    return gd.Simulator(robot, sc)


def exercise(gd: Any, sc: Scenario, sim: Simulator) -> None:
    """Call every compiled function a run of ``sc`` calls: batched, logged, stepped, checked."""
    short = gd.with_changes(sc, duration_s=0.02)
    gd.simulate(short)
    sim.advance(20)
    sim.step()
    sim.controller.torque(sim.q, sim.v)
    sim.energies()
