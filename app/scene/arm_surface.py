"""Points on the arm's surface, and how much of a path they hide from a view (pure NumPy).

The camera framing (:mod:`.framing`) samples the arm's visual meshes once per robot, poses
the samples as a snapshot draws the arm, and asks from which direction they hide least of
the desired path (a grid of cells per view, nearest sample per cell: cheap, not exact; see
:mod:`.occlusion` for the exact ray test). The goal ring's size comes from how far the last
link reaches from the end effector. Nothing here talks to viser.
"""

from __future__ import annotations

import threading

import numpy as np

import gyrodemo as gd

from ..live.kinematics import LinkPoser
from ..live.snapshot import ArmView
from .meshes import surface_samples, visual_parts

WRIST_MAX_M = 0.08
"""The goal ring clears the last link up to this radius (longer last links: their tip)."""
SAMPLE_SPACING_M = 0.02
"""One arm surface point per this length squared, to find what hides the path."""
OCCLUDER_SEP_M = 0.06
"""Arm surface this near a path point does not count as hiding it (the wrist sits on it)."""


_ARM_SAMPLES: dict[str, tuple[object, np.ndarray, np.ndarray]] = {}
_ARM_SAMPLES_LOCK = threading.Lock()


def _local_samples(robot: gd.Robot) -> tuple[np.ndarray, np.ndarray]:
    """Arm surface points: index of their geometry joint (n,), position in its frame (n, 3)."""
    with _ARM_SAMPLES_LOCK:
        cached = _ARM_SAMPLES.get(robot.name)
    if cached is not None and cached[0] is robot.visual_model:
        return cached[1], cached[2]
    index = {j: k for k, j in enumerate(LinkPoser(robot).joint_ids)}
    samples = surface_samples(visual_parts(robot.visual_model), SAMPLE_SPACING_M)
    k = np.concatenate([np.full(len(p), index[j]) for j, p in samples] + [np.zeros(0, int)])
    local = np.vstack([p for _, p in samples] + [np.zeros((0, 3))])
    with _ARM_SAMPLES_LOCK:
        _ARM_SAMPLES[robot.name] = (robot.visual_model, k, local)
    return k, local


FRAMING_POINTS_PER_POSE = 600
"""At most this many surface points of each pose enter the camera framing."""


_FRAMING: dict[str, tuple[object, np.ndarray]] = {}


def _framing_samples(robot: gd.Robot) -> np.ndarray:
    """Indices of the samples the framing uses: on moving links, at most a pose's worth."""
    with _ARM_SAMPLES_LOCK:
        cached = _FRAMING.get(robot.name)
    if cached is not None and cached[0] is robot.visual_model:
        return cached[1]
    k, _ = _local_samples(robot)
    joint_ids = np.asarray(LinkPoser(robot).joint_ids + [0], dtype=int)
    chosen = np.flatnonzero(joint_ids[k] != 0)
    if len(chosen) > FRAMING_POINTS_PER_POSE:
        chosen = chosen[np.linspace(0, len(chosen) - 1, FRAMING_POINTS_PER_POSE).astype(int)]
    with _ARM_SAMPLES_LOCK:
        _FRAMING[robot.name] = (robot.visual_model, chosen)
    return chosen


def moving_surface(
    robot: gd.Robot, joint_wxyz: np.ndarray, joint_position: np.ndarray
) -> np.ndarray:
    """Points on the surface of the arm's moving links (not its base), (n, 3) [m].

    What the camera must hold of the arm: a desk arm's long jaws as much as an industrial
    arm's wrist, each by its own meshes; the base stands still under the first joint.
    At most :data:`FRAMING_POINTS_PER_POSE`, spread over the surface (chosen once per arm).
    """
    k, local = _local_samples(robot)
    chosen = _framing_samples(robot)
    return _posed(k[chosen], local[chosen], joint_wxyz, joint_position)


def arm_surface(robot: gd.Robot, joint_wxyz: np.ndarray, joint_position: np.ndarray) -> np.ndarray:
    """Points spread over the arm's visual surface in the world, (n, 3) [m].

    Args:
        robot: The arm.
        joint_wxyz: World orientation of each geometry-carrying joint (see :class:`ArmView`).
        joint_position: World position of each geometry-carrying joint [m].

    """
    k, local = _local_samples(robot)
    return _posed(k, local, joint_wxyz, joint_position)


def _posed(
    k: np.ndarray, local: np.ndarray, joint_wxyz: np.ndarray, joint_position: np.ndarray
) -> np.ndarray:
    """Samples ``local`` on geometry joints ``k``, placed by the joints' world poses."""
    R = np.stack([gd.rotations.matrix_from_wxyz(q) for q in joint_wxyz] + [np.eye(3)])
    return np.einsum("nij,nj->ni", R[k], local) + np.asarray(joint_position)[k]


def hidden_share(targets: np.ndarray, occluders: np.ndarray, views: np.ndarray) -> np.ndarray:
    """Share of ``targets`` behind ``occluders`` seen from far along each of ``views``.

    Each view projects the occluders onto a grid of :data:`SAMPLE_SPACING_M` cells and keeps
    the nearest one per cell; a target is hidden when its cell or a neighbour holds an
    occluder more than :data:`OCCLUDER_SEP_M` nearer the eye than the target.

    Args:
        targets: Points that should show (m, 3) [m].
        occluders: Points on the surfaces in the way (n, 3) [m].
        views: Unit vectors toward the eye (k, 3).

    Returns:
        The hidden share per view (k,), each in [0, 1].

    """
    views = np.atleast_2d(views)
    out = np.zeros(len(views))
    if len(targets) == 0 or len(occluders) == 0:
        return out
    span = 1 << 20
    near_cells = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1)])
    for k, view in enumerate(views):
        right = np.cross(view, [0.0, 0.0, 1.0])
        if np.linalg.norm(right) < 1e-6:
            right = np.array([1.0, 0.0, 0.0])
        right /= np.linalg.norm(right)
        basis = np.stack([right, np.cross(view, right), view])
        o, t = occluders @ basis.T, targets @ basis.T
        cell = np.floor(o[:, :2] / SAMPLE_SPACING_M).astype(np.int64)
        key = cell[:, 0] * span + cell[:, 1]
        order = np.argsort(key, kind="stable")
        keys, first = np.unique(key[order], return_index=True)
        nearest = np.maximum.reduceat(o[order, 2], first)  # largest depth: nearest the eye
        tc = np.floor(t[:, :2] / SAMPLE_SPACING_M).astype(np.int64)[:, None, :] + near_cells
        want = tc[..., 0] * span + tc[..., 1]  # (m, 9)
        at = np.clip(np.searchsorted(keys, want), 0, len(keys) - 1)
        hides = (keys[at] == want) & (nearest[at] > t[:, 2:3] + OCCLUDER_SEP_M)
        out[k] = hides.any(axis=1).mean()
    return out


def wrist_radius(robot: gd.Robot, arm: ArmView) -> float:
    """How far the last link's surface reaches from the end effector [m], at most 0.08."""
    k, _ = _local_samples(robot)
    pts = arm_surface(robot, arm.joint_wxyz, arm.joint_position)[k == len(arm.joint_position) - 1]
    if len(pts) == 0:
        return 0.0
    return float(min(np.percentile(np.linalg.norm(pts - arm.ee, axis=1), 90), WRIST_MAX_M))
