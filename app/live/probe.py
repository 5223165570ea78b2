"""What the display needs from one simulator: plot samples, arrows, the desired path.

The plot samples read what the law computed at its last control step (``ControlStep``);
nothing here evaluates the law again. The energies and the path's field still run
Pinocchio or the path through the simulator's own objects, so every function is called
only from the thread that steps it, between physics steps.
"""

from __future__ import annotations

import math

import numpy as np

import gyrodemo as gd
from gyrodemo import measures
from gyrodemo.law import diagnostics

#: Columns of a task-law plot sample row; one joint torque and then one joint velocity per
#: joint follow.
PLOT_COLUMNS: tuple[str, ...] = (
    "t",
    "dev",
    "dev_ghost",
    "orient",
    "orient_ghost",
    "T",
    "U",
    "V",
    "V_ghost",
    "p_ape",
    "p_damping",
    "p_gyro",
)
COL = {name: i for i, name in enumerate(PLOT_COLUMNS)}

#: Columns of a joint-law plot sample row (Appendix A: no goal, no path); joint torques and
#: joint velocities follow, as for the task law.
JOINT_COLUMNS: tuple[str, ...] = (
    "t",
    "theta",
    "theta_ghost",
    "band_lo",
    "band_hi",
    "T",
    "T_ghost",
    "p_gyro",
)
JOINT_COL = {name: i for i, name in enumerate(JOINT_COLUMNS)}


def columns(law: str) -> tuple[str, ...]:
    """The named columns of a plot row under ``law`` ('task' or 'joint')."""
    return JOINT_COLUMNS if law == "joint" else PLOT_COLUMNS


def row_width(law: str, nv: int) -> int:
    """Length of a plot row: the named columns, then nv torques and nv velocities."""
    return len(columns(law)) + 2 * nv


def to_world(p: np.ndarray | list[float], planar: bool) -> np.ndarray:
    """Task points (n, dim) or (dim,) to world points with z: planar arms live in z = 0."""
    arr = np.atleast_2d(np.asarray(p, dtype=float))
    if planar:
        arr = np.column_stack([arr[:, :2], np.zeros(len(arr))])
    return arr[:, :3]


def path_deviation(ctrl: gd.Controller, x: np.ndarray) -> float:
    """Distance [m] of the EEF position ``x`` from the desired path (nan: no path)."""
    path = ctrl.path
    if not path.steers:
        return math.nan
    n = 2 if ctrl.robot.planar else 3
    return float(path.deviation(np.asarray(x, dtype=float)[None, :n])[0])


def orientation_error_deg(ctrl: gd.Controller, R: np.ndarray) -> float:
    """The orientation mode's error, degrees: tilt (axis), rotation angle (full), θ (planar).

    nan when the mode has no goal.
    """
    theta = ctrl.task_point(np.zeros(3), R)[2] if ctrl.planar_pose else math.nan
    return float(ctrl.mode.error_deg(R, np.asarray(theta), ctrl.orientation_goal))


def energy(sim: gd.Simulator) -> tuple[float, float]:
    """(T, Û) of a simulator's current state [J]."""
    return sim.energies()


def direction_error_deg(sim: gd.Simulator) -> float:
    """θ: the angle of q̇ from the joint law's direction q̄, signed for 2 DoF [deg]."""
    q_bar = np.asarray(sim.controller.q_bar, dtype=float)
    return float(measures.signed_angle_deg(np.asarray(sim.v, dtype=float)[None], q_bar)[0])


def joint_plot_row(sim: gd.Simulator, ghost: gd.Simulator | None) -> list[float]:
    """One joint-law sample: θ of arm and ghost, the thesis's θ band, kinetic energies.

    Then the gyro power, the torques τ and the joint velocities q̇.
    """
    row = [math.nan] * len(JOINT_COLUMNS)
    row[JOINT_COL["t"]] = sim.t
    row[JOINT_COL["theta"]] = direction_error_deg(sim)
    row[JOINT_COL["T"]] = energy(sim)[0]
    row[JOINT_COL["p_gyro"]] = float(sim.gyro_power)
    thesis = sim.scenario.thesis  # the θ band of Table A.1, for reference
    row[JOINT_COL["band_lo"]] = float(thesis.get("theta_min_deg", math.nan))
    row[JOINT_COL["band_hi"]] = float(thesis.get("theta_max_deg", math.nan))
    if ghost is not None:
        row[JOINT_COL["theta_ghost"]] = direction_error_deg(ghost)
        row[JOINT_COL["T_ghost"]] = energy(ghost)[0]
    return row + [float(t) for t in sim.tau] + [float(w) for w in sim.v]


