"""Report sections for the planar arms: Figs 3.2, 3.7, 3.8, 3.9 and 4.2, and friction."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyrodemo import figures
from gyrodemo.control import Controller
from gyrodemo.paths.circle import CirclePath
from gyrodemo.report import prose
from gyrodemo.report.rows import (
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
from gyrodemo.report.sweeps import (
    EXTRA_STARTS_3DOF,
    K_PG_SWEEP_2DOF,
    RHO_SWEEP_2DOF,
    planar3_links_m,
)
from gyrodemo.robots import load_robot
from gyrodemo.simulation import Result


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


# ------------------------------------------------------------------------- circle, Fig 3.9
def section_circle(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Fig 3.9: the circular path and its contour error."""
    g, z = runs["circle-3dof"], runs["circle-3dof-kg0"]
    figures.plot_side_by_side(
        [("k^g = 0", z)],
        [("k^g = 100", g)],
        ("(a) transpose Jacobian", "(b) gyroscopic, circle field"),
        fig_dir / "circle-3dof.png",
    )
    ctrl = Controller(load_robot("planar3"), g.scenario)
    assert isinstance(ctrl.path, CirclePath)  # the preset's path is a circle
    err = ctrl.path.deviation(g.p)
    t_max = float(g.t[int(np.argmax(err))])
    c = np.asarray(ctrl.path.center[:2])
    tangent_angle = _chord_tangent_angle(g.anchor[:2], g.goal[:2], c)
    extra.setdefault("circle-3dof", {})["time_of_max_contour_error_s"] = t_max
    rows = [
        Row(
            scenario="circle-3dof",
            ref="Fig 3.9",
            quantity="max contour error",
            thesis=thesis(g, "circle-3dof", "max_contour_error_m", 100),
            ours=m(g, "max_contour_error_m") * 100,
            unit="cm",
            note=f"Peak at t = {t_max:.2f} s, at the start, as in the thesis: the APE pulls along "
            "the chord "
            f"start→goal, {tangent_angle:.0f}° off the circle's tangent, while the EEF is too "
            "slow for "
            "the quadratic-in-speed gyroscopic force. The angle is set by the circle's "
            "centre, which "
            "the thesis does not give (ours puts start and goal on the circle); "
            f"k^g = 0 gives {cm(m(z, 'max_contour_error_m'))} cm.",
        )
    ]
    body = prose.text("circle-3dof", cx=c[0], cy=c[1])
    return Section(
        "circle-3dof",
        "3-DoF arm, circular path",
        "Fig 3.9",
        body,
        rows,
        [("circle-3dof.png", "Fig 3.9: (a) k^g = 0, (b) the circle field with k^g = 100.")],
    )


def _chord_tangent_angle(start: np.ndarray, goal: np.ndarray, center: np.ndarray) -> float:
    radial = start - center
    tangent = np.array([-radial[1], radial[0]])
    chord = goal - start
    cosang = abs(tangent @ chord) / (np.linalg.norm(tangent) * np.linalg.norm(chord))
    return float(np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0))))


