"""Report sections for the planar arms' line tasks: Figs 3.2, 3.7 and 3.8, and friction.

The circle (Fig 3.9) and the planar pose task (Fig 4.2) are in
:mod:`gyrodemo.studies.report.planar_circle_se2`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyrodemo.simulation import Result
from gyrodemo.studies import figures
from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import (
    Extra,
    Row,
    Runs,
    Section,
    cm,
    kpg_sweep_row,
    m,
    start_label,
    thesis,
)
from gyrodemo.studies.report.sweeps import (
    EXTRA_STARTS_3DOF,
    K_PG_SWEEP_2DOF,
    RHO_SWEEP_2DOF,
)


def section_tj_starts(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Fig 3.2: transpose-Jacobian paths from several starts to one goal."""
    tj = [runs["tj-starts"]] + [
        runs[f"tj-starts/start{i}"] for i in range(1, len(EXTRA_STARTS_3DOF) + 1)
    ]
    devs = [m(r, "max_path_deviation_m") for r in tj]
    figures.plot_planar(
        [(start_label(r), r) for r in tj],
        fig_dir / "tj-starts.png",
        "Transpose-Jacobian control, four starts, one goal (k^g = 0)",
    )
    thesis_start = tj[1]
    rows = [
        Row(
            scenario="tj-starts",
            ref="Fig 3.2",
            quantity="max deviation from the straight line, 4 starts",
            thesis=None,
            ours=None,
            unit="cm",
            note=(
                f"Same gains, very different paths: a spread of {cm(min(devs))}–{cm(max(devs))} cm."
            ),
            thesis_text="paths differ wildly",
            ours_text=", ".join(cm(d) for d in devs),
        ),
        Row(
            scenario="tj-starts",
            ref="Fig 3.2",
            quantity="deviation of the start x = (−0.52, 0.35) m",
            thesis=None,
            ours=m(thesis_start, "max_path_deviation_m") * 100,
            unit="cm",
            note="The thesis calls this start's path the one closest to a straight line; ours is "
            "the "
            f"{'straightest' if devs[1] == min(devs) else 'not the straightest'} of the four "
            "(the goal, which the thesis does not print, is ours: (0.15, 0.35) m).",
            thesis_text="closest to a straight line",
        ),
    ]
    body = prose.text("tj-starts")
    return Section(
        "tj-starts",
        "3-DoF arm, transpose-Jacobian control from several starts",
        "Fig 3.2",
        body,
        rows,
        [("tj-starts.png", "Fig 3.2: four starts, one goal, k^g = 0.")],
    )


