"""Figures in the thesis's manner, drawn with matplotlib (Agg backend, no display needed).

Planar runs show the end-effector path with the start (×), the goal (○) and the desired
path (dashed); sweeps overlay a family of paths; WAM runs show the 3-D path beside the
orientation error or tilt over time, each with its k^g = 0 twin. Every function writes one
PNG and returns nothing.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.backend_bases import FigureCanvasBase  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from gyrodemo import measures  # noqa: E402
from gyrodemo.law.control import Controller  # noqa: E402
from gyrodemo.preset_changes import changes_line  # noqa: E402
from gyrodemo.robots import Robot, load_robot  # noqa: E402
from gyrodemo.simulation import Result  # noqa: E402

Labeled = Sequence[tuple[str, Result]]
"""(legend label, run) pairs."""

_DPI = 110


@lru_cache(maxsize=8)
def _robot(name: str) -> Robot:
    return load_robot(name)


def desired_path(res: Result) -> np.ndarray | None:
    """Points of the run's desired path in task coordinates (n, dim), or None."""
    sc = res.scenario
    if sc.law == "joint":
        return None
    path = Controller(_robot(sc.robot), sc).path
    return path.polyline(200) if path.steers else None


def figure_formats() -> tuple[str, ...]:
    """File suffixes a figure can be saved as (``.png``, ``.pdf``, ``.svg``, ...)."""
    return tuple(sorted(f".{ext}" for ext in FigureCanvasBase.get_supported_filetypes()))


def _save(fig: Figure, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=_DPI, bbox_inches="tight")
    plt.close(fig)


def _planar_axes(ax: Axes, title: str) -> None:
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x₁ (m)")
    ax.set_ylabel("x₂ (m)")
    ax.grid(True, alpha=0.3)
    ax.set_title(title, fontsize=10)


def draw_planar(ax: Axes, runs: Labeled, title: str = "", desired: bool = True) -> None:
    """Overlay planar EEF paths with start ×, goal ○ and each run's desired path."""
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(runs), 1)))
    drawn: set[tuple[float, ...]] = set()
    for (label, res), color in zip(runs, colors):
        ax.plot(res.x[:, 0], res.x[:, 1], color=color, lw=1.6, label=label)
        ax.plot(*res.x[0, :2], "x", color="k", ms=9, mew=2)
        ax.plot(*res.goal[:2], "o", color="k", mfc="none", ms=9, mew=1.5)
        line = desired_path(res) if desired else None
        key = tuple(np.round(np.ravel(line), 4)) if line is not None else ()
        if line is not None and key not in drawn:
            drawn.add(key)
            ax.plot(line[:, 0], line[:, 1], "--", color="0.45", lw=1.0)
    ax.plot([], [], "--", color="0.45", lw=1.0, label="desired path")
    ax.legend(fontsize=8, loc="best")
    _planar_axes(ax, title)


def plot_planar(runs: Labeled, path: Path, title: str = "") -> None:
    """One planar panel: a family of paths (a sweep, or a run beside its twin)."""
    fig, ax = plt.subplots(figsize=(5.2, 5.0))
    draw_planar(ax, runs, title)
    _save(fig, path)


def plot_side_by_side(left: Labeled, right: Labeled, titles: tuple[str, str], path: Path) -> None:
    """Two planar panels, as the thesis's (a)/(b) figures: baseline left, gyroscopic right."""
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.8))
    draw_planar(axes[0], left, titles[0])
    draw_planar(axes[1], right, titles[1])
    fig.canvas.draw()  # settle each panel's limits, then give both the union
    x0 = min(a.get_xlim()[0] for a in axes)
    x1 = max(a.get_xlim()[1] for a in axes)
    y0 = min(a.get_ylim()[0] for a in axes)
    y1 = max(a.get_ylim()[1] for a in axes)
    for ax in axes:
        ax.set_aspect("equal", adjustable="box")  # keep both limits, shrink the box
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    _save(fig, path)


