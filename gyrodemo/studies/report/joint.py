"""Report section for Appendix A: the joint-space law's θ band (Table A.1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyrodemo.measures import signed_angle_deg
from gyrodemo.studies import figures
from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import Extra, Row, Runs, Section, m, thesis
from gyrodemo.studies.report.sweeps import (
    K_JG_SWEEP,
)


# ------------------------------------------------------------------------- Appendix A
def band_fit(gains: list[float], half_bands: list[float]) -> float:
    """Least-squares c of half_band ≈ c / k_g (deg)."""
    k = np.asarray(gains, dtype=float)
    b = np.asarray(half_bands, dtype=float)
    return float(np.sum(b / k) / np.sum(1.0 / k**2))


def section_joint_gyro(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Table A.1 / Fig A.2: the θ band of the joint-space law against k_g."""
    ours = [
        (m(r, "theta_min_deg"), m(r, "theta_max_deg"))
        for r in (runs[f"joint-gyro/k_jg={k:g}"] for k in K_JG_SWEEP)
    ]
    table = [
        (thesis(runs[run], run, "theta_min_deg"), thesis(runs[run], run, "theta_max_deg"))
        for run in (f"joint-gyro/k_jg={k:g}" for k in K_JG_SWEEP)
    ]
    c_ours = band_fit(list(K_JG_SWEEP), [max(abs(a), abs(b)) for a, b in ours])
    c_th = band_fit(list(K_JG_SWEEP), [max(abs(a), abs(b)) for a, b in table])
    extra.setdefault("joint-gyro", {}).update({"band_fit_c_deg": c_ours})
    figures.plot_band(list(K_JG_SWEEP), ours, table, c_ours, fig_dir / "joint-gyro-band.png")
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
    scale = prose.text("joint-gyro-scale", c_ours=c_ours, c_th=c_th)
    rows = []
    for k, (lo, hi), (tlo, thi) in zip(K_JG_SWEEP, ours, table):
        short = "q̄ and q̇(t₀) are ours; see the fit row below."
        rows.append(
            Row(
                scenario="joint-gyro",
                ref="Table A.1",
                quantity=f"θ min after settling, k_g = {k:g}",
                thesis=tlo,
                ours=lo,
                unit="deg",
                note=short,
            )
        )
        rows.append(
            Row(
                scenario="joint-gyro",
                ref="Table A.1",
                quantity=f"θ max after settling, k_g = {k:g}",
                thesis=thi,
                ours=hi,
                unit="deg",
                note=short,
            )
        )
    rows.append(
        Row(
            scenario="joint-gyro",
            ref="Table A.1",
            quantity="c of the fit half-band ≈ c / k_g",
            thesis=c_th,
            ours=c_ours,
            unit="deg",
            note=scale,
        )
    )
    alt = runs["joint-gyro/k_jg=2,|q_bar|=0.3"]
    rows.append(
        Row(
            scenario="joint-gyro",
            ref="Table A.1",
            quantity="θ min, k_g = 2 with ‖q̄‖ = 0.3 (sensitivity)",
            thesis=thesis(runs["joint-gyro"], "joint-gyro", "theta_min_deg"),
            ours=m(alt, "theta_min_deg"),
            unit="deg",
            note="Same direction of q̄, 0.3× its length.",
        )
    )
    rows.append(
        Row(
            scenario="joint-gyro",
            ref="Table A.1",
            quantity="θ max, k_g = 2 with ‖q̄‖ = 0.3 (sensitivity)",
            thesis=thesis(runs["joint-gyro"], "joint-gyro", "theta_max_deg"),
            ours=m(alt, "theta_max_deg"),
            unit="deg",
            note="Same direction of q̄, 0.3× its length.",
        )
    )
    z = runs["joint-gyro-kg0"]
    body = prose.text(
        "joint-gyro",
        theta_min_kg0=m(z, "theta_min_deg"),
        theta_max_kg0=m(z, "theta_max_deg"),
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
