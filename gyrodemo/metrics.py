"""Scalar measures of a run, each named with its unit (DESIGN.md)."""

from __future__ import annotations

import math

import numpy as np

from gyrodemo.control import Controller
from gyrodemo.fields import CircleField, LineField
from gyrodemo.simulation import Result


def energy_increase(energy: np.ndarray) -> float:
    """Largest rise of an energy signal along the run: max over t of V(t) − min_{s≤t} V(s)."""
    if energy.size == 0:
        return 0.0
    return float(np.max(energy - np.minimum.accumulate(energy)))


def signed_angle_deg(v: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Angle of each row of ``v`` from ``ref``: signed for 2-D, unsigned otherwise (deg)."""
    ref = np.asarray(ref, dtype=float)
    dots = v @ ref
    norms = np.linalg.norm(v, axis=1) * np.linalg.norm(ref)
    safe = np.where(norms > 1e-12, norms, 1.0)
    if v.shape[1] == 2:
        crosses = ref[0] * v[:, 1] - ref[1] * v[:, 0]
        ang = np.degrees(np.arctan2(crosses, dots))
    else:
        ang = np.degrees(np.arccos(np.clip(dots / safe, -1.0, 1.0)))
    return np.where(norms > 1e-12, ang, 0.0)


def compute_metrics(res: Result, ctrl: Controller) -> dict[str, float]:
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
    anchor = np.asarray(res.anchor[:dim_pos])
    if sc.path == "line" or sc.path == "none":
        line = LineField(anchor, goal_pos, sc.rho)
        m["path_length_desired_m"] = float(line.length)
        m["max_path_deviation_m"] = float(np.max(line.deviation(pos)))
    if sc.path == "circle" and isinstance(ctrl.field, CircleField):
        m["max_contour_error_m"] = float(np.max(ctrl.field.contour_error(res.p[:, :dim_pos])))
    if ctrl.planar_pose:
        theta_err = np.degrees(np.abs(res.p[:, 2] - ctrl.goal_theta))
        m["max_orientation_error_deg"] = float(np.max(theta_err))
        m["final_orientation_error_deg"] = float(theta_err[-1])
    elif sc.orientation == "full" or (sc.orientation == "none" and not ctrl.robot.planar):
        traces = np.einsum("ij,nij->n", ctrl.R_goal, res.R)
        cos_angle = np.clip((traces - 1.0) / 2.0, -1.0, 1.0)
        angle = np.degrees(np.arccos(cos_angle))
        # ½ tr(I − R̄ᵀR) = 1 − cos(angle): the orientation APE per unit γ
        ape = 0.5 * (3.0 - traces)
        m["max_orientation_ape"] = float(np.max(ape))
        m["max_orientation_error_deg"] = float(np.max(angle))
        m["final_orientation_error_deg"] = float(angle[-1])
    if sc.orientation in ("axis", "full"):
        axis = np.asarray(ctrl.goal_axis if sc.orientation == "axis" else ctrl.R_goal[:, 2])
        cos_tilt = np.clip(res.R[:, :, 2] @ axis, -1.0, 1.0)
        tilt = np.degrees(np.arccos(cos_tilt))
        m["max_tilt_deg"] = float(np.max(tilt))
        m["final_tilt_deg"] = float(tilt[-1])
    return m
