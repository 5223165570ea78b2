"""``gyrodemo bench``'s whole runs: ``simulate`` runs per second, and the 20 × 20 gain map.

- ``simulate_runs_per_s``: 100 five-second runs of ``wam7-gyro-axis`` (a new simulator and
  the metrics each, as a sweep's cell does), one after another in this process and on a
  pool of two worker processes; medians of ``rounds``, each pool's start-up excluded (its
  workers have run one cell before the clock starts).
- ``gain_map_20x20_s``: the 400 runs (8 s each, the preset's length) of the k_p^g × ρ map
  of ``wam7-gyro-axis`` (the app's *Explore gains* default; ``gyrodemo sweep
  docs/sweeps/wam7-gain-map.toml``) as ``gyrodemo sweep`` runs it on two workers, start-up
  included: what a user waits.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from gyrodemo.scenario import scenario
from gyrodemo.simulation import simulate

RUNS = 100
"""Runs per timed round of ``simulate_runs_per_s``."""

RUN_SCENARIO = "wam7-gyro-axis"
RUN_SECONDS = 5.0

GAIN_MAP = {
    "k_pg": [float(10 * i) for i in range(20)],
    "rho": [
        5.0,
        10,
        15,
        20,
        25,
        30,
        40,
        50,
        60,
        70,
        80,
        90,
        100,
        120,
        140,
        160,
        180,
        200,
        250,
        300,
    ],
}
"""The 20 × 20 map's grid (as docs/sweeps/wam7-gain-map.toml)."""

GAIN_MAP_METRICS = ("max_path_deviation_m", "max_tilt_deg", "time_to_goal_s")


def _runs(count: int) -> float:
    """Run ``count`` five-second runs in this process; the wall time (s)."""
    sc = dataclasses.replace(scenario(RUN_SCENARIO), duration_s=RUN_SECONDS)
    t0 = time.perf_counter()
    for _ in range(count):
        simulate(sc)
    return time.perf_counter() - t0


def runs_per_s(rounds: int = 3, runs: int = RUNS) -> dict[str, float]:
    """Five-second wam7 runs per second, sequential and on a pool of 2; medians of rounds."""
    _runs(1)  # compile or load the kernels first
    sequential = [runs / _runs(runs) for _ in range(rounds)]
    pooled = []
    with ProcessPoolExecutor(max_workers=2) as pool:
        list(pool.map(_runs, [1, 1]))
        for _ in range(rounds):
            t0 = time.perf_counter()
            list(pool.map(_runs, [runs // 2, runs - runs // 2]))
            pooled.append(runs / (time.perf_counter() - t0))
    return {
        "sequential": round(statistics.median(sequential), 1),
        "pool_2": round(statistics.median(pooled), 1),
    }


def gain_map_s() -> float:
    """Seconds for the 20 × 20 gain map on two workers, as ``gyrodemo sweep`` runs it."""
    from gyrodemo.studies.sweeps import make_spec, run_spec

    spec = make_spec(RUN_SCENARIO, GAIN_MAP, GAIN_MAP_METRICS)
    t0 = time.perf_counter()
    rows = run_spec(spec, workers=2, progress=False)
    elapsed = time.perf_counter() - t0
    if len(rows) != 400:
        raise RuntimeError(f"the gain map returned {len(rows)} rows, not 400")
    return round(elapsed, 2)


def bench_runs(rounds: int = 3) -> dict[str, Any]:
    """Both measures, as ``gyrodemo bench`` prints them."""
    return {"simulate_runs_per_s": runs_per_s(rounds), "gain_map_20x20_s": gain_map_s()}
