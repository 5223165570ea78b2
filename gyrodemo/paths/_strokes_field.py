"""The strokes path's compiled field: its parameter array's layout, v̄, the APE's goal.

The desired velocity of the active segment (:func:`velocity`), the waypoint switching
(:func:`advance`) and the moving APE goal (:func:`attractor`) of
:mod:`gyrodemo.paths.strokes`, which places the word and fills the array these read; the
step kernel (:mod:`gyrodemo.law.compose`) compiles them in through that module. Underscore-
prefixed: not a path plug-in of its own.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gyrodemo.law.layout import SIZE, offsets

_HEAD_FIELDS = offsets((("rho", 1), ("count", 1), ("active", 1), ("radius", 1)))
"""The params' head: ρ, the segment count, the active segment, the reach radius; then
each segment's :data:`_SEGMENT_FIELDS`."""
_RHO, _COUNT, _ACTIVE, _RADIUS = (_HEAD_FIELDS[k] for k in ("rho", "count", "active", "radius"))
_HEAD = _HEAD_FIELDS[SIZE]
_SEGMENT_FIELDS = offsets(
    (
        ("kind", 1),  # 0 line, 1 arc
        ("ink", 1),
        ("start", 3),
        ("end", 3),
        ("center", 3),
        ("normal", 3),
        ("sweep", 1),  # signed, rad
        ("length", 1),
        ("reach", 1),  # the radius within which its end counts as reached
    )
)
"""One segment's entries, after the head."""
_KIND, _INK, _START, _END, _CENTER, _NORMAL, _SWEEP, _LEN, _REACH = (
    _SEGMENT_FIELDS[k]
    for k in ("kind", "ink", "start", "end", "center", "normal", "sweep", "length", "reach")
)
_SEG = _SEGMENT_FIELDS[SIZE]


@njit(cache=True)
def _at(fp: np.ndarray, i: int) -> tuple[float, float, float]:
    """Three entries of ``fp`` from ``i`` as a value (no allocation in the step)."""
    return fp[i], fp[i + 1], fp[i + 2]


@njit(cache=True)
def _passed(fp: np.ndarray, s: int, p: np.ndarray, dim: int) -> bool:
    """The hand at p has reached or passed the end of segment s.

    Points and parameters are zero beyond ``dim``, so every sum runs over three entries.
    """
    px, py, pz = p[0], p[1], p[2] if dim == 3 else 0.0
    ex, ey, ez = _at(fp, s + _END)
    if math.sqrt((px - ex) ** 2 + (py - ey) ** 2 + (pz - ez) ** 2) <= fp[s + _REACH]:
        return True
    ax, ay, az = _at(fp, s + _START)
    if fp[s + _KIND] == 0.0:
        along = (px - ax) * (ex - ax) + (py - ay) * (ey - ay) + (pz - az) * (ez - az)
        return along >= fp[s + _LEN] ** 2
    # an arc: the angle turned from its start, in its direction of travel, in [0, 2π)
    cx, cy, cz = _at(fp, s + _CENTER)
    nx, ny, nz = _at(fp, s + _NORMAL)
    r0x, r0y, r0z = ax - cx, ay - cy, az - cz
    r1x, r1y, r1z = px - cx, py - cy, pz - cz
    h = r1x * nx + r1y * ny + r1z * nz
    r1x, r1y, r1z = r1x - h * nx, r1y - h * ny, r1z - h * nz
    cross = (r0y * r1z - r0z * r1y) * nx + (r0z * r1x - r0x * r1z) * ny
    cross += (r0x * r1y - r0y * r1x) * nz
    dot = r0x * r1x + r0y * r1y + r0z * r1z
    sweep = fp[s + _SWEEP]
    turned = math.atan2(cross, dot) * (1.0 if sweep > 0.0 else -1.0)
    if turned < 0.0:
        turned += 2.0 * math.pi
    span = abs(sweep)
    return span <= turned <= span + 0.5 * (2.0 * math.pi - span)


@njit(cache=True)
def advance(fp: np.ndarray, p: np.ndarray, dim: int) -> int:
    """Move the active segment on while the hand has reached or passed its end."""
    last = int(fp[_COUNT]) - 1
    i = int(fp[_ACTIVE])
    while i < last and _passed(fp, _HEAD + _SEG * i, p, dim):
        i += 1
    fp[_ACTIVE] = i
    return i


@njit(cache=True)
def velocity(fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """v̄(p) of the active segment into out[:dim]; advances the segment first."""
    if fp[_COUNT] < 1.0:
        return
    s = _HEAD + _SEG * advance(fp, p, dim)
    rho = fp[_RHO]
    px, py, pz = p[0], p[1], p[2] if dim == 3 else 0.0
    ax, ay, az = _at(fp, s + _START)
    if fp[s + _KIND] == 0.0:
        ex, ey, ez = _at(fp, s + _END)
        length = fp[s + _LEN]
        tx, ty, tz = (ex - ax) / length, (ey - ay) / length, (ez - az) / length
        along = (px - ax) * tx + (py - ay) * ty + (pz - az) * tz
        zx, zy, zz = px - ax - along * tx, py - ay - along * ty, pz - az - along * tz
    else:
        cx, cy, cz = _at(fp, s + _CENTER)
        nx, ny, nz = _at(fp, s + _NORMAL)
        dx, dy, dz = px - cx, py - cy, pz - cz
        h = dx * nx + dy * ny + dz * nz
        dx, dy, dz = dx - h * nx, dy - h * ny, dz - h * nz
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        if dist < 1e-12:  # at the centre: the radial direction of the start
            dx, dy, dz = ax - cx, ay - cy, az - cz
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        radius = math.sqrt((ax - cx) ** 2 + (ay - cy) ** 2 + (az - cz) ** 2)
        sign = 1.0 if fp[s + _SWEEP] > 0.0 else -1.0
        ux, uy, uz = dx / dist, dy / dist, dz / dist
        tx, ty, tz = (
            sign * (ny * uz - nz * uy),
            sign * (nz * ux - nx * uz),
            sign * (nx * uy - ny * ux),
        )
        gap = dist - radius
        zx, zy, zz = gap * ux + h * nx, gap * uy + h * ny, gap * uz + h * nz
    scale = 1.0 / math.sqrt(1.0 + rho * rho * (zx * zx + zy * zy + zz * zz))
    out[0] = (tx - rho * zx) * scale
    out[1] = (ty - rho * zy) * scale
    if dim == 3:
        out[2] = (tz - rho * zz) * scale


@njit(cache=True)
def attractor(fp: np.ndarray, goal: np.ndarray, dim: int, out: np.ndarray) -> None:
    """The APE's goal now: the end of the active segment (``goal`` when there is none)."""
    if fp[_COUNT] < 1.0:
        for k in range(dim):
            out[k] = goal[k]
        return
    s = _HEAD + _SEG * int(fp[_ACTIVE])
    for k in range(dim):
        out[k] = fp[s + _END + k]
