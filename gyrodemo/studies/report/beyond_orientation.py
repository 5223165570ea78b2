"""Beyond the thesis (Ch. 5): the orientation APE under joint friction, quadratic vs log-cosh.

The thesis asks how its orientation APE (4.9) fares with joint friction, and proposes a
design like its position APE (3.6) if the arm sticks short of the goal. Both runs ask the
same peak restoring torque of the motors; the log-cosh one is λ_o times stiffer near R̄.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyrodemo import ape, measures
from gyrodemo.orientations.shape import peak_torque
from gyrodemo.simulation import Result
from gyrodemo.studies import figures
from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import Extra, Row, Runs, Section, m

QUADRATIC, LOGCOSH = "wam7-friction-orientation-quadratic", "wam7-friction-orientation-logcosh"
"""The two runs: the thesis's orientation APE, and the log-cosh one."""


def restoring_peak(res: Result) -> float:
    """The peak restoring torque of the run's orientation APE over every angle (N m)."""
    sc = res.scenario
    return peak_torque(ape.ape_shape(sc.orientation_ape), sc.gamma, sc.lam_o)


def _goal_rotation(res: Result) -> np.ndarray:
    """R̄ of the run (these scenarios set it)."""
    assert res.scenario.goal_rotation is not None
    return np.asarray(res.scenario.goal_rotation, dtype=float)


def section_orientation_friction(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Ch. 5's orientation APE under joint friction: where the wrist sticks."""
    quad, lc = runs[QUADRATIC], runs[LOGCOSH]
    figures.plot_series(
        [
            (
                f"quadratic (4.9), γ = {quad.scenario.gamma:g}",
                quad.t,
                measures.rotation_error_deg(quad.R, _goal_rotation(quad)),
            ),
            (
                f"log-cosh, γ = {lc.scenario.gamma:g}, λ_o = {lc.scenario.lam_o:g}",
                lc.t,
                measures.rotation_error_deg(lc.R, _goal_rotation(lc)),
            ),
        ],
        "angle to R̄ (deg)",
        fig_dir / "wam7-friction-orientation.png",
        "WAM7 with Coulomb friction 0.2 N m per joint: orientation error",
    )
    peaks = restoring_peak(quad), restoring_peak(lc)
    for run_id, peak in zip((QUADRATIC, LOGCOSH), peaks):
        extra.setdefault(run_id, {})["peak_restoring_torque_nm"] = peak
    q_err, l_err = m(quad, "final_orientation_error_deg"), m(lc, "final_orientation_error_deg")
    rows = [
        Row(
            scenario=LOGCOSH,
            ref="Ch. 5 / (4.9), (3.6)",
            quantity="final orientation error under friction: log-cosh (quadratic (4.9))",
            thesis=None,
            ours=l_err,
            unit="deg",
            thesis_text=f"{q_err:.2f} (quadratic, our run)",
            note=(
                f"Equal peak restoring torque ({peaks[0]:.3f} vs {peaks[1]:.3f} N m); Coulomb "
                f"{lc.scenario.coulomb} N m per joint; final position error "
                f"{100 * m(quad, 'final_position_error_m'):.2f} / "
                f"{100 * m(lc, 'final_position_error_m'):.2f} cm (log-cosh position APE in both)."
            ),
        )
    ]
    body = prose.text(
        "wam7-friction-orientation",
        quad=q_err,
        logcosh=l_err,
        lam_o=lc.scenario.lam_o,
        peak=peaks[1],
    )
    return Section(
        "wam7-friction-orientation",
        "The orientation APE under joint friction",
        "Ch. 5",
        body,
        rows,
        [
            (
                "wam7-friction-orientation.png",
                "Orientation error with joint friction: the quadratic APE sticks, log-cosh "
                "pulls on.",
            )
        ],
        beyond=True,
    )
