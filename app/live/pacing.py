"""How many physics steps a tick of the session thread owes real time.

The session thread ticks at 60 Hz and steps the simulated time the wall clock advanced
since the last tick (times the slow-motion factor). A tick that came late (a page being
built on another thread, the compiled kernels loading) leaves time owed; the next ticks
pay it, at most :data:`MAX_BATCH_S` of simulated time each, so simulated time keeps to the
wall clock. Only a hitch longer than :data:`CATCH_UP_S` is dropped: the run then falls
behind real time, and its real-time factor says so.
"""

from __future__ import annotations

import dataclasses

MAX_BATCH_S = 0.2
"""Most simulated time one tick steps (the rest of what is owed waits for the next ticks)."""
CATCH_UP_S = 1.0
"""Most simulated time the run may owe real time; beyond it the rest is dropped."""


@dataclasses.dataclass
class Pacer:
    """What the run owes the wall clock, in simulated seconds."""

    owed_s: float = 0.0

    def due(self, wall_s: float, slowmo: float, dt: float) -> int:
        """Steps of ``dt`` to take now, ``wall_s`` after the last tick, and count them paid.

        Args:
            wall_s: Wall-clock seconds since the last tick.
            slowmo: Simulated seconds per wall second.
            dt: The physics step [s].

        """
        self.owed_s = min(self.owed_s + min(wall_s, CATCH_UP_S) * slowmo, CATCH_UP_S)
        n = min(int(self.owed_s / dt + 1e-9), int(MAX_BATCH_S / dt))
        self.owed_s -= n * dt
        return n

    def forgive(self) -> None:
        """Owe nothing: paused, or a run that starts from its beginning."""
        self.owed_s = 0.0
