"""The contract of a position APE shape: the force it pulls with and its potential.

The artificial potential energy Û_p = Σᵢ U(eᵢ) over the task error e = x̄ − x is separable;
a shape is the pair of one axis's potential U(e; K, λ) and its force f = −∂U/∂x = U'(e).
One module per shape holds a compiled ``force(e, k, lam)`` (by that name) and a class
meeting :class:`ApeShape`; :mod:`gyrodemo.law.compose` compiles the force into the step
kernel, and ``tests/test_ape_shapes.py`` checks every registered shape's force against its
potential by finite differences.
"""

from __future__ import annotations

from typing import ClassVar, Protocol

import numpy as np

Number = float | np.ndarray
"""A value or an array of them (the potentials work elementwise)."""


class ApeShape(Protocol):
    """One APE shape (stateless; K and λ come from the scenario)."""

    kind: ClassVar[str]
    """Its registered name, the scenario's ``ape`` value."""

    def potential(self, e: Number, k: float, lam: float) -> Number:
        """U(e) for one task axis (J): K stiffness, λ sharpness; elementwise on an array."""
        ...
