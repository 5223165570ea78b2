"""Beyond the thesis (ref. [68]): gyroscopic obstacle avoidance over random start/goal pairs.

Each of the WAM7's random pairs has a sphere centred on its straight line. Four variants
show what each part does: the thesis's law alone, the repelling potential alone, the
work-free gyroscopic steering alone, and both.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gyrodemo.simulation import Result  # noqa: E402
from gyrodemo.studies.report import prose  # noqa: E402
from gyrodemo.studies.report.rows import Extra, Row, Runs, Section, m  # noqa: E402
from gyrodemo.studies.report.sweeps import OBSTACLE_PAIRS, OBSTACLE_VARIANTS  # noqa: E402

LABELS = {
    "none": "thesis's law (no obstacle term)",
    "repel": "repelling potential only",
    "steer": "gyroscopic steering only",
    "both": "steering + repelling (obstacle-wam7)",
}


def _reached(res: Result) -> bool:
    return bool(m(res, "final_position_error_m") <= res.scenario.goal_tolerance_m)


def pair_runs(runs: Runs, variant: str) -> list[Result]:
    """The variant's run of every pair in ``runs`` (all of them, or a quick run's first)."""
    return [
        runs[f"obstacle-wam7/pair{i:02d}-{variant}"]
        for i in range(OBSTACLE_PAIRS)
        if f"obstacle-wam7/pair{i:02d}-{variant}" in runs
    ]


def variant_numbers(runs: Runs, variant: str) -> dict[str, float]:
    """reach_fraction, inside_fraction, min_clearance_m, energy_increase_j over the pairs."""
    rows = pair_runs(runs, variant)
    clearance = np.array([m(r, "min_clearance_m") for r in rows])
    return {
        "reach_fraction": float(np.mean([_reached(r) for r in rows])),
        "inside_fraction": float(np.mean(clearance < 0.0)),
        "min_clearance_m": float(np.min(clearance)),
        "median_clearance_m": float(np.median(clearance)),
        "energy_increase_j": float(np.max([m(r, "energy_increase_j") for r in rows])),
        "max_gyro_power_w": float(np.max([m(r, "max_gyro_power_w") for r in rows])),
    }


def _parts_text(numbers: dict[str, dict[str, float]]) -> str:
    """What the repelling potential and the steering do alone (a full run has both)."""
    if "repel" not in numbers or "steer" not in numbers:
        return "(a quick run leaves out the two parts alone)"
    return (
        f"with the repelling potential alone {100 * numbers['repel']['inside_fraction']:.0f} %; "
        f"with the steering alone {100 * numbers['steer']['inside_fraction']:.0f} %"
    )


def section_obstacle(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Gyroscopic obstacle avoidance: the preset's detour and the 50 pairs' clearances."""
    variants = [v for v in OBSTACLE_VARIANTS if pair_runs(runs, v)]
    numbers = {v: variant_numbers(runs, v) for v in variants}
    pairs = len(pair_runs(runs, "both"))
    extra.setdefault("obstacle-wam7", {}).update(numbers["both"])
    for variant, values in numbers.items():  # and each variant's, named by it
        extra["obstacle-wam7"].update({f"{k}_{variant}": v for k, v in values.items()})
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10.5, 4.2))
    gyro, twin = runs["obstacle-wam7"], runs["obstacle-wam7-kg0"]
    sphere = np.asarray(gyro.scenario.obstacle)
    start, goal = gyro.x[0], np.asarray(gyro.goal)
    along = (goal - start) / np.linalg.norm(goal - start)
    rel = gyro.x - start
    off = rel - np.outer(rel @ along, along)
    side = off[int(np.argmax(np.linalg.norm(off, axis=1)))]
    side /= np.linalg.norm(side)  # the plane of the line and of the detour

    def flat(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r = np.atleast_2d(points) - start
        return r @ along, r @ side

    a = np.linspace(0.0, 2.0 * np.pi, 200)
    cu, cv = flat(sphere[:3])
    ax0.fill(cu + sphere[3] * np.cos(a), cv + sphere[3] * np.sin(a), color="0.8")
    for res, label, color in (
        (gyro, "steering + repelling", "tab:red"),
        (twin, "k^g = 0: repelling shell only", "tab:blue"),
    ):
        u, v = flat(res.x)
        ax0.plot(u, v, color=color, lw=1.4, label=label)
    gu, gv = flat(goal)
    ax0.plot([0.0, gu[0]], [0.0, gv[0]], ":", color="0.4", lw=1.0, label="straight line")
    ax0.plot(0.0, 0.0, "kx", ms=8)
    ax0.plot(gu, gv, "ko", mfc="none", ms=8)
    ax0.set_aspect("equal", adjustable="datalim")
    ax0.set_xlabel("along the line (m)")
    ax0.set_ylabel("across it, toward the detour (m)")
    ax0.legend(fontsize=8)
    ax0.set_title("obstacle-wam7: the hand in the plane of the line and its detour", fontsize=9)
    for k, variant in enumerate(variants):
        clearance = [100 * m(r, "min_clearance_m") for r in pair_runs(runs, variant)]
        ax1.scatter(
            np.full(len(clearance), k) + np.linspace(-0.2, 0.2, len(clearance)), clearance, s=9
        )
    ax1.axhline(0.0, color="k", lw=0.8)
    ax1.set_xticks(
        range(len(variants)),
        [LABELS[v].split(" (")[0] for v in variants],
        fontsize=7,
        rotation=12,
    )
    ax1.set_ylabel("closest approach to the surface (cm); < 0: inside")
    ax1.set_title(f"{pairs} random WAM7 start/goal pairs, a sphere on each line", fontsize=9)
    ax1.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(fig_dir / "obstacle-wam7.png", dpi=110)
    plt.close(fig)
    rows = []
    for variant in variants:
        n = numbers[variant]
        rows.append(
            Row(
                scenario="obstacle-wam7" if variant == "both" else f"obstacle-wam7/{variant}",
                ref="Ch. 5, ref. [68]",
                quantity=f"{LABELS[variant]}: reached; inside the sphere; min clearance (cm)",
                thesis=None,
                ours=None,
                thesis_text="not built" if variant != "none" else "the thesis's method",
                ours_text=(
                    f"{100 * n['reach_fraction']:.0f} %; {100 * n['inside_fraction']:.0f} %; "
                    f"{100 * n['min_clearance_m']:.1f} (median {100 * n['median_clearance_m']:.1f})"
                ),
                note=(
                    f"Energy rise at most {n['energy_increase_j']:.1g} J, gyroscopic power at most "
                    f"{n['max_gyro_power_w']:.1g} W over the {pairs} pairs."
                ),
            )
        )
    body = prose.text(
        "obstacle-wam7",
        pairs=pairs,
        reach=100 * numbers["both"]["reach_fraction"],
        clear=100 * numbers["both"]["min_clearance_m"],
        inside_none=100 * numbers["none"]["inside_fraction"],
        parts=_parts_text(numbers),
    )
    return Section(
        "obstacle-wam7",
        "Gyroscopic obstacle avoidance",
        "Ch. 5, ref. [68]",
        body,
        rows,
        [
            (
                "obstacle-wam7.png",
                "The preset's detour, and the closest approach of each pair's hand to its sphere.",
            )
        ],
        beyond=True,
    )
