"""Gain schedules of the position gyroscopic force, one module each, by ``kind``.

A new schedule is one module meeting :class:`~gyrodemo.gains.base.GainSchedule` (with a
compiled ``gain``) plus one line in :data:`BUILT_IN`, or a call to :func:`register`. Its
parameters become settings with flat names, in the "law" section.
"""

from __future__ import annotations

import importlib

from gyrodemo import params
from gyrodemo.gains.base import MAX_PARAMS, GainSchedule

BUILT_IN: tuple[str, ...] = ("gyrodemo.gains.constant",)
"""The shipped schedule modules, each exposing its class as ``SCHEDULE``."""

_REGISTRY: dict[str, type[GainSchedule]] = {}


def register(schedule: type[GainSchedule]) -> type[GainSchedule]:
    """Make ``schedule`` available as ``Scenario.k_pg_mode == schedule.kind``.

    Raises:
        ValueError: The kind is taken, too many parameters, or a parameter name clashes.

    """
    taken = _REGISTRY.get(schedule.kind)
    if taken is not None and taken is not schedule:
        raise ValueError(f"gain schedule {schedule.kind!r} is already registered")
    if len(schedule.params_declared) > MAX_PARAMS:
        raise ValueError(f"a gain schedule declares at most {MAX_PARAMS} parameters")
    params.declare(schedule.params_declared, section="law", owner=schedule.__name__)
    _REGISTRY[schedule.kind] = schedule
    return schedule


def gain_kinds() -> tuple[str, ...]:
    """Every registered schedule, in registration order."""
    return tuple(_REGISTRY)


def gain_schedule(kind: str) -> type[GainSchedule]:
    """The schedule registered as ``kind``.

    Raises:
        KeyError: No such schedule; the message lists the valid ones.

    """
    try:
        return _REGISTRY[kind]
    except KeyError:
        raise KeyError(f"unknown gain schedule {kind!r}; valid: {', '.join(_REGISTRY)}") from None


for _module in BUILT_IN:
    register(importlib.import_module(_module).SCHEDULE)
