"""The sweeps, extra starts and thesis table that the plan runs and the sections report.

Both :mod:`gyrodemo.studies.reproduce` (which plans the runs) and the section builders (which look
the runs up by these values) import them from here, so the sections never import the module
that imports them.
"""

from __future__ import annotations

import functools
import math

import numpy as np

K_PG_SWEEP_2DOF = (0.0, 10.0, 20.0, 40.0, 60.0, 100.0)
"""Fig 3.7(a): k_p^g at ρ = 100."""
RHO_SWEEP_2DOF = (3.0, 10.0, 30.0, 60.0, 100.0)
"""Fig 3.7(b): ρ at k_p^g = 100."""
K_PG_SWEEP_WAM4 = (0.0, 10.0, 25.0, 50.0)
"""Figs 3.11/3.12: k_p^g at ρ = 50 (the thesis sweeps "up to 50")."""
K_JG_SWEEP = (0.5, 1.0, 2.0, 4.0, 20.0)
"""Table A.1: joint-space gyroscopic gains."""
EXTRA_STARTS_3DOF: tuple[tuple[tuple[float, float], float, bool], ...] = (
    ((-0.52, 0.35), 0.75 * math.pi, False),
    ((0.55, 0.25), 0.3, True),
    ((0.30, -0.45), -0.6, True),
)
"""Fig 3.2/3.8: three more starts of the 3-DoF arm toward the tj-starts goal (0.15, 0.35) m:
((x₁, x₂) of the EEF in m, its orientation θ in rad, elbow sign of q₂ > 0). The first is
the one start the thesis prints, x = (−0.52, 0.35) m ("closer to a quasi-straight line");
the other two are ours: one close to the goal on its right, one below the base, so the
four paths differ in length (0.41–0.67 m), direction and arm posture."""


@functools.lru_cache(maxsize=1)
def planar3_links_m() -> tuple[float, float, float]:
    """Link lengths of the 3-DoF planar arm (m), for its closed-form IK and wrist geometry.

    Read from its URDF (the offsets of joints 2 and 3 and of the tip frame), so the report
    never disagrees with the model it simulates.
    """
    from gyrodemo.robots import load_robot

    robot = load_robot("planar3")
    model = robot.model
    l1, l2 = (float(np.linalg.norm(model.jointPlacements[j].translation)) for j in (2, 3))
    l3 = float(np.linalg.norm(model.frames[robot.ee_frame_id].placement.translation))
    return l1, l2, l3


SPEEDNORM_EQUAL_TORQUE_K_PG = 400.0
"""Beyond the thesis: the constant k_p^g whose circle-3dof run peaks at the same joint torque
as circle-3dof-speednorm's (1.77 N m both, measured): the fair constant-gain rival."""
SPEEDNORM_WAM_RUNS = ("line-wam4", "line-wam4-goal2", "wam7-gyro-axis")
"""The WAM runs rerun with the speed-normalised gain (their start and end deviations)."""
SPEEDNORM_WAM_V_REF = 1.0
"""v_ref on the WAMs (m/s): about their peak hand speed, so k ≥ k_p^g all the way."""
END_FRACTION = 0.2
""""Near the start / end": the first and last 20 % of the way along the chord."""
WRITE_C_D_SWEEP = (4.0, 5.0, 6.0, 8.0, 10.0, 12.0)
"""Beyond the thesis: joint damping of the WAM7 writing hello (the time-error trade-off)."""
OBSTACLE_PAIRS = 50
"""Beyond the thesis: random start/goal pairs of the WAM7, each with a sphere on its line."""
OBSTACLE_QUICK_PAIRS = 12
"""The pairs of a quick run, with only the "none" and "both" variants (24 runs, not 200)."""
OBSTACLE_SEED = 16
OBSTACLE_RADIUS_M = 0.08
"""The sphere's radius, at most 30 % of the line's length (so start and goal lie clear)."""
OBSTACLE_VARIANTS: dict[str, dict[str, float]] = {
    "none": {"k_obs": 0.0, "k_repel": 0.0},
    "repel": {"k_obs": 0.0},
    "steer": {"k_repel": 0.0},
    "both": {},
}
"""What each part of the avoidance does: none (the thesis's law), the repelling potential
alone, the gyroscopic steering alone, both (obstacle-wam7 as set)."""


def obstacle_pairs(
    n: int = OBSTACLE_PAIRS,
) -> list[tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]]:
    """(q0, goal, obstacle) of the first ``n`` random pairs: a sphere centred on each line."""
    from gyrodemo.scenario import scenario
    from gyrodemo.start_goal import sample_pairs

    out = []
    for pair in sample_pairs(scenario("obstacle-wam7"), OBSTACLE_PAIRS, seed=OBSTACLE_SEED)[:n]:
        start, goal = np.asarray(pair.start_x), np.asarray(pair.goal)
        radius = min(OBSTACLE_RADIUS_M, 0.3 * float(np.linalg.norm(goal - start)))
        center = 0.5 * (start + goal)
        out.append((pair.q0, pair.goal, (*map(float, center), radius)))
    return out
