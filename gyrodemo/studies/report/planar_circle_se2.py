"""Report sections for the 3-DoF planar arm's curved and pose tasks: Figs 3.9 and 4.2.

The circular path (:func:`section_circle`) and position and orientation on SE(2)
(:func:`section_se2`); the line tasks are in :mod:`gyrodemo.studies.report.planar`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyrodemo.law.control import Controller
from gyrodemo.paths.circle import CirclePath
from gyrodemo.robots import load_robot
from gyrodemo.simulation import Result
from gyrodemo.studies import figures
from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import (
    Extra,
    Row,
    Runs,
    Section,
    cm,
    m,
    thesis,
)
from gyrodemo.studies.report.sweeps import (
    planar3_links_m,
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
