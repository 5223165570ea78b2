"""Sweeps: one scenario run over a grid of settings, on a process pool or a Dask cluster.

A sweep is a base scenario, the settings to vary (a grid over numeric fields by their flat
names) and the metrics to keep. Every cell is a call of :func:`run_cell`, a pure top-level
function of (scenario, changes, metrics), so the same code ships to a local
``ProcessPoolExecutor`` or to the workers of a Dask ``distributed`` cluster; the rows come
back in grid order whatever finished first, so both give the same table. A cell whose run
diverges is a row with ``diverged = True`` (its metrics from the run up to then).

``gyrodemo sweep SPEC.toml --out DIR`` reads a spec (:func:`load_spec`)::

    base = "line-2dof"
    metrics = ["max_path_deviation_m"]
    [grid]
    k_pg = [0, 50, 100]
    rho = [10, 100]

and writes ``DIR/results.csv`` (one column per varied field, one per metric, and
``diverged``), ``results.parquet`` when pyarrow is installed, a figure and ``summary.md``
(:mod:`gyrodemo.studies.sweep_report`).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import os
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

from tqdm import tqdm

from gyrodemo.lifeline import end_pool, hold_on, lifeline

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from gyrodemo import own_arm
from gyrodemo.errors import InvalidScenario, SimulationDiverged
from gyrodemo.params import declared
from gyrodemo.robots import Robot, RobotSpec, load_robot
from gyrodemo.scenario import load_scenario_file, scenario, scenario_names, with_changes
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_tables import PARAM_RANGES, SETTABLE_FIELDS, kind_of
from gyrodemo.simulation import simulate
from gyrodemo.start_goal import sample_pairs

MAX_CELLS = 100_000
"""Most cells one sweep may have."""
MAX_SIMULATED_S = 1_000_000.0
"""Most simulated seconds one sweep may ask for, all cells together (about two hours of one
core on the 7-DoF arm): 100 000 cells of 600 s would be 330 hours."""
Row = dict[str, Any]


class InvalidSpec(ValueError):
    """A sweep spec that cannot run; the one-line message says what is valid."""


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """What to sweep: the base scenario, the grid and the metrics kept."""

    base: Scenario
    grid: Mapping[str, tuple[float, ...]]
    """Flat field name to its values, in the order the table's columns take."""
    metrics: tuple[str, ...]

    @property
    def cells(self) -> list[dict[str, float]]:
        """Every combination of the grid's values, the last field varying fastest."""
        names = list(self.grid)
        return [dict(zip(names, values)) for values in itertools.product(*self.grid.values())]


def _start_worker(line: Connection, arms: dict[str, RobotSpec]) -> None:
    """In each worker: die with the parent, and know the operator's own arms."""
    hold_on(line)
    own_arm.adopt(arms)


def numeric_fields() -> tuple[str, ...]:
    """The flat names a grid may vary: the scenario's numbers and the paths' parameters."""
    names = [f for f in SETTABLE_FIELDS if kind_of(f) in ("number", "whole", "gain")]
    return tuple(names + [n for n in declared() if kind_of(n) in ("number", "whole")])


def metric_names(base: Scenario) -> tuple[str, ...]:
    """The metrics a run of ``base`` reports (from a run of a few steps)."""
    short = with_changes(base, duration_s=max(base.dt_s * 4, 0.002))
    return tuple(simulate(short).metrics)