# ------------------------------------------------------------------------- SE(2), Fig 4.2
def section_se2(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Fig 4.2: the planar pose task (x, y, θ) on the 3-DoF arm."""
    g, z = runs["se2-3dof"], runs["se2-3dof-kg0"]
    figures.plot_side_by_side(
        [("k^g = 0", z)],
        [("k^g = 200", g)],
        ("(a) transpose Jacobian (3.1)", "(b) gyroscopic on h = (x, y, θ) (4.5)"),
        fig_dir / "se2-3dof.png",
    )
    figures.plot_series(
        [("k^g = 0", z.t, np.degrees(z.p[:, 2])), ("k^g = 200", g.t, np.degrees(g.p[:, 2]))],
        "θ − θ̄ (deg)",
        fig_dir / "se2-3dof-theta.png",
        "Fig 4.2: orientation error",
    )
    d_min, s_need = _se2_min_wrist_distance(g)
    q2_thesis = _elbow_deg(0.11 + 0.012)
    q2_ours = float(np.degrees(np.max(np.abs(g.q[:, 1]))))
    extra.setdefault("se2-3dof", {}).update(
        {"min_wrist_distance_on_line_m": d_min, "max_q2_deg": q2_ours}
    )
    geo = prose.text(
        "se2-3dof-geometry",
        d_min_mm=1000 * d_min,
        s_need_pct=100 * s_need,
        q2_thesis=q2_thesis,
        q2_ours=q2_ours,
    )
    rows = [
        Row(
            scenario="se2-3dof",
            ref="Fig 4.2",
            quantity="max deviation from the line",
            thesis=thesis(g, "se2-3dof", "max_path_deviation_m", 100),
            ours=m(g, "max_path_deviation_m") * 100,
            unit="cm",
            note=geo,
        ),
        Row(
            scenario="se2-3dof",
            ref="Fig 4.2",
            quantity="max orientation error",
            thesis=thesis(g, "se2-3dof", "max_orientation_error_deg"),
            ours=m(g, "max_orientation_error_deg"),
            unit="deg",
            note="Same cause: holding θ while folding through the near-singular posture; k^g = 0 "
            "gives "
            f"{m(z, 'max_orientation_error_deg'):.1f}°.",
        ),
        Row(
            scenario="se2-3dof",
            ref="Fig 4.2",
            quantity="max joint torque, gyroscopic",
            thesis=thesis(g, "se2-3dof", "max_abs_torque_nm"),
            ours=m(g, "max_abs_torque_nm"),
            unit="N m",
            note="Our peak is at t = 0 for both runs (see the next row).",
        ),
        Row(
            scenario="se2-3dof-kg0",
            ref="Fig 4.2",
            quantity="max joint torque, k^g = 0",
            thesis=thesis(z, "se2-3dof-kg0", "max_abs_torque_nm"),
            ours=m(z, "max_abs_torque_nm"),
            unit="N m",
            note="At rest τ(0) = Jᵀ K (h̄ − h₀) depends only on the printed q₀, h̄, K: 1.62 N m at "
            "joint 2. "
            "The thesis's 2.25 N m must occur during the motion, from its own dynamics model "
            "(a damping or torque convention we cannot recover).",
        ),
        Row(
            scenario="se2-3dof",
            ref="Fig 4.2",
            quantity="time to within 1 cm of the goal",
            thesis=None,
            ours=m(g, "time_to_goal_s"),
            unit="s",
            note=f"Duration ours ({g.scenario.duration_s:g} s; not printed). "
            f"k^g = 0: {m(z, 'time_to_goal_s'):.1f} s.",
            thesis_text="not printed",
        ),
    ]
    body = prose.text("se2-3dof")
    return Section(
        "se2-3dof",
        "3-DoF arm, position and orientation on SE(2)",
        "Fig 4.2",
        body,
        rows,
        [
            ("se2-3dof.png", "Fig 4.2: (a) k^g = 0, (b) k^g = 200."),
            ("se2-3dof-theta.png", "Orientation error θ over time."),
        ],
    )


def _se2_min_wrist_distance(res: Result) -> tuple[float, float]:
    """Closest approach (m) of the desired line's wrist point to the shoulder, and where (0..1)."""
    l3 = planar3_links_m()[2]
    s = np.linspace(0.0, 1.0, 20001)
    h = res.anchor[None, :] + s[:, None] * (res.goal - res.anchor)[None, :]
    d = np.hypot(h[:, 0] - l3 * np.cos(h[:, 2]), h[:, 1] - l3 * np.sin(h[:, 2]))
    i = int(np.argmin(d))
    return float(d[i]), float(s[i])


def _elbow_deg(wrist_distance: float) -> float:
    """|q₂| (deg) that puts the 3-DoF arm's wrist point at ``wrist_distance`` from the shoulder."""
    l1, l2, _ = planar3_links_m()
    c2 = (wrist_distance**2 - l1**2 - l2**2) / (2 * l1 * l2)
    return float(np.degrees(np.arccos(np.clip(c2, -1.0, 1.0))))