def plot_row(sim: gd.Simulator, ghost: gd.Simulator | None) -> list[float]:
    """One plot sample of the simulator's law (see :func:`columns`), read, not re-evaluated.

    Task law: errors of the last control step's pose, energies now, term powers (the torques
    that step computed, at the velocity now), then joint torques and velocities. Call it
    only once the law has run (``sim.controller.last`` is set).
    """
    if sim.controller.joint_law:
        return joint_plot_row(sim, ghost)
    ctrl = sim.controller
    v = sim.v
    last = ctrl.last
    assert last is not None, "plot_row reads the last control step: step the run first"
    T, U = energy(sim)
    row = [math.nan] * len(PLOT_COLUMNS)
    row[COL["t"]] = sim.t
    row[COL["dev"]] = path_deviation(ctrl, last.x)
    row[COL["orient"]] = orientation_error_deg(ctrl, last.R)
    row[COL["T"]], row[COL["U"]], row[COL["V"]] = T, U, T + U
    row[COL["p_ape"]] = diagnostics.step_ape_power(ctrl, v)
    row[COL["p_damping"]] = float(-v @ (sim.damping * v))
    row[COL["p_gyro"]] = float(sim.gyro_power)
    if ghost is not None and ghost.controller.last is not None:
        gl = ghost.controller.last
        row[COL["dev_ghost"]] = path_deviation(ghost.controller, gl.x)
        row[COL["orient_ghost"]] = orientation_error_deg(ghost.controller, gl.R)
        row[COL["V_ghost"]] = sum(energy(ghost))
    return row + [float(t) for t in sim.tau] + [float(w) for w in v]


def path_points(ctrl: gd.Controller) -> np.ndarray:
    """The desired path in the world, (n, 3); empty when there is none."""
    path = ctrl.path
    if not path.steers:
        return np.zeros((0, 3))
    pts = path.polyline()
    if pts.shape[1] == 2 and not ctrl.robot.planar:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    return to_world(pts, ctrl.robot.planar)


def field_arrows(ctrl: gd.Controller, x: np.ndarray, theta: float) -> np.ndarray:
    """Arrows of v̄ on a plane through the EEF, (N, 2, 3) start/end points in the world."""
    path = ctrl.path
    curve = path_points(ctrl)
    if len(curve) < 2:
        return np.zeros((0, 2, 3))
    planar = ctrl.robot.planar
    if np.linalg.norm(curve[0] - curve[-1]) < 1e-9:
        # a closed curve: a square grid about its centre, in its (horizontal) plane
        c = curve[:-1].mean(axis=0)
        r = float(np.max(np.linalg.norm(curve - c, axis=1))) * 1.6
        s = np.linspace(-r, r, 9)
        grid = [c + np.array([a, b, 0.0]) for a in s for b in s]
        size = 2 * r
    else:
        # an open path: a grid along its chord, from its start to its end
        a, g = curve[0], curve[-1]
        u = g - a
        length = float(np.linalg.norm(u))
        if length < 1e-6:
            return np.zeros((0, 2, 3))
        u /= length
        w = x - a - ((x - a) @ u) * u
        if planar:
            w = np.array([-u[1], u[0], 0.0])
        elif np.linalg.norm(w) < 0.02 * length:
            w = np.cross(u, [0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.cross(u, [1.0, 0.0, 0.0])
        w /= np.linalg.norm(w)
        grid = [
            a + su * length * u + sw * length * w
            for su in np.linspace(-0.1, 1.1, 9)
            for sw in np.linspace(-0.4, 0.4, 7)
        ]
        size = length
    out = []
    for p in grid:
        tp = [p[0], p[1]] + ([theta] if ctrl.planar_pose else []) if planar else list(p)
        vb = np.asarray(path(tp), dtype=float)
        vb3 = to_world(vb, planar)[0] if planar else vb[:3]
        norm = float(np.linalg.norm(vb3))
        if norm < 1e-9:
            continue
        out.append([p, p + vb3 / norm * 0.07 * size])
    return np.asarray(out).reshape(-1, 2, 3)
