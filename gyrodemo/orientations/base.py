"""The contract every orientation mode meets: what the law, metrics and the app ask of it.

An orientation mode says what the end effector's rotation should do: nothing, match a
goal rotation R̄, point its z axis along ā, or (planar arms) reach a goal angle θ̄. One
module per mode holds a compiled ``orientation(gamma, g, axis, R, omega_bar, torque)`` (by
that name): from γ, R̄ by rows (``g``, 9), ā and the EEF rotation R it writes the desired
angular velocity ω̄ and the thesis's (quadratic) orientation APE torque (world frame, 3
each; both arrive zeroed), and returns s² = 2Û_o/γ, the squared error that torque is γ
times the gradient of ½s² of (−1 when the mode has no orientation potential of its own).
It depends on no layout of the law's buffers. And a class meeting
:class:`OrientationMode`. Its module is registered with one line in
:mod:`gyrodemo.orientations`; :mod:`gyrodemo.law.compose` builds the step kernel of each
(path, orientation) pair from the two modules' compiled functions, and reshapes the
torque by the orientation APE shape (:mod:`gyrodemo.orientations.shape`).
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar, Literal, Protocol

import numpy as np

Potential = float | np.ndarray
"""A potential, or one per rotation of a stack."""

GoalKind = Literal["none", "rotation", "axis", "angle"]
"""What a mode's goal is: nothing, a rotation R̄, an axis ā, or a planar angle θ̄."""


@dataclasses.dataclass(frozen=True)
class OrientationGoal:
    """Every orientation goal the controller holds; a mode reads the one it uses."""

    rotation: np.ndarray
    """R̄ (3, 3)."""
    axis: np.ndarray
    """ā (3,), unit."""
    theta: float
    """θ̄ (rad)."""


@dataclasses.dataclass(frozen=True)
class FrameGoal:
    """What a dragged goal frame sets, per mode (None: keep the current value)."""

    rotation: np.ndarray | None = None
    axis: np.ndarray | None = None
    theta: float | None = None


class OrientationMode(Protocol):
    """One orientation mode (stateless; its goal lives in :class:`OrientationGoal`)."""

    kind: ClassVar[str]
    """Its registered name, the scenario's ``orientation`` value."""
    planar_arms: ClassVar[bool]
    """Planar arms take it."""
    spatial_arms: ClassVar[bool]
    """Spatial arms take it."""
    angle_in_task: ClassVar[bool]
    """θ is the third task coordinate (the planar pose task of Sec. 4.1): the position APE
    acts on it and the law's task point is (x, y, θ)."""
    steers: ClassVar[bool]
    """It gives a desired angular velocity ω̄, so the orientation gyroscopic gain acts."""
    goal_kind: ClassVar[GoalKind]
    """What its goal is (the app shapes the goal gizmo by it)."""

    def potential(self, R: np.ndarray, goal: OrientationGoal, gamma: float) -> Potential:
        """Û_o of R (3, 3), or of each of a stack (..., 3, 3) (J); 0 where none or θ's."""
        ...

    def error_deg(self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal) -> np.ndarray:
        """The error the app plots, per sample (deg): R (..., 3, 3), θ (...,); nan: none."""
        ...

    def metrics(
        self, R: np.ndarray, theta: np.ndarray, goal: OrientationGoal, spatial: bool
    ) -> dict[str, float]:
        """The run's orientation metrics from its rotations and θ samples."""
        ...

    def frame(self, goal: OrientationGoal) -> np.ndarray:
        """The goal gizmo's frame (3, 3) for this goal."""
        ...

    def from_frame(self, frame: np.ndarray) -> FrameGoal:
        """What dragging the goal gizmo to ``frame`` sets."""
        ...
