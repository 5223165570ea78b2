"""The quadratic APE: U = ½ K e², force K e (thesis eq. 3.5)."""

from __future__ import annotations

from typing import ClassVar

from numba import njit

from gyrodemo.ape.base import Number


@njit(cache=True)
def force(e: float, k: float, lam: float) -> float:
    """K e."""
    return k * e


class Quadratic:
    """A spring: the force grows with the error."""

    kind: ClassVar[str] = "quadratic"

    def potential(self, e: Number, k: float, lam: float) -> Number:
        """½ K e²."""
        return 0.5 * k * e * e


SHAPE = Quadratic
