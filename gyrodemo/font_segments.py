"""The single-stroke font's geometry: line and arc segments, and the glyph they chain into.

Coordinates are in units of the x-height, (u, v) in the writing plane (see
:mod:`gyrodemo.font`, which holds the letters made of these and the layout of a text).

An arc is a circle's part about ``center`` from ``start`` to ``end``, counter-clockwise
in (u, v) when ``ccw`` is True. Full circles are not segments (their start and end would
be the same point, and which circle they go round ambiguous): split one into two arcs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Point = tuple[float, float]
"""A point (u, v) of the writing plane."""

Floats = npt.NDArray[np.float64]

_CHAIN_TOL = 1e-9  # glyph units: the gap allowed between a segment's end and the next start
_RADIUS_RTOL = 1e-9  # an arc's start and end lie on one circle to this relative tolerance
_SHOWN = 20  # characters of the caller's text echoed in a message


def _point(p: object, name: str) -> Point:
    """``p`` as a tuple of two finite floats, or ValueError naming ``name``."""
    try:
        u, v = (float(x) for x in p)  # type: ignore[attr-defined]
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected two numbers (u, v), got {_shown(p)}") from exc
    if not (math.isfinite(u) and math.isfinite(v)):
        raise ValueError(f"{name}: expected finite numbers, got ({u}, {v})")
    return (u, v)


def _shown(value: object) -> str:
    """A short repr of ``value`` for a message: at most ~``_SHOWN`` characters of it."""
    if isinstance(value, str):
        return repr(value) if len(value) <= _SHOWN else f"{value[:_SHOWN]!r}…"
    if value is None or isinstance(value, float):
        return repr(value)
    if isinstance(value, int) and abs(value) < 10**_SHOWN:  # no huge int's repr
        return repr(value)
    return f"a value of type {type(value).__name__}"


def _direction(deg: float) -> Point:
    """(cos, sin) of ``deg`` degrees, exact at the multiples of 90°."""
    rad = math.radians(deg)
    c, s = math.cos(rad), math.sin(rad)
    return (_snap(c), _snap(s))


def _snap(x: float) -> float:
    """``x`` rounded to 0 or ±1 when it is within rounding error of them."""
    if abs(x) < 1e-12:
        return 0.0
    if abs(abs(x) - 1.0) < 1e-12:
        return math.copysign(1.0, x)
    return x


@dataclass(frozen=True)
class Segment:
    """A straight line or a circular arc of the writing plane, travelled start to end.

    Attributes:
        start: Where the segment begins, (u, v).
        end: Where it ends; never the same point as ``start``.
        center: None for a straight line; else the centre of the arc's circle, which
            ``start`` and ``end`` both lie on.
        ccw: The arc's direction: counter-clockwise in (u, v) when True (ignored for a
            line). An arc is less than a full turn (``0 < |sweep| < 2π``).
        ink: False for a pen-up travel move (draws nothing).

    Raises:
        ValueError: A point is not two finite numbers, the segment has no length, or an
            arc's end is not on the circle its start is on.

    """

    start: Point
    end: Point
    center: Point | None = None
    ccw: bool = True
    ink: bool = True

    def __post_init__(self) -> None:
        start, end = _point(self.start, "start"), _point(self.end, "end")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        object.__setattr__(self, "ccw", bool(self.ccw))
        object.__setattr__(self, "ink", bool(self.ink))
        chord = math.dist(start, end)
        if self.center is None:
            if chord == 0.0:
                raise ValueError(f"a line from {start} to itself has no length")
            return
        center = _point(self.center, "center")
        object.__setattr__(self, "center", center)
        r_start, r_end = math.dist(start, center), math.dist(end, center)
        if r_start == 0.0:
            raise ValueError(f"an arc's start {start} is its center")
        if abs(r_start - r_end) > _RADIUS_RTOL * max(r_start, r_end):
            raise ValueError(
                f"an arc's start {start} and end {end} are at different distances "
                f"({r_start:.12g}, {r_end:.12g}) from its center {center}"
            )
        turn = abs(self.sweep)
        if chord <= _RADIUS_RTOL * r_start or turn == 0.0 or turn == 2.0 * math.pi:
            raise ValueError(
                f"an arc's start and end are the same point {start}: a full circle is not a "
                "segment; split it into two arcs"
            )

    @property
    def is_arc(self) -> bool:
        """True for a circular arc, False for a straight line."""
        return self.center is not None

    @property
    def radius(self) -> float:
        """The arc's radius (distance from center to start); ``inf`` for a line."""
        if self.center is None:
            return math.inf
        return math.dist(self.start, self.center)

    @property
    def sweep(self) -> float:
        """The signed angle the arc turns through, rad: positive ccw, 0 < |sweep| < 2π.

        A line's sweep is 0.
        """
        if self.center is None:
            return 0.0
        a0 = self._angle(self.start)
        turn = (self._angle(self.end) - a0) % (2.0 * math.pi)  # in [0, 2π); 0 is refused
        return turn if self.ccw else turn - 2.0 * math.pi

    def length(self) -> float:
        """The arc length, in the plane's units."""
        if self.center is None:
            return math.dist(self.start, self.end)
        return self.radius * abs(self.sweep)

    def point(self, s: float) -> Floats:
        """The point a fraction ``s`` of the length along, shape (2,).

        Args:
            s: Arc-length fraction in [0, 1]; 0 is ``start`` and 1 is ``end`` exactly.

        Raises:
            ValueError: ``s`` is outside [0, 1] (or not a number).

        """
        return self._at(np.array([_fraction(s)]))[0]

    def tangent(self, s: float) -> Floats:
        """The unit direction of travel at the fraction ``s`` of the length, shape (2,).

        Raises:
            ValueError: ``s`` is outside [0, 1] (or not a number).

        """
        s = _fraction(s)
        if self.center is None:
            d = np.subtract(self.end, self.start)
            return d / float(np.hypot(d[0], d[1]))
        a = self._angle(self.start) + self.sweep * s
        sign = 1.0 if self.ccw else -1.0
        return np.array([-math.sin(a) * sign, math.cos(a) * sign])

    def sample(self, n: int) -> Floats:
        """``n`` points equally spaced along the segment, first ``start``, last ``end``.

        Args:
            n: How many points, at least 2.

        Returns:
            An (n, 2) array of (u, v).

        Raises:
            ValueError: ``n`` is not an integer >= 2.

        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"n: expected an integer >= 2, got {_shown(n)}")
        return self._at(np.linspace(0.0, 1.0, int(n)))

    def placed(self, origin: Sequence[float], scale: float) -> Segment:
        """The segment mapped by (u, v) -> origin + scale * (u, v).

        Args:
            origin: Where the point (0, 0) goes.
            scale: A positive factor (the x-height in the plane's units, for a glyph).

        Raises:
            ValueError: ``scale`` is not a positive finite number, or ``origin`` is not two
                finite numbers.

        """
        ou, ov = _point(origin, "origin")
        k = _positive(scale, "scale")

        def move(p: Point) -> Point:
            return (ou + k * p[0], ov + k * p[1])

        center = None if self.center is None else move(self.center)
        return Segment(move(self.start), move(self.end), center, self.ccw, self.ink)

    def _angle(self, p: Point) -> float:
        assert self.center is not None
        return math.atan2(p[1] - self.center[1], p[0] - self.center[0])

    def _at(self, s: Floats) -> Floats:
        """Points at the fractions ``s`` (1-D, within [0, 1]), shape (len(s), 2)."""
        start, end = np.asarray(self.start), np.asarray(self.end)
        if self.center is None:
            out = start + s[:, None] * (end - start)
        else:
            a = self._angle(self.start) + self.sweep * s
            c = np.asarray(self.center)
            out = c + self.radius * np.column_stack((np.cos(a), np.sin(a)))
        out[s == 0.0] = start  # exactly, so consecutive segments' samples meet
        out[s == 1.0] = end
        return out


def _fraction(s: object) -> float:
    try:
        x = float(s)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"s: expected a number in [0, 1], got {_shown(s)}") from exc
    if not 0.0 <= x <= 1.0:
        raise ValueError(f"s: expected a number in [0, 1], got {x}")
    return x


def _positive(x: object, name: str) -> float:
    try:
        value = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected a positive number, got {_shown(x)}") from exc
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name}: expected a positive finite number, got {value}")
    return value


def line(a: Sequence[float], b: Sequence[float], ink: bool = True) -> Segment:
    """The straight segment from ``a`` to ``b`` (a pen-up travel move if not ``ink``)."""
    return Segment(_point(a, "a"), _point(b, "b"), None, True, ink)


def arc(
    center: Sequence[float],
    radius: float,
    start_deg: float,
    end_deg: float,
    ccw: bool = True,
    ink: bool = True,
) -> Segment:
    """The arc of the circle (``center``, ``radius``) from angle ``start_deg`` to ``end_deg``.

    Angles are in degrees from the +u axis, counter-clockwise; the arc goes from the first
    to the second the ``ccw`` way round (so 0 -> 270 ccw is three quarters of a turn, and
    cw a quarter).

    Raises:
        ValueError: The radius is not positive, or both angles are the same point (a
            full circle is two arcs).

    """
    c = _point(center, "center")
    r = _positive(radius, "radius")
    (c0, s0), (c1, s1) = _direction(start_deg), _direction(end_deg)
    return Segment((c[0] + r * c0, c[1] + r * s0), (c[0] + r * c1, c[1] + r * s1), c, ccw, ink)


@dataclass(frozen=True)
class Glyph:
    """One character of the font: a continuous chain of segments and an advance width.

    Attributes:
        char: The character.
        segments: One continuous chain (each segment starts where the previous one ends);
            pen-up moves inside the letter are segments with ``ink=False``. The first and
            last are ink. Empty for the space.
        width: The advance, in x-heights: the ink lies within 0 <= u <= width.

    Raises:
        ValueError: The chain is broken, starts or ends with a pen-up move, or the width
            is negative.

    """

    char: str
    segments: tuple[Segment, ...]
    width: float

    def __post_init__(self) -> None:
        segments = tuple(self.segments)
        object.__setattr__(self, "segments", segments)
        if not (math.isfinite(self.width) and self.width >= 0.0):
            raise ValueError(f"glyph {self.char!r}: width {self.width} is not >= 0")
        if segments and not (segments[0].ink and segments[-1].ink):
            raise ValueError(f"glyph {self.char!r}: starts or ends with a pen-up move")
        for i, (a, b) in enumerate(zip(segments, segments[1:])):
            if math.dist(a.end, b.start) > _CHAIN_TOL:
                raise ValueError(
                    f"glyph {self.char!r}: segment {i + 1} starts at {b.start}, "
                    f"not where segment {i} ends {a.end}"
                )

    @property
    def start(self) -> Point | None:
        """Where the pen first touches down; None for the space."""
        return self.segments[0].start if self.segments else None

    @property
    def end(self) -> Point | None:
        """Where the pen last leaves the paper; None for the space."""
        return self.segments[-1].end if self.segments else None

    @property
    def pen_lifts(self) -> int:
        """How many pen-up moves the letter has inside it (0 or 1)."""
        return sum(not s.ink for s in self.segments)
