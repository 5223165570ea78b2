"""Random start/goal pairs of an arm: starts as joint angles, goals it can reach.

A start is a joint configuration within the middle :data:`LIMIT_SHARE` of each joint's
range; its goal is where the end effector is at another such configuration (so it is
reachable), at least :data:`MIN_MOVE_M` away. Sweeps over samples and the workspace map
draw their pairs here, reproducibly from a seed.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gyrodemo.robots import load_robot
from gyrodemo.scenario_fields import Scenario

LIMIT_SHARE = 0.8
MIN_MOVE_M = 0.1
MAX_PAIRS = 10_000


@dataclasses.dataclass(frozen=True)
class Pair:
    """One start (joint angles) and goal (end-effector position)."""

    q0: tuple[float, ...]
    goal: tuple[float, ...]
    start_x: tuple[float, float, float]
    """Where the end effector starts (m)."""


def sample_pairs(base: Scenario, n: int, seed: int = 0) -> list[Pair]:
    """``n`` start/goal pairs for ``base``'s robot, reproducible from ``seed``.

    Raises:
        ValueError: ``n`` outside 1 to :data:`MAX_PAIRS`.

    """
    if not 1 <= n <= MAX_PAIRS:
        raise ValueError(f"pairs must be 1 to {MAX_PAIRS}, not {n}")
    robot = load_robot(base.robot)
    lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * LIMIT_SHARE
    rng = np.random.default_rng(seed)
    dim = 2 if robot.planar else 3
    pairs: list[Pair] = []
    while len(pairs) < n:
        q_start = mid + half * rng.uniform(-1.0, 1.0, len(lo))
        q_goal = mid + half * rng.uniform(-1.0, 1.0, len(lo))
        x_start = robot.ee_placement(q_start).translation
        x_goal = robot.ee_placement(q_goal).translation
        if np.linalg.norm(x_goal[:dim] - x_start[:dim]) < MIN_MOVE_M:
            continue
        start = (float(x_start[0]), float(x_start[1]), float(x_start[2]))
        pairs.append(Pair(tuple(map(float, q_start)), tuple(map(float, x_goal[:dim])), start))
    return pairs
