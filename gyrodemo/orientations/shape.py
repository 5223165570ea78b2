"""The orientation APE's shape: any position APE shape, applied to the orientation error.

Every orientation mode's potential is the thesis's quadratic one, Û_o = ½ γ s², in a
dimensionless error s: s = 2 sin(φ/2) for a full rotation φ away from R̄ (4.9), s = ‖a − ā‖
for one axis (4.12). Its torque is γ times the gradient of ½ s². A shape U(s; γ, λ_o) of
:mod:`gyrodemo.ape` (the thesis's quadratic, or log-cosh, Sec. 3.3) makes the potential
U(s) and the torque U'(s)/s × (gradient of ½ s²), that is the mode's torque scaled by

    U'(s) / (γ s),

which is 1 for the quadratic shape and tanh(λ_o s) / s for log-cosh: λ_o times stiffer near
the goal, and saturating far from it (the peak torque stays near γ). The step kernel
applies the factor (:mod:`gyrodemo.law.compose`); :func:`shaped_potential` is the potential
that the energy accounting and the tests' finite differences use.
"""

from __future__ import annotations

import importlib
import math

import numpy as np

from gyrodemo.ape.base import ApeShape
from gyrodemo.orientations.base import Potential


def shaped_potential(
    shape: ApeShape, quadratic: Potential, gamma: float, lam_o: float
) -> Potential:
    """U(s; γ, λ_o) from a mode's quadratic potential ½ γ s² (J).

    Args:
        shape: The orientation APE's shape.
        quadratic: The mode's potential ½ γ s² (one value or one per sample).
        gamma: γ (N m); 0 gives no potential.
        lam_o: λ_o, the shape's sharpness.

    """
    if gamma <= 0.0:
        return np.zeros_like(np.asarray(quadratic, dtype=float)) + 0.0
    s = np.sqrt(np.maximum(2.0 * np.asarray(quadratic, dtype=float) / gamma, 0.0))
    return shape.potential(s, gamma, lam_o)


def peak_torque(shape: ApeShape, gamma: float, lam_o: float, samples: int = 4001) -> float:
    """The largest restoring torque (N m) of the shape over every error angle φ ∈ [0, π].

    The torque about the error axis is dU/dφ = U'(s) cos(φ/2) with s = 2 sin(φ/2): for the
    quadratic shape γ sin φ, largest (γ) at 90°. Two shapes compared at equal peak torque
    ask the same of the motors far from the goal.
    """
    force = importlib.import_module(type(shape).__module__).force
    best = 0.0
    for phi in np.linspace(0.0, math.pi, samples):
        half = 0.5 * float(phi)
        best = max(best, force(2.0 * math.sin(half), gamma, lam_o) * math.cos(half))
    return best
