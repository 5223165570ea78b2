"""The contract every desired path meets, and what the controller asks of it.

A path is a desired velocity field v̄(x) that encodes a curve (thesis Sec. 3.2.3), plus
what drawing and metrics need. One module per path holds:

- a compiled ``velocity(params, p, dim, out)`` that writes v̄(p) into ``out[:dim]``
  (``params`` is the path's own array; the function may keep state in it, e.g. the active
  segment of a polyline);
- a class meeting :class:`Path` (an instance: one path placed in the task space) whose
  ``build`` classmethod places it from its parameters, the anchor (where the end effector
  starts) and the goal.

A path whose APE goal moves (writing, :mod:`gyrodemo.paths.strokes`) also holds a compiled
``attractor(params, goal, dim, out)`` that writes the APE's goal of this step into ``out``,
and its class sets ``moves_goal = True`` and gives ``target()`` (the goal now) and
``targets(points)`` (the goal at each point of a trajectory, from the path's start), which
the energy accounting reads; for the others the APE pulls to the scenario's goal.

Its module is registered with one line in :mod:`gyrodemo.paths`. :mod:`gyrodemo.law.compose`
puts the velocity into one compiled step kernel with the law and the orientation mode.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar, Protocol, TypeGuard

import numpy as np

from gyrodemo.params import Param, Value

Floats = Sequence[float] | np.ndarray
"""A vector given as a sequence of floats or a NumPy array."""

VelocityKernel = Callable[[np.ndarray, np.ndarray, int, np.ndarray], None]
"""A path's compiled ``velocity(params, p, dim, out)``."""


class Path(Protocol):
    """One desired path placed in the task space: what the law, metrics and drawing use.

    Task points are (x, y), (x, y, z) or (x, y, θ): ``dim`` coordinates.
    """

    kind: ClassVar[str]
    """Its registered name, the scenario's ``path`` value."""
    params_declared: ClassVar[tuple[Param, ...]]
    """The parameters it reads from a scenario, by flat name."""
    deviation_metric: ClassVar[str]
    """The metric its :meth:`deviation` feeds: max_path_deviation_m or max_contour_error_m."""
    steers: ClassVar[bool]
    """False when there is no field (v̄ = 0): the gyroscopic position term is then off."""

    params: np.ndarray
    """The packed parameters (and state) its compiled velocity reads."""
    dim: int
    """Task-space dimension."""

    @classmethod
    def build(
        cls,
        values: Mapping[str, Value],
        anchor: Sequence[float],
        goal: Sequence[float],
        *,
        planar: bool,
    ) -> Path:
        """Place the path from its parameters, the anchor and the goal.

        Args:
            values: Every declared parameter's value.
            anchor: Where the path starts (the end effector when it was placed), dim entries.
            goal: The APE goal, dim entries.
            planar: The arm is planar: the first two coordinates are its plane (and a third
                is θ); else they are (x, y, z) in the world.

        """
        ...

    def __call__(self, x: Floats) -> np.ndarray:
        """Desired velocity v̄ at the task point ``x`` (dim,)."""
        ...

    def deviation(self, points: np.ndarray) -> np.ndarray:
        """Distance [m] of each point (rows of 2 or 3 position coordinates) from the curve."""
        ...

    def polyline(self, n: int | None = None) -> np.ndarray:
        """Points along the curve for drawing, (n, dim); None: the path's own resolution."""
        ...

    def desired_length(self, n: int) -> float | None:
        """Length [m] from anchor to goal over the first ``n`` (position) coordinates.

        None for a closed curve, which has no one length from start to goal.
        """
        ...


class MovingGoal(Protocol):
    """A path whose APE goal steps from waypoint to waypoint (see the module docstring)."""

    moves_goal: ClassVar[bool]

    def target(self) -> np.ndarray:
        """The APE's goal now (dim,)."""
        ...

    def targets(self, points: np.ndarray) -> np.ndarray:
        """The APE's goal at each point of a trajectory from the path's start (N, dim)."""
        ...

    def inking(self) -> bool:
        """Whether the pen is down now (the trail drawn as ink); False on a pen-up move."""
        ...


def moves_goal(path: object) -> TypeGuard[MovingGoal]:
    """True for a path whose APE goal moves from waypoint to waypoint."""
    return bool(getattr(path, "moves_goal", False))


def evaluate(velocity: VelocityKernel, params: np.ndarray, x: Floats) -> np.ndarray:
    """v̄(x) through a path's compiled velocity, for use outside the law (a copy of params).

    The copy keeps a stateful path's state untouched by a query from drawing or tests.
    """
    dim = len(x)
    p = np.zeros(3)
    p[:dim] = np.asarray(x, dtype=float)
    out = np.zeros(3)
    velocity(params.copy(), p, dim, out)
    return out[:dim]


def values_for(declared: Sequence[Param], values: Mapping[str, Any]) -> dict[str, Value]:
    """Every declared parameter's value: from ``values`` where given, else its default."""
    return {p.name: values.get(p.name, p.default) for p in declared}
