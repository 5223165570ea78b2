"""Project world points with a client's camera as its browser last reported it."""

from __future__ import annotations

import math

import numpy as np

import gyrodemo as gd


def project(camera, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u, v, depth) of ``points`` (n, 3) seen by a viser ``CameraHandle``.

    ``u`` and ``v`` are fractions of the canvas's width and height from its top-left corner
    (0..1 is on the canvas), ``depth`` the distance in front of the camera [m]. viser's
    camera follows OpenCV: its rotation maps camera to world, +z looks ahead, +y is down;
    ``fov`` is vertical.
    """
    R = gd.rotations.matrix_from_wxyz(np.asarray(camera.wxyz, dtype=float))
    rel = (np.asarray(points, dtype=float).reshape(-1, 3) - camera.position) @ R
    depth = rel[:, 2]
    focal = 0.5 / math.tan(0.5 * camera.fov)  # in canvas heights
    aspect = camera.image_width / camera.image_height
    z = np.maximum(depth, 1e-9)
    return 0.5 + focal * rel[:, 0] / z / aspect, 0.5 + focal * rel[:, 1] / z, depth