def section_line_3dof(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Fig 3.8: the same starts with gyroscopic steering, beside Fig 3.2."""
    n = len(EXTRA_STARTS_3DOF) + 1
    tj = [runs["tj-starts"]] + [runs[f"tj-starts/start{i}"] for i in range(1, n)]
    gy = [runs["line-3dof"]] + [runs[f"line-3dof/start{i}"] for i in range(1, n)]
    figures.plot_side_by_side(
        [(start_label(r), r) for r in tj],
        [(start_label(r), r) for r in gy],
        ("(a) k^g = 0 (Fig 3.2)", "(b) k^g = 100, ρ = 100 (Fig 3.8)"),
        fig_dir / "line-3dof.png",
    )
    d0 = [m(r, "max_path_deviation_m") for r in tj]
    d1 = [m(r, "max_path_deviation_m") for r in gy]
    t0 = [m(r, "time_to_goal_s") for r in tj]
    t1 = [m(r, "time_to_goal_s") for r in gy]
    over = [_overshoot(r) for r in gy]
    rows = [
        Row(
            scenario="line-3dof",
            ref="Fig 3.8",
            quantity="max line deviation per start, k^g = 100 (vs k^g = 0)",
            thesis=None,
            ours=None,
            unit="cm",
            note=f"Straighter for {sum(a < b for a, b in zip(d1, d0))} of {n} starts.",
            thesis_text="much straighter",
            ours_text=", ".join(f"{cm(a)} ({cm(b)})" for a, b in zip(d1, d0)),
        ),
        Row(
            scenario="line-3dof",
            ref="Fig 3.8",
            quantity="overshoot past the goal along the line, per start",
            thesis=None,
            ours=None,
            unit="cm",
            note="Overshoot = how far the EEF passes the goal along the line direction.",
            thesis_text="some overshoot",
            ours_text=", ".join(cm(o) for o in over),
        ),
        Row(
            scenario="line-3dof",
            ref="Sec 3.4",
            quantity="time to reach the goal (1 cm), k^g = 100 (vs 0)",
            thesis=None,
            ours=None,
            unit="s",
            note="The thesis notes the gyroscopic runs reach the target sooner (shorter path).",
            thesis_text="shorter",
            ours_text=", ".join(f"{a:.1f} ({b:.1f})" for a, b in zip(t1, t0)),
        ),
    ]
    body = prose.text("line-3dof")
    return Section(
        "line-3dof",
        "3-DoF arm, gyroscopic steering onto straight lines",
        "Fig 3.8",
        body,
        rows,
        [
            (
                "line-3dof.png",
                "Figs 3.2 vs 3.8: the same starts without (a) and with (b) gyroscopic steering.",
            )
        ],
    )


def _overshoot(res: Result) -> float:
    start, goal = res.anchor[:2], res.goal[:2]
    u = (goal - start) / np.linalg.norm(goal - start)
    return float(max(0.0, np.max((res.x[:, :2] - goal) @ u)))


# ------------------------------------------------------------------------- 2-DoF, Fig 3.7
def section_line_2dof(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Fig 3.7: the 2-DoF k_p^g and ρ sweeps."""
    ks = [(f"k_p^g = {k:g}", runs[f"line-2dof/k_pg={k:g}"]) for k in K_PG_SWEEP_2DOF]
    rhos = [(f"ρ = {r:g}", runs[f"line-2dof/rho={r:g}"]) for r in RHO_SWEEP_2DOF]
    figures.plot_side_by_side(
        ks,
        rhos,
        ("(a) ρ = 100, k_p^g swept", "(b) k_p^g = 100, ρ swept"),
        fig_dir / "line-2dof.png",
    )
    dk = [m(r, "max_path_deviation_m") for _, r in ks]
    dr = [m(r, "max_path_deviation_m") for _, r in rhos]
    res = runs["line-2dof"]
    fin = m(res, "final_position_error_m")
    rows = [
        kpg_sweep_row(
            "line-2dof",
            "Fig 3.7(a)",
            K_PG_SWEEP_2DOF,
            dk,
            "shrinks with k; on the line for k > 60 except near x̄",
        ),
        Row(
            scenario="line-2dof",
            ref="Fig 3.7(b)",
            quantity="max line deviation for ρ = " + ", ".join(f"{r:g}" for r in RHO_SWEEP_2DOF),
            thesis=None,
            ours=None,
            unit="cm",
            note=f"Range {cm(max(dr) - min(dr))} cm over ρ against {cm(dk[0] - dk[-1])} cm over "
            "k_p^g; "
            f"ρ = 60 vs 100 differ by {cm(abs(dr[-2] - dr[-1]))} cm.",
            thesis_text="small effect next to k; 60 ≈ 100",
            ours_text=", ".join(cm(d) for d in dr),
        ),
        Row(
            scenario="line-2dof",
            ref="Sec 3.3",
            quantity="final distance to the goal (log-cosh APE, k^g = 100)",
            thesis=thesis(res, "line-2dof", "final_position_error_m", 100),
            ours=fin * 100,
            unit="cm",
            note="With our Coulomb friction (0.05, 0.02) N m, 400 Hz control.",
            thesis_text="≤ 1.5",
            bound=True,
        ),
    ]
    body = prose.text("line-2dof")
    return Section(
        "line-2dof",
        "2-DoF arm, k_p^g and ρ sweeps",
        "Fig 3.7",
        body,
        rows,
        [
            (
                "line-2dof.png",
                "Fig 3.7: (a) the k_p^g sweep at ρ = 100, (b) the ρ sweep at k_p^g = 100.",
            )
        ],
    )


def section_friction(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Sec. 3.3/3.5: steady-state error under Coulomb friction, quadratic vs log-cosh."""
    series2, seriesw = [], []
    for run_id, label in (
        ("line-2dof/quadratic", "quadratic APE, friction"),
        ("line-2dof/logcosh", "log-cosh APE, friction"),
        ("line-2dof/quadratic-nofriction", "quadratic APE, no friction"),
    ):
        r = runs[run_id]
        series2.append((label, r.t, np.linalg.norm(r.x[:, :2] - r.goal[:2], axis=1) * 100))
    for run_id, label in (
        ("line-wam4/quadratic", "quadratic APE, friction"),
        ("line-wam4/logcosh", "log-cosh APE, friction"),
        ("line-wam4/quadratic-nofriction", "quadratic APE, no friction"),
    ):
        r = runs[run_id]
        seriesw.append((label, r.t, np.linalg.norm(r.x - r.goal[:3], axis=1) * 100))
    figures.plot_series(
        series2,
        "distance to goal (cm)",
        fig_dir / "friction-2dof.png",
        "2-DoF arm, k^g = 0: steady-state error from Coulomb friction",
    )
    figures.plot_series(
        seriesw,
        "distance to goal (cm)",
        fig_dir / "friction-wam4.png",
        "4-DoF WAM, k^g = 0: steady-state error from Coulomb friction",
    )
    q2_run, l2_run, qw_run, lw_run = (
        "line-2dof/quadratic",
        "line-2dof/logcosh",
        "line-wam4/quadratic",
        "line-wam4/logcosh",
    )
    q2, l2, n2 = (
        m(runs[i], "final_position_error_m")
        for i in ("line-2dof/quadratic", "line-2dof/logcosh", "line-2dof/quadratic-nofriction")
    )
    qw, lw, nw = (
        m(runs[i], "final_position_error_m")
        for i in ("line-wam4/quadratic", "line-wam4/logcosh", "line-wam4/quadratic-nofriction")
    )
    ours = "Friction level is ours (the thesis gives none)"
    rows = [
        Row(
            scenario="line-2dof",
            ref="Sec 3.3",
            quantity="steady-state error, quadratic APE, Coulomb friction",
            thesis=thesis(runs[q2_run], q2_run, "final_position_error_m", 100),
            ours=q2 * 100,
            unit="cm",
            note=f"{ours}: (0.05, 0.02) N m; {cm(n2)} cm without friction.",
        ),
        Row(
            scenario="line-2dof",
            ref="Sec 3.3",
            quantity="steady-state error, log-cosh APE, Coulomb friction",
            thesis=thesis(runs[l2_run], l2_run, "final_position_error_m", 100),
            ours=l2 * 100,
            unit="cm",
            note="Same friction; log-cosh keeps the APE force near K_p when close to the goal.",
            thesis_text="≤ 1.5",
            bound=True,
        ),
        Row(
            scenario="line-wam4",
            ref="Sec 3.5",
            quantity="steady-state error, quadratic APE, Coulomb friction",
            thesis=thesis(runs[qw_run], qw_run, "final_position_error_m", 100),
            ours=qw * 100,
            unit="cm",
            note=f"{ours}: 0.3 N m per joint; {cm(nw)} cm without friction.",
            thesis_text="up to 10",
            bound=True,
        ),
        Row(
            scenario="line-wam4",
            ref="Sec 3.5",
            quantity="steady-state error, log-cosh APE, Coulomb friction",
            thesis=thesis(runs[lw_run], lw_run, "final_position_error_m", 100),
            ours=lw * 100,
            unit="cm",
            note="Same friction, λ = 40.",
            thesis_text="≤ 3",
            bound=True,
        ),
    ]
    body = prose.text("friction")
    return Section(
        "friction",
        "Coulomb friction: quadratic vs log-cosh APE",
        "Secs 3.3, 3.5",
        body,
        rows,
        [
            ("friction-2dof.png", "2-DoF arm: distance to the goal over time."),
            ("friction-wam4.png", "4-DoF WAM: distance to the goal over time."),
        ],
    )
