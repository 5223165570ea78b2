"""Beyond the thesis (Ch. 5): writing a word with multi-segment paths, waypoint by waypoint.

The thesis cites MPC writing "hello" in 20 s. The runs: the WAM7 and the 3-DoF arm write
"hello" (x-height 5 cm, ascenders 10 cm) with the strokes path, beside their k^g = 0 twins,
and the WAM's time-versus-error trade-off over the joint damping.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gyrodemo.law.control import Controller  # noqa: E402
from gyrodemo.paths.strokes import StrokesPath, plane_axes  # noqa: E402
from gyrodemo.robots import load_robot  # noqa: E402
from gyrodemo.simulation import Result  # noqa: E402
from gyrodemo.studies.report import prose  # noqa: E402
from gyrodemo.studies.report.rows import Extra, Row, Runs, Section, m  # noqa: E402
from gyrodemo.studies.report.sweeps import WRITE_C_D_SWEEP  # noqa: E402

WAM, PLANAR = "write-hello", "write-planar-hello"
"""The run ids: "hello" on the WAM7 and on the 3-DoF arm (each with a ``-kg0`` twin)."""


def _in_plane(res: Result) -> tuple[StrokesPath, np.ndarray, np.ndarray]:
    """The run's path and the pen's (u, v) in its writing plane (m) up to the finish."""
    robot = load_robot(res.scenario.robot)
    path = Controller(robot, res.scenario).path
    assert isinstance(path, StrokesPath)
    goal = np.zeros(3)
    goal[: len(res.goal)] = res.goal
    right, up, _ = plane_axes(goal, robot.planar)
    pen = np.zeros((len(res.p), 3))
    pen[:, : path.dim] = res.p[:, : path.dim]
    finish = m(res, "time_s")
    keep = res.t <= (finish if np.isfinite(finish) else res.t[-1])
    active = path.active_series(res.p[:, : path.dim])
    inked = path.ink()[active] & keep
    rel = pen - goal
    return path, np.where(inked, rel @ right, np.nan), np.where(inked, rel @ up, np.nan)


def _draw(ax: plt.Axes, res: Result, title: str) -> None:
    path, u, v = _in_plane(res)
    goal = np.zeros(3)
    goal[: len(res.goal)] = res.goal
    right, up, _ = plane_axes(goal, load_robot(res.scenario.robot).planar)
    for stroke in path.strokes():
        s3 = np.zeros((len(stroke), 3))
        s3[:, : stroke.shape[1]] = stroke
        ax.plot(100 * (s3 - goal) @ right, 100 * (s3 - goal) @ up, color="0.75", lw=4)
    ax.plot(100 * u, 100 * v, color="tab:blue", lw=1.2)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("cm")


def section_writing(runs: Runs, fig_dir: Path, extra: Extra) -> Section:
    """Ch. 5's drawing and writing: "hello" on both arms, and the trade-off on the WAM."""
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 5.4))
    for row, run_id in enumerate((WAM, PLANAR)):
        for col, rid in enumerate((run_id, f"{run_id}-kg0")):
            res = runs[rid]
            label = "k^g = 0" if col else f"k_p^g = {res.scenario.k_pg:g}"
            _draw(
                axes[row][col],
                res,
                f"{res.scenario.robot}, {label}: {m(res, 'time_s'):.1f} s, "
                f"max {100 * m(res, 'max_contour_error_m'):.2f} cm, "
                f"{100 * m(res, 'ink_coverage'):.0f} % inked",
            )
    fig.tight_layout()
    fig.savefig(fig_dir / "write-hello.png", dpi=110)
    plt.close(fig)
    sweep = [runs[f"{WAM}/C_d={c:g}"] for c in WRITE_C_D_SWEEP]
    fig, ax = plt.subplots(figsize=(6.0, 3.8))
    times = [m(r, "time_s") for r in sweep]
    errors = [100 * m(r, "max_contour_error_m") for r in sweep]
    ax.plot(times, errors, "o-", color="tab:blue", label="max contour error")
    ax.plot(
        times,
        [100 * m(r, "rms_contour_error_m") for r in sweep],
        "s--",
        color="tab:green",
        label="RMS",
    )
    for c, t, e in zip(WRITE_C_D_SWEEP, times, errors):
        ax.annotate(f"C_d={c:g}", (t, e), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
    ax.axvline(10.0, color="0.5", lw=0.8, ls=":")
    ax.set_xlabel("time to write hello (s)")
    ax.set_ylabel("contour error (cm)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("WAM7: time against error over the joint damping C_d", fontsize=10)
    fig.savefig(fig_dir / "write-hello-tradeoff.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    rows = []
    for run_id in (WAM, PLANAR):
        g, z = runs[run_id], runs[f"{run_id}-kg0"]
        rows.append(
            Row(
                scenario=run_id,
                ref="Ch. 5; MPC writes hello in 20 s",
                quantity="time; max, RMS contour error (cm); ink covered; k^g = 0 in brackets",
                thesis=None,
                ours=None,
                thesis_text="proposed, not built",
                ours_text=(
                    f"{m(g, 'time_s'):.2f} s; {100 * m(g, 'max_contour_error_m'):.2f}, "
                    f"{100 * m(g, 'rms_contour_error_m'):.2f}; {100 * m(g, 'ink_coverage'):.0f} % "
                    f"({m(z, 'time_s'):.2f} s; {100 * m(z, 'max_contour_error_m'):.2f}, "
                    f"{100 * m(z, 'rms_contour_error_m'):.2f}; {100 * m(z, 'ink_coverage'):.0f} %)"
                ),
                note=(
                    f"Pen-up moves: max {100 * m(g, 'max_travel_error_m'):.2f} cm off their "
                    f"line. Switch work {m(g, 'switch_work_j'):.2f} J; energy net of it rises "
                    f"{m(g, 'energy_increase_j'):.1g} J."
                ),
            )
        )
    body = prose.text(
        "write-hello",
        time=m(runs[WAM], "time_s"),
        max=100 * m(runs[WAM], "max_contour_error_m"),
        rms=100 * m(runs[WAM], "rms_contour_error_m"),
        cover=100 * m(runs[WAM], "ink_coverage"),
        cover0=100 * m(runs[f"{WAM}-kg0"], "ink_coverage"),
    )
    return Section(
        "write-hello",
        "Writing with multi-segment paths",
        "Ch. 5",
        body,
        rows,
        [
            (
                "write-hello.png",
                "hello on the WAM7 (top) and the 3-DoF arm, with and without k^g; grey: the "
                "strokes, blue: the ink.",
            ),
            (
                "write-hello-tradeoff.png",
                "The WAM7's time to write against its contour error as C_d varies.",
            ),
        ],
        beyond=True,
    )
