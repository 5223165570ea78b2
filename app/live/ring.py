"""Fixed-capacity ring buffers of rows: trails and plot histories that never grow."""

from __future__ import annotations

import numpy as np


class Ring:
    """The last ``capacity`` rows of width ``width``, oldest first on read.

    Args:
        capacity: Rows kept.
        width: Floats per row.

    """

    def __init__(self, capacity: int, width: int):
        self._buf = np.zeros((capacity, width))
        self._next = 0
        self._full = False

    def __len__(self) -> int:
        return self._buf.shape[0] if self._full else self._next

    def push(self, row: np.ndarray | list[float]) -> None:
        """Append one row, overwriting the oldest when full."""
        self._buf[self._next] = row
        self._next += 1
        if self._next == self._buf.shape[0]:
            self._next = 0
            self._full = True

    def rows(self) -> np.ndarray:
        """A copy of the stored rows, oldest first, (len, width)."""
        if not self._full:
            return self._buf[: self._next].copy()
        return np.concatenate([self._buf[self._next :], self._buf[: self._next]])

    def clear(self) -> None:
        """Forget every row."""
        self._next = 0
        self._full = False