def make_spec(
    base: str | Scenario, grid: Mapping[str, Sequence[Any]], metrics: Sequence[str]
) -> SweepSpec:
    """A checked spec.

    Raises:
        InvalidSpec: An unknown scenario, field or metric, an empty or non-numeric list of
            values, a value out of the field's range, over :data:`MAX_CELLS` cells or
            over :data:`MAX_SIMULATED_S` simulated seconds; the message lists what is valid.

    """
    if isinstance(base, str):
        if base not in scenario_names():
            raise InvalidSpec(
                f"base {base!r} is not a preset; valid: {', '.join(scenario_names())}"
            )
        sc = scenario(base)
    else:
        sc = base
    if not grid:
        raise InvalidSpec("the grid is empty; give [grid] with at least one field")
    valid = numeric_fields()
    checked: dict[str, tuple[float, ...]] = {}
    for name, values in grid.items():
        if name not in valid:
            raise InvalidSpec(f"grid: unknown field {name!r}; valid fields: {', '.join(valid)}")
        if (
            not isinstance(values, list | tuple)
            or not values
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
            or not all(math.isfinite(v) for v in values)
        ):
            raise InvalidSpec(f"grid: {name} must be a non-empty list of finite numbers")
        lo, hi = PARAM_RANGES.get(name, (-math.inf, math.inf))
        bad = [v for v in values if not lo <= v <= hi]
        if bad:
            raise InvalidSpec(f"grid: {name} = {bad[0]:g} is outside its range [{lo:g}, {hi:g}]")
        try:
            with_changes(sc, **{name: values[0]})
        except InvalidScenario as err:
            raise InvalidSpec(f"grid: {err}") from None
        checked[name] = tuple(float(v) for v in values)
    cells = math.prod(len(v) for v in checked.values())
    if cells > MAX_CELLS:
        raise InvalidSpec(f"the grid has {cells:,} cells; at most {MAX_CELLS:,}")
    longest = max(checked.get("duration_s", (sc.duration_s,)))
    if cells * longest > MAX_SIMULATED_S:
        raise InvalidSpec(
            f"the sweep would simulate up to {cells * longest:,.0f} s ({cells:,} cells of"
            f" {longest:g} s); at most {MAX_SIMULATED_S:,.0f} s: fewer cells or a shorter"
            " duration_s"
        )
    available = metric_names(sc)
    if not metrics:
        raise InvalidSpec(f"metrics is empty; valid metrics: {', '.join(available)}")
    for m in metrics:
        if m not in available:
            raise InvalidSpec(f"unknown metric {m!r}; valid metrics: {', '.join(available)}")
    return SweepSpec(sc, checked, tuple(metrics))


def load_spec(path: str | Path) -> SweepSpec:
    """Read a sweep spec TOML file (see the module docs).

    Raises:
        InvalidSpec: Unreadable, not TOML, an unknown key or any :func:`make_spec` error.

    """
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as err:
        raise InvalidSpec(f"cannot read {path}: {err.strerror}") from None
    except tomllib.TOMLDecodeError as err:
        raise InvalidSpec(f"{path} is not TOML: {err}") from None
    except RecursionError:
        raise InvalidSpec(f"{path} nests arrays or tables too deeply to be a sweep") from None
    keys = {"base", "metrics", "grid"}
    unknown = sorted(set(data) - keys)
    if unknown:
        raise InvalidSpec(f"unknown key {unknown[0]!r}; valid keys: base, grid, metrics")
    if "base" not in data:
        raise InvalidSpec("missing key 'base' (a preset scenario's name or a FILE.toml)")
    base = data["base"]
    if isinstance(base, str) and base.endswith(".toml"):  # the operator's scenario file
        try:
            own = load_scenario_file(Path(path).parent / base)  # (relative to the spec)
        except (OSError, InvalidScenario) as err:
            raise InvalidSpec(f"base {base!r}: {err}") from None
        data["base"] = own
    metrics = data.get("metrics", [])
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise InvalidSpec("metrics must be a list of metric names")
    grid = data.get("grid", {})
    if not isinstance(grid, dict):
        raise InvalidSpec("grid must be a table of field = [values]")
    base = data["base"]
    return make_spec(base if isinstance(base, Scenario) else str(base), grid, metrics)


def run_cell(base: Scenario, changes: Mapping[str, Any], metrics: Sequence[str]) -> Row:
    """One cell: the run of ``base`` with ``changes``; the row of its inputs and metrics.

    Pure and top-level, so it ships to any worker. A diverged run is a row with
    ``diverged`` True and the metrics of the run up to then (NaN if it never stepped).
    """
    sc = with_changes(base, **changes)
    diverged = False
    try:
        result = simulate(sc, _robot(sc.robot))
    except SimulationDiverged as err:
        diverged, result = True, err.result
    got = result.metrics if result is not None else {}
    row: Row = dict(changes)
    for m in metrics:
        row[m] = float(got.get(m, math.nan))
    row["diverged"] = diverged
    return row


@functools.lru_cache(maxsize=8)
def _robot(name: str) -> Robot:
    """Each worker loads an arm once (a URDF and its meshes take longer than a short run)."""
    return load_robot(name)


Executor = Callable[[Callable[..., Row], list[tuple[Any, ...]]], Iterable[tuple[int, Row]]]


