"""What a control's value may be: the refusal of a value and the checks of numbers and presses.

The gate (:mod:`.inbound`) runs these on every value a client sends; a check returns the
value to apply or raises :class:`Refusal`, whose message says what is valid.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from gyrodemo.messages import quote

MAX_TEXT = 200
"""Longest string accepted in any message."""


class Refusal(ValueError):
    """A value a control does not take; the message says what is valid."""


def finite_number(value: object) -> float:
    """``value`` as a float if it is a finite int or float (not a bool).

    Raises:
        Refusal: Anything else.

    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise Refusal(f"{quote(value)} is not a number")
    number = float(value)
    if not math.isfinite(number):
        raise Refusal(f"{quote(value)} is not a finite number")
    return number


def finite_vector(value: object, n: int, bound: float) -> tuple[float, ...]:
    """``value`` as ``n`` finite floats each within ±``bound``.

    Raises:
        Refusal: Wrong length, a non-number, a non-finite or an out-of-bound entry.

    """
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise Refusal(f"expected {n} numbers, got {quote(value)}")
    out = tuple(finite_number(v) for v in value)
    if any(abs(v) > bound for v in out):
        raise Refusal(f"{quote(value)} is outside ±{bound:g}")
    return out


def number_check(lo: float, hi: float) -> Callable[[Any], float]:
    """The check of a slider or number box: a finite number in [lo, hi]."""

    def check(value: Any) -> float:
        number = finite_number(value)
        if not lo <= number <= hi:
            raise Refusal(f"{quote(value)} is outside {lo:g} to {hi:g}")
        return number

    return check


def press(value: Any) -> bool:
    """The check of a button: a press is ``True``.

    Raises:
        Refusal: Anything else.

    """
    if value is not True:
        raise Refusal(f"{quote(value)} is not a press")
    return True
