"""Report sections for the Barrett WAM: Figs 3.11/3.12 (4-DoF) and 4.3-4.6 (7-DoF)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gyrodemo.law.control import Controller
from gyrodemo.measures import orientation_ape, segment_deviation
from gyrodemo.robots import load_robot
from gyrodemo.rotations import rpy_deg
from gyrodemo.simulation import Result
from gyrodemo.studies import figures
from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import Extra, Row, Runs, Section, cm, kpg_sweep_row, m, thesis
from gyrodemo.studies.report.sweeps import (
    K_PG_SWEEP_WAM4,
)


# ------------------------------------------------------------------------- WAM 4, Figs 3.11/3.12
def section_wam4(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Figs 3.11/3.12: the 4-DoF WAM k_p^g sweeps for both goals."""
    rows, figs = [], []
    for goal, ref in (("line-wam4", "Fig 3.11"), ("line-wam4-goal2", "Fig 3.12")):
        sweep = [(f"k_p^g = {k:g}", runs[f"{goal}/k_pg={k:g}"]) for k in K_PG_SWEEP_WAM4]
        gpos = sweep[0][1].goal
        figures.plot_wam_sweep(
            sweep,
            fig_dir / f"{goal}.png",
            f"{ref}: goal ({gpos[0]:g}, {gpos[1]:g}, {gpos[2]:g}) m, ρ = 50",
        )
        figs.append((f"{goal}.png", f"{ref}: the k_p^g sweep, 4-DoF WAM."))
        d = [m(r, "max_path_deviation_m") for _, r in sweep]
        rows.append(
            kpg_sweep_row(
                goal, ref, K_PG_SWEEP_WAM4, d, "straighter with larger k; 50 works for both goals"
            )
        )
    body = prose.text("line-wam4")
    return Section(
        "line-wam4", "4-DoF WAM, k_p^g sweeps for two goals", "Figs 3.11, 3.12", body, rows, figs
    )


# ------------------------------------------------------------------------- WAM 7, Figs 4.3-4.6
def _rpy_at_max_ape(res: Result) -> tuple[float, float, float, float]:
    ctrl = Controller(load_robot(res.scenario.robot), res.scenario)
    i = int(np.argmax(orientation_ape(res.R, ctrl.R_goal)))
    rpy = rpy_deg(ctrl.R_goal.T @ res.R[i])
    return float(rpy[0]), float(rpy[1]), float(rpy[2]), float(res.t[i])


