"""Link poses for drawing, from Pinocchio: the app's one source of forward kinematics.

Each visual geometry object hangs off a joint at a fixed placement, so the scene keeps
one frame per joint that carries geometry and moves only those frames each frame.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

import gyrodemo as gd
from gyrodemo.rotations import wxyz_from_matrix


class LinkPoser:
    """World poses (wxyz, position) of the joints that carry visual geometry.

    Owns its own ``pin.Data``: call it only from the thread that owns the simulation.

    Args:
        robot: The arm to pose.

    """

    def __init__(self, robot: gd.Robot):
        self.model = robot.model
        self.data = self.model.createData()
        self.joint_ids: list[int] = sorted(
            {int(g.parentJoint) for g in robot.visual_model.geometryObjects}
        )

    def poses(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint frames in the world at ``q``: wxyz (n, 4) and position (n, 3)."""
        pin.forwardKinematics(self.model, self.data, q)
        n = len(self.joint_ids)
        wxyz = np.empty((n, 4))
        pos = np.empty((n, 3))
        for k, j in enumerate(self.joint_ids):
            T_world_joint = self.data.oMi[j]
            wxyz[k] = wxyz_from_matrix(T_world_joint.rotation)
            pos[k] = T_world_joint.translation
        return wxyz, pos


class Reach(NamedTuple):
    """Where the end effector can go: a ball (spatial arms) or an annulus (planar arms)."""

    centre: np.ndarray
    """The first joint's origin in the world (3,)."""
    outer: float
    """Largest distance of the end effector from ``centre`` [m]."""
    inner: float
    """Smallest distance kept from ``centre`` [m] (planar arms: the annulus' hole)."""
    planar: bool
    """Distances are measured in the arm's plane (z of ``centre``)."""

    def clamp(self, goal: np.ndarray) -> np.ndarray:
        """``goal`` projected onto the reachable set (unchanged when inside).

        Spatial arms: onto the ball of radius ``outer``; planar arms: in their plane, onto the
        annulus ``inner`` ≤ r ≤ ``outer``. Raises ValueError for a non-finite goal.
        """
        goal = np.asarray(goal, dtype=float)
        if goal.shape != (3,) or not np.isfinite(goal).all():
            raise ValueError("the goal must be 3 finite coordinates")
        offset = goal - self.centre
        if self.planar:
            offset[2] = 0.0
        r = float(np.linalg.norm(offset))
        if r > self.outer:
            offset *= self.outer / r
        elif r < self.inner:
            offset = (offset / r if r > 1e-9 else np.array([1.0, 0.0, 0.0])) * self.inner
        out = self.centre + offset
        if self.planar:
            out[2] = goal[2]
        return out

    def bound(self) -> float:
        """Coordinates beyond this are nonsense, not a far drag (which :meth:`clamp` takes) [m]."""
        return float(np.abs(self.centre).max() + 100.0 * self.outer + 100.0)


def reach_estimate(robot: gd.Robot, samples: int = 1500, seed: int = 0) -> Reach:
    """Base point and radii of the workspace, from random configurations.

    Returns:
        The first joint's origin, the largest distance of the end effector from it over
        ``samples`` random configurations within joint limits, and an inner radius: for
        planar arms the smallest such distance, at least a quarter of the outer one (a goal
        nearer the base folds the arm onto its singular elbow), for spatial arms 0.

    """
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    pin.framesForwardKinematics(model, data, robot.q_home)
    centre = data.oMi[1].translation.copy() if model.njoints > 1 else np.zeros(3)
    radius, closest = 0.0, np.inf
    fid = robot.ee_frame_id
    for _ in range(samples):
        q = lo + (hi - lo) * rng.random(model.nq)
        pin.framesForwardKinematics(model, data, q)
        distance = float(np.linalg.norm(data.oMf[fid].translation - centre))
        radius, closest = max(radius, distance), min(closest, distance)
    inner = max(closest, 0.25 * radius) if robot.planar else 0.0
    return Reach(centre, radius, inner, robot.planar)


def follow(
    robot: gd.Robot, q0: np.ndarray, points: np.ndarray, iters: int = 40, damping: float = 0.05
) -> list[np.ndarray]:
    """Configurations that carry the end effector through ``points`` in turn, from ``q0``.

    Damped least squares on the position only, each point from the last solution, joint
    limits kept: a guess at the poses the arm passes through on its way (the controller's
    own redundancy resolution differs), for choosing where to look from.

    Args:
        robot: The arm.
        q0: Where it starts (nq,).
        points: Targets (n, 3) in the world [m].
        iters: Newton steps per point at most.
        damping: Damping of the least-squares step [m].

    Returns:
        One configuration (nq,) per point.

    """
    model = robot.model
    data = model.createData()
    fid = robot.ee_frame_id
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    q = np.asarray(q0, dtype=float).copy()
    out = []
    for p in np.asarray(points, dtype=float).reshape(-1, 3):
        for _ in range(iters):
            pin.framesForwardKinematics(model, data, q)
            err = p - data.oMf[fid].translation
            if float(np.linalg.norm(err)) < 1e-3:
                break
            J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            step = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(3), err)
            q = np.clip(pin.integrate(model, q, step), lo, hi)
        out.append(q.copy())
    return out
