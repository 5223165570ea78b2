"""Gain schedules of the position gyroscopic force, one module each, by ``kind``.

A new schedule is one module meeting :class:`~gyrodemo.gains.base.GainSchedule` (with a
compiled ``gain``) plus one line in :data:`BUILT_IN`, or a call to :func:`register`. Its
parameters become settings with flat names, in the "law" section.
"""

from __future__ import annotations

import importlib

from gyrodemo import params
from gyrodemo.gains.base import MAX_PARAMS, GainSchedule
from gyrodemo.params import Param
from gyrodemo.registry import Registry

BUILT_IN: tuple[str, ...] = ("gyrodemo.gains.constant", "gyrodemo.gains.speed_normalised")
"""The shipped schedule modules, each exposing its class as ``SCHEDULE``."""

_REGISTRY: Registry[type[GainSchedule]] = Registry("gain schedule")
_PARAMS: dict[str, Param] = {}


def register(schedule: type[GainSchedule]) -> type[GainSchedule]:
    """Make ``schedule`` available as ``Scenario.k_pg_mode == schedule.kind``.

    Raises:
        ValueError: The kind is taken, too many parameters, or a parameter name clashes.

    """
    if len(schedule.params_declared) > MAX_PARAMS:
        raise ValueError(f"a gain schedule declares at most {MAX_PARAMS} parameters")
    _REGISTRY.check_free(schedule.kind, schedule)  # before its parameters are declared
    params.declare(schedule.params_declared, section="law", owner=schedule.__name__)
    _REGISTRY.add(schedule.kind, schedule, same=schedule)
    for param in schedule.params_declared:
        _PARAMS[param.name] = param
    return schedule


def gain_kinds() -> tuple[str, ...]:
    """Every registered schedule, in registration order."""
    return _REGISTRY.kinds()


def gain_schedule(kind: str) -> type[GainSchedule]:
    """The schedule registered as ``kind``.

    Raises:
        KeyError: No such schedule; the message lists the valid ones.

    """
    return _REGISTRY.get(kind)


def gain_params() -> dict[str, Param]:
    """Every registered schedule's parameters by flat name."""
    return dict(_PARAMS)


for _module in BUILT_IN:
    register(importlib.import_module(_module).SCHEDULE)
