"""The candidate trails of a "which of these trails?" question, drawn for everyone.

Each candidate is a dashed curve in its own colour with its letter beside it, where it
stands farthest from the others (:func:`app.classroom.trail_question.label_points`). They stay while
the question is open and through the reveal, so the class sees the run's trail land on one
of them; they go when the question ends or another is asked.
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import numpy as np
import viser

from gyrodemo.palette import STANDARD

from .trail_question import Candidate, label_points

COLORS = STANDARD.candidates
"""A, B, C: violet, rose, near black (:mod:`gyrodemo.palette`; dashed, told from the solid
trail, path and ghost by their dashes)."""
ROOT = "/quiz/trails"


DASH_M = 0.03
"""A dash's length along the curve [m]: ≥ 9 px on a phone framing the workspace (≈300 px
per metre at 390 px wide), so dashes 6 px thick stay dashes there (1.2 cm ran together)."""
GAP_M = 0.02
"""The gap between two dashes [m]."""


def dashed(trail: np.ndarray, dash_m: float = DASH_M, gap_m: float = GAP_M) -> np.ndarray:
    """``trail`` as dashes of ``dash_m`` with gaps of ``gap_m`` of arc length: (N, 2, 3)."""
    steps = np.linalg.norm(np.diff(trail, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(steps)])
    if s[-1] <= 0.0:
        return np.zeros((0, 2, 3))
    starts = np.arange(0.0, s[-1], dash_m + gap_m)
    ends = np.minimum(starts + dash_m, s[-1])
    keep = ends > starts
    cuts = np.stack([starts[keep], ends[keep]], axis=1)  # (N, 2) arc lengths
    return np.stack([np.interp(cuts, s, trail[:, k]) for k in range(3)], axis=-1)


class CandidateTrails:
    """The candidate curves of the open trail question (none drawn when there is none).

    Args:
        scene: The server's scene (everyone sees the candidates).

    """

    def __init__(self, scene: viser.SceneApi):
        self.scene = scene
        self._nodes: list[Any] = []
        self._serial: int | None = None
        self._lock = threading.Lock()
        self._claimed_at = -math.inf

    @property
    def serial(self) -> int | None:
        """The quiz serial the drawn candidates belong to (None: none drawn)."""
        return self._serial

    def claim(self, every_s: float) -> float:
        """Claim the right to ask a trail question now: 0, or the seconds still to wait.

        One question per ``every_s`` for the whole class, whoever asks.
        """
        with self._lock:
            wait = self._claimed_at + every_s - time.monotonic()
            if wait <= 0.0:
                self._claimed_at = time.monotonic()
            return max(0.0, wait)

    def show(self, found: list[Candidate], serial: int) -> None:
        """Draw ``found`` for the question of quiz serial ``serial``."""
        with self._lock:
            self._clear()
            for candidate, at, color in zip(found, label_points(found), COLORS):
                name = f"{ROOT}/{candidate.label}"
                self._nodes.append(
                    self.scene.add_line_segments(
                        name,
                        dashed(candidate.trail),
                        color,
                        thickness=6.0,  # wider than the path, which a close one follows
                        thickness_units="screen",
                    )
                )
                self.scene.add_label(  # a child: removed with its curve
                    f"{name}/label",
                    candidate.label,
                    position=tuple(at),  # on its own curve, which it interrupts: no doubt
                    anchor="center-center",  # which curve a letter names, on any screen
                    font_screen_scale=1.3,
                    depth_test=False,
                )
            self._serial = serial

    def clear_unless(self, serial: int) -> None:
        """Take the candidates away unless they belong to quiz serial ``serial``."""
        with self._lock:
            if self._serial is not None and self._serial != serial:
                self._clear()

    def _clear(self) -> None:
        for node in self._nodes:
            node.remove()
        self._nodes = []
        self._serial = None
