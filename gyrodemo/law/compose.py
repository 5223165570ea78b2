"""One compiled step kernel per (path, orientation mode, APE shapes, gain), generated, cached.

A control step must be one compiled call (no Python between its terms), and Numba caches
compiled code only for functions defined in a real source file that call other compiled
functions as globals. So for each combination in use this writes a short module that imports
the APE shape's ``force``, the path's ``velocity`` and the mode's ``orientation`` and
calls them between :func:`gyrodemo.law.task_law.task_begin` and
:func:`gyrodemo.law.task_law.task_finish`, imports it, and lets Numba cache it beside the file.
The file's name carries a digest of its source and of the modules it compiles in,
so an edited kernel never runs stale cached code (Numba alone would not notice a change
in a called function). The plug-in functions take plain arrays and numbers, not the law's
buffers, so their own caches never depend on the kernels' layout.

The files go to ``$GYRODEMO_KERNEL_DIR``, else ``$XDG_CACHE_HOME/gyrodemo/kernels`` (default
``~/.cache``), else the temporary directory when that is not writable.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import threading
import types
from collections.abc import Callable
from pathlib import Path

from gyrodemo.law import chain, fused, kernel_mode, kernels, task_law
from gyrodemo.law.kernel_mode import kernel_dir

StepKernel = Callable[..., None]
"""``task_step(J, x, R, v, v_true, g, law, params, out)``: one control step, compiled."""

AdvanceKernel = Callable[..., float]
"""``advance_step(M, b, g, Jw, x, R, controller, params, work, log, k, t, dt, vmax)``: a
whole physics step of :meth:`gyrodemo.simulator.Simulator.advance` from what Pinocchio
left in its Data (M, b, g, the joint Jacobians, the end effector's x and R), with the
controller's and the simulator's arenas (``fused.controller_views``, ``fused.work_views``),
logged into row k (k ≥ 0) and committed to the arena's state when max |q̇⁺| ≤ vmax;
returns max |q̇⁺|. Few, separate arguments: Numba unboxes each at every call."""

StepsKernel = Callable[..., tuple[int, float, float]]
"""``advance_steps(n, arm, b_with_gravity, g_out, M, b, g, Jw, x, R, controller, params,
work, log, k, t, dt, vmax)``: n steps of :data:`AdvanceKernel` on a serial arm, each after
:func:`gyrodemo.law.chain.dynamics` (``arm`` = (joints, tip, scratch)) has written what
Pinocchio would; returns (steps taken, max |q̇⁺| of the last, the time reached)."""

TEMPLATE = Path(__file__).with_name("step_template.py")
"""The control step's source, with the default combination's parts (see the file)."""

_GOAL_OF_PATH = "attractor(params, law[kernels.LAW_GOAL : kernels.LAW_GOAL + 3], dim, target)"

_LOADED: dict[tuple[str, ...], types.ModuleType] = {}
_LOCK = threading.Lock()


def step_module(
    path_module: str,
    orientation_module: str,
    ape_module: str,
    gain_module: str,
    orientation_ape_module: str = "gyrodemo.ape.quadratic",
) -> types.ModuleType:
    """The generated module of a path, an orientation mode, APE shapes and a schedule.

    Its ``task_step`` (:data:`StepKernel`) and ``advance_step`` (:data:`AdvanceKernel`) are
    read from it at each use: :mod:`gyrodemo.law.kernel_mode` may swap them for their
    uncompiled selves while they compile elsewhere.

    Args:
        path_module: Dotted name of a module with a compiled ``velocity``.
        orientation_module: Dotted name of a module with a compiled ``orientation``.
        ape_module: Dotted name of a module with a compiled ``force`` (the position APE).
        gain_module: Dotted name of a module with a compiled ``gain``.
        orientation_ape_module: The orientation APE's shape, a module with a compiled
            ``force`` (see :mod:`gyrodemo.orientations.shape`).

    """
    key = (path_module, orientation_module, ape_module, gain_module, orientation_ape_module)
    with _LOCK:
        loaded = _LOADED.get(key)
        if loaded is None:
            loaded = _LOADED[key] = _load(*key)
    return loaded


def step_kernel(*parts: str) -> StepKernel:
    """The combination's compiled control step (see :func:`step_module` for ``parts``)."""
    kernel: StepKernel = step_module(*parts).task_step
    return kernel


def advance_kernel(*parts: str) -> AdvanceKernel:
    """The same combination's whole batched physics step (see :data:`AdvanceKernel`)."""
    kernel: AdvanceKernel = step_module(*parts).advance_step
    return kernel


def _source_digest(*modules: str) -> str:
    h = hashlib.sha256()
    for name in modules:
        spec = importlib.util.find_spec(name)
        if spec is None or spec.origin is None:
            raise ImportError(f"cannot find the module {name!r}")
        h.update(Path(spec.origin).read_bytes())
    return h.hexdigest()


def _load(
    path_module: str,
    orientation_module: str,
    ape_module: str,
    gain_module: str,
    orientation_ape_module: str,
) -> types.ModuleType:
    path = importlib.import_module(path_module)
    # the path's compiled field may live in a module of its own that the path's imports
    # (the strokes path's does): its source goes into the digest too
    field_module = path.velocity.__module__
    modules = tuple(
        dict.fromkeys(
            (
                kernels.__name__,
                task_law.__name__,
                fused.__name__,
                chain.__name__,
                path_module,
                field_module,
                orientation_module,
                ape_module,
                gain_module,
                orientation_ape_module,
            )
        )
    )
    moves_goal = hasattr(path, "attractor")
    parts = [
        f"from {ape_module} import force",
        f"from {gain_module} import gain",
        f"from {orientation_module} import orientation",
        f"from {orientation_ape_module} import force as orientation_force",
        f"from {path_module} import {'attractor, velocity' if moves_goal else 'velocity'}",
    ]
    source = _replace_block(TEMPLATE.read_text(encoding="utf-8"), "parts", parts)
    if moves_goal:
        source = _replace_block(source, "goal", [_GOAL_OF_PATH])
    source = (
        '"""Generated by gyrodemo.law.compose from step_template.py: one control step."""\n'
        f"# sources: {_source_digest(*modules)}\n" + source[source.index("import math") :]
    )
    name = "gyrodemo_step_" + hashlib.sha256(source.encode()).hexdigest()[:20]
    folder = kernel_dir()
    folder.mkdir(parents=True, exist_ok=True)
    file = folder / f"{name}.py"
    if not file.is_file() or file.read_text() != source:
        tmp = file.with_name(f"{name}.{os.getpid()}.{threading.get_ident()}.tmp")
        tmp.write_text(source)
        os.replace(tmp, file)  # atomic: a parallel process sees the old file or this one
    spec = importlib.util.spec_from_file_location(name, file)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # Numba's cache finds the module by name when it loads
    spec.loader.exec_module(module)
    kernel_mode.adopt(module)
    return module


def _replace_block(source: str, marker: str, lines: list[str]) -> str:
    """``source`` with the lines between ``# marker: begin`` and ``# marker: end`` replaced.

    The new lines take the markers' indentation; the markers stay.
    """
    text = source.splitlines(keepends=True)
    begin = next(i for i, ln in enumerate(text) if ln.strip().startswith(f"# {marker}: begin"))
    end = next(i for i, ln in enumerate(text) if ln.strip().startswith(f"# {marker}: end"))
    indent = text[begin][: len(text[begin]) - len(text[begin].lstrip())]
    return "".join([*text[: begin + 1], *(f"{indent}{ln}\n" for ln in lines), *text[end:]])
