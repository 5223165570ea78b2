"""The goal moved by keys: a presenter who cannot or will not use a mouse drives the class.

The arrow keys move the goal 1 cm across and into the view (Shift: 5 cm), PageUp and
PageDown 1 cm up and down; **T** switches them to turning it, 5° a press (Shift: 15°). Each
press is a command the inbound gate admits (from that presenter only, within its message
budget); its pose is clamped onto the arm's reach exactly as a drag's is, and goes to the
class the way a drag does (:meth:`app.scene.goal.SceneGoal.key_moved`).

"Across" and "into" are the view's: the camera's right and forward directions laid flat.
viser also turns the camera with the arrow keys; the view a presenter had before a burst of
presses is put back once it ends (:data:`RESTORE_AFTER_S`), so only the goal moves.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

STEP_M = 0.01
"""One press's move [m]."""
BIG_STEP_M = 0.05
"""One press's move with Shift held [m]."""
TURN_DEG = 5.0
BIG_TURN_DEG = 15.0
RESTORE_AFTER_S = 0.4
"""The camera is put back this long after the last goal key of a burst."""

KEYS = {
    "arrowleft": "left",
    "arrowright": "right",
    "arrowup": "away",
    "arrowdown": "nearer",
    "pageup": "up",
    "pagedown": "down",
}
"""The keys that move (or turn) the goal, and which way each moves it."""


@dataclasses.dataclass(frozen=True)
class View:
    """Where a presenter looks from: the camera's position and the point it looks at."""

    position: np.ndarray
    look_at: np.ndarray

    def flat_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The view's right and forward directions in the ground's plane (unit vectors)."""
        forward = np.asarray(self.look_at, float) - np.asarray(self.position, float)
        forward[2] = 0.0
        n = float(np.linalg.norm(forward))
        forward = forward / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])
        right = np.cross(forward, [0.0, 0.0, 1.0])
        return right, forward


def _rotation(axis: np.ndarray, degrees: float) -> np.ndarray:
    """The rotation by ``degrees`` about the unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, float) / float(np.linalg.norm(axis))
    a = math.radians(degrees)
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(a) * cross + (1.0 - math.cos(a)) * (cross @ cross)


def moved(
    goal: np.ndarray,
    rotation: np.ndarray,
    key: str,
    shift: bool,
    turning: bool,
    view: View,
    kind: str,
    planar: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """The goal pose after one press of ``key`` (before the reach clamp).

    Args:
        goal: The goal position now [m].
        rotation: The goal rotation now (3, 3).
        key: One of :data:`KEYS`.
        shift: Shift was held (the big step).
        turning: The keys turn the goal instead of moving it.
        view: Where the presenter looks from.
        kind: The goal's kind (``none``: a point; ``angle``: a planar pose's θ; else 3-D).
        planar: The arm moves in the ground's plane (its goal cannot go up or down).

    """
    right, forward = view.flat_axes()
    up = np.array([0.0, 0.0, 1.0])
    sign = 1.0 if key in ("arrowright", "arrowup", "pageup") else -1.0
    axis = {"arrowleft": right, "arrowright": right, "arrowup": forward, "arrowdown": forward}
    goal, rotation = np.asarray(goal, float), np.asarray(rotation, float)
    if not turning:
        direction = axis.get(key, up)
        if planar and key in ("pageup", "pagedown"):
            return goal.copy(), rotation.copy()  # the plane's arm: no height to change
        return goal + sign * (BIG_STEP_M if shift else STEP_M) * direction, rotation.copy()
    degrees = sign * (BIG_TURN_DEG if shift else TURN_DEG)
    if kind == "none":
        return goal.copy(), rotation.copy()
    if kind == "angle":  # a planar pose turns about the plane's normal only
        if key not in ("arrowleft", "arrowright"):
            return goal.copy(), rotation.copy()
        return goal.copy(), _rotation(up, -degrees) @ rotation
    turn_axis = {"arrowleft": up, "arrowright": up, "arrowup": right, "arrowdown": right}
    about = turn_axis.get(key, forward)
    if key in ("arrowleft", "arrowright"):
        degrees = -degrees  # right turns clockwise seen from above, as a wheel
    return goal.copy(), _rotation(about, degrees) @ rotation