def sweep(
    base: str | Scenario,
    grid: Mapping[str, Sequence[Any]] | None = None,
    metrics: Sequence[str] = ("max_path_deviation_m",),
    *,
    samples: int | None = None,
    seed: int = 0,
    workers: int | None = None,
    dask: str | None = None,
    progress: bool = True,
) -> list[Row]:
    """Run ``base`` over a grid of settings, or over random start/goal pairs (``gd.sweep``).

    Args:
        base: A preset's name or a scenario.
        grid: Flat field name to its values (every combination runs), or None with
            ``samples``.
        metrics: The metrics each row keeps.
        samples: N random start/goal pairs instead of a grid: starts as joint angles in
            the middle of the joints' ranges, goals where the end effector is at another
            such sample (:func:`gyrodemo.start_goal.sample_pairs`); the rows add the
            start angles ``q0`` and the goal ``goal_position``.
        seed: The pairs' random seed.
        workers: See :func:`run_spec`.
        dask: See :func:`run_spec`.
        progress: Show a progress bar on stderr.

    Raises:
        InvalidSpec: See :func:`make_spec`; also both or neither of grid and samples.

    """
    if (grid is None) == (samples is None):
        raise InvalidSpec("give a grid or samples (one of them)")
    if grid is not None:
        return run_spec(
            make_spec(base, grid, metrics), workers=workers, dask=dask, progress=progress
        )
    sc = scenario(base) if isinstance(base, str) else base
    available = metric_names(sc)
    for m in metrics:
        if m not in available:
            raise InvalidSpec(f"unknown metric {m!r}; valid metrics: {', '.join(available)}")
    assert samples is not None
    try:
        pairs = sample_pairs(sc, samples, seed)
    except ValueError as err:
        raise InvalidSpec(f"samples: {err}") from None
    jobs = [(sc, {"q0": p.q0, "goal_position": p.goal}, tuple(metrics)) for p in pairs]
    return run_jobs(jobs, workers=workers, dask=dask, progress=progress)


def run_spec(
    spec: SweepSpec,
    *,
    workers: int | None = None,
    dask: str | None = None,
    progress: bool = True,
) -> list[Row]:
    """Run every cell of ``spec``; the rows in grid order.

    Args:
        spec: What to run (:func:`make_spec`, :func:`load_spec`).
        workers: Local worker processes (default: one per core); 1 runs in this process.
        dask: None for the local pool; ``"local"`` for a Dask ``LocalCluster`` on this
            machine; ``"tcp://HOST:PORT"`` for a running Dask scheduler.
        progress: Show a progress bar on stderr.

    """
    jobs = [(spec.base, cell, spec.metrics) for cell in spec.cells]
    return run_jobs(jobs, workers=workers, dask=dask, progress=progress)


def run_jobs(
    jobs: Sequence[tuple[Any, ...]],
    *,
    workers: int | None = None,
    dask: str | None = None,
    progress: bool = True,
) -> list[Row]:
    """:func:`run_cell` of each (scenario, changes, metrics) job; the rows in job order.

    Args:
        jobs: The cells' arguments.
        workers: See :func:`sweep`.
        dask: See :func:`sweep`.
        progress: Show a progress bar on stderr.

    """
    rows: list[Row | None] = [None] * len(jobs)
    bar = tqdm(total=len(jobs), desc="sweep", unit="run", file=sys.stderr, disable=not progress)
    with bar:
        for i, row in _run(list(jobs), workers, dask):
            rows[i] = row
            bar.update()
    return [row for row in rows if row is not None]


def _run(
    jobs: list[tuple[Any, ...]], workers: int | None, dask: str | None
) -> Iterable[tuple[int, Row]]:
    if dask is not None:
        yield from _run_dask(jobs, dask, workers)
        return
    workers = workers or os.cpu_count() or 1
    if workers <= 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            yield i, run_cell(*job)
        return
    pool = ProcessPoolExecutor(
        max_workers=workers, initializer=_start_worker, initargs=(lifeline(), own_arm.registered())
    )
    try:
        chunks = max(1, len(jobs) // (4 * workers))
        yield from enumerate(pool.map(run_cell, *zip(*jobs), chunksize=chunks))
    except BaseException:  # Ctrl-C, a signal (see gyrodemo.lifeline): stop now, not after
        end_pool(pool)
        raise
    else:
        pool.shutdown()


def _run_dask(
    jobs: list[tuple[Any, ...]], where: str, workers: int | None
) -> Iterable[tuple[int, Row]]:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise InvalidSpec(
            "Dask is not installed: pip install 'gyrodemo[cluster]' (dask[distributed])"
        ) from None
    cluster = None
    if where == "local":
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        client = Client(cluster)
    elif where.startswith("tcp://"):
        client = Client(where)
    else:
        raise InvalidSpec(f"--dask must be 'local' or tcp://HOST:PORT, not {where!r}")
    try:
        futures = [client.submit(run_cell, *job, pure=False) for job in jobs]
        index = {f.key: i for i, f in enumerate(futures)}
        for future in as_completed(futures):
            yield index[future.key], future.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
