"""What a demo needs of an arm it was not written for: its size, a start, a goal, gains.

An arm from a URDF comes with no demo: these functions derive one from the arm itself, the
way the shipped presets for other arms were made. The goal is a pose the arm can take
with its tool axis as at the start (a "cup held upright" moved along a line), found from
the start by turning the base and the elbow and then righting the tool; the gains are
the UR5 demo's, scaled by the arm's mass and reach so the motion takes about as long.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

GOAL_TURN_RAD = ((0, 0.5), (2, 0.5))
"""(joint, angle) turned from the start to find the goal: the base and the elbow."""

REFERENCE_MASS_KG = 16.99
"""The UR5's moving mass, for which the demo's gains were tuned (``ur5-gyro-axis``)."""
REFERENCE_REACH_M = 1.329
"""The UR5's chain length at its home pose (:func:`chain_length`)."""
REFERENCE_GAINS = {"K_p": 30.0, "gamma": 3.0, "C_d": 1.0, "k_pg": 100.0, "k_og": 33.0}
"""``ur5-gyro-axis``'s gains: position stiffness, axis stiffness, damping, gyroscopic."""


@dataclasses.dataclass(frozen=True)
class ArmSize:
    """How big an arm is, for scaling a demo to it."""

    mass_kg: float
    """Mass of every moving link."""
    reach_m: float
    """Length of the chain from the base through every joint to the tool, at home."""


def chain_length(model: pin.Model, q: np.ndarray, frame_id: int) -> float:
    """Length of the polyline base → each joint → the frame at ``q``, metres."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    points = [np.zeros(3)] + [data.oMi[i].translation for i in range(1, model.njoints)]
    points.append(data.oMf[frame_id].translation)
    return float(sum(np.linalg.norm(b - a) for a, b in zip(points, points[1:])))


def arm_size(model: pin.Model, q: np.ndarray, frame_id: int) -> ArmSize:
    """The arm's moving mass and its reach at ``q``."""
    mass = float(sum(model.inertias[i].mass for i in range(1, model.njoints)))
    return ArmSize(mass, chain_length(model, q, frame_id))


def start_within_limits(model: pin.Model, q: np.ndarray | None) -> np.ndarray:
    """A start pose inside the joint limits: ``q`` if given, else zero moved into them."""
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    if q is not None:
        return np.asarray(q, dtype=float)
    neutral = pin.neutral(model)
    middle = np.where(np.isfinite(lower + upper), 0.5 * (lower + upper), 0.0)
    inside = (neutral >= lower) & (neutral <= upper)
    return np.where(inside, neutral, middle)


def goal_keeping_axis(
    model: pin.Model, q_start: np.ndarray, frame_id: int, iterations: int = 50
) -> tuple[np.ndarray, np.ndarray]:
    """A goal configuration whose tool z axis is the start's, and the tool's position there.

    From ``q_start`` the joints of :data:`GOAL_TURN_RAD` are turned (those the arm has),
    then the other joints right the tool, by least squares, until its z axis is again the
    start's; every step stays inside the joint limits.

    Returns:
        (goal configuration, goal position of the frame).

    """
    data = model.createData()
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit

    def axis(q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[frame_id].rotation[:, 2].copy()

    wanted = axis(q_start)
    q = q_start.astype(float).copy()
    turned = [joint for joint, _ in GOAL_TURN_RAD if joint < model.nq]
    for joint, angle in GOAL_TURN_RAD:
        if joint < model.nq:
            q[joint] += angle
    q = np.clip(q, lower, upper)
    righting = np.ones(model.nv, dtype=bool)  # the other joints right the tool
    righting[turned] = False
    for _ in range(iterations):
        a = axis(q)
        error = a - wanted
        if np.linalg.norm(error) < 1e-10:
            break
        jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.WORLD)[3:]
        axis_rate = -pin.skew(a) @ jacobian  # d a / d q: the axis turns with ω, a' = ω × a
        step = np.zeros(model.nv)
        step[righting] = np.linalg.pinv(axis_rate[:, righting]) @ error
        q = np.clip(q - step, lower, upper)
    pin.framesForwardKinematics(model, data, q)
    return q, data.oMf[frame_id].translation.copy()


def scaled_gains(size: ArmSize) -> dict[str, float]:
    """The demo's gains for an arm of ``size``: the UR5's, scaled by mass and reach.

    A stiffness in N/m scales with the mass (the same natural frequency), the damping
    and the axis gains (torques, N·m) with mass × reach², the position gyroscopic gain
    (N·s²/m²) with mass / reach.
    """
    m = size.mass_kg / REFERENCE_MASS_KG
    length = size.reach_m / REFERENCE_REACH_M
    g = REFERENCE_GAINS
    return {
        "K_p": g["K_p"] * m,
        "gamma": g["gamma"] * m * length**2,
        "C_d": g["C_d"] * m * length**2,
        "k_pg": g["k_pg"] * m / length,
        "k_og": g["k_og"] * m * length**2,
    }
