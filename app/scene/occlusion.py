"""What the arm's meshes hide from a camera, by casting a ray to each point.

The camera framing (:mod:`gyrodemo.app.scene.framing`, with :mod:`.arm_surface`) estimates
occlusion cheaply from surface samples; this module answers it exactly, for the tests and
for checks of a framing: a point
is hidden when the segment from the eye to it crosses a triangle of the arm's visual
meshes, posed as drawn, more than ``clearance`` before the point.
"""

from __future__ import annotations

import numpy as np

import gyrodemo as gd

from ..live.snapshot import ArmView
from .meshes import inflated, visual_parts

CHUNK = 2_000_000
"""Ray-triangle pairs tested at once (bounds the working memory to ~200 MB)."""


def arm_triangles(robot: gd.Robot, arm: ArmView, inflate_m: float = 0.0) -> np.ndarray:
    """Every visual triangle of ``robot`` posed as ``arm`` draws it, (n, 3, 3) [m].

    Args:
        robot: The arm's robot.
        arm: Its joints' world poses (the order of :class:`gyrodemo.app.live.kinematics.LinkPoser`).
        inflate_m: Push each vertex out along its normal (the ghost's shells are drawn so).

    """
    from ..live.kinematics import LinkPoser

    index = {j: k for k, j in enumerate(LinkPoser(robot).joint_ids)}
    out = []
    for part in visual_parts(robot.visual_model):
        k = index[part.joint_id]
        R_joint = gd.rotations.matrix_from_wxyz(arm.joint_wxyz[k])
        R_part = gd.rotations.matrix_from_wxyz(part.wxyz)
        mesh = inflated(part.mesh, inflate_m) if inflate_m else part.mesh
        local = np.asarray(mesh.vertices, dtype=float) @ R_part.T + part.position
        world = local @ R_joint.T + arm.joint_position[k]
        out.append(world[np.asarray(mesh.faces)])
    return np.concatenate(out) if out else np.zeros((0, 3, 3))


def hidden(
    points: np.ndarray, triangles: np.ndarray, eye: np.ndarray, clearance: float = 0.005
) -> np.ndarray:
    """Which ``points`` (m, 3) a triangle hides from ``eye``: a bool per point.

    Möller–Trumbore on every ray-triangle pair, vectorised in chunks of :data:`CHUNK`.

    Args:
        points: What should show [m].
        triangles: The occluders (n, 3, 3) [m].
        eye: The camera's position (3,) [m].
        clearance: A hit this near the point (along the ray) does not hide it [m]: the
            point lies on or just under that surface.

    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    out = np.zeros(len(points), dtype=bool)
    if len(points) == 0 or len(triangles) == 0:
        return out
    direction = points - eye
    length = np.linalg.norm(direction, axis=1)
    direction = direction / np.maximum(length, 1e-12)[:, None]
    v0, e1, e2 = (
        triangles[:, 0],
        triangles[:, 1] - triangles[:, 0],
        triangles[:, 2] - triangles[:, 0],
    )
    step = max(1, CHUNK // len(triangles))
    for start in range(0, len(points), step):
        d = direction[start : start + step, None, :]  # (r, 1, 3)
        p = np.cross(d, e2[None])  # (r, n, 3)
        det = np.einsum("rnk,nk->rn", p, e1)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = eye - v0  # (n, 3)
        u = np.einsum("rnk,nk->rn", p, s) * inv
        q = np.cross(s, e1)  # (n, 3)
        v = np.einsum("rk,nk->rn", d[:, 0], q) * inv
        t = np.einsum("nk,nk->n", q, e2)[None] * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        near = t < (length[start : start + step, None] - clearance)
        out[start : start + step] = (hit & near).any(axis=1)
    return out
