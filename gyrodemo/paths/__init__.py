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
from gyrodemo.registry import Registry

BUILT_IN: tuple[str, ...] = (
    "gyrodemo.paths.line",
    "gyrodemo.paths.circle",
    "gyrodemo.paths.no_path",
    "gyrodemo.paths.ellipse",
    "gyrodemo.paths.polyline",
    "gyrodemo.paths.strokes",
)
"""The shipped path modules, each exposing its class as ``PATH``: one line per path."""

_REGISTRY: Registry[type[Path]] = Registry("path")
_PARAMS: dict[str, Param] = {}


def register(path: type[Path]) -> type[Path]:
    """Make ``path`` available as ``Scenario.path == path.kind``.

    A parameter name two paths share (e.g. ``alpha``) must be declared the same way by
    both: a flat name means one thing in every path.

    Raises:
        ValueError: The kind is taken by another class, or a parameter name clashes.

    """
    _REGISTRY.check_free(path.kind, path)  # before its parameters are declared
    params.declare(path.params_declared, section="path", owner=path.__name__)
    _REGISTRY.add(path.kind, path, same=path)
    for param in path.params_declared:
        _PARAMS[param.name] = param
    return path


def path_kinds() -> tuple[str, ...]:
    """Every registered path kind, in registration order."""
    return _REGISTRY.kinds()


def path_type(kind: str) -> type[Path]:
    """The path class registered as ``kind``.

    Raises:
        KeyError: No such path; the message lists the valid kinds.

    """
    return _REGISTRY.get(kind)


def path_params() -> dict[str, Param]:
    """Every registered path's parameters by flat name."""
    return dict(_PARAMS)


for _module in BUILT_IN:
    register(importlib.import_module(_module).PATH)
