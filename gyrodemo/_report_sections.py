"""The sections of ``gyrodemo reproduce``'s report: rows beside the thesis, figures, notes.

Each ``_section_*`` function takes the runs of :func:`gyrodemo.reproduce.plan`, draws its
figures and returns a :class:`Section`; derived numbers that are not library metrics
(chattering measures, roll-pitch-yaw at the worst instant, fits) go into ``extra`` so the
JSON carries them too.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gyrodemo import figures
from gyrodemo.control import Controller
from gyrodemo.fields import LineField
from gyrodemo.reproduce import (
    _PLANAR3_LINKS,
    EXTRA_STARTS_3DOF,
    K_JG_SWEEP,
    K_PG_SWEEP_2DOF,
    K_PG_SWEEP_WAM4,
    RHO_SWEEP_2DOF,
    TABLE_A1,
)
from gyrodemo.robots import load_robot
from gyrodemo.rotations import rpy_deg
from gyrodemo.simulation import Result

Runs = Mapping[str, Result]
Extra = dict[str, dict[str, float]]

TOLERANCE = 0.30
"""Relative difference from the thesis above which a row needs a cause in its note."""


@dataclasses.dataclass
class Row:
    """One reported number: the thesis's value beside ours."""

    scenario: str
    ref: str
    quantity: str
    thesis: float | None
    ours: float | None
    unit: str = ""
    note: str = ""
    thesis_text: str = ""
    """Shown instead of ``thesis`` (qualitative claims, bounds such as '≤ 1.5')."""
    ours_text: str = ""
    """Shown instead of ``ours`` (lists of sweep values)."""
    bound: bool = False
    """The thesis value is an upper bound: ours matches if it is below."""

    @property
    def ratio(self) -> float | None:
        """Ours / thesis, when both are numbers."""
        if self.thesis is None or self.ours is None or self.thesis == 0:
            return None
        return self.ours / self.thesis

    @property
    def off(self) -> bool:
        """True when ours differs from the thesis by more than :data:`TOLERANCE`."""
        r = self.ratio
        if r is None:
            return False
        if self.bound:
            return r > 1.0 + TOLERANCE
        return abs(r - 1.0) > TOLERANCE


@dataclasses.dataclass
class Section:
    """A scenario's part of the report."""

    id: str
    title: str
    ref: str
    body: str
    rows: list[Row]
    figures: list[tuple[str, str]]
    """(file name in the figure directory, caption)."""


def _m(res: Result, key: str) -> float:
    return float(res.metrics.get(key, math.nan))


def _cm(x: float) -> str:
    return f"{100 * x:.1f}"


# ------------------------------------------------------------------------- 3-DoF, Fig 3.2/3.8
def _start_label(res: Result) -> str:
    return f"start ({res.x[0, 0]:.2f}, {res.x[0, 1]:.2f})"