def _error_series(res: Result, quantity: str) -> np.ndarray:
    """Orientation APE per unit γ ('ape') or tilt of the EEF z axis in degrees ('tilt')."""
    ctrl = Controller(_robot(res.scenario.robot), res.scenario)
    if quantity == "ape":
        return measures.orientation_ape(res.R, ctrl.R_goal)
    axis = ctrl.mode.frame(ctrl.orientation_goal)[:, 2]  # ā, or R̄'s z axis
    return measures.tilt_deg(res.R[:, :, 2], axis)


def plot_wam(gyro: Result, twin: Result, quantity: str, path: Path, title: str = "") -> None:
    """3-D EEF paths of a WAM run and its k^g = 0 twin, beside the orientation error over time.

    Args:
        gyro: The run with gyroscopic forces.
        twin: Its k^g = 0 twin.
        quantity: 'ape' (½ tr(I − R̄ᵀR)) or 'tilt' (angle of the EEF z axis from ā, deg).
        path: Output PNG.
        title: Figure title.

    """
    fig = plt.figure(figsize=(11.0, 4.6))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    for res, label, color in ((twin, "k^g = 0", "tab:red"), (gyro, "gyroscopic", "tab:blue")):
        ax3.plot(res.x[:, 0], res.x[:, 1], res.x[:, 2], color=color, lw=1.6, label=label)
    line = desired_path(gyro)
    if line is not None:
        ax3.plot(
            line[:, 0], line[:, 1], line[:, 2], "--", color="0.4", lw=1.0, label="desired path"
        )
    ax3.scatter(*gyro.x[0], marker="x", color="k", s=50)
    ax3.scatter(*gyro.goal[:3], marker="o", facecolors="none", edgecolors="k", s=60)
    ax3.set_xlabel("x (m)")
    ax3.set_ylabel("y (m)")
    ax3.set_zlabel("z (m)")
    ax3.legend(fontsize=8, loc="upper left")
    ax3.set_title("end-effector path", fontsize=10)
    ax = fig.add_subplot(1, 2, 2)
    for res, label, color in ((twin, "k^g = 0", "tab:red"), (gyro, "gyroscopic", "tab:blue")):
        ax.plot(res.t, _error_series(res, quantity), color=color, lw=1.4, label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("orientation APE" if quantity == "ape" else "tilt of the z axis (deg)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("orientation error" if quantity == "ape" else "tilt", fontsize=10)
    fig.suptitle(title, fontsize=11)
    _save(fig, path)


def plot_wam_sweep(runs: Labeled, path: Path, title: str = "") -> None:
    """A k^g sweep of 3-D WAM paths with the desired line (Figs 3.11/3.12)."""
    fig = plt.figure(figsize=(6.0, 5.2))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(runs), 1)))
    for (label, res), color in zip(runs, colors):
        ax.plot(res.x[:, 0], res.x[:, 1], res.x[:, 2], color=color, lw=1.5, label=label)
    first = runs[0][1]
    line = desired_path(first)
    if line is not None:
        ax.plot(line[:, 0], line[:, 1], line[:, 2], "--", color="0.4", lw=1.0, label="desired path")
    ax.scatter(*first.x[0], marker="x", color="k", s=50)
    ax.scatter(*first.goal[:3], marker="o", facecolors="none", edgecolors="k", s=60)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    _save(fig, path)


