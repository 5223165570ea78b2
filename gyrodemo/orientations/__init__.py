"""Orientation modes, one module each, found through a registry by their ``kind``.

A new mode is one module meeting :class:`~gyrodemo.orientations.base.OrientationMode`
plus one line in :data:`BUILT_IN`, or a call to :func:`register` from your own code.
"""

from __future__ import annotations

import importlib

from gyrodemo.orientations.base import OrientationMode

BUILT_IN: tuple[str, ...] = (
    "gyrodemo.orientations.none",
    "gyrodemo.orientations.full",
    "gyrodemo.orientations.axis",
    "gyrodemo.orientations.planar",
)
"""The shipped orientation modules, each exposing its class as ``MODE``."""

_REGISTRY: dict[str, OrientationMode] = {}


def register(mode: type[OrientationMode]) -> type[OrientationMode]:
    """Make ``mode`` available as ``Scenario.orientation == mode.kind``.

    Raises:
        ValueError: The kind is taken by another class.

    """
    taken = _REGISTRY.get(mode.kind)
    if taken is not None and type(taken) is not mode:
        raise ValueError(f"orientation {mode.kind!r} is already registered")
    _REGISTRY[mode.kind] = mode()
    return mode


def orientation_kinds() -> tuple[str, ...]:
    """Every registered mode, in registration order."""
    return tuple(_REGISTRY)


def modes_for(planar: bool) -> tuple[str, ...]:
    """The modes an arm takes: planar arms or spatial ones."""
    return tuple(
        kind
        for kind, mode in _REGISTRY.items()
        if (mode.planar_arms if planar else mode.spatial_arms)
    )


def orientation_mode(kind: str) -> OrientationMode:
    """The mode registered as ``kind``.

    Raises:
        KeyError: No such mode; the message lists the valid ones.

    """
    try:
        return _REGISTRY[kind]
    except KeyError:
        valid = ", ".join(_REGISTRY)
        raise KeyError(f"unknown orientation {kind!r}; valid: {valid}") from None


for _module in BUILT_IN:
    register(importlib.import_module(_module).MODE)