def _section_tj_starts(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    tj = [runs["tj-starts"]] + [
        runs[f"tj-starts/start{i}"] for i in range(1, len(EXTRA_STARTS_3DOF) + 1)
    ]
    devs = [_m(r, "max_path_deviation_m") for r in tj]
    figures.plot_planar(
        [(_start_label(r), r) for r in tj],
        fig_dir / "tj-starts.png",
        "Transpose-Jacobian control, four starts, one goal (k^g = 0)",
    )
    thesis_start = tj[1]
    rows = [
        Row(
            "tj-starts",
            "Fig 3.2",
            "max deviation from the straight line, 4 starts",
            None,
            None,
            "cm",
            f"Same gains, very different paths: a spread of {_cm(min(devs))}–{_cm(max(devs))} cm.",
            thesis_text="paths differ wildly",
            ours_text=", ".join(_cm(d) for d in devs),
        ),
        Row(
            "tj-starts",
            "Fig 3.2",
            "deviation of the start x = (−0.52, 0.35) m",
            None,
            _m(thesis_start, "max_path_deviation_m") * 100,
            "cm",
            "The thesis calls this start's path the one closest to a straight line; ours is the "
            f"{'straightest' if devs[1] == min(devs) else 'not the straightest'} of the four "
            "(the goal, which the thesis does not print, is ours: (0.15, 0.35) m).",
            thesis_text="closest to a straight line",
        ),
    ]
    body = (
        "Quadratic APE K_p = 5 I, C_d = 0.7 I, no gyroscopic force. The thesis prints neither the "
        "goal nor three of the starts: the goal (0.15, 0.35) m and the starts other than "
        "(−0.52, 0.35) m are ours (`EXTRA_STARTS_3DOF` in `gyrodemo/reproduce.py`, start poses "
        "solved by closed-form IK)."
    )
    return Section(
        "tj-starts",
        "3-DoF arm, transpose-Jacobian control from several starts",
        "Fig 3.2",
        body,
        rows,
        [("tj-starts.png", "Fig 3.2: four starts, one goal, k^g = 0.")],
    )


def _section_line_3dof(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    n = len(EXTRA_STARTS_3DOF) + 1
    tj = [runs["tj-starts"]] + [runs[f"tj-starts/start{i}"] for i in range(1, n)]
    gy = [runs["line-3dof"]] + [runs[f"line-3dof/start{i}"] for i in range(1, n)]
    figures.plot_side_by_side(
        [(_start_label(r), r) for r in tj],
        [(_start_label(r), r) for r in gy],
        ("(a) k^g = 0 (Fig 3.2)", "(b) k^g = 100, ρ = 100 (Fig 3.8)"),
        fig_dir / "line-3dof.png",
    )
    d0 = [_m(r, "max_path_deviation_m") for r in tj]
    d1 = [_m(r, "max_path_deviation_m") for r in gy]
    t0 = [_m(r, "time_to_goal_s") for r in tj]
    t1 = [_m(r, "time_to_goal_s") for r in gy]
    over = [_overshoot(r) for r in gy]
    rows = [
        Row(
            "line-3dof",
            "Fig 3.8",
            "max line deviation per start, k^g = 100 (vs k^g = 0)",
            None,
            None,
            "cm",
            f"Straighter for {sum(a < b for a, b in zip(d1, d0))} of {n} starts.",
            thesis_text="much straighter",
            ours_text=", ".join(f"{_cm(a)} ({_cm(b)})" for a, b in zip(d1, d0)),
        ),
        Row(
            "line-3dof",
            "Fig 3.8",
            "overshoot past the goal along the line, per start",
            None,
            None,
            "cm",
            "Overshoot = how far the EEF passes the goal along the line direction.",
            thesis_text="some overshoot",
            ours_text=", ".join(_cm(o) for o in over),
        ),
        Row(
            "line-3dof",
            "Sec 3.4",
            "time to reach the goal (1 cm), k^g = 100 (vs 0)",
            None,
            None,
            "s",
            "The thesis notes the gyroscopic runs reach the target sooner (shorter path).",
            thesis_text="shorter",
            ours_text=", ".join(f"{a:.1f} ({b:.1f})" for a, b in zip(t1, t0)),
        ),
    ]
    body = "As tj-starts plus the rectilinear field, ρ = 100, k_p^g = 100; same four starts."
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
def _section_line_2dof(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    ks = [(f"k_p^g = {k:g}", runs[f"line-2dof/k_pg={k:g}"]) for k in K_PG_SWEEP_2DOF]
    rhos = [(f"ρ = {r:g}", runs[f"line-2dof/rho={r:g}"]) for r in RHO_SWEEP_2DOF]
    figures.plot_side_by_side(
        ks,
        rhos,
        ("(a) ρ = 100, k_p^g swept", "(b) k_p^g = 100, ρ swept"),
        fig_dir / "line-2dof.png",
    )
    dk = [_m(r, "max_path_deviation_m") for _, r in ks]
    dr = [_m(r, "max_path_deviation_m") for _, r in rhos]
    res = runs["line-2dof"]
    fin = _m(res, "final_position_error_m")
    rows = [
        Row(
            "line-2dof",
            "Fig 3.7(a)",
            "max line deviation for k_p^g = " + ", ".join(f"{k:g}" for k in K_PG_SWEEP_2DOF),
            None,
            None,
            "cm",
            "Monotone in k_p^g"
            if all(a >= b for a, b in zip(dk, dk[1:]))
            else "Not monotone in k_p^g",
            thesis_text="shrinks with k; on the line for k > 60 except near x̄",
            ours_text=", ".join(_cm(d) for d in dk),
        ),
        Row(
            "line-2dof",
            "Fig 3.7(b)",
            "max line deviation for ρ = " + ", ".join(f"{r:g}" for r in RHO_SWEEP_2DOF),
            None,
            None,
            "cm",
            f"Range {_cm(max(dr) - min(dr))} cm over ρ against {_cm(dk[0] - dk[-1])} cm over "
            "k_p^g; "
            f"ρ = 60 vs 100 differ by {_cm(abs(dr[-2] - dr[-1]))} cm.",
            thesis_text="small effect next to k; 60 ≈ 100",
            ours_text=", ".join(_cm(d) for d in dr),
        ),
        Row(
            "line-2dof",
            "Sec 3.3",
            "final distance to the goal (log-cosh APE, k^g = 100)",
            1.5,
            fin * 100,
            "cm",
            "With our Coulomb friction (0.05, 0.02) N m, 400 Hz control.",
            thesis_text="≤ 1.5",
            bound=True,
        ),
    ]
    body = (
        "Log-cosh APE K_p = 3 I, λ = 5, C_d = 0.5 I, 400 Hz control, Coulomb friction (ours: "
        "0.05 and 0.02 N m; the thesis gives no number). The thesis's curves are experiments on "
        "hardware; ours are simulations of its model (Table 3.1)."
    )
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


def _section_friction(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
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
    q2, l2, n2 = (
        _m(runs[i], "final_position_error_m")
        for i in ("line-2dof/quadratic", "line-2dof/logcosh", "line-2dof/quadratic-nofriction")
    )
    qw, lw, nw = (
        _m(runs[i], "final_position_error_m")
        for i in ("line-wam4/quadratic", "line-wam4/logcosh", "line-wam4/quadratic-nofriction")
    )
    ours = "Friction level is ours (the thesis gives none)"
    rows = [
        Row(
            "line-2dof",
            "Sec 3.3",
            "steady-state error, quadratic APE, Coulomb friction",
            5.0,
            q2 * 100,
            "cm",
            f"{ours}: (0.05, 0.02) N m; {_cm(n2)} cm without friction.",
        ),
        Row(
            "line-2dof",
            "Sec 3.3",
            "steady-state error, log-cosh APE, Coulomb friction",
            1.5,
            l2 * 100,
            "cm",
            "Same friction; log-cosh keeps the APE force near K_p when close to the goal.",
            thesis_text="≤ 1.5",
            bound=True,
        ),
        Row(
            "line-wam4",
            "Sec 3.5",
            "steady-state error, quadratic APE, Coulomb friction",
            10.0,
            qw * 100,
            "cm",
            f"{ours}: 0.3 N m per joint; {_cm(nw)} cm without friction.",
            thesis_text="up to 10",
            bound=True,
        ),
        Row(
            "line-wam4",
            "Sec 3.5",
            "steady-state error, log-cosh APE, Coulomb friction",
            3.0,
            lw * 100,
            "cm",
            "Same friction, λ = 40.",
            thesis_text="≤ 3",
            bound=True,
        ),
    ]
    body = (
        "The experiments' steady-state error comes from Coulomb friction, which the thesis does "
        "not quantify. We add a smoothed Coulomb term (2-DoF: 0.05/0.02 N m; WAM: 0.3 N m per "
        "joint; smoothing 0.01 rad/s) and run the transpose-Jacobian law (k^g = 0) with the "
        "quadratic APE (same K_p) and with the log-cosh APE. The error level scales with our "
        "friction choice; the claim reproduced is the mechanism and the ordering."
    )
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


# ------------------------------------------------------------------------- Remark 5
def gyro_torque(res: Result) -> np.ndarray:
    """The gyroscopic joint torque the controller computed at each sample (N, nv).

    Logged by the simulator (``Result.tau_gyro``): it acts on the measured velocity, so
    encoder differentiation noise and latency show up in it.
    """
    assert res.tau_gyro is not None
    return res.tau_gyro


def chatter_measures(res: Result, window_s: float = 0.025) -> dict[str, float]:
    """Two measures of gyroscopic chattering.

    Returns:
        ``gyro_hf_rms_nm``: RMS of the gyroscopic torque minus its moving average over
        ``window_s`` (the part above ~40 Hz), worst joint; ``gyro_sign_changes_per_s``:
        sign changes per second of the joint-1 gyroscopic torque while the arm moves
        (EEF speed above 10 % of its peak).

    """
    tg = gyro_torque(res)
    dt = float(np.median(np.diff(res.t)))
    n = max(1, int(round(window_s / dt)))
    kernel = np.ones(n) / n
    smooth = np.stack(
        [np.convolve(tg[:, j], kernel, mode="same") for j in range(tg.shape[1])], axis=1
    )
    hf = (tg - smooth)[n:-n]
    speed = np.linalg.norm(np.gradient(res.x[:, :2], res.t, axis=0), axis=1)
    moving = speed > 0.1 * speed.max()
    s = np.sign(tg[:, 0])
    flips = (s[1:] * s[:-1] < 0) & moving[1:] & moving[:-1]
    t_moving = float(np.sum(moving)) * dt
    return {
        "gyro_hf_rms_nm": float(np.max(np.sqrt(np.mean(hf**2, axis=0)))),
        "gyro_sign_changes_per_s": float(np.sum(flips) / max(t_moving, dt)),
    }


def _section_chatter(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    ids = (
        ("line-2dof-chatter", "400 Hz, differentiated 16-bit encoder, unfiltered"),
        ("line-2dof-chatter/exact-velocity", "400 Hz, exact velocity, no latency"),
        ("line-2dof-filtered", "1 kHz, same encoder, 20 Hz low-pass"),
    )
    meas = {}
    series = []
    for run_id, label in (ids[0], ids[2], ids[1]):  # the exact run last, on top
        r = runs[run_id]
        meas[run_id] = chatter_measures(r)
        meas[run_id]["max_gyro_power_w"] = _m(r, "max_gyro_power_w")
        extra.setdefault(run_id, {}).update(meas[run_id])
        series.append((label, r.t, gyro_torque(r)[:, 0]))
    figures.plot_series(
        series,
        "gyroscopic torque, joint 1 (N m)",
        fig_dir / "chatter.png",
        "2-DoF arm, k_p^g = 200 (Remark 5)",
    )
    c, e, f = (meas[i] for i, _ in ids)
    rows = [
        Row(
            "line-2dof-chatter",
            "Remark 5",
            "HF gyro torque RMS: 400 Hz encoder / exact / 1 kHz filtered",
            None,
            None,
            "N m",
            f"Measurement is the cause: 400 Hz unfiltered is "
            f"{c['gyro_hf_rms_nm'] / max(f['gyro_hf_rms_nm'], 1e-12):.1f}× the 1 kHz filtered "
            f"level and {c['gyro_hf_rms_nm'] / max(e['gyro_hf_rms_nm'], 1e-12):.0f}× the "
            "exact-velocity run. Ours stays bounded (the thesis saw unstable chattering "
            "on hardware, where the motor and structure add dynamics we do not model).",
            thesis_text="chattering / — / none",
            ours_text=" / ".join(f"{m['gyro_hf_rms_nm']:.3f}" for m in (c, e, f)),
        ),
        Row(
            "line-2dof-chatter",
            "Remark 5",
            "gyro torque sign changes per second (joint 1, moving)",
            None,
            None,
            "1/s",
            "",
            thesis_text="chattering / — / none",
            ours_text=" / ".join(f"{m['gyro_sign_changes_per_s']:.0f}" for m in (c, e, f)),
        ),
        Row(
            "line-2dof-chatter",
            "Remark 5",
            "max |gyroscopic power| (zero for an ideal gyroscopic force)",
            None,
            None,
            "W",
            "Encoder differentiation noise, latency and the hold make the gyroscopic force "
            "do work.",
            thesis_text="energy-conserving property broken",
            ours_text=" / ".join(f"{m['max_gyro_power_w']:.3f}" for m in (c, e, f)),
        ),
    ]
    body = (
        "k_p^g = 200 with the line-2dof gains, on a digital controller fed as the rig was: "
        "16-bit encoder angles (stated in Sec. 3.3), velocity by backward difference over one "
        "control period (0.038 rad/s steps at 400 Hz), damping computed from it and held, one "
        "period of latency (ours). line-2dof-filtered runs the same sensors at 1 kHz through a "
        "20 Hz low-pass filter (cut-off ours), as the WAM was run. Chattering measures: the RMS "
        "of the gyroscopic torque's high-frequency part (torque minus its 25 ms moving "
        "average) and the rate of sign changes of the joint-1 gyroscopic torque while the arm "
        "moves."
    )
    return Section(
        "chatter",
        "Gyroscopic chattering at k^g = 200 (400 Hz, unfiltered velocity)",
        "Remark 5",
        body,
        rows,
        [("chatter.png", "Remark 5: joint-1 gyroscopic torque.")],
    )


# ------------------------------------------------------------------------- circle, Fig 3.9
def _section_circle(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    g, z = runs["circle-3dof"], runs["circle-3dof-kg0"]
    figures.plot_side_by_side(
        [("k^g = 0", z)],
        [("k^g = 100", g)],
        ("(a) transpose Jacobian", "(b) gyroscopic, circle field"),
        fig_dir / "circle-3dof.png",
    )
    ctrl = Controller(load_robot("planar3"), g.scenario)
    err = ctrl.field.contour_error(g.p)
    t_max = float(g.t[int(np.argmax(err))])
    c = np.asarray(ctrl.field.center[:2])
    tangent_angle = _chord_tangent_angle(g.anchor[:2], g.goal[:2], c)
    extra.setdefault("circle-3dof", {})["time_of_max_contour_error_s"] = t_max
    rows = [
        Row(
            "circle-3dof",
            "Fig 3.9",
            "max contour error",
            1.2,
            _m(g, "max_contour_error_m") * 100,
            "cm",
            f"Peak at t = {t_max:.2f} s, at the start, as in the thesis: the APE pulls along "
            "the chord "
            f"start→goal, {tangent_angle:.0f}° off the circle's tangent, while the EEF is too "
            "slow for "
            "the quadratic-in-speed gyroscopic force. The angle is set by the circle's "
            "centre, which "
            "the thesis does not give (ours puts start and goal on the circle); "
            f"k^g = 0 gives {_cm(_m(z, 'max_contour_error_m'))} cm.",
        )
    ]
    body = (
        "q₀ = (−π/2, π/4, π/4), x̄ = (0.38, −0.14) m, r = 0.18 m, α = 100, β = 5, K_p = 5, "
        f"C_d = 0.7, k^g = 100. Circle centre (ours): ({c[0]:.3f}, {c[1]:.3f}) m."
    )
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


# ------------------------------------------------------------------------- WAM 4, Figs 3.11/3.12
def _section_wam4(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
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
        d = [_m(r, "max_path_deviation_m") for _, r in sweep]
        rows.append(
            Row(
                goal,
                ref,
                "max line deviation for k_p^g = " + ", ".join(f"{k:g}" for k in K_PG_SWEEP_WAM4),
                None,
                None,
                "cm",
                "Monotone in k_p^g"
                if all(a >= b for a, b in zip(d, d[1:]))
                else "Not monotone in k_p^g",
                thesis_text="straighter with larger k; 50 works for both goals",
                ours_text=", ".join(_cm(x) for x in d),
            )
        )
    body = (
        "Log-cosh APE K_p = 15 I, λ = 40, C_d = diag(0.3, 4, 2, 4), ρ = 50, 1 kHz control, "
        "Coulomb friction 0.3 N m per joint (ours). Base frame: the shoulder (DH frame 0), ours: "
        "the thesis's start position (−0.358, 0.019, 0.288) m is not reproduced by any base "
        "convention tried, so our start is (0.339, 0, −0.365) m and the paths differ in shape "
        "from Figs 3.11/3.12; the ordering in k_p^g is the claim compared."
    )
    return Section(
        "line-wam4", "4-DoF WAM, k_p^g sweeps for two goals", "Figs 3.11, 3.12", body, rows, figs
    )


# ------------------------------------------------------------------------- SE(2), Fig 4.2
def _section_se2(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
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
    geo = (
        "Geometry, not a library bug: at θ = 0 the desired line needs the wrist point (tip − "
        "l₃ (cos θ, sin θ)) "
        f"to pass {1000 * d_min:.3f} mm from the shoulder at {100 * s_need:.0f} % of the way, "
        "and the wrist cannot "
        "come closer than |l₁ − l₂| = 110 mm: the line is just out of reach from the printed "
        "q₀ (in reach by "
        "0.06 mm from the rounded h₀ = (0.475, −0.095)), so it runs through the q₂ = 180° "
        "singularity, where "
        "Jᵀ-forces cannot act along the folding direction. Staying within the thesis's 1.2 cm "
        "needs "
        f"q₂ ≈ {q2_thesis:.0f}°; our arm stops folding at q₂ = {q2_ours:.0f}° and bulges off "
        "the line. Converged "
        "in dt (1e-4 s gives the same), and the printed sign of (4.5) makes it 19 cm. How far "
        "an arm folds "
        "here depends on its dynamics (the thesis's Appendix B model), to which this singular "
        "path is very "
        "sensitive."
    )
    rows = [
        Row(
            "se2-3dof",
            "Fig 4.2",
            "max deviation from the line",
            1.2,
            _m(g, "max_path_deviation_m") * 100,
            "cm",
            geo,
        ),
        Row(
            "se2-3dof",
            "Fig 4.2",
            "max orientation error",
            0.2,
            _m(g, "max_orientation_error_deg"),
            "deg",
            "Same cause: holding θ while folding through the near-singular posture; k^g = 0 gives "
            f"{_m(z, 'max_orientation_error_deg'):.1f}°.",
        ),
        Row(
            "se2-3dof",
            "Fig 4.2",
            "max joint torque, gyroscopic",
            2.84,
            _m(g, "max_abs_torque_nm"),
            "N m",
            "Our peak is at t = 0 for both runs (see the next row).",
        ),
        Row(
            "se2-3dof-kg0",
            "Fig 4.2",
            "max joint torque, k^g = 0",
            2.25,
            _m(z, "max_abs_torque_nm"),
            "N m",
            "At rest τ(0) = Jᵀ K (h̄ − h₀) depends only on the printed q₀, h̄, K: 1.62 N m at "
            "joint 2. "
            "The thesis's 2.25 N m must occur during the motion, from its own dynamics model "
            "(a damping or torque convention we cannot recover).",
        ),
        Row(
            "se2-3dof",
            "Fig 4.2",
            "time to within 1 cm of the goal",
            None,
            _m(g, "time_to_goal_s"),
            "s",
            f"Duration ours ({g.scenario.duration_s:g} s; not printed). "
            f"k^g = 0: {_m(z, 'time_to_goal_s'):.1f} s.",
            thesis_text="not printed",
        ),
    ]
    body = (
        "q₀ = (−π/3, 2π/3, −π/3), h₀ = (0.475, −0.095, 0), h̄ = (0.0475, 0.3, 0), K = 8 I, "
        "C_d = diag(1, 0.6, 0.6), ρ = 100, k^g = 200; the 3-D line field acts on h = (x₁, x₂, θ)."
    )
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
    l3 = _PLANAR3_LINKS[2]
    s = np.linspace(0.0, 1.0, 20001)
    h = res.anchor[None, :] + s[:, None] * (res.goal - res.anchor)[None, :]
    d = np.hypot(h[:, 0] - l3 * np.cos(h[:, 2]), h[:, 1] - l3 * np.sin(h[:, 2]))
    i = int(np.argmin(d))
    return float(d[i]), float(s[i])


def _elbow_deg(wrist_distance: float) -> float:
    """|q₂| (deg) that puts the 3-DoF arm's wrist point at ``wrist_distance`` from the shoulder."""
    l1, l2, _ = _PLANAR3_LINKS
    c2 = (wrist_distance**2 - l1**2 - l2**2) / (2 * l1 * l2)
    return float(np.degrees(np.arccos(np.clip(c2, -1.0, 1.0))))


# ------------------------------------------------------------------------- WAM 7, Figs 4.3-4.6
def _rpy_at_max_ape(res: Result) -> tuple[float, float, float, float]:
    ctrl = Controller(load_robot(res.scenario.robot), res.scenario)
    traces = np.einsum("ij,nij->n", ctrl.R_goal, res.R)
    i = int(np.argmax(0.5 * (3.0 - traces)))
    rpy = rpy_deg(ctrl.R_goal.T @ res.R[i])
    return float(rpy[0]), float(rpy[1]), float(rpy[2]), float(res.t[i])


def _section_wam7_full(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    tj, gy = runs["wam7-tj-full"], runs["wam7-gyro-full"]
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
                run_id,
                ref,
                "max orientation APE ½tr(I − R̄ᵀR)",
                ape_th,
                _m(res, "max_orientation_ape"),
                "",
                f"At t = {t:.2f} s.",
            )
        )
        rows.append(
            Row(
                run_id,
                ref,
                "roll, pitch, yaw at the max APE",
                None,
                None,
                "deg",
                "The split over the axes depends on the path the arm takes; compare the total "
                "angle (APE row).",
                thesis_text=", ".join(f"{v:g}" for v in rpy_th),
                ours_text=f"{r:.1f}, {p:.1f}, {y:.1f}",
            )
        )
    rows.append(
        Row(
            "wam7-gyro-full",
            "Fig 4.5",
            "max line deviation",
            2.63,
            _m(gy, "max_path_deviation_m") * 100,
            "cm",
            _wam7_dev_note(gy, tj),
        )
    )
    rows.append(
        Row(
            "wam7-gyro-full",
            "Fig 4.5",
            "length of the desired path",
            96.7,
            _m(gy, "path_length_desired_m") * 100,
            "cm",
            "From the printed start and goal.",
        )
    )
    body = (
        "q₀ = (−3.11, 2.28, −1.44, 2.18, −0.91, 1.27, 2.10), wrist centre as the end point, "
        "shoulder "
        "base frame; quadratic K_p = 10 I, K_o = I, C_d = diag(2.5, 2.5, 0.5, 0.5, 0.1, 0.1, 0.1); "
        f"gyroscopic k_p^g = 30, k_o^g = 10, full ω̄ (4.15). ρ = {gy.scenario.rho:g} is ours "
        "(not printed)."
    )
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
    line = LineField(gy.anchor, gy.goal, gy.scenario.rho)
    dev = line.deviation(gy.x)
    i = int(np.argmax(dev))
    return (
        f"Peak at t = {gy.t[i]:.2f} s (k^g = 0: {_cm(_m(tj, 'max_path_deviation_m'))} cm). ρ "
        "is not printed "
        f"for Figs 4.5/4.6 (ours {gy.scenario.rho:g}); full pose: ρ = 50 gives 4.7 cm, 100 "
        "4.0 cm, 200 3.8 cm, "
        "so ρ alone does not close the gap; the rest we attribute to the WAM model (link "
        "inertias from libbarrett, no rotor inertia; "
        "assets/README.md) which sets how the gyroscopic force of a given gain bends the "
        "path, and to "
        "the thesis's unstated integration and duration."
    )


def _section_wam7_axis(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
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
        f"value, ours is {_m(tj, 'max_tilt_deg') / max(_m(gy, 'max_tilt_deg'), 1e-9):.0f}×; ρ "
        "= 50 gives 3.1°, "
        "100 3.0°, 200 3.0°."
    )
    rows = [
        Row(
            "wam7-tj-axis",
            "Fig 4.4",
            "max tilt of the EEF z axis",
            20.9,
            _m(tj, "max_tilt_deg"),
            "deg",
            "",
        ),
        Row(
            "wam7-gyro-axis",
            "Fig 4.6",
            "max tilt of the EEF z axis",
            1.9,
            _m(gy, "max_tilt_deg"),
            "deg",
            note,
        ),
        Row(
            "wam7-gyro-axis",
            "Fig 4.6",
            "max line deviation",
            2.04,
            _m(gy, "max_path_deviation_m") * 100,
            "cm",
            _wam7_dev_note(gy, tj),
        ),
    ]
    body = (
        "As the full-pose runs with the one-axis APE γ J_oᵀ (a × ā), ā = (0, 0, 1), γ = 1, and the "
        "one-axis ω̄ = a × ā (4.24)."
    )
    return Section(
        "wam7-axis",
        "7-DoF WAM, one axis (keep a cup upright)",
        "Figs 4.4, 4.6",
        body,
        rows,
        [("wam7-axis.png", "Figs 4.4/4.6: path and tilt, k^g = 0 (red) vs gyroscopic (blue).")],
    )


# ------------------------------------------------------------------------- Appendix A
def band_fit(gains: list[float], half_bands: list[float]) -> float:
    """Least-squares c of half_band ≈ c / k_g (deg)."""
    k = np.asarray(gains, dtype=float)
    b = np.asarray(half_bands, dtype=float)
    return float(np.sum(b / k) / np.sum(1.0 / k**2))


def _section_joint_gyro(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    from gyrodemo.metrics import signed_angle_deg

    ours = [
        (_m(r, "theta_min_deg"), _m(r, "theta_max_deg"))
        for r in (runs[f"joint-gyro/k_jg={k:g}"] for k in K_JG_SWEEP)
    ]
    thesis = [TABLE_A1[k] for k in K_JG_SWEEP]
    c_ours = band_fit(list(K_JG_SWEEP), [max(abs(a), abs(b)) for a, b in ours])
    c_th = band_fit(list(K_JG_SWEEP), [max(abs(a), abs(b)) for a, b in thesis])
    extra.setdefault("joint-gyro", {}).update({"band_fit_c_deg": c_ours})
    figures.plot_band(list(K_JG_SWEEP), ours, thesis, c_ours, fig_dir / "joint-gyro-band.png")
    series = []
    for k in K_JG_SWEEP:
        r = runs[f"joint-gyro/k_jg={k:g}"]
        series.append((f"k_g = {k:g}", r.t, signed_angle_deg(r.v, np.asarray(r.scenario.q_bar))))
    figures.plot_series(
        series,
        "θ = angle(q̇, q̄) (deg)",
        fig_dir / "joint-gyro-theta.png",
        "Fig A.2: direction error under the joint-space gyroscopic law",
    )
    scale = (
        "Both follow 1/k_g. The band depends on k_g ‖q̄‖ and the arm's inertia, not on the "
        "speed (the law "
        "has no time scale: 3× q̇(t₀) gives the same band); q̄ and q̇(t₀) are not printed, ours are "
        "q̄ = (1, 1)/√2, q̇(t₀) = (1, 0) rad/s. "
        f"Our band × k_g = {c_ours:.2f}° vs the thesis's {c_th:.2f}°: the thesis's band "
        "matches ours "
        "for ‖q̄‖ ≈ 0.3 (next rows)."
    )
    rows = []
    for k, (lo, hi), (tlo, thi) in zip(K_JG_SWEEP, ours, thesis):
        short = "q̄ and q̇(t₀) are ours; see the fit row below."
        rows.append(
            Row(
                "joint-gyro",
                "Table A.1",
                f"θ min after settling, k_g = {k:g}",
                tlo,
                lo,
                "deg",
                short,
            )
        )
        rows.append(
            Row(
                "joint-gyro",
                "Table A.1",
                f"θ max after settling, k_g = {k:g}",
                thi,
                hi,
                "deg",
                short,
            )
        )
    rows.append(
        Row(
            "joint-gyro",
            "Table A.1",
            "c of the fit half-band ≈ c / k_g",
            c_th,
            c_ours,
            "deg",
            scale,
        )
    )
    alt = runs["joint-gyro/k_jg=2,|q_bar|=0.3"]
    rows.append(
        Row(
            "joint-gyro",
            "Table A.1",
            "θ min, k_g = 2 with ‖q̄‖ = 0.3 (sensitivity)",
            -4.38,
            _m(alt, "theta_min_deg"),
            "deg",
            "Same direction of q̄, 0.3× its length.",
        )
    )
    rows.append(
        Row(
            "joint-gyro",
            "Table A.1",
            "θ max, k_g = 2 with ‖q̄‖ = 0.3 (sensitivity)",
            4.02,
            _m(alt, "theta_max_deg"),
            "deg",
            "Same direction of q̄, 0.3× its length.",
        )
    )
    z = runs["joint-gyro-kg0"]
    body = (
        "Law (A.1) alone on the 2-DoF arm, 20 s; θ band = min/max of θ over the last quarter "
        "of the "
        "run. Without the gyroscopic force (k_g = 0) θ wanders over "
        f"{_m(z, 'theta_min_deg'):.0f}° … "
        f"{_m(z, 'theta_max_deg'):.0f}°."
    )
    return Section(
        "joint-gyro",
        "Joint-space gyroscopic law: band of θ vs k_g",
        "Table A.1, Fig A.2",
        body,
        rows,
        [
            ("joint-gyro-band.png", "Table A.1: band of θ against k_g with the 1/k_g fits."),
            ("joint-gyro-theta.png", "Fig A.2: θ(t) for each k_g."),
        ],
    )


SECTIONS: tuple[Callable[[Runs, Path, Extra], Section], ...] = (
    _section_tj_starts,
    _section_line_2dof,
    _section_friction,
    _section_chatter,
    _section_line_3dof,
    _section_circle,
    _section_wam4,
    _section_se2,
    _section_wam7_full,
    _section_wam7_axis,
    _section_joint_gyro,
)


def build_sections(runs: Runs, fig_dir: Path) -> tuple[list[Section], Extra]:
    """Every section of the report (drawing figures into ``fig_dir``) and the derived metrics."""
    fig_dir.mkdir(parents=True, exist_ok=True)
    extra: Extra = {}
    return [build(runs, fig_dir, extra) for build in SECTIONS], extra


# ------------------------------------------------------------------------- markdown
def _fmt(x: float | None, text: str) -> str:
    if text:
        return text
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x:.3g}"


def _row_md(row: Row) -> str:
    ratio = row.ratio
    rtxt = "—" if ratio is None else f"{ratio:.2f}" + (" ⚠" if row.off else "")
    unit = f" {row.unit}" if row.unit else ""
    cells = [
        row.scenario,
        row.ref,
        row.quantity + (f" ({row.unit})" if row.unit else ""),
        _fmt(row.thesis, row.thesis_text),
        _fmt(row.ours, row.ours_text),
        rtxt,
        row.note,
    ]
    del unit
    return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"


def render(sections: list[Section], doc: Mapping[str, Any], fig_rel: str) -> str:
    """The report as markdown: summary, one table of every number, then a section per scenario."""
    rows = [r for s in sections for r in s.rows]
    off = [r for r in rows if r.off]
    quick = " — QUICK mode: shortened runs" if doc["quick"] else ""
    lines = [
        "# Reproduction of the thesis's results",
        "",
        "Generated by `gyrodemo reproduce` (do not edit by hand). Every scenario of "
        "`METHOD.md` is simulated headless and compared with the number the thesis reports. "
        "Ratio = ours / thesis; ⚠ marks a difference above 30 %, whose cause is in the note.",
        "",
        f"Runs: {doc['runs']}; wall time {doc['wall_time_s']:.0f} s (simulation "
        f"{doc['simulation_time_s']:.0f} s){quick}. "
        f"{len(rows)} rows, {len(off)} beyond 30 %.",
        "",
        "| scenario | thesis | quantity | thesis value | ours | ratio | note |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [_row_md(r) for r in rows]
    for s in sections:
        lines += ["", f"## {s.title} ({s.ref})", "", f'<a id="{s.id}"></a>', "", s.body, ""]
        for name, caption in s.figures:
            lines += [f"![{caption}]({fig_rel}/{name})", "", f"*{caption}*", ""]
    return "\n".join(lines) + "\n"


def write_report(
    path: Path, sections: list[Section], doc: Mapping[str, Any], fig_dir: Path
) -> None:
    """Write the markdown report; figure links are relative to the report."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        rel = fig_dir.resolve().relative_to(path.parent.resolve()).as_posix()
    except ValueError:
        rel = fig_dir.resolve().as_posix()
    path.write_text(render(sections, doc, rel))
