"""The controller's goal, and the desired path placed from its anchor to the goal.

:class:`GoalPlacement` is a mixin of :class:`gyrodemo.law.control.Controller`: moving the goal
(online, from the app or a tape), putting a checkpoint's goal and path back, the task
coordinates of a pose, and the goal's parts as properties. Each placement writes the goal
into the law array and rebuilds the path (:attr:`GoalPlacement.path`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from gyrodemo import paths
from gyrodemo.goal import Goal
from gyrodemo.law import kernels
from gyrodemo.measures import wrap_angle
from gyrodemo.orientations.base import OrientationGoal
from gyrodemo.paths.base import Floats, Path
from gyrodemo.robots import Robot
from gyrodemo.scenario import Scenario


class GoalPlacement:
    """Mixin of :class:`~gyrodemo.law.control.Controller`: the goal and the desired path.

    Expects of the controller its ``robot``, ``q0``, ``scenario``, the task layout
    (``planar_pose``, ``dim``), the law array ``_law`` and the last evaluation (``_fresh``,
    ``_x``, ``_R``).
    """

    robot: Robot
    q0: np.ndarray
    scenario: Scenario
    planar_pose: bool
    dim: int
    _law: np.ndarray
    _fresh: bool
    _x: np.ndarray
    _R: np.ndarray

    def task_point(
        self,
        x: Floats,
        R: np.ndarray | Sequence[Sequence[float]],
        theta_goal: float | None = None,
    ) -> list[float]:
        """Task coordinates of a pose: (x, y), (x, y, z) or (x, y, θ).

        θ is unwrapped to within π of ``theta_goal`` (default: the goal's θ̄), so that
        θ̄ − θ is the short way round.
        """
        if self.planar_pose:
            ref = self.goal.theta if theta_goal is None else theta_goal
            theta = float(wrap_angle(math.atan2(R[1][0], R[0][0]), ref))
            return [float(x[0]), float(x[1]), theta]
        return [float(c) for c in x[: self.dim]]

    def set_goal(
        self,
        position: Floats,
        rotation: np.ndarray | None = None,
        axis: Floats | None = None,
        *,
        anchor_q: np.ndarray | None = None,
        anchor_p: Floats | None = None,
        theta: float | None = None,
    ) -> None:
        """Move the goal and re-anchor the desired path at the current end effector.

        Args:
            position: Goal position (2 entries for planar arms, else 3).
            rotation: Goal rotation matrix (full orientation mode); None keeps the old one.
            axis: Goal direction of the EEF z axis (one-axis mode); None keeps the old one.
            anchor_q: Configuration whose EEF position starts the new line.
            anchor_p: Task point that starts the new line (overrides ``anchor_q``);
                with neither, the line starts at the last controlled EEF position.
            theta: Goal θ for the planar pose task; None keeps the old one.

        Raises:
            ValueError: Wrong sizes or non-finite numbers (the old goal is kept).

        """
        goal = self.goal
        self._place(
            position,
            goal.rotation if rotation is None else rotation,
            goal.axis if axis is None else axis,
            goal.theta if theta is None else float(theta),
            anchor_q=anchor_q,
            anchor_p=anchor_p,
        )

    def restore_goal(self, goal: Goal, path_params: np.ndarray) -> None:
        """Put back a goal and its path as they were, the path's own state included."""
        self.set_goal(
            goal.position, goal.rotation, goal.axis, anchor_p=goal.anchor, theta=goal.theta
        )
        self.path.params[:] = path_params

    def _place(
        self,
        position: Floats,
        rotation: Floats | np.ndarray,
        axis: Floats,
        theta: float,
        *,
        anchor_q: np.ndarray | None = None,
        anchor_p: Floats | None = None,
    ) -> None:
        if anchor_p is None:
            if anchor_q is not None:
                pose = self.robot.ee_placement(anchor_q)
                anchor_p = self.task_point(pose.translation, pose.rotation, theta)
            elif self._fresh:
                anchor_p = self.task_point(self._x, self._R, theta)
            else:
                pose = self.robot.ee_placement(self.q0)
                anchor_p = self.task_point(pose.translation, pose.rotation, theta)
        goal = Goal.checked(
            position,
            rotation,
            axis,
            theta,
            planar=self.robot.planar,
            angle_in_task=self.planar_pose,
            anchor=anchor_p,
        )
        self.goal = goal
        """The goal: position, rotation, axis, angle and the path's anchor (immutable)."""
        law = self._law
        law[kernels.LAW_GOAL : kernels.LAW_GOAL + 3] = 0.0
        law[kernels.LAW_GOAL : kernels.LAW_GOAL + len(goal.task)] = goal.task
        law[kernels.LAW_R_GOAL : kernels.LAW_R_GOAL + 9] = goal.rotation.ravel()
        law[kernels.LAW_AXIS : kernels.LAW_AXIS + 3] = goal.axis
        self._build_field()

    def _build_field(self) -> None:
        sc = self.scenario
        kind = paths.path_type(sc.path)
        values = {param.name: sc.value(param.name) for param in kind.params_declared}
        goal = self.goal
        self.path: Path = kind.build(values, goal.anchor, goal.task, planar=self.robot.planar)
        """The desired path, placed from the anchor to the goal."""

    @property
    def orientation_goal(self) -> OrientationGoal:
        """The goal rotation R̄, axis ā and angle θ̄ (the mode reads the one it uses)."""
        return self.goal.orientation

    @property
    def anchor(self) -> list[float]:
        """Start point of the current desired path (task coordinates)."""
        return list(self.goal.anchor)

    @property
    def goal_position(self) -> np.ndarray:
        """x̄ (see :attr:`goal`)."""
        return self.goal.position

    @property
    def R_goal(self) -> np.ndarray:
        """R̄ (see :attr:`goal`)."""
        return self.goal.rotation

    @property
    def goal_axis(self) -> np.ndarray:
        """ā (see :attr:`goal`)."""
        return self.goal.axis

    @property
    def goal_theta(self) -> float:
        """θ̄ (see :attr:`goal`)."""
        return self.goal.theta

    @property
    def goal_task(self) -> list[float]:
        """The goal task point (see :attr:`goal`)."""
        return list(self.goal.task)
