"""The library's exceptions: one base class, each subclass naming what went wrong.

Each also derives from the built-in exception callers caught before there were typed ones
(``ValueError``, ``RuntimeError``), so ``except ValueError`` keeps working.
"""

from __future__ import annotations

import math
from typing import Any


class GyrodemoError(Exception):
    """Base class of every error the library raises on purpose."""


class InvalidScenario(GyrodemoError, ValueError):
    """A scenario name, field, value or combination the library does not take.

    The message names the field and what is valid (its range or choices).
    """


class SimulationDiverged(GyrodemoError, RuntimeError):
    """A run produced a non-finite state or a runaway speed.

    Attributes:
        result: The trajectory up to the last good state (a ``Result``), or None.
        time_s: Simulated time at which it diverged.

    """

    def __init__(self, message: str, result: Any = None, time_s: float = math.nan):
        super().__init__(message)
        self.result = result
        self.time_s = time_s
