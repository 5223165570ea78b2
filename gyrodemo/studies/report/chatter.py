"""Report section for Remark 5: gyroscopic chattering and its measures."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyrodemo.simulation import Result
from gyrodemo.studies import figures
from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import Extra, Row, Runs, Section, m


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


def section_chatter(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Remark 5: chattering of the gyroscopic torque, 400 Hz encoder vs 1 kHz filtered."""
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
        meas[run_id]["max_gyro_power_w"] = m(r, "max_gyro_power_w")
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
            scenario="line-2dof-chatter",
            ref="Remark 5",
            quantity="HF gyro torque RMS: 400 Hz encoder / exact / 1 kHz filtered",
            thesis=None,
            ours=None,
            unit="N m",
            note=f"Measurement is the cause: 400 Hz unfiltered is "
            f"{c['gyro_hf_rms_nm'] / max(f['gyro_hf_rms_nm'], 1e-12):.1f}× the 1 kHz filtered "
            f"level and {c['gyro_hf_rms_nm'] / max(e['gyro_hf_rms_nm'], 1e-12):.0f}× the "
            "exact-velocity run. Ours stays bounded (the thesis saw unstable chattering "
            "on hardware, where the motor and structure add dynamics we do not model).",
            thesis_text="chattering / — / none",
            ours_text=" / ".join(f"{m['gyro_hf_rms_nm']:.3f}" for m in (c, e, f)),
        ),
        Row(
            scenario="line-2dof-chatter",
            ref="Remark 5",
            quantity="gyro torque sign changes per second (joint 1, moving)",
            thesis=None,
            ours=None,
            unit="1/s",
            note="",
            thesis_text="chattering / — / none",
            ours_text=" / ".join(f"{m['gyro_sign_changes_per_s']:.0f}" for m in (c, e, f)),
        ),
        Row(
            scenario="line-2dof-chatter",
            ref="Remark 5",
            quantity="max |gyroscopic power| (zero for an ideal gyroscopic force)",
            thesis=None,
            ours=None,
            unit="W",
            note="Encoder differentiation noise, latency and the hold make the gyroscopic force "
            "do work.",
            thesis_text="energy-conserving property broken",
            ours_text=" / ".join(f"{m['max_gyro_power_w']:.3f}" for m in (c, e, f)),
        ),
    ]
    body = prose.text("line-2dof-chatter")
    return Section(
        "chatter",
        "Gyroscopic chattering at k^g = 200 (400 Hz, unfiltered velocity)",
        "Remark 5",
        body,
        rows,
        [("chatter.png", "Remark 5: joint-1 gyroscopic torque.")],
    )
