"""Link poses for drawing, from Pinocchio: the app's one source of forward kinematics.

Each visual geometry object hangs off a joint at a fixed placement, so the scene keeps
one frame per joint that carries geometry and moves only those frames each frame.
"""

from __future__ import annotations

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


def reach_estimate(robot: gd.Robot, samples: int = 1500, seed: int = 0) -> tuple[np.ndarray, float]:
    """Base point and radius of the workspace, from random configurations.

    Returns:
        (centre (3,), radius [m]): the first joint's origin and the largest distance of the
        end effector from it over ``samples`` random configurations within joint limits.

    """
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    pin.framesForwardKinematics(model, data, robot.q_home)
    centre = data.oMi[1].translation.copy() if model.njoints > 1 else np.zeros(3)
    radius = 0.0
    fid = robot.ee_frame_id
    for _ in range(samples):
        q = lo + (hi - lo) * rng.random(model.nq)
        pin.framesForwardKinematics(model, data, q)
        radius = max(radius, float(np.linalg.norm(data.oMf[fid].translation - centre)))
    return centre, radius
