"""Position APE shapes, one module each, found through a registry by their ``kind``.

A new shape is one module meeting :class:`~gyrodemo.ape.base.ApeShape` (with a compiled
``force``) plus one line in :data:`BUILT_IN`, or a call to :func:`register`.
"""

from __future__ import annotations

import importlib

from gyrodemo.ape.base import ApeShape

BUILT_IN: tuple[str, ...] = ("gyrodemo.ape.quadratic", "gyrodemo.ape.logcosh")
"""The shipped shape modules, each exposing its class as ``SHAPE``."""

_REGISTRY: dict[str, ApeShape] = {}


def register(shape: type[ApeShape]) -> type[ApeShape]:
    """Make ``shape`` available as ``Scenario.ape == shape.kind``.

    Raises:
        ValueError: The kind is taken by another class.

    """
    taken = _REGISTRY.get(shape.kind)
    if taken is not None and type(taken) is not shape:
        raise ValueError(f"APE shape {shape.kind!r} is already registered")
    _REGISTRY[shape.kind] = shape()
    return shape


def ape_kinds() -> tuple[str, ...]:
    """Every registered shape, in registration order."""
    return tuple(_REGISTRY)


def ape_shape(kind: str) -> ApeShape:
    """The shape registered as ``kind``.

    Raises:
        KeyError: No such shape; the message lists the valid ones.

    """
    try:
        return _REGISTRY[kind]
    except KeyError:
        raise KeyError(f"unknown APE shape {kind!r}; valid: {', '.join(_REGISTRY)}") from None


for _module in BUILT_IN:
    register(importlib.import_module(_module).SHAPE)
