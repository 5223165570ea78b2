"""Where in the workspace gyroscopic steering helps: start/goal pairs with and without k^g.

``gyrodemo sweep --workspace ROBOT --pairs N`` samples N pairs: a start as joint angles
within the middle :data:`LIMIT_SHARE` of each joint's range, and a goal where the end
effector is at another such sample (so it is reachable), at least :data:`MIN_MOVE_M` away.
Each pair runs the robot's line-following preset twice, with its gyroscopic gains and with
them at zero (the same cells as any sweep, :func:`gyrodemo.studies.sweeps.run_cell`, on the same
executors), and is reported by:

- the worst-deviation ratio ``max(dev_gyro, floor) / max(dev_free, floor)`` with a floor of
  :data:`FLOOR_M` (1 mm), so a path already straight without steering does not blow it up;
  below 1 the gyroscopic forces helped;
- the difference ``dev_free - dev_gyro`` [m] and both times to the goal.

The figure colours each start (the end effector's x, y) by the ratio; the summary gives
the median ratio and the fraction of pairs improved.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gyrodemo import start_goal
from gyrodemo.scenario import scenario, scenario_names
from gyrodemo.scenario_fields import Scenario
from gyrodemo.start_goal import Pair
from gyrodemo.studies.sweeps import InvalidSpec, Row, run_jobs

FLOOR_M = 1e-3
MIN_MOVE_M = start_goal.MIN_MOVE_M
METRICS = ("max_path_deviation_m", "time_to_goal_s")


def base_for(robot: str) -> Scenario:
    """The robot's preset that follows a line with gyroscopic steering.

    Raises:
        InvalidSpec: The robot has none; the message lists the robots that do.

    """

    def steering(name: str) -> bool:
        sc = scenario(name)
        return sc.path == "line" and sc.k_pg > 0 and sc.law == "task"

    found = [n for n in scenario_names() if scenario(n).robot == robot and steering(n)]
    if not found:
        robots = sorted({scenario(n).robot for n in scenario_names() if steering(n)})
        raise InvalidSpec(f"no line-following preset for {robot!r}; robots: {', '.join(robots)}")
    return scenario(found[0])


def sample_pairs(base: Scenario, n: int, seed: int = 0) -> list[Pair]:
    """``n`` start/goal pairs (:func:`gyrodemo.start_goal.sample_pairs`).

    Raises:
        InvalidSpec: ``n`` out of range.

    """
    try:
        return start_goal.sample_pairs(base, n, seed)
    except ValueError as err:
        raise InvalidSpec(f"--{err}") from None


def workspace_map(
    robot: str,
    pairs: int,
    seed: int = 0,
    workers: int | None = None,
    dask: str | None = None,
    progress: bool = True,
    base: Scenario | None = None,
) -> tuple[Scenario, list[Row]]:
    """Run every pair with and without k^g; (the base scenario, a row per pair).

    ``base``: the line-following scenario to map (default: ``robot``'s preset,
    :func:`base_for`), e.g. the derived demo of an operator's own arm.
    """
    base = base if base is not None else base_for(robot)
    sampled = sample_pairs(base, pairs, seed)
    free = {"k_pg": 0.0, "k_og": 0.0}
    jobs: list[tuple[Any, ...]] = []
    for pair in sampled:
        where = {"q0": pair.q0, "goal_position": pair.goal}
        jobs.append((base, where, METRICS))
        jobs.append((base, {**where, **free}, METRICS))
    cells = run_jobs(jobs, workers=workers, dask=dask, progress=progress)
    rows = []
    for i, pair in enumerate(sampled):
        gyro, plain = cells[2 * i], cells[2 * i + 1]
        dev_gyro, dev_free = gyro[METRICS[0]], plain[METRICS[0]]
        rows.append(
            {
                "pair": i,
                "start_x": pair.start_x[0],
                "start_y": pair.start_x[1],
                "start_z": pair.start_x[2],
                "goal_x": pair.goal[0],
                "goal_y": pair.goal[1],
                "goal_z": pair.goal[2] if len(pair.goal) > 2 else 0.0,
                "dev_gyro_m": dev_gyro,
                "dev_free_m": dev_free,
                "ratio": max(dev_gyro, FLOOR_M) / max(dev_free, FLOOR_M),
                "difference_m": dev_free - dev_gyro,
                "time_to_goal_gyro_s": gyro[METRICS[1]],
                "time_to_goal_free_s": plain[METRICS[1]],
                "diverged": bool(gyro["diverged"] or plain["diverged"]),
            }
        )
    return base, rows


def summary_numbers(rows: Sequence[Row]) -> dict[str, float]:
    """Median ratio, fraction improved (ratio < 1) and median difference, of pairs that ran."""
    ok = [r for r in rows if not r["diverged"] and math.isfinite(r["ratio"])]
    if not ok:
        return {"pairs": 0.0, "median_ratio": math.nan, "fraction_improved": math.nan}
    ratios = np.array([r["ratio"] for r in ok])
    return {
        "pairs": float(len(ok)),
        "median_ratio": float(np.median(ratios)),
        "fraction_improved": float(np.mean(ratios < 1.0)),
        "median_difference_m": float(np.median([r["difference_m"] for r in ok])),
    }


def write(
    rows: Sequence[Row], base: Scenario, out: Path, seconds: float, command: str
) -> list[Path]:
    """results.csv, map.png (starts coloured by ratio) and summary.md in ``out``."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    out.mkdir(parents=True, exist_ok=True)
    names = list(rows[0]) if rows else ["pair"]
    with (out / "results.csv").open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        for row in rows:
            writer.writerow([_cell(row[k]) for k in names])
    ok = [r for r in rows if not r["diverged"]]
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    if ok:
        ratios = np.clip([r["ratio"] for r in ok], 0.05, 20.0)
        points = ax.scatter(
            [r["start_x"] for r in ok],
            [r["start_y"] for r in ok],
            c=ratios,
            cmap="coolwarm",
            norm=LogNorm(vmin=0.1, vmax=10.0),
            s=28,
            edgecolors="k",
            linewidths=0.3,
        )
        fig.colorbar(points, ax=ax, label="worst deviation with / without k^g (< 1: helps)")
    ax.set_xlabel("start x [m]")
    ax.set_ylabel("start y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{base.robot}: where gyroscopic steering helps ({len(ok)} pairs)")
    fig.tight_layout()
    fig.savefig(out / "map.png", dpi=110)
    plt.close(fig)
    numbers = summary_numbers(rows)
    diverged = sum(1 for r in rows if r["diverged"])
    text = "\n".join(
        [
            f"# Workspace map of {base.robot} ({base.name})",
            "",
            f"Made by `{command}` in {seconds:.1f} s.",
            "",
            f"- pairs that ran: {numbers['pairs']:.0f} of {len(rows)} ({diverged} diverged)",
            f"- median worst-deviation ratio (with / without k^g, floor {FLOOR_M * 1e3:g} mm):"
            f" {numbers['median_ratio']:.3f}",
            f"- pairs improved (ratio < 1): {100 * numbers['fraction_improved']:.0f} %",
            f"- median improvement: {1e3 * numbers.get('median_difference_m', math.nan):.1f} mm",
            "",
        ]
    )
    (out / "summary.md").write_text(text, encoding="utf-8")
    return [out / "results.csv", out / "map.png", out / "summary.md"]


def _cell(value: object) -> object:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if not math.isfinite(value) else f"{value:.6g}"
    return value
