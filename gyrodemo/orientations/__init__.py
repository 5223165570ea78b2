"""Orientation modes, one module each, found through a registry by their ``kind``.

A new mode is one module meeting :class:`~gyrodemo.orientations.base.OrientationMode`
plus one line in :data:`BUILT_IN`, or a call to :func:`register` from your own code.
"""

from __future__ import annotations

import importlib

from gyrodemo.orientations.base import OrientationMode
from gyrodemo.registry import Registry

BUILT_IN: tuple[str, ...] = (
    "gyrodemo.orientations.none",
    "gyrodemo.orientations.full",
    "gyrodemo.orientations.axis",
    "gyrodemo.orientations.planar",
)
"""The shipped orientation modules, each exposing its class as ``MODE``."""

_REGISTRY: Registry[OrientationMode] = Registry("orientation")


def register(mode: type[OrientationMode]) -> type[OrientationMode]:
    """Make ``mode`` available as ``Scenario.orientation == mode.kind``.

    Raises:
        ValueError: The kind is taken by another class.

    """
    _REGISTRY.add(mode.kind, mode(), same=mode)
    return mode


def orientation_kinds() -> tuple[str, ...]:
    """Every registered mode, in registration order."""
    return _REGISTRY.kinds()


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
    return _REGISTRY.get(kind)


for _module in BUILT_IN:
    register(importlib.import_module(_module).MODE)
