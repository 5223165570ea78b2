"""Trimesh geometry for each visual object of a Pinocchio GeometryModel.

URDF primitives (box, cylinder, sphere, capsule) come from ``trimesh.creation``; meshes
are loaded from their resolved path and scaled by the object's ``meshScale``. Built once
per robot, then only poses change.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import numpy as np
import pinocchio as pin
import trimesh

from gyrodemo.rotations import wxyz_from_matrix


@dataclasses.dataclass(frozen=True)
class VisualPart:
    """One drawable piece: its mesh, colour and fixed placement on its parent joint."""

    name: str
    joint_id: int
    mesh: trimesh.Trimesh
    rgba: tuple[float, float, float, float]
    wxyz: np.ndarray
    """Orientation in the parent joint's frame (4,)."""
    position: np.ndarray
    """Position in the parent joint's frame (3,) [m]."""
    textured: bool
    """True when the mesh file brings its own materials (draw it as loaded)."""


@functools.lru_cache(maxsize=64)
def _load_mesh(path: str) -> trimesh.Trimesh:
    mesh = trimesh.load(path, force="mesh")
    assert isinstance(mesh, trimesh.Trimesh)
    return mesh


def _primitive(geometry: Any) -> trimesh.Trimesh | None:  # a hpp-fcl shape
    kind = type(geometry).__name__
    if kind == "Box":
        return trimesh.creation.box(extents=2.0 * np.asarray(geometry.halfSide))
    if kind == "Cylinder":
        return trimesh.creation.cylinder(
            radius=geometry.radius, height=2.0 * geometry.halfLength, sections=32
        )
    if kind == "Sphere":
        return trimesh.creation.icosphere(subdivisions=2, radius=geometry.radius)
    if kind == "Capsule":
        return trimesh.creation.capsule(
            height=2.0 * geometry.halfLength, radius=geometry.radius, count=[24, 12]
        )
    return None


def visual_parts(geom_model: pin.GeometryModel) -> list[VisualPart]:
    """Every visual object of ``geom_model`` as a :class:`VisualPart` (unknown kinds skipped)."""
    parts = []
    for g in geom_model.geometryObjects:
        mesh = _primitive(g.geometry)
        textured = False
        if mesh is None and g.meshPath and not g.meshPath.isupper():
            mesh = _load_mesh(g.meshPath).copy()
            scale = np.asarray(g.meshScale, dtype=float)
            if not np.allclose(scale, 1.0):
                mesh.apply_scale(scale)
            textured = not g.overrideMaterial
        if mesh is None:
            continue
        rgba = tuple(float(c) for c in g.meshColor)
        parts.append(
            VisualPart(
                g.name,
                int(g.parentJoint),
                mesh,
                rgba,  # type: ignore[arg-type]
                wxyz_from_matrix(g.placement.rotation),
                g.placement.translation.copy(),
                textured,
            )
        )
    return parts
