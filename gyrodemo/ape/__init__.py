"""Position APE shapes, one module each, found through a registry by their ``kind``.

A new shape is one module meeting :class:`~gyrodemo.ape.base.ApeShape` (with a compiled
``force``) plus one line in :data:`BUILT_IN`, or a call to :func:`register`.
"""

from __future__ import annotations

import importlib

from gyrodemo.ape.base import ApeShape
from gyrodemo.registry import Registry

BUILT_IN: tuple[str, ...] = ("gyrodemo.ape.quadratic", "gyrodemo.ape.logcosh")
"""The shipped shape modules, each exposing its class as ``SHAPE``."""

_REGISTRY: Registry[ApeShape] = Registry("APE shape")


def register(shape: type[ApeShape]) -> type[ApeShape]:
    """Make ``shape`` available as ``Scenario.ape == shape.kind``.

    Raises:
        ValueError: The kind is taken by another class.

    """
    _REGISTRY.add(shape.kind, shape(), same=shape)
    return shape


def ape_kinds() -> tuple[str, ...]:
    """Every registered shape, in registration order."""
    return _REGISTRY.kinds()


def ape_shape(kind: str) -> ApeShape:
    """The shape registered as ``kind``.

    Raises:
        KeyError: No such shape; the message lists the valid ones.

    """
    return _REGISTRY.get(kind)


for _module in BUILT_IN:
    register(importlib.import_module(_module).SHAPE)