def plot_series(
    series: Sequence[tuple[str, np.ndarray, np.ndarray]], ylabel: str, path: Path, title: str = ""
) -> None:
    """Curves y(t) from (label, t, y) triples on one axis."""
    fig, ax = plt.subplots(figsize=(7.0, 3.6))
    for label, t, y in series:
        ax.plot(t, y, lw=1.1, label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    _save(fig, path)


def plot_band(
    gains: Sequence[float],
    ours: Sequence[tuple[float, float]],
    thesis: Sequence[tuple[float, float]],
    fit_c: float,
    path: Path,
) -> None:
    """Table A.1: the band of θ after settling against k_g, ours and the thesis's, with c/k_g.

    Args:
        gains: k_g values.
        ours: (θ_min, θ_max) of our runs (deg).
        thesis: (θ_min, θ_max) of Table A.1 (deg).
        fit_c: Least-squares c of the half-band ≈ c / k_g (deg), ours.
        path: Output PNG.

    """
    k = np.asarray(gains, dtype=float)
    o, th = np.asarray(ours), np.asarray(thesis)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.vlines(k * 0.97, o[:, 0], o[:, 1], color="tab:blue", lw=4, label="ours: θ band")
    ax.vlines(k * 1.03, th[:, 0], th[:, 1], color="tab:orange", lw=4, label="thesis Table A.1")
    kk = np.geomspace(k.min() * 0.8, k.max() * 1.2, 100)
    ax.plot(kk, fit_c / kk, "--", color="tab:blue", lw=1, label=f"fit ±{fit_c:.2f}°/k_g")
    ax.plot(kk, -fit_c / kk, "--", color="tab:blue", lw=1)
    c_th = float(np.sum(np.abs(th).max(axis=1) / k) / np.sum(1.0 / k**2))
    ax.plot(kk, c_th / kk, ":", color="tab:orange", lw=1, label=f"thesis fit ±{c_th:.2f}°/k_g")
    ax.plot(kk, -c_th / kk, ":", color="tab:orange", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("k_g")
    ax.set_ylabel("θ = angle(q̇, q̄) after settling (deg)")
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("Joint-space gyroscopic law (A.1): band of θ vs k_g", fontsize=10)
    _save(fig, path)


def plot_result(res: Result, path: Path, changed: str | None = None) -> None:
    """Overview of one run (``gyrodemo run S --plot f.png``): path and errors over time.

    Planar arms get the planar path (start ×, goal ○, desired path); others the 3-D path.
    The right panel shows the distance to the goal, and the orientation error if the run
    controls orientation. The title says what the run changed from its preset, if
    anything: ``changed`` (default: :func:`gyrodemo.preset_changes.changes_line` of the
    run's scenario).

    Raises:
        ValueError: The run has no samples (it diverged at its first step).

    """
    if res.t.size == 0:
        raise ValueError("the run has no samples to plot")
    planar = _robot(res.scenario.robot).planar
    fig = plt.figure(figsize=(11.0, 4.6))
    if planar:
        draw_planar(fig.add_subplot(1, 2, 1), [(res.scenario.name, res)], "end-effector path")
    else:
        ax3 = fig.add_subplot(1, 2, 1, projection="3d")
        ax3.plot(res.x[:, 0], res.x[:, 1], res.x[:, 2], lw=1.5, label=res.scenario.name)
        line = desired_path(res)
        if line is not None:
            ax3.plot(line[:, 0], line[:, 1], line[:, 2], "--", color="0.4", label="desired path")
        ax3.scatter(*res.x[0], marker="x", color="k", s=50)
        ax3.scatter(*res.goal[:3], marker="o", facecolors="none", edgecolors="k", s=60)
        ax3.legend(fontsize=8)
        ax3.set_title("end-effector path", fontsize=10)
    ax = fig.add_subplot(1, 2, 2)
    if res.scenario.law == "joint":
        ax.plot(res.t, measures.signed_angle_deg(res.v, np.asarray(res.scenario.q_bar)), lw=1.0)
        ax.set_ylabel("θ = angle(q̇, q̄) (deg)")
    else:
        dim = 2 if planar else 3
        ax.plot(res.t, np.linalg.norm(res.x[:, :dim] - res.goal[:dim], axis=1), label="|x − x̄| (m)")
        ctrl = Controller(_robot(res.scenario.robot), res.scenario)
        if ctrl.mode.goal_kind != "none":
            theta = res.p[:, 2] if ctrl.planar_pose else np.full(len(res.t), np.nan)
            error = ctrl.mode.error_deg(res.R, theta, ctrl.orientation_goal)
            ax.plot(res.t, error, label=f"{ctrl.mode.kind} orientation error (deg)")
        ax.legend(fontsize=8)
    ax.set_xlabel("t (s)")
    ax.grid(True, alpha=0.3)
    title = f"{res.scenario.name}: {res.scenario.description}"
    changed = changes_line(res.scenario) if changed is None else changed
    if changed:
        title += "\n" + textwrap.shorten(f"changed from the preset: {changed}", 160)
    fig.suptitle(title, fontsize=10)
    _save(fig, path)
