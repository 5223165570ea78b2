"""Trimesh geometry for each visual object of a Pinocchio GeometryModel.

URDF primitives (box, cylinder, sphere, capsule) come from ``trimesh.creation``; meshes
are loaded from their resolved path and scaled by the object's ``meshScale``. Built once
per robot, then only poses change.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import numpy as np
import pinocchio as pin
import trimesh

from gyrodemo.rotations import matrix_from_wxyz, wxyz_from_matrix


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


def inflated(mesh: trimesh.Trimesh, by_m: float) -> trimesh.Trimesh:
    """A copy of ``mesh`` with every vertex moved ``by_m`` along its normal.

    Vertices at the same place (to 1e-6 m) share one normal, the area-weighted mean of the
    faces around them, so the shell stays closed where the mesh was.
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    _, place = np.unique(np.round(vertices / 1e-6).astype(np.int64), axis=0, return_inverse=True)
    place = place.ravel()
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    face_normals = np.cross(b - a, c - a)  # length: twice the face's area
    normals = np.zeros((place.max() + 1 if len(place) else 0, 3))
    for i in range(3):
        np.add.at(normals, place[faces[:, i]], face_normals)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    return trimesh.Trimesh(vertices + by_m * normals[place], faces, process=False)


def surface_samples(
    parts: list[VisualPart], spacing_m: float = 0.02, max_per_part: int = 3000, seed: int = 0
) -> list[tuple[int, np.ndarray]]:
    """Points spread over each part's surface, in its joint's frame.

    Args:
        parts: What to sample (see :func:`visual_parts`).
        spacing_m: About one point per ``spacing_m``² of surface [m].
        max_per_part: At most this many points on one part.
        seed: The same seed gives the same points.

    Returns:
        One (joint id, points (n, 3) [m] in that joint's frame) per part.

    """
    out = []
    for part in parts:
        count = int(np.clip(part.mesh.area / spacing_m**2, 8, max_per_part))
        points, _ = trimesh.sample.sample_surface(part.mesh, count, seed=seed)
        R = matrix_from_wxyz(part.wxyz)
        out.append((part.joint_id, np.asarray(points) @ R.T + part.position))
    return out


TOOL_MIN_M = 0.03
"""An end point this far beyond every visual of its link sits at the tip of a tool."""


@dataclasses.dataclass(frozen=True)
class Tool:
    """What the end point sits at the tip of, beyond its link's visuals (a held pen).

    A robot description draws the links; a frame-only end point past them (the WAM's
    ``pen``) is held by something the description does not draw: the scene draws it as a
    thin cylinder from the link's visuals to the end point.
    """

    joint_id: int
    """The joint whose frame carries it."""
    wxyz: np.ndarray
    """Its orientation in that frame (its z axis along the tool)."""
    position: np.ndarray
    """Its middle in that frame [m]."""
    length_m: float


def tool(robot: Any) -> Tool | None:
    """The tool from ``robot``'s end-point link to its end point; None if the link reaches it.

    Args:
        robot: A :class:`gyrodemo.Robot` (its model, visual model and end-point frame).

    """
    frame = robot.model.frames[robot.ee_frame_id]
    joint_id = int(frame.parentJoint)
    tip = np.asarray(frame.placement.translation, dtype=float)
    length = float(np.linalg.norm(tip))
    if length < TOOL_MIN_M:
        return None
    along = tip / length
    reach = 0.0  # how far along the tool the link's own visuals go
    for part in visual_parts(robot.visual_model):
        if part.joint_id == joint_id:
            local = np.asarray(part.mesh.vertices) @ matrix_from_wxyz(part.wxyz).T + part.position
            reach = max(reach, float(np.max(local @ along)))
    start = min(max(reach, 0.0), length)
    if length - start < TOOL_MIN_M:
        return None
    z = np.array([0.0, 0.0, 1.0])
    axis, c = np.cross(z, along), float(z @ along)
    if np.linalg.norm(axis) < 1e-9:
        wxyz = np.array([1.0, 0.0, 0.0, 0.0]) if c > 0 else np.array([0.0, 1.0, 0.0, 0.0])
    else:  # the shortest turn of z onto the tool's direction
        half = 0.5 * math.acos(max(-1.0, min(1.0, c)))
        wxyz = np.concatenate([[math.cos(half)], math.sin(half) * axis / np.linalg.norm(axis)])
    return Tool(joint_id, wxyz, 0.5 * (start + length) * along, length - start)
