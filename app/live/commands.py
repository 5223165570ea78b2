"""What a viewer can ask of the live run: typed commands, applied in order by the session.

GUI callbacks (on viser's thread pool) never touch a simulator: each turns what a viewer
did into one of these commands and puts it in the run's queue (:class:`app.live.intent.Intent`).
The session thread takes the queue between two ticks and applies the commands in the order
they came; what it applied to the run is what the run's tape records (goal moves, changes,
pauses).

A command holds values already checked by the gate and the caller (a goal of finite numbers,
changes validated against the scenario they apply to); the session applies them and never
trusts them further than that.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np


@dataclasses.dataclass(frozen=True, eq=False)
class MoveGoal:
    """Move the goal: a world position and, from a turned gizmo, a rotation."""

    position: np.ndarray
    """World position (3,), finite; the session clamps it to the arm's reach."""
    rotation: np.ndarray | None = None
    """Rotation matrix (3, 3), finite (None: the orientation goal stays)."""

    def __post_init__(self) -> None:
        p = np.array(self.position, dtype=float)
        R = None if self.rotation is None else np.array(self.rotation, dtype=float)
        if p.shape != (3,) or not np.isfinite(p).all():
            raise ValueError("the goal position must be 3 finite coordinates")
        if R is not None and (R.shape != (3, 3) or not np.isfinite(R).all()):
            raise ValueError("the goal rotation must be a finite 3x3 matrix")
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "rotation", R)


@dataclasses.dataclass(frozen=True)
class Change:
    """Change settings by flat name (validated first: see ``Session.propose``)."""

    changes: Mapping[str, Any]


@dataclasses.dataclass(frozen=True)
class Reset:
    """Both arms back to the start at rest; the goal stays, the path re-anchors."""

    then_pause: bool = False
    """Wait paused at the start (a question freezes the run there)."""


@dataclasses.dataclass(frozen=True)
class RestoreGoal:
    """Put the goal back where the scenario puts it (both arms retarget from where they are)."""


@dataclasses.dataclass(frozen=True)
class Switch:
    """Load another scenario, or another robot's default scenario."""

    kind: str
    """"scenario" or "robot"."""
    name: str


@dataclasses.dataclass(frozen=True)
class Reload:
    """Load the preset scenario whole again: gains, goal and start (paced like a switch)."""


@dataclasses.dataclass(frozen=True, eq=False)
class Play:
    """Play a tape (a :class:`gyrodemo.Tape`) from its start, looping."""

    tape: Any
    held: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    """Settings kept over the whole tape: its hand motion with other gains."""


@dataclasses.dataclass(frozen=True)
class Scrub:
    """Show the run as it was at simulated time ``t`` (the latest checkpoint before it)."""

    t: float


@dataclasses.dataclass(frozen=True)
class Fork:
    """Go on from the past moment shown, with the settings as they are now."""


@dataclasses.dataclass(frozen=True)
class Step:
    """Take ``n`` physics steps while paused (ignored while the run goes on by itself)."""

    n: int


Command = MoveGoal | Change | Reset | RestoreGoal | Switch | Reload | Play | Scrub | Fork | Step
"""Everything a viewer can ask of the run that happens once (levels such as pause, slow
motion and loop are :class:`app.live.intent.Levels`)."""

#: Commands that load another run: what was asked of the old run before them is moot.
LOADS = (Switch, Reload)

#: Commands that go on from the past moment shown while scrubbing (the run forks there).
GOES_ON = (Fork, Change, MoveGoal, Step, RestoreGoal)

#: Commands that take over from a tape being played (the run goes on live from there).
TAKES_OVER = (Change, MoveGoal, Reset, RestoreGoal, Switch, Reload)
