"""Desired paths, one module each, found through a registry by their ``kind``.

A new path is one module meeting :class:`~gyrodemo.paths.base.Path` (read that module's
docstring) plus one line in :data:`BUILT_IN` below, or a call to :func:`register` from
your own code. A path declares its parameters (flat names, ranges, units, sliders) where
it is defined; scenarios, ``--set``, the app's panel and validation read them from here.
"""

from __future__ import annotations

import importlib

from gyrodemo import params
from gyrodemo.params import Param
from gyrodemo.paths.base import Path

BUILT_IN: tuple[str, ...] = (
    "gyrodemo.paths.line",
    "gyrodemo.paths.circle",
    "gyrodemo.paths.no_path",
    "gyrodemo.paths.ellipse",
    "gyrodemo.paths.polyline",
)
"""The shipped path modules, each exposing its class as ``PATH``: one line per path."""

_REGISTRY: dict[str, type[Path]] = {}
_PARAMS: dict[str, Param] = {}


def register(path: type[Path]) -> type[Path]:
    """Make ``path`` available as ``Scenario.path == path.kind``.

    A parameter name two paths share (e.g. ``alpha``) must be declared the same way by
    both: a flat name means one thing in every path.

    Raises:
        ValueError: The kind is taken by another class, or a parameter name clashes.

    """
    taken = _REGISTRY.get(path.kind)
    if taken is not None and taken is not path:
        raise ValueError(f"path kind {path.kind!r} is already registered by {taken.__name__}")
    params.declare(path.params_declared, section="path", owner=path.__name__)
    _REGISTRY[path.kind] = path
    for param in path.params_declared:
        _PARAMS[param.name] = param
    return path


def path_kinds() -> tuple[str, ...]:
    """Every registered path kind, in registration order."""
    return tuple(_REGISTRY)


def path_type(kind: str) -> type[Path]:
    """The path class registered as ``kind``.

    Raises:
        KeyError: No such path; the message lists the valid kinds.

    """
    try:
        return _REGISTRY[kind]
    except KeyError:
        raise KeyError(f"unknown path {kind!r}; valid paths: {', '.join(_REGISTRY)}") from None


def path_params() -> dict[str, Param]:
    """Every registered path's parameters by flat name."""
    return dict(_PARAMS)


for _module in BUILT_IN:
    register(importlib.import_module(_module).PATH)
