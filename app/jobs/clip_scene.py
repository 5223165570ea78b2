"""The 3-D scene painted into an image, for a clip: no browser, no GPU.

The same scene the app draws, from the same camera (:mod:`app.scene.framing`): the arm and
its translucent ghost (flat-shaded triangles, far ones first), the ground's grid, the desired
path, both trails (the arm's coloured by its deviation and wide off the path,
:mod:`app.scene.trail_look`) and the goal marker, in :data:`gyrodemo.palette.STANDARD`.
Meshes of many triangles are thinned by vertex clustering to about :data:`TRIANGLES` for
the whole arm, so a frame paints in tens of milliseconds with Pillow.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
from PIL import Image, ImageDraw

from gyrodemo.palette import STANDARD, Palette
from gyrodemo.rotations import matrix_from_wxyz

from ..live.kinematics import LinkPoser
from ..live.snapshot import ArmView, Snapshot
from ..scene.draw import GHOST_OPACITY, apart_from_ghost
from ..scene.framing import (
    VFOV_RAD,
    _poses_on_the_way,
    arm_on_the_way,
    camera_view,
    gizmo_size,
    goal_matters,
    ground_height,
    view_direction,
)
from ..scene.meshes import visual_parts
from ..scene.trail_look import deviation_colors, off_path, trail_red_m

TRIANGLES = 6000
"""About how many triangles the arm keeps (the ghost as many)."""
LIGHT = np.array([0.3, -0.4, 0.87]) / np.linalg.norm([0.3, -0.4, 0.87])
AMBIENT = 0.45


def thinned(vertices: np.ndarray, faces: np.ndarray, keep: int) -> tuple[np.ndarray, np.ndarray]:
    """A mesh with at most about ``keep`` faces, collapsed faces dropped.

    Vertices are merged on a grid: the finest whose merge leaves few enough faces.
    """
    if len(faces) <= keep:
        return vertices, faces
    extent = float(np.ptp(vertices, axis=0).max()) or 1.0
    cell = extent / 256.0
    while True:
        keys = np.floor(vertices / cell).astype(np.int64)
        _, inverse = np.unique(keys, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        f = inverse[faces]
        alive = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
        if alive.sum() <= keep or cell > extent:
            n = int(inverse.max()) + 1
            sums = np.zeros((n, 3))
            np.add.at(sums, inverse, vertices)
            counts = np.bincount(inverse, minlength=n)[:, None]
            return sums / np.maximum(counts, 1), f[alive]
        cell *= 1.25


@dataclasses.dataclass(frozen=True)
class _Part:
    joint: int  # index into the arm's link frames
    vertices: np.ndarray  # in the joint's frame
    faces: np.ndarray
    rgb: tuple[int, int, int]


class ClipScene:
    """Paints snapshots of one run (one robot and scenario) at one size.

    Args:
        first: The run's first snapshot: its robot, path and goal frame the camera.
        size: (width, height) of the 3-D view [px].
        look: The palette.

    """

    def __init__(self, first: Snapshot, size: tuple[int, int], look: Palette = STANDARD):
        self.size, self.look = size, look
        robot = first.robot
        index = {j: k for k, j in enumerate(LinkPoser(robot).joint_ids)}
        parts = visual_parts(robot.visual_model)
        total = max(1, sum(len(p.mesh.faces) for p in parts))
        self.parts: list[_Part] = []
        for part in parts:
            keep = max(12, int(TRIANGLES * len(part.mesh.faces) / total))
            local = np.asarray(part.mesh.vertices, float) @ matrix_from_wxyz(part.wxyz).T
            vertices, faces = thinned(local + part.position, np.asarray(part.mesh.faces), keep)
            rgb = look.arm_light if index[part.joint_id] % 2 == 0 else look.arm_dark
            if part.rgba[:3] != (0.3499999940395355, 0.3499999940395355, 0.3799999952316284):
                r, g, b = (int(255 * c) for c in part.rgba[:3])
                rgb = (r, g, b)
            self.parts.append(_Part(index[part.joint_id], vertices, faces, apart_from_ghost(rgb)))
        poses = _poses_on_the_way(first) if goal_matters(first.scenario) else []
        view = view_direction(first, poses)
        way = arm_on_the_way(first, poses) if poses else None
        self.look_at, self.eye = camera_view(first, VFOV_RAD, size[0] / size[1], view, way=way)
        forward = self.look_at - self.eye
        self.forward = forward / np.linalg.norm(forward)
        right = np.cross(self.forward, [0.0, 0.0, 1.0])
        self.right = right / np.linalg.norm(right)
        self.up = np.cross(self.right, self.forward)
        self.focal = 0.5 * size[1] / math.tan(0.5 * VFOV_RAD)
        self.ground_z = ground_height(robot)
        self.colors = deviation_colors(trail_red_m(first), look)
        self.off = off_path(first, look)
        self.goal_size = gizmo_size(first)

    # ----------------------------------------------------------------- projection
    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (n, 2) and depths (n,) of world points (n, 3)."""
        d = np.asarray(points, float) - self.eye
        z = d @ self.forward
        zs = np.maximum(z, 1e-3)
        u = 0.5 * self.size[0] + self.focal * (d @ self.right) / zs
        v = 0.5 * self.size[1] - self.focal * (d @ self.up) / zs
        return np.stack([u, v], axis=1), z

    # ---------------------------------------------------------------------- paint
    def paint(self, snap: Snapshot) -> Image.Image:
        """The 3-D view of ``snap`` as an RGB image."""
        image = Image.new("RGB", self.size, self.look.background)
        draw = ImageDraw.Draw(image, "RGBA")
        self._ground(draw)
        items: list[tuple[float, int, tuple]] = []  # (depth, order, what): far first
        self._arm_items(items, snap.main, 255)
        self._arm_items(items, snap.ghost, int(255 * GHOST_OPACITY), ghost=True)
        self._line_items(items, snap.path, self.look.path, 3)
        self._trail_items(items, snap.ghost.trail, None, 3)
        self._trail_items(items, snap.main.trail, self.colors, self.look.line_px)
        items.sort(key=lambda item: (-item[0], item[1]))
        for _, _, (kind, xy, fill, width) in items:
            if kind == "polygon":
                draw.polygon(xy, fill=fill)
            else:
                draw.line(xy, fill=fill, width=width)
        if goal_matters(snap.scenario):
            self._goal(draw, snap)
        return image

    def _ground(self, draw: ImageDraw.ImageDraw) -> None:
        half, z = 1.5, self.ground_z
        corners = np.array([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]])
        xy, depth = self.project(corners)
        if (depth > 0.05).all():
            draw.polygon([tuple(p) for p in xy], fill=(*self.look.ground, 255))
        for s in np.arange(-half, half + 1e-9, 0.1):
            major = abs(s / 0.5 - round(s / 0.5)) < 1e-6
            color = (140, 140, 140, 255) if major else (205, 205, 205, 255)
            for a, b in (([s, -half, z], [s, half, z]), ([-half, s, z], [half, s, z])):
                xy, depth = self.project(np.array([a, b]))
                if (depth > 0.05).all():
                    draw.line([tuple(xy[0]), tuple(xy[1])], fill=color, width=1)

    def _arm_items(self, items: list, arm: ArmView, alpha: int, ghost: bool = False) -> None:
        rotations = [matrix_from_wxyz(q) for q in arm.joint_wxyz]
        for part in self.parts:
            world = part.vertices @ rotations[part.joint].T + arm.joint_position[part.joint]
            tri = world[part.faces]  # (m, 3, 3)
            normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
            length = np.linalg.norm(normal, axis=1)
            ok = length > 1e-12
            tri, normal = tri[ok], normal[ok] / length[ok, None]
            xy, depth = self.project(tri.reshape(-1, 3))
            xy, depth = xy.reshape(-1, 3, 2), depth.reshape(-1, 3)
            front = depth.min(axis=1) > 0.05
            shade = AMBIENT + (1.0 - AMBIENT) * np.abs(normal @ LIGHT)
            base = np.array(self.look.ghost if ghost else part.rgb, float)
            rgb = np.clip(shade[:, None] * base, 0, 255).astype(int)
            for t in np.nonzero(front)[0]:
                fill = (int(rgb[t, 0]), int(rgb[t, 1]), int(rgb[t, 2]), alpha)
                polygon = [tuple(p) for p in xy[t]]
                items.append((float(depth[t].mean()), 0, ("polygon", polygon, fill, 0)))

    def _line_items(
        self, items: list, points: np.ndarray, rgb: tuple[int, int, int], width: float
    ) -> None:
        if len(points) < 2:
            return
        xy, depth = self.project(points)
        for i in range(len(points) - 1):
            if depth[i] > 0.05 and depth[i + 1] > 0.05:
                seg = [tuple(xy[i]), tuple(xy[i + 1])]
                near = float(min(depth[i], depth[i + 1])) - 0.01  # over the surface it lies on
                items.append((near, 1, ("line", seg, (*rgb, 255), int(round(width)))))

    def _trail_items(self, items: list, rows: np.ndarray, colors, width: float) -> None:
        if len(rows) < 2:
            return
        if colors is None:
            self._line_items(items, rows[:, :3], self.look.ghost, width)
            return
        rgb = colors(rows[:, 3])
        wide = np.concatenate([self.off.mask(rows[:, 3]), [False]])
        xy, depth = self.project(rows[:, :3])
        for i in range(len(rows) - 1):
            if depth[i] > 0.05 and depth[i + 1] > 0.05:
                w = self.off.thickness if wide[i] else width
                fill = (int(rgb[i, 0]), int(rgb[i, 1]), int(rgb[i, 2]), 255)
                near = float(min(depth[i], depth[i + 1])) - 0.01
                items.append((near, 2, ("line", [tuple(xy[i]), tuple(xy[i + 1])], fill, int(w))))

    def _goal(self, draw: ImageDraw.ImageDraw, snap: Snapshot) -> None:
        size, color = self.goal_size, (*self.look.goal, 255)
        a = np.linspace(0.0, 2.0 * np.pi, 49)
        radius = 0.6 * size
        circle = radius * np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
        ring = circle @ snap.goal_rotation.T + snap.goal
        xy, depth = self.project(ring)
        if (depth > 0.05).all():
            draw.line([tuple(p) for p in xy], fill=color, width=3)
        (centre,), (d,) = self.project(snap.goal[None, :])
        if d > 0.05:
            r = max(2.0, self.focal * 0.11 * size / d)
            draw.ellipse([centre[0] - r, centre[1] - r, centre[0] + r, centre[1] + r], fill=color)


@functools.lru_cache(maxsize=4)
def font(px: int):  # noqa: ANN201 - a Pillow font
    """DejaVu Sans (the copy matplotlib ships) at ``px`` pixels."""
    from matplotlib import font_manager
    from PIL import ImageFont

    return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), px)
