"""The current run's history: checkpoints to scrub back to, with the trails and plots then.

Every :data:`EVERY_S` of simulated time the session stores a :class:`Moment`: both arms'
whole simulator state (:class:`gyrodemo.sim_state.SimState`). Beside it, every trail point
and plot row since the run began, stamped with its time. Scrubbing to a time shows the
latest moment at or before it: the arms as they were, the trails and plots up to then.

Memory is bounded: the ring keeps the last :data:`KEEP_S` of the run (older moments,
trail points and plot rows are dropped), about :data:`BYTES_PER_S` a second for a 7-joint
arm; :meth:`History.describe` states the cap for the panel.
"""

from __future__ import annotations

import collections
import dataclasses

import numpy as np

from gyrodemo.sim_state import SimState

EVERY_S = 0.1
"""Simulated time between checkpoints."""
KEEP_S = 60.0
"""The ring keeps this much of the run's end."""


@dataclasses.dataclass(frozen=True, eq=False)
class Moment:
    """Both arms at one checkpoint."""

    t: float
    main: SimState
    ghost: SimState


class History:
    """The ring of moments, trail points and plot rows of the current run."""

    def __init__(self) -> None:
        self.moments: collections.deque[Moment] = collections.deque(
            maxlen=int(round(KEEP_S / EVERY_S)) + 1
        )
        self.trails: tuple[collections.deque[tuple[float, np.ndarray]], ...] = (
            collections.deque(),
            collections.deque(),
        )
        """Each arm's trail points since the run began: (time, row)."""
        self.plots: collections.deque[np.ndarray] = collections.deque()
        """Plot rows since the run began (their first column is the time)."""

    def clear(self) -> None:
        """A new run: nothing to go back to."""
        self.moments.clear()
        for trail in self.trails:
            trail.clear()
        self.plots.clear()

    def due(self, t: float) -> bool:
        """A checkpoint is due at simulated time ``t``."""
        return not self.moments or t >= self.moments[-1].t + EVERY_S - 1e-9

    def record(self, main: SimState, ghost: SimState) -> None:
        """Store a checkpoint of both arms and drop what is older than :data:`KEEP_S`."""
        self.moments.append(Moment(main.t, main, ghost))
        oldest = self.moments[0].t - 1.0  # a second of trail and plots before the oldest
        for trail in self.trails:
            while trail and trail[0][0] < oldest:
                trail.popleft()
        while self.plots and self.plots[0][0] < oldest:
            self.plots.popleft()

    def trail_point(self, arm: int, t: float, row: np.ndarray) -> None:
        """Arm ``arm`` (0: main, 1: ghost) drew a trail point at time ``t``."""
        self.trails[arm].append((t, np.array(row, dtype=float)))

    def plot_row(self, row: np.ndarray) -> None:
        """A plot row was sampled (its first column is its time)."""
        self.plots.append(np.array(row, dtype=float))

    def at(self, t: float) -> Moment | None:
        """The latest moment at or before ``t`` (the earliest kept if ``t`` is before it)."""
        if not self.moments:
            return None
        times = [m.t for m in self.moments]
        i = int(np.searchsorted(times, t + 1e-9, side="right")) - 1
        return self.moments[max(0, i)]

    def trail_until(self, arm: int, t: float, most: int) -> np.ndarray:
        """Arm ``arm``'s last ``most`` trail points up to time ``t``, (n, 4)."""
        rows = [row for when, row in self.trails[arm] if when <= t + 1e-9][-most:]
        return np.array(rows).reshape(-1, 4)

    def plots_until(self, t: float, most: int, width: int) -> np.ndarray:
        """The last ``most`` plot rows up to time ``t``, (n, width).

        Rows of another law's width, from before a switch of law, are left out.
        """
        rows = [row for row in self.plots if row[0] <= t + 1e-9 and len(row) == width][-most:]
        return np.array(rows).reshape(-1, width)

    def forget_after(self, t: float) -> None:
        """Drop everything after ``t`` (the run forks there)."""
        while self.moments and self.moments[-1].t > t + 1e-9:
            self.moments.pop()
        for trail in self.trails:
            while trail and trail[-1][0] > t + 1e-9:
                trail.pop()
        while self.plots and self.plots[-1][0] > t + 1e-9:
            self.plots.pop()

    @property
    def span(self) -> tuple[float, float]:
        """(earliest, latest) time one can go back to; (nan, nan) when empty."""
        if not self.moments:
            return float("nan"), float("nan")
        return self.moments[0].t, self.moments[-1].t

    def nbytes(self) -> int:
        """Bytes of the arrays held (checkpoints, trail points, plot rows)."""
        states = sum(m.main.nbytes + m.ghost.nbytes for m in self.moments)
        trails = sum(row.nbytes for trail in self.trails for _, row in trail)
        return states + trails + sum(row.nbytes for row in self.plots)

    def describe(self) -> str:
        """The panel's line: what can be scrubbed, how much it holds, and the cap."""
        lo, hi = self.span
        if lo != lo:
            return f"History: nothing yet (keeps the last {KEEP_S:g} s of a run)."
        return (
            f"History: {lo:.1f}–{hi:.1f} s, {len(self.moments)} checkpoints,"
            f" {self.nbytes() / 1e6:.1f} MB (keeps the last {KEEP_S:g} s of a run)."
        )
