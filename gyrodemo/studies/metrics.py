"""Scalar measures of a run, each named with its unit (`max_path_deviation_m`, ...)."""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from gyrodemo.law.control import Controller
from gyrodemo.law.diagnostics import obstacle_clearance
from gyrodemo.measures import (
    energy_increase,
    signed_angle_deg,
)
from gyrodemo.paths.base import moves_goal
from gyrodemo.scenario_fields import Scenario
from gyrodemo.studies.waypoint_metrics import waypoint_metrics


class Run(Protocol):
    """The samples of a run that :func:`compute_metrics` reads.

    :class:`gyrodemo.simulation.Result` is one; naming the fields here keeps this module
    below the simulation (which calls it) in the import graph.
    """

    scenario: Scenario
    """The scenario that ran."""
    t: np.ndarray
    """Sample times [s], (N,)."""
    v: np.ndarray
    """Joint velocities [rad/s or m/s], (N, nv)."""
    tau: np.ndarray
    """Applied joint torques [N m], (N, nv)."""
    x: np.ndarray
    """EEF positions in the world [m], (N, 3)."""
    R: np.ndarray
    """EEF rotations, (N, 3, 3)."""
    p: np.ndarray
    """Task points, (N, dim): (x, y), (x, y, z) [m] or (x, y [m], θ [rad])."""
    gyro_power_w: np.ndarray
    """q̇ᵀ τ_g [W], (N,)."""
    energy_j: np.ndarray
    """V = T + Û [J], (N,)."""
    anchor: np.ndarray
    """Start of the desired path (a task point)."""


def compute_metrics(res: Run, ctrl: Controller) -> dict[str, float]:
    """Every metric that applies to the run's law, path and orientation mode."""
    sc = res.scenario
    m: dict[str, float] = {"duration_s": float(res.t[-1]) if res.t.size else 0.0}
    if res.t.size == 0:
        return m
    dim_pos = 2 if ctrl.robot.planar else 3
    pos = res.x[:, :dim_pos]
    goal_pos = np.asarray(ctrl.goal_position, dtype=float)
    err = np.linalg.norm(pos - goal_pos, axis=1)
    m["final_position_error_m"] = float(err[-1])
    m["max_abs_torque_nm"] = float(np.max(np.abs(res.tau)))
    m["max_gyro_power_w"] = float(np.max(np.abs(res.gyro_power_w)))
    m["energy_increase_j"] = energy_increase(res.energy_j)
    m["initial_energy_j"] = float(res.energy_j[0])
    m["path_length_m"] = float(np.sum(np.linalg.norm(np.diff(pos, axis=0), axis=1)))
    reached = np.nonzero(err < sc.goal_tolerance_m)[0]
    m["time_to_goal_s"] = float(res.t[reached[0]]) if reached.size else math.nan
    if ctrl.joint_law:
        theta = signed_angle_deg(res.v, np.asarray(ctrl.q_bar))
        tail = res.t >= res.t[-1] * 0.75
        m["theta_min_deg"] = float(np.min(theta[tail]))
        m["theta_max_deg"] = float(np.max(theta[tail]))
        m["theta_band_deg"] = float(np.max(np.abs(theta[tail])))
        return m
    path = ctrl.path
    desired = path.desired_length(dim_pos)
    if desired is not None:
        m["path_length_desired_m"] = desired
    m[path.deviation_metric] = float(np.max(path.deviation(res.p[:, :dim_pos])))
    theta = res.p[:, 2] if ctrl.planar_pose else np.full(len(res.t), np.nan)
    spatial = not ctrl.robot.planar
    m.update(ctrl.mode.metrics(res.R, theta, ctrl.orientation_goal, spatial=spatial))
    if ctrl.obstacle is not None:
        m["min_clearance_m"] = float(np.min(obstacle_clearance(ctrl, res.p[:, :dim_pos])))
    if moves_goal(path):  # writing: the ink's error, the switches' work
        m.update(waypoint_metrics(res, ctrl))
    return m
