"""Beyond the thesis (Ch. 5): a speed-normalised gyroscopic gain, against the constant one.

The circle of Fig 3.9 peaks at the start, where the arm is slow and a force quadratic in
speed is weak; the WAM lines bow most near their ends for the same reason. The rows compare
the speed-normalised schedule with the thesis's constant gain, and with a constant gain
raised until its run peaks at the same joint torque (the fair rival: a larger constant gain
also straightens, at the price of torque).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyrodemo.simulation import Result
from gyrodemo.studies import figures
from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import Extra, Row, Runs, Section, cm, m, thesis
from gyrodemo.studies.report.sweeps import (
    END_FRACTION,
    SPEEDNORM_EQUAL_TORQUE_K_PG,
    SPEEDNORM_WAM_RUNS,
)


def end_deviations(res: Result, fraction: float = END_FRACTION) -> tuple[float, float]:
    """Largest path deviation (m) over the first and the last ``fraction`` of the chord.

    Progress is the hand's projection on the chord from the anchor to the goal, so a run
    that overshoots the goal counts its overshoot as "near the end".
    """
    assert res.deviation_m is not None
    a, g = res.anchor[:3], res.goal[:3]
    n = min(len(a), 3)
    chord = g[:n] - a[:n]
    s = (res.x[:, :n] - a[:n]) @ chord / float(chord @ chord)
    d = res.deviation_m
    start, end = d[s < fraction], d[s > 1.0 - fraction]
    return (
        float(start.max()) if start.size else 0.0,
        float(end.max()) if end.size else 0.0,
    )


def peak_torque(res: Result) -> float:
    """The run's largest joint torque magnitude (N m)."""
    return float(np.abs(res.tau).max())


def section_speed_normalised(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Ch. 5's variable gyroscopic gain on the circle and the WAM lines."""
    sn, const = runs["circle-3dof-speednorm"], runs["circle-3dof"]
    rival = runs[f"circle-3dof/k_pg={SPEEDNORM_EQUAL_TORQUE_K_PG:g}"]
    figures.plot_side_by_side(
        [
            ("constant k_p^g = 100 (thesis)", const),
            (f"constant k_p^g = {SPEEDNORM_EQUAL_TORQUE_K_PG:g}", rival),
        ],
        [("speed-normalised, v_ref = 0.5 m/s", sn)],
        ("(a) constant gain", "(b) speed-normalised gain"),
        fig_dir / "circle-3dof-speednorm.png",
    )
    assert sn.deviation_m is not None and const.deviation_m is not None
    assert rival.deviation_m is not None
    figures.plot_series(
        [
            ("constant k_p^g = 100", const.t, 100 * const.deviation_m),
            (f"constant k_p^g = {SPEEDNORM_EQUAL_TORQUE_K_PG:g}", rival.t, 100 * rival.deviation_m),
            ("speed-normalised", sn.t, 100 * sn.deviation_m),
        ],
        "contour error (cm)",
        fig_dir / "circle-3dof-speednorm-error.png",
        "Circle contour error over time",
    )
    for run_id, res in (("circle-3dof-speednorm", sn), ("circle-3dof", const)):
        extra.setdefault(run_id, {})["max_abs_torque_nm"] = peak_torque(res)
    rows = [
        Row(
            scenario="circle-3dof-speednorm",
            ref="Ch. 5 / Fig 3.9",
            quantity="max contour error, speed-normalised k_p^g",
            thesis=thesis(sn, "circle-3dof-speednorm", "max_contour_error_m", 100),
            ours=m(sn, "max_contour_error_m") * 100,
            unit="cm",
            bound=True,
            note=(
                "Constant k_p^g = 100 (the thesis's law): "
                f"{cm(m(const, 'max_contour_error_m'))} cm; "
                f"constant k_p^g = {SPEEDNORM_EQUAL_TORQUE_K_PG:g}, at equal peak torque "
                f"({peak_torque(rival):.2f} vs {peak_torque(sn):.2f} N m): "
                f"{cm(m(rival, 'max_contour_error_m'))} cm. Energy rise "
                f"{m(sn, 'energy_increase_j'):.1g} J, max |gyro power| "
                f"{float(np.abs(sn.gyro_power_w).max()):.1g} W."
            ),
        )
    ]
    cells = []
    for name in SPEEDNORM_WAM_RUNS:
        base, new = runs[name], runs[f"{name}/speednorm"]
        b0, b1 = end_deviations(base)
        n0, n1 = end_deviations(new)
        extra.setdefault(f"{name}/speednorm", {}).update(start_deviation_m=n0, end_deviation_m=n1)
        extra.setdefault(name, {}).update(start_deviation_m=b0, end_deviation_m=b1)
        cells.append(f"{name}: {cm(n0)}/{cm(n1)} ({cm(b0)}/{cm(b1)})")
    rows.append(
        Row(
            scenario="wam speed-normalised",
            ref="Ch. 5 / Figs 3.11, 4.3",
            quantity=(
                f"line deviation in the first/last {END_FRACTION:.0%} of the chord, "
                "speed-normalised (constant)"
            ),
            thesis=None,
            ours=None,
            unit="cm",
            thesis_text="poorer near the start and the goal",
            ours_text="; ".join(cells),
            note="v_ref = 1 m/s, v_min = 0.02 m/s; peak torques within "
            + f"{_torque_spread(runs):.0%} of the constant gain's.",
        )
    )
    body = prose.text(
        "circle-3dof-speednorm",
        ours=100 * m(sn, "max_contour_error_m"),
        const=100 * m(const, "max_contour_error_m"),
        rival=100 * m(rival, "max_contour_error_m"),
        k_rival=SPEEDNORM_EQUAL_TORQUE_K_PG,
    )
    return Section(
        "circle-3dof-speednorm",
        "A speed-normalised gyroscopic gain",
        "Ch. 5",
        body,
        rows,
        [
            (
                "circle-3dof-speednorm.png",
                "The circle of Fig 3.9: (a) constant gains, (b) the speed-normalised gain.",
            ),
            ("circle-3dof-speednorm-error.png", "Contour error over time: the peak at the start."),
        ],
        beyond=True,
    )


def _torque_spread(runs: Runs) -> float:
    """Largest relative change of peak torque from constant to speed-normalised (WAMs)."""
    return max(
        abs(peak_torque(runs[f"{n}/speednorm"]) / peak_torque(runs[n]) - 1.0)
        for n in SPEEDNORM_WAM_RUNS
    )
