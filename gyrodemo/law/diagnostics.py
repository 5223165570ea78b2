"""What the law is doing, for drawing and energy plots: arrows and potentials.

The arrows at the end effector and the artificial potentials, as functions of a
:class:`~gyrodemo.law.control.Controller`, kept out of it so the law stays the law.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from gyrodemo import measures
from gyrodemo.law import kernels
from gyrodemo.law.control import Controller
from gyrodemo.orientations.base import Potential
from gyrodemo.orientations.shape import shaped_potential
from gyrodemo.paths.base import moves_goal

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def task_forces(ctrl: Controller, q: np.ndarray, v: np.ndarray) -> dict[str, np.ndarray]:
    """World-frame 3-vectors at the end effector, for drawing arrows, with the law at (q, q̇).

    Evaluates the task law at (q, v) like :meth:`Controller.torque` (and so updates
    ``ctrl.last``), then reads the arrows as :func:`step_forces` does. The app draws
    :func:`step_forces` of the simulator's own last control step instead.

    Raises:
        ValueError: ``q`` or ``v`` has the wrong shape or is not finite.

    """
    q, v = ctrl.checked_state(q, v)
    if not ctrl.joint_law:
        ctrl.compute(q, v)
    return step_forces(ctrl, v, q)


def step_forces(ctrl: Controller, v: np.ndarray, q: np.ndarray) -> dict[str, np.ndarray]:
    """The arrows of the law's last evaluation (``ctrl.step``), without evaluating it again.

    Keys: velocity (ẋ = J q̇), v_bar (desired velocity), ape (APE force), gyro (gyroscopic
    force) and damping (the EEF force whose Jᵀ-image best matches −C_d q̇, least squares),
    world-frame 3-vectors. The forces are those the last control step computed (and the
    plant holds); ẋ and damping are drawn for the joint velocity ``v`` with that step's
    Jacobian. Planar arms get z = 0; the θ part of the planar pose task is left out.

    Args:
        ctrl: The controller whose last control step is drawn.
        v: The joint velocity (nv,) to draw ẋ and the damping force for.
        q: The configuration (nq,): the joint law, which has no task step, takes its
            Jacobian there (a kinematics pass); the task law reads its step's.

    """
    out: dict[str, np.ndarray] = {}
    if ctrl.joint_law:
        model, data = ctrl.model, ctrl.aux_data
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        J = pin.getFrameJacobian(model, data, ctrl.frame_id, _LWA)
        zero = np.zeros(3)
        out.update(velocity=J[:3] @ v, v_bar=zero, ape=zero, gyro=zero.copy())
    else:
        step = ctrl.step
        J = ctrl.jacobian
        vb = step.v_bar.copy()
        if ctrl.planar_pose:
            vb[2] = 0.0
        W = step.wrench
        out.update(
            velocity=J[:3] @ v,
            v_bar=vb,
            ape=W[kernels.W_APE_POSITION, :3].copy(),
            gyro=W[kernels.W_GYRO_POSITION, :3].copy(),
        )
    out["damping"] = np.linalg.lstsq(J[:3].T, -ctrl.C_d * v, rcond=None)[0]
    return out


def step_ape_power(ctrl: Controller, v: np.ndarray) -> float:
    """q̇ᵀ τ_APE: the power of the last control step's APE torques at joint velocity ``v`` (W).

    τ_APE = Jᵀ (W_APE,p + W_APE,o), the wrenches and Jacobian that step computed (the
    torque the plant holds until the next control step), without evaluating the law again.
    Zero for the joint law (no potential). At the state the step measured it is −dÛ/dt.
    """
    if ctrl.joint_law:
        return 0.0
    W = ctrl.step.wrench
    wrench = W[kernels.W_APE_POSITION] + W[kernels.W_APE_ORIENTATION]
    return float((ctrl.jacobian @ np.asarray(v, dtype=float)) @ wrench)


def ape_potentials(ctrl: Controller, x: np.ndarray, R: np.ndarray) -> tuple[float, float]:
    """(Û_p, Û_o) of an end-effector pose: the artificial potential energies (J).

    Û_p = Σᵢ U(eᵢ; Kᵢ, λ) over the task error e, with U the APE shape's; for the planar
    pose task the θ term is Û_o. Otherwise Û_o is the orientation mode's.
    """
    p = ctrl.task_point(x, R)
    path = ctrl.path
    goal = path.target() if moves_goal(path) else ctrl.goal_task
    e = [g - c for g, c in zip(goal, p)]
    terms = [ctrl.ape.potential(ei, k, ctrl.lam) for k, ei in zip(ctrl.K, e)]
    repel = float(obstacle_potential(ctrl, np.asarray(p, dtype=float)[None])[0])
    if ctrl.planar_pose:
        return float(terms[0] + terms[1]) + repel, float(terms[2])
    return float(sum(terms)) + repel, float(orientation_potential(ctrl, R))


def ape_potential_series(ctrl: Controller, x: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Û = Û_p + Û_o of every pose of a run at once (J): x (N, 3), R (N, 3, 3).

    The same sums as :func:`ape_potentials`, one array operation per term instead of a
    Python loop over the samples.
    """
    x, R = np.asarray(x, dtype=float), np.asarray(R, dtype=float)
    dim = ctrl.dim
    if ctrl.planar_pose:
        theta = measures.wrap_angle(np.arctan2(R[:, 1, 0], R[:, 0, 0]), ctrl.goal_theta)
        p = np.column_stack([x[:, :2], theta])
    else:
        p = x[:, :dim]
    path = ctrl.path
    goal = path.targets(p) if moves_goal(path) else np.asarray(ctrl.goal_task, dtype=float)[None]
    e = goal - p
    total = np.zeros(len(x))
    for i, k in enumerate(ctrl.K):
        total += ctrl.ape.potential(e[:, i], k, ctrl.lam)
    return total + obstacle_potential(ctrl, p) + orientation_potential(ctrl, R)


