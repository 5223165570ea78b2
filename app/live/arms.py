"""An arm of the live run: its simulator, its link poses and its trail, and when it settled.

The class run has two (the gyroscopic arm and its k^g = 0 ghost); a sandbox's worker draws
its trails with the same :func:`trail_row` and settles by the same :func:`settled`.
"""

from __future__ import annotations

import math

import numpy as np

import gyrodemo as gd
from gyrodemo.paths.base import moves_goal

from . import probe
from .kinematics import LinkPoser
from .ring import Ring
from .snapshot import ArmView

REPLAY_AFTER_S = 1.5
"""Wall-clock seconds both arms must stay settled before the loop replays the run."""
SETTLED_SPEED_MPS = 0.01
SETTLED_GOAL_M = 0.02
"""An arm has settled when its EEF is this slow and this close to the goal."""
TRAIL_DT_S = 0.01
TRAIL_STEP_M = 0.003
"""A trail point every 10 ms, and only once the EEF moved 3 mm: an arm at rest keeps its
whole trail (and the scene sends nothing new)."""
PEN_UP = -1.0
"""A trail row's deviation while a writing path's pen is up (drawn faint, not as ink)."""
TRAIL_LEN = 600


class LiveArm:
    """A simulator with what the display needs of it: link poses and a bounded trail.

    Args:
        robot: The arm.
        sc: Its scenario (the ghost's is the class scenario with k^g = 0).

    """

    def __init__(self, robot: gd.Robot, sc: gd.Scenario):
        self.sim = gd.Simulator(robot, sc)
        self.poser = LinkPoser(robot)
        self.trail = Ring(TRAIL_LEN, 4)
        self.trail_version = 0
        self.trail_count = 0
        self.trail_epoch = 0
        self._trail_last: np.ndarray | None = None

    def view(self) -> ArmView:
        """What a snapshot draws of this arm now: link poses, the EEF pose, the trail."""
        wxyz, pos = self.poser.poses(self.sim.q)
        last = self.sim.controller.last
        if last is None:
            T = self.sim.robot.ee_placement(self.sim.q)
            x, R = T.translation.copy(), T.rotation.copy()
        else:
            x, R = last.x, last.R
        return ArmView(
            wxyz,
            pos,
            x,
            R,
            self.trail.rows(),
            self.trail_version,
            self.trail_count,
            self.trail_epoch,
        )

    def push_trail(self) -> list[float] | None:
        """Add the end effector to the trail if it moved; the row added (None: none)."""
        row = trail_row(self.sim, self._trail_last)
        if row is None:
            return None
        self.trail.push(row)
        self._trail_last = np.array(row[:3])
        self.trail_version += 1
        self.trail_count += 1
        return row

    def show_trail(self, rows: np.ndarray) -> None:
        """Replace the trail by ``rows`` (n, 4) (the trail as it was at a past moment)."""
        self.trail.clear()
        for row in rows:
            self.trail.push(row)
        self._trail_last = rows[-1, :3].copy() if len(rows) else None
        self.trail_version += 1
        self.trail_count = len(rows)
        self.trail_epoch += 1

    def clear_trail(self) -> None:
        """Start the trail over (a reset, a new run)."""
        self.trail.clear()
        self._trail_last = None
        self.trail_version += 1
        self.trail_count = 0
        self.trail_epoch += 1


def trail_row(sim: gd.Simulator, last: np.ndarray | None) -> list[float] | None:
    """The trail row of ``sim``'s end effector now, (x, y, z, deviation); None if not due.

    Not due before the law has run, or while the EEF lies within :data:`TRAIL_STEP_M` of
    ``last`` (the previous row's position). The deviation is the distance from the desired
    path [m] (0 without one), :data:`PEN_UP` while a writing path's pen is up. The class
    run's arms and the sandboxes' (:mod:`app.sandbox.worker`) draw their trails from it.
    """
    ctrl = sim.controller
    state = ctrl.last
    if state is None and not ctrl.joint_law:
        return None  # not controlled yet
    if state is not None and sim.scenario.control_rate_hz == 0:
        x = state.x  # controlled every step: the EEF one step ago, for both arms alike
    else:
        # sampled control: the last state is as old as the last control step, which
        # would draw the trail in steps of the control period; the EEF from the joint
        # angles now is where the hand is, for arm and ghost alike
        x = sim.robot.ee_placement(sim.q).translation.copy()
    if last is not None and np.linalg.norm(x - last) < TRAIL_STEP_M:
        return None
    dev = math.nan if ctrl.joint_law else probe.path_deviation(ctrl, x)
    if moves_goal(ctrl.path) and not ctrl.path.inking():
        dev = PEN_UP  # writing: the pen is off the page, the trail is the ink
    return [*(float(c) for c in x), 0.0 if math.isnan(dev) else dev]


def settled(sim: gd.Simulator) -> bool:
    """The arm's EEF is at rest at the goal (not yet controlled: not settled)."""
    last = sim.controller.last
    if last is None:
        return False
    n = 2 if sim.robot.planar else 3
    speed = float(np.linalg.norm(np.asarray(last.p_dot[:n])))
    gap = float(np.linalg.norm(last.x[:n] - np.asarray(sim.controller.goal_position[:n])))
    return speed < SETTLED_SPEED_MPS and gap < SETTLED_GOAL_M
