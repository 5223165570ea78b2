"""The per-control-step samples of a run, preallocated and packed in one array.

One row per sample, in the column layout of :func:`gyrodemo.law.fused.log_columns`, so the
batched step (:meth:`gyrodemo.simulator.Simulator.advance`) writes a sample in the same
compiled call as the step, from one array argument.
"""

from __future__ import annotations

import numpy as np

from gyrodemo.law import fused


class RunLog:
    """Samples of a run: t, gyroscopic power, kinetic energy, q, q̇, τ, τ_g, x, R, p, v̄.

    Args:
        capacity: Most rows it holds.
        nq: Configuration size.
        nv: Velocity size.
        dim: Task dimension (2 or 3).

    """

    def __init__(self, capacity: int, nq: int, nv: int, dim: int):
        self.array = np.empty((capacity, fused.log_width(nq, nv, dim)))
        """The packed rows (capacity, width); the first :attr:`count` are samples."""
        self.count = 0
        """Rows written."""
        self._columns = fused.log_columns(nq, nv, dim)

    @property
    def full(self) -> bool:
        """True when no row is left."""
        return self.count >= self.array.shape[0]

    def append(self, t: float, scalars: tuple[float, float], state: tuple[np.ndarray, ...]) -> None:
        """Append one sample of a control step.

        ``scalars`` are (gyroscopic power, kinetic energy); ``state`` is (q, q̇, τ, τ_g, x,
        R, p, v̄).

        Raises:
            IndexError: The log is full.

        """
        if self.full:
            raise IndexError(f"the run log holds {self.array.shape[0]} samples; it is full")
        q, v, tau, tau_gyro, x, R, p, v_bar = state
        parts = (tau_gyro, x, R, p, v_bar, np.array(scalars))
        fused.log_row(self.array, self.count, t, (q, v, tau), parts)
        self.count += 1

    def column(self, name: str) -> np.ndarray:
        """The samples of one quantity (a view): (N,) for the scalars, (N, 3, 3) for R."""
        start, stop = self._columns[name]
        block = self.array[: self.count, start:stop]
        if name in ("t", "power", "kinetic"):
            return block[:, 0]
        if name == "R":
            return block.reshape(self.count, 3, 3)
        return block
