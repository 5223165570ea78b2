"""Compiled kernels, or the very same code interpreted while Numba compiles it elsewhere.

On a fresh install Numba compiles the law's kernels the first time they run: about 12
CPU-seconds, during which ``gyrodemo serve`` would show a frozen arm and ``gyrodemo run``
would wait. :func:`interpret` makes every compiled function of the loaded gyrodemo modules
run as the Python it is written in (each dispatcher's ``py_func``: the same operations in
the same order, so the law's results are bit for bit those of the compiled code),
about 40x slower per step but fast enough for an arm and its ghost in real time. While
interpreting, the batched steps take the arm's dynamics from Pinocchio's C++ calls rather
than run :mod:`gyrodemo.law.chain` as Python: equal to rounding (a test checks every
shipped scenario to 1e-9 relative). A :class:`gyrodemo.law.kernel_prep.Preparation`
compiles the kernels of the runs in use in a child process meanwhile (the other core) and,
once it reports them cached, :func:`use_compiled` puts the compiled functions back; each
then loads from Numba's cache on its first call.

The switch is process-wide (module attributes are swapped), so only programs that opt in
use it: ``gyrodemo serve`` and ``gyrodemo run``. The library's default is unchanged:
compiled, compiling in the foreground on first use.
"""

from __future__ import annotations

import os
import sys
import tempfile
import threading
import time
import types
from pathlib import Path
from typing import Any

from numba.core.dispatcher import Dispatcher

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
    # (the plug-ins and step modules load with the controllers, which :func:`adopt` sweeps)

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


PRELOAD_PAUSE_S = 0.02
"""Least pause after each function loaded."""
PRELOAD_DUTY = 0.2
"""Most of the interpreter's time the loading takes: after each function it pauses four
times the CPU time that function took. The loading (56 versions for an arm and its ghost,
0.4 CPU-seconds, the first alone 0.2-0.27) is spread over two seconds or
so, beside an interpreted run that holds the interpreter about 70 % of the time."""


def preload(stop: threading.Event | None = None) -> int:
    """Load every compiled function's cached machine code now, while still interpreting.

    Otherwise each loads on its first call after :func:`use_compiled`: about half a second
    for a whole step, all at once, in the thread that steps the run. Called on another
    thread, the loading overlaps the interpreted run instead, taking at most
    :data:`PRELOAD_DUTY` of the interpreter's time (it holds the interpreter lock for up
    to ~45 ms at a time). Only what Numba's cache holds for this machine is loaded;
    nothing is compiled here (a function not cached compiles on its first call, as before)
    and the mode is not switched: that stays with the thread that steps the run.

    Args:
        stop: Set to give up early (the program is ending).

    Returns:
        How many compiled versions were loaded.

    """
    with _lock:
        dispatchers = list(_saved.values())
    stop = stop if stop is not None else threading.Event()
    loaded = 0
    for dispatcher in dispatchers:
        for sig in _cached_signatures(dispatcher):
            if stop.is_set():
                return loaded
            cpu_s = time.thread_time()
            if _load_cached(dispatcher, sig):
                loaded += 1
                took_s = time.thread_time() - cpu_s
                # the run's thread gets the interpreter meanwhile
                stop.wait(max(PRELOAD_PAUSE_S, took_s * (1.0 / PRELOAD_DUTY - 1.0)))
    return loaded


def _load_cached(dispatcher: Any, sig: Any) -> bool:
    """Add ``dispatcher``'s version for ``sig`` from Numba's cache; False if none is there.

    What :meth:`numba.core.dispatcher.Dispatcher.compile` does before it compiles, without
    the compiling: under Numba's compiler lock, so it never races a compile.
    """
    from numba.core import sigutils
    from numba.core.compiler_lock import global_compiler_lock

    try:
        with global_compiler_lock:
            args, _ = sigutils.normalize_signature(sig)
            if dispatcher.overloads.get(tuple(args)) is not None:
                return False  # loaded already (a call got there first)
            cres = dispatcher._cache.load_overload(sig, dispatcher.targetctx)
            if cres is None:
                return False
            if not cres.objectmode:
                dispatcher.targetctx.insert_user_function(
                    cres.entry_point, cres.fndesc, [cres.library]
                )
            dispatcher.add_overload(cres)
            return True
    except Exception:  # noqa: BLE001 - another numba's layout: it loads on its first call
        return False


def _cached_signatures(dispatcher: Any) -> list[Any]:
    """The signatures ``dispatcher`` has in Numba's cache for this machine's code."""
    try:
        index = dispatcher._cache._cache_file._load_index()
        magic = dispatcher.targetctx.codegen().magic_tuple()
    except Exception:  # noqa: BLE001 - another numba's layout: nothing known
        return []
    return [key[0] for key in index if len(key) > 1 and key[1] == magic]


def _kernel_modules() -> list[types.ModuleType]:
    return [
        m
        for name, m in list(sys.modules.items())
        if isinstance(m, types.ModuleType) and name.startswith(_PREFIXES)
    ]


def _swap(module: types.ModuleType) -> None:
    from gyrodemo.law.interpreted import TWINS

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


def kernel_dir() -> Path:
    """Where the generated step modules (and Numba's cache of them) live.

    ``$GYRODEMO_KERNEL_DIR``, else ``$XDG_CACHE_HOME/gyrodemo/kernels`` (default
    ``~/.cache``), else the temporary directory when that is not writable.
    """
    given = os.environ.get("GYRODEMO_KERNEL_DIR")
    if given:
        return Path(given)
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    candidate = base / "gyrodemo" / "kernels"
    try:
        candidate.mkdir(parents=True, exist_ok=True)
        probe = candidate / f".probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
    except OSError:
        candidate = Path(tempfile.gettempdir()) / f"gyrodemo-kernels-{os.getuid()}"
    return candidate


def stamp_path(step_module: str) -> Path:
    """The file that says a generated step module and all it calls are in Numba's cache."""
    return kernel_dir() / f"{step_module}.ready"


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
        _cached(module, attr) for attr in ("task_step", "advance_step", "advance_steps")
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


def mark_ready(step_module: str) -> None:
    """Stamp ``step_module``'s kernels as compiled into Numba's cache (see :func:`is_ready`)."""
    path = stamp_path(step_module)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(_stamp_text())
    os.replace(tmp, path)
