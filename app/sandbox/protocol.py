"""What the server and a sandbox worker send each other over their pipe (pickled).

Commands go to the worker as ``(verb, sandbox id, *arguments)``; every value in them has
been checked by the server first. Reports come back as :class:`Frame` (a sandbox's latest
state, :data:`~app.sandbox.worker.PUBLISH_S` apart, with the plot rows and trail points
added since the last one) and :class:`Notice` (a sandbox failed or ended).
"""

from __future__ import annotations

import dataclasses

import numpy as np

FORK, CHANGE, GOAL, PAUSE, RESUME, DROP, STOP = (
    "fork",
    "change",
    "goal",
    "pause",
    "resume",
    "drop",
    "stop",
)
"""Command verbs: fork(id, state, ghost state or None), change(id, changes), goal(id,
position, rotation, axis, theta), pause(id), resume(id), drop(id), stop()."""


@dataclasses.dataclass(frozen=True)
class Frame:
    """A sandbox's latest state, as its worker publishes it."""

    sandbox: int
    t: float
    """Simulated time (s)."""
    q: np.ndarray
    """Joint configuration."""
    ee: np.ndarray
    """End-effector position (3,)."""
    R: np.ndarray
    """End-effector rotation (3, 3) (the cup's)."""
    ghost_q: np.ndarray | None
    """The sandbox ghost's configuration (None: it has none)."""
    rtf: float
    """Real-time factor over the last second (NaN before a second has passed or paused)."""
    paused: bool
    rows: np.ndarray
    """Plot rows (:mod:`app.live.probe`) sampled since the previous frame, (k, width), k ≥ 0."""
    trail: np.ndarray
    """Trail rows (x, y, z, deviation; :func:`app.live.arms.trail_row`) of the arm added
    since the previous frame, (k, 4), k ≥ 0."""
    ghost_trail: np.ndarray
    """The same of the ghost, (k, 4)."""
    epoch: int
    """Changes whenever the run starts over (a gain changed, a replay): the trails so far
    belong to the last run and are dropped."""
    path: np.ndarray | None
    """The desired path in the world (n, 3) when it changed since the previous frame (a
    fork, a goal moved, a start over); None: as before."""


@dataclasses.dataclass(frozen=True)
class Notice:
    """A sandbox stopped: it diverged, a command failed, or its worker died."""

    sandbox: int
    kind: str
    """"diverged", "error" or "worker died"."""
    message: str