def section_wam7_full(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Figs 4.3/4.5: the 7-DoF WAM with full orientation, k^g = 0 vs gyroscopic."""
    tj, gy = runs["wam7-tj-full"], runs["wam7-gyro-full"]
    rho = gy.scenario.value("rho")
    figures.plot_wam(
        gy,
        tj,
        "ape",
        fig_dir / "wam7-full.png",
        "Figs 4.3 / 4.5: 7-DoF WAM, full orientation (k^g = 0 vs k_p^g = 30, k_o^g = 10)",
    )
    rows = []
    for run_id, res, ref, rpy_th in (
        ("wam7-tj-full", tj, "Fig 4.3", (15.8, 15.0, 1.7)),
        ("wam7-gyro-full", gy, "Fig 4.5", (3.34, -0.80, 5.96)),
    ):
        r, p, y, t = _rpy_at_max_ape(res)
        extra.setdefault(run_id, {}).update(
            {
                "roll_at_max_ape_deg": r,
                "pitch_at_max_ape_deg": p,
                "yaw_at_max_ape_deg": y,
                "time_of_max_ape_s": t,
            }
        )
        ape_th = res.scenario.thesis.get("max_orientation_ape", math.nan)
        rows.append(
            Row(
                scenario=run_id,
                ref=ref,
                quantity="max orientation APE ½tr(I − R̄ᵀR)",
                thesis=ape_th,
                ours=m(res, "max_orientation_ape"),
                unit="",
                note=f"At t = {t:.2f} s.",
            )
        )
        rows.append(
            Row(
                scenario=run_id,
                ref=ref,
                quantity="roll, pitch, yaw at the max APE",
                thesis=None,
                ours=None,
                unit="deg",
                note="The split over the axes depends on the path the arm takes; compare the total "
                "angle (APE row).",
                thesis_text=", ".join(f"{v:g}" for v in rpy_th),
                ours_text=f"{r:.1f}, {p:.1f}, {y:.1f}",
            )
        )
    rows.append(
        Row(
            scenario="wam7-gyro-full",
            ref="Fig 4.5",
            quantity="max line deviation",
            thesis=thesis(gy, "wam7-gyro-full", "max_path_deviation_m", 100),
            ours=m(gy, "max_path_deviation_m") * 100,
            unit="cm",
            note=_wam7_dev_note(gy, tj),
        )
    )
    rows.append(
        Row(
            scenario="wam7-gyro-full",
            ref="Fig 4.5",
            quantity="length of the desired path",
            thesis=thesis(gy, "wam7-gyro-full", "path_length_desired_m", 100),
            ours=m(gy, "path_length_desired_m") * 100,
            unit="cm",
            note="From the printed start and goal.",
        )
    )
    body = prose.text("wam7-full", rho=rho)
    return Section(
        "wam7-full",
        "7-DoF WAM, full pose",
        "Figs 4.3, 4.5",
        body,
        rows,
        [
            (
                "wam7-full.png",
                "Figs 4.3/4.5: path and orientation APE, k^g = 0 (red) vs gyroscopic (blue).",
            )
        ],
    )


def _wam7_dev_note(gy: Result, tj: Result) -> str:
    dev = segment_deviation(gy.x, gy.anchor, gy.goal)
    i = int(np.argmax(dev))
    rho = gy.scenario.value("rho")
    return (
        f"Peak at t = {gy.t[i]:.2f} s (k^g = 0: {cm(m(tj, 'max_path_deviation_m'))} cm). ρ "
        "is not printed "
        f"for Figs 4.5/4.6 (ours {rho:g}); full pose: ρ = 50 gives 4.7 cm, 100 "
        "4.0 cm, 200 3.8 cm, "
        "so ρ alone does not close the gap; the rest we attribute to the WAM model (link "
        "inertias from libbarrett, no rotor inertia; "
        "assets/README.md) which sets how the gyroscopic force of a given gain bends the "
        "path, and to "
        "the thesis's unstated integration and duration."
    )


def section_wam7_axis(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Figs 4.4/4.6: the 7-DoF WAM with one-axis orientation."""
    tj, gy = runs["wam7-tj-axis"], runs["wam7-gyro-axis"]
    figures.plot_wam(
        gy,
        tj,
        "tilt",
        fig_dir / "wam7-axis.png",
        "Figs 4.4 / 4.6: 7-DoF WAM, one axis (k^g = 0 vs k_p^g = 30, k_o^g = 10)",
    )
    note = (
        "Same model cause as the line deviation of Fig 4.5: the thesis's 1.9° is 12× below "
        "its k^g = 0 "
        f"value, ours is {m(tj, 'max_tilt_deg') / max(m(gy, 'max_tilt_deg'), 1e-9):.0f}×; ρ "
        "= 50 gives 3.1°, "
        "100 3.0°, 200 3.0°."
    )
    rows = [
        Row(
            scenario="wam7-tj-axis",
            ref="Fig 4.4",
            quantity="max tilt of the EEF z axis",
            thesis=thesis(tj, "wam7-tj-axis", "max_tilt_deg"),
            ours=m(tj, "max_tilt_deg"),
            unit="deg",
            note="",
        ),
        Row(
            scenario="wam7-gyro-axis",
            ref="Fig 4.6",
            quantity="max tilt of the EEF z axis",
            thesis=thesis(gy, "wam7-gyro-axis", "max_tilt_deg"),
            ours=m(gy, "max_tilt_deg"),
            unit="deg",
            note=note,
        ),
        Row(
            scenario="wam7-gyro-axis",
            ref="Fig 4.6",
            quantity="max line deviation",
            thesis=thesis(gy, "wam7-gyro-axis", "max_path_deviation_m", 100),
            ours=m(gy, "max_path_deviation_m") * 100,
            unit="cm",
            note=_wam7_dev_note(gy, tj),
        ),
    ]
    body = prose.text("wam7-axis")
    return Section(
        "wam7-axis",
        "7-DoF WAM, one axis (keep a cup upright)",
        "Figs 4.4, 4.6",
        body,
        rows,
        [("wam7-axis.png", "Figs 4.4/4.6: path and tilt, k^g = 0 (red) vs gyroscopic (blue).")],
    )
