"""Which link frames moved enough to resend: the arm's poses, thinned below what shows.

viser sends a frame's pose to every viewer whenever it changes, so an arm drawn at 30 Hz
costs two messages per link per frame even when it creeps. A link is resent only once it
has moved :data:`POSE_STEP_M` or turned :data:`POSE_STEP_RAD` since it was last sent, so the
drawing is never further than that from the simulation: 0.5 mm and 0.11°, half a pixel of
the whole-arm view (about 1 mm a pixel at 1600 px wide). A moving arm is resent every
frame as before; an arm at rest, or a link that barely moves, costs nothing.
"""

from __future__ import annotations

import math

import numpy as np

POSE_STEP_M = 5e-4
"""Resend a link that has moved this far since it was last sent (m)."""
POSE_STEP_RAD = 2e-3
"""Resend a link that has turned this far since it was last sent (rad)."""
_COS_HALF_STEP = math.cos(POSE_STEP_RAD / 2.0)


class SentPoses:
    """The poses last sent for a list of frames, and which ones are due again.

    Args:
        count: How many frames.

    """

    def __init__(self, count: int):
        self.wxyz = np.full((count, 4), np.nan)
        self.position = np.full((count, 3), np.nan)

    def due(self, wxyz: np.ndarray, position: np.ndarray) -> np.ndarray:
        """Indices of the frames to resend for these poses, which are then taken as sent.

        A frame never sent is due; so is one that moved or turned past the steps. (A unit
        quaternion pair q, q' differs by the angle 2 acos |q · q'|.)
        """
        wxyz = np.asarray(wxyz, dtype=float)
        position = np.asarray(position, dtype=float)
        moved = np.sum((position - self.position) ** 2, axis=1) > POSE_STEP_M**2
        dots = np.abs(np.sum(wxyz * self.wxyz, axis=1))
        turned = ~(dots >= _COS_HALF_STEP)  # NaN (never sent) counts as turned
        index = np.flatnonzero(moved | turned)
        self.wxyz[index] = wxyz[index]
        self.position[index] = position[index]
        return index