def obstacle_potential(ctrl: Controller, points: np.ndarray) -> np.ndarray:
    """The obstacle's repelling potential ½ k_r (m_r − d)² (d < m_r) at task points (J).

    Args:
        ctrl: The controller (its obstacle and repelling gains).
        points: Task points (N, dim); their position coordinates are measured.

    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    if ctrl.obstacle is None:
        return np.zeros(len(points))
    clearance = obstacle_clearance(ctrl, points)
    k_repel, margin = ctrl.repel
    return np.where(clearance < margin, 0.5 * k_repel * (margin - clearance) ** 2, 0.0)


def obstacle_clearance(ctrl: Controller, points: np.ndarray) -> np.ndarray:
    """Distance (m) of task points (N, dim) from the obstacle's surface (inf without one)."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    if ctrl.obstacle is None:
        return np.full(len(points), np.inf)
    *center, radius = ctrl.obstacle
    n = len(center)
    return np.linalg.norm(points[:, :n] - np.asarray(center), axis=1) - radius


def orientation_potential(ctrl: Controller, R: np.ndarray) -> Potential:
    """Û_o of a rotation (3, 3), or of each of a stack (N, 3, 3), in the law's shape (J)."""
    quadratic = ctrl.mode.potential(R, ctrl.orientation_goal, ctrl.gamma)
    return shaped_potential(ctrl.orientation_ape, quadratic, ctrl.gamma, ctrl.lam_o)


def potential(ctrl: Controller, q: np.ndarray) -> float:
    """Û(q) = Û_p + Û_o at a configuration (J)."""
    data = ctrl.aux_data
    pin.framesForwardKinematics(ctrl.model, data, np.asarray(q, dtype=float))
    oMf = data.oMf[ctrl.frame_id]
    return sum(ape_potentials(ctrl, oMf.translation, oMf.rotation))


def term_powers(ctrl: Controller, q: np.ndarray, v: np.ndarray) -> dict[str, float]:
    """The power q̇ᵀτ of each term of the law at (q, q̇) (W), by the names of ``torque``.

    The energy budget term by term: the APE terms' power is −dÛ/dt (they are the
    potential's forces), damping's is ≤ 0, the gyroscopic terms' is 0 (they do no work),
    gravity compensation's cancels gravity's. Evaluates the law like ``torque``.

    Raises:
        ValueError: ``q`` or ``v`` has the wrong shape or is not finite.

    """
    _, terms = ctrl.torque(q, v)
    v = np.asarray(v, dtype=float)
    return {name: float(v @ tau) for name, tau in terms.items()}
