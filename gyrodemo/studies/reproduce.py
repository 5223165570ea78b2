"""``gyrodemo reproduce``: rerun every result of the thesis and report ours beside it.

The run has three stages: :func:`plan` lists every simulation (presets, their k^g = 0 twins,
the sweeps, extra starts and plant variants) as ``{run id: Scenario}``; :func:`run_all`
simulates them (in parallel worker processes when there are several cores) with a progress
bar on stderr; the section builders in :mod:`gyrodemo.studies.report` turn the results
into table rows and figures, and :func:`run_reproduce` writes ``REPORT.md``, the PNGs and
the JSON.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import time
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from gyrodemo.lifeline import end_pool, hold_on, lifeline
from gyrodemo.scenario import scenario, with_changes
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_tables import FIELD_NAMES
from gyrodemo.simulation import Result, SimulationDiverged, simulate
from gyrodemo.studies.report import build_sections, write_report
from gyrodemo.studies.report.sweeps import (
    EXTRA_STARTS_3DOF,
    K_JG_SWEEP,
    K_PG_SWEEP_2DOF,
    K_PG_SWEEP_WAM4,
    OBSTACLE_PAIRS,
    OBSTACLE_QUICK_PAIRS,
    OBSTACLE_VARIANTS,
    RHO_SWEEP_2DOF,
    SPEEDNORM_EQUAL_TORQUE_K_PG,
    SPEEDNORM_WAM_RUNS,
    SPEEDNORM_WAM_V_REF,
    WRITE_C_D_SWEEP,
    obstacle_pairs,
    planar3_links_m,
)


def planar3_ik(x: tuple[float, float], theta: float, elbow_up: bool) -> tuple[float, float, float]:
    """Closed-form inverse kinematics of the 3-DoF planar arm (link lengths from its URDF).

    Args:
        x: EEF position (m).
        theta: EEF orientation q₁ + q₂ + q₃ (rad).
        elbow_up: Sign of q₂ (True: q₂ > 0).

    Returns:
        (q₁, q₂, q₃) in rad.

    Raises:
        ValueError: The wrist point is out of reach.

    """
    l1, l2, l3 = planar3_links_m()
    wx, wy = x[0] - l3 * math.cos(theta), x[1] - l3 * math.sin(theta)
    c2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    if abs(c2) > 1.0:
        raise ValueError(f"pose {x}, θ = {theta} is out of reach of the 3-DoF arm")
    q2 = math.acos(c2) * (1.0 if elbow_up else -1.0)
    q1 = math.atan2(wy, wx) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return (q1, q2, theta - q1 - q2)


def _shorten(sc: Scenario, quick: bool) -> Scenario:
    """Quick mode: 40 % of the duration; the joint law runs 3× faster instead.

    The joint-space gyroscopic law (A.1) has no length or time scale of its own: scaling
    q̇(t₀) by s scales time by 1/s and leaves θ(t) unchanged, so 3× the start speed for a
    third of the time gives the same band as the full run.
    """
    if not quick or sc.path == "strokes" or sc.obstacle is not None:
        return sc  # a word is written whole; a hand goes round the sphere all the way
    if sc.law == "joint":
        return dataclasses.replace(
            sc, v0=tuple(3.0 * v for v in sc.v0), duration_s=sc.duration_s / 3.0
        )
    return dataclasses.replace(sc, duration_s=round(0.4 * sc.duration_s, 3))


def plan(quick: bool = False) -> dict[str, Scenario]:
    """Every run of the report: ``{run id: scenario}``.

    Run ids are preset names, or ``preset/change`` for a sweep point or a variant.
    """
    jobs: dict[str, Scenario] = {}

    def add(run_id: str, base: str, **changes: Any) -> None:
        sc = with_changes(scenario(base), **changes) if changes else scenario(base)
        jobs[run_id] = _shorten(sc, quick)

    add("tj-starts", "tj-starts")
    add("line-3dof", "line-3dof")
    add("line-3dof-kg0", "line-3dof-kg0")
    for i, (x, theta, up) in enumerate(EXTRA_STARTS_3DOF, start=1):
        q0 = planar3_ik(x, theta, up)
        add(f"tj-starts/start{i}", "tj-starts", q0=q0)
        add(f"line-3dof/start{i}", "line-3dof", q0=q0)
    add("line-2dof", "line-2dof")
    add("line-2dof-kg0", "line-2dof-kg0")
    for k in K_PG_SWEEP_2DOF:
        add(f"line-2dof/k_pg={k:g}", "line-2dof", k_pg=k)
    for rho in RHO_SWEEP_2DOF:
        add(f"line-2dof/rho={rho:g}", "line-2dof", rho=rho)
    # friction runs last long enough to settle (the quadratic APE with K_p = 3 is slow)
    add("line-2dof/quadratic", "line-2dof-kg0", ape="quadratic", duration_s=20.0)
    add("line-2dof/logcosh", "line-2dof-kg0", duration_s=20.0)
    add(
        "line-2dof/quadratic-nofriction",
        "line-2dof-kg0",
        ape="quadratic",
        coulomb=0.0,
        duration_s=20.0,
    )
    add("line-2dof-chatter", "line-2dof-chatter")
    add("line-2dof-filtered", "line-2dof-filtered")
    add(
        "line-2dof-chatter/exact-velocity",
        "line-2dof-chatter",
        encoder_bits=0,
        control_delay_s=0.0,
        digital_damping=False,
    )
    add("circle-3dof", "circle-3dof")
    add("circle-3dof-kg0", "circle-3dof-kg0")
    for goal in ("line-wam4", "line-wam4-goal2"):
        add(goal, goal)
        add(f"{goal}-kg0", f"{goal}-kg0")
        for k in K_PG_SWEEP_WAM4:
            add(f"{goal}/k_pg={k:g}", goal, k_pg=k)
    add("line-wam4/quadratic", "line-wam4-kg0", ape="quadratic", duration_s=15.0)
    add("line-wam4/logcosh", "line-wam4-kg0", duration_s=15.0)
    add(
        "line-wam4/quadratic-nofriction",
        "line-wam4-kg0",
        ape="quadratic",
        coulomb=0.0,
        duration_s=15.0,
    )
    add("se2-3dof", "se2-3dof")
    add("se2-3dof-kg0", "se2-3dof-kg0")
    for name in (
        "wam7-tj-full",
        "wam7-tj-axis",
        "wam7-gyro-full",
        "wam7-gyro-axis",
        "wam7-gyro-full-kg0",
        "wam7-gyro-axis-kg0",
    ):
        add(name, name)
    add("joint-gyro", "joint-gyro")
    add("joint-gyro-kg0", "joint-gyro-kg0")
    for k in K_JG_SWEEP:
        add(f"joint-gyro/k_jg={k:g}", "joint-gyro", k_jg=k)
    base = scenario("joint-gyro")
    add(
        "joint-gyro/k_jg=2,|q_bar|=0.3",
        "joint-gyro",
        k_jg=2.0,
        q_bar=tuple(0.3 * c for c in base.q_bar),
    )
    _plan_beyond(add, quick)
    return jobs


def _plan_beyond(add: Any, quick: bool) -> None:
    """The runs of "Beyond the thesis": its Ch. 5 future work, beside the thesis's method.

    Quick mode runs :data:`OBSTACLE_QUICK_PAIRS` obstacle pairs, without and with the
    obstacle term only.
    """
    add("circle-3dof-speednorm", "circle-3dof-speednorm")
    add(
        f"circle-3dof/k_pg={SPEEDNORM_EQUAL_TORQUE_K_PG:g}",
        "circle-3dof",
        k_pg=SPEEDNORM_EQUAL_TORQUE_K_PG,
    )
    add("write-hello", "write", text="hello")
    add("write-hello-kg0", "write-kg0", text="hello")
    add("write-planar-hello", "write-planar", text="hello")
    add("write-planar-hello-kg0", "write-planar-kg0", text="hello")
    for c_d in WRITE_C_D_SWEEP:
        add(f"write-hello/C_d={c_d:g}", "write", text="hello", C_d=c_d)
    add("obstacle-wam7", "obstacle-wam7")
    add("obstacle-wam7-kg0", "obstacle-wam7-kg0")
    pairs = obstacle_pairs(OBSTACLE_QUICK_PAIRS if quick else OBSTACLE_PAIRS)
    for i, (q0, goal, sphere) in enumerate(pairs):
        for variant, changes in OBSTACLE_VARIANTS.items():
            if quick and variant not in ("none", "both"):
                continue
            add(
                f"obstacle-wam7/pair{i:02d}-{variant}",
                "obstacle-wam7",
                q0=q0,
                goal_position=goal,
                obstacle=sphere,
                **changes,
            )
    add("wam7-friction-orientation-quadratic", "wam7-friction-orientation-quadratic")
    add("wam7-friction-orientation-logcosh", "wam7-friction-orientation-logcosh")
    for name in SPEEDNORM_WAM_RUNS:
        add(
            f"{name}/speednorm",
            name,
            k_pg_mode="speed-normalised",
            k_pg_v_ref=SPEEDNORM_WAM_V_REF,
        )


THINNED = ("obstacle-wam7/pair",)
"""Run ids (prefixes) whose sections read only metrics and a coarse trajectory: their
samples are thinned to :data:`THIN_EVERY` in the worker (200 full WAM logs are ~0.8 GB)."""
THIN_EVERY = 50


def _thin(res: Result) -> Result:
    """The run with every :data:`THIN_EVERY`-th sample (and the last); metrics unchanged."""
    keep = np.unique(np.r_[np.arange(0, len(res.t), THIN_EVERY), len(res.t) - 1])
    arrays = {
        f.name: getattr(res, f.name)[keep]
        for f in dataclasses.fields(res)
        if isinstance(getattr(res, f.name), np.ndarray) and len(getattr(res, f.name)) == len(res.t)
    }
    return dataclasses.replace(res, **arrays)


def _run_one(item: tuple[str, Scenario]) -> tuple[str, Result, float]:
    run_id, sc = item
    start = time.perf_counter()
    try:
        res = simulate(sc)
    except SimulationDiverged as err:  # keep what ran; the report flags it
        if err.result is None:
            raise
        res = err.result
    if run_id.startswith(THINNED):
        res = _thin(res)
    return run_id, res, time.perf_counter() - start


def run_all(jobs: Mapping[str, Scenario], workers: int | None = None) -> dict[str, Result]:
    """Simulate every job, printing a progress bar on stderr.

    Args:
        jobs: ``{run id: scenario}`` from :func:`plan`.
        workers: Worker processes (default: one per core, at most 4; 1 runs in-process).

    Returns:
        ``{run id: Result}`` in the order of ``jobs``.

    """
    workers = workers or min(4, os.cpu_count() or 1)
    items = sorted(jobs.items(), key=lambda kv: -kv[1].duration_s / kv[1].dt_s)  # long first
    results: dict[str, Result] = {}
    with tqdm(total=len(items), desc="runs", unit="run", file=sys.stderr) as bar:
        if workers <= 1:
            for run_id, res, _ in map(_run_one, items):
                results[run_id] = res
                bar.set_postfix_str(run_id[:40], refresh=False)
                bar.update()
        else:
            pool = ProcessPoolExecutor(
                max_workers=workers, initializer=hold_on, initargs=(lifeline(),)
            )
            try:
                for run_id, res, _ in pool.map(_run_one, items):
                    results[run_id] = res
                    bar.set_postfix_str(run_id[:40], refresh=False)
                    bar.update()
            except BaseException:  # Ctrl-C, a signal: stop the workers now, not after
                end_pool(pool)
                raise
            pool.shutdown()
    return {run_id: results[run_id] for run_id in jobs}


def _clean(value: Any) -> Any:
    """JSON-safe copy: tuples to lists, NaN/inf to None, numpy scalars to floats."""
    if isinstance(value, Mapping):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(float(value)) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def to_json(
    results: Mapping[str, Result], extra: Mapping[str, Mapping[str, float]]
) -> dict[str, Any]:
    """``{"scenarios": {id: {"metrics", "thesis", "params"}}}`` for every run.

    Args:
        results: The runs.
        extra: Derived metrics per run id (chattering measures, RPY angles, ...), merged
            into that run's metrics.

    """
    out: dict[str, Any] = {}
    for run_id, res in results.items():
        params = {
            name: res.scenario.value(name)
            for name in FIELD_NAMES
            if name not in ("thesis", "thesis_runs", "notes", "description")
        }
        metrics = dict(res.metrics)
        metrics.update(extra.get(run_id, {}))
        variant = run_id.split("/", 1)[1] if "/" in run_id else ""
        thesis = dict(res.scenario.thesis_runs.get(variant, {}) if variant else res.scenario.thesis)
        out[run_id] = {
            "metrics": metrics,
            "thesis": thesis,
            "params": params,
            "diverged": res.diverged,
        }
    return _clean({"scenarios": out})


def run_reproduce(
    out_dir: Path,
    json_path: Path | None = None,
    quick: bool = False,
    workers: int | None = None,
    report_name: str = "REPORT.md",
    fig_subdir: str = "figures",
) -> dict[str, Any]:
    """Run every thesis scenario and write ``out_dir/REPORT.md``, its figures and the JSON.

    Args:
        out_dir: Output directory (created).
        json_path: Also write ``{"scenarios": {id: {metrics, thesis, params}}}`` here.
        quick: Shorter runs (40 % of each duration) for tests.
        workers: Worker processes for the simulations (default: one per core, at most 4).
        report_name: File name of the report in ``out_dir``.
        fig_subdir: Folder of the PNGs, relative to ``out_dir``. The committed copy is
            ``run_reproduce(Path("docs"), report_name="reproduction.md",
            fig_subdir="reproduction")``.

    Returns:
        The JSON document, plus ``"sections"`` (the report's rows) and ``"wall_time_s"``.

    """
    start = time.perf_counter()
    results = run_all(plan(quick), workers)
    sim_time = time.perf_counter() - start
    out_dir = Path(out_dir)
    fig_dir = out_dir / fig_subdir
    sections, extra = build_sections(results, fig_dir)
    wall = time.perf_counter() - start
    doc = to_json(results, extra)
    doc["wall_time_s"] = wall
    doc["simulation_time_s"] = sim_time
    doc["quick"] = quick
    doc["runs"] = len(results)
    write_report(out_dir / report_name, sections, doc, fig_dir)
    if json_path is not None:
        Path(json_path).parent.mkdir(parents=True, exist_ok=True)
        Path(json_path).write_text(json.dumps(doc, indent=1) + "\n")
    doc["sections"] = sections
    sys.stderr.write(f"reproduce: {len(results)} runs in {wall:.1f} s -> {out_dir / report_name}\n")
    return doc
