"""A single-stroke font of lower-case letters made of line and arc segments.

The arm "writes" a word by following a path of segments in a 2-D writing plane; this
module is that path's font and its layout, nothing else.

Coordinates are in units of the x-height: the baseline is v = 0, the x-height v = 1, the
top of the ascenders (b d f h k l) v = 2 (t stops at 1.6) and the bottom of the
descenders (g j p q y) v = -1. u runs left to right; every letter keeps its ink within
``0 <= u <= width``, so ``width`` is the advance to the next letter before the spacing
that :func:`layout` adds.

Design choices, for a robot that is slow to stop:

* **One stroke a letter.** Each glyph is one continuous chain of segments: every segment
  starts where the previous one ends, the first point is where a hand starts the letter
  and the last point is where it ends it.
* **Retracing instead of lifting.** Where a hand would go back over a line without
  lifting the pen, so does the glyph: ``h`` goes down the ascender, back up to the hump,
  over it and down; ``d`` closes its bowl, goes up the stem and back down. A retraced line
  is inked twice, which costs nothing on paper.
* **Few pen lifts.** A pen-up travel move is a straight segment with ``ink=False``. Only
  the letters a hand lifts the pen in have one, and never more than one: the dots of
  ``i`` and ``j``, the crossbars of ``f`` and ``t`` and the second diagonal of ``x``.
  :func:`layout` adds one travel move between letters (none where a letter ends where the
  next one starts).
* **Few, long segments, round where the letter is round.** The bowls of a b c d e g o p q
  are one circle of radius 0.5 (in b o p, whose bowl is the whole circle, two half
  circles, so that an arc's start and end are never the same point); the humps of h m n r u are arcs
  tangent to their stems, so the pen turns smoothly into them; ``s`` is two stacked
  arcs, ccw then cw, that meet where both go the same way.

The segments and the glyph type are in :mod:`gyrodemo.font_segments`; this module holds
the letters themselves and the layout of a text.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from types import MappingProxyType

from gyrodemo.font_segments import (
    _CHAIN_TOL,
    Glyph,
    Point,
    Segment,
    _direction,
    _point,
    _positive,
    _shown,
)

SUPPORTED: str = "abcdefghijklmnopqrstuvwxyz "
"""The characters the font has: lower-case a to z and the space."""

MAX_TEXT = 12
"""The most characters :func:`check_text` (and so :func:`layout`) accepts."""

_VALID = f"use lower-case a-z and spaces, 1 to {MAX_TEXT} characters"


class _Pen:
    """Builds a glyph's chain from where the pen is: each move starts at the last end."""

    def __init__(self, start: Point) -> None:
        self._at = start
        self._segments: list[Segment] = []

    def line(self, to: Point, ink: bool = True) -> _Pen:
        self._segments.append(Segment(self._at, to, None, True, ink))
        self._at = self._segments[-1].end
        return self

    def move(self, to: Point) -> _Pen:
        return self.line(to, ink=False)

    def arc(self, center: Point, sweep_deg: float) -> _Pen:
        """Round ``center`` from where the pen is, by ``sweep_deg`` (positive ccw)."""
        r = math.dist(self._at, center)
        a0 = math.degrees(math.atan2(self._at[1] - center[1], self._at[0] - center[0]))
        cu, cv = _direction(a0 + sweep_deg)
        segment = Segment(self._at, (center[0] + r * cu, center[1] + r * cv), center, sweep_deg > 0)
        assert abs(segment.sweep - math.radians(sweep_deg)) < 1e-9, (segment, sweep_deg)
        self._segments.append(segment)
        self._at = segment.end
        return self

    def glyph(self, char: str, width: float) -> Glyph:
        return Glyph(char, tuple(self._segments), width)


def _on(center: Point, radius: float, deg: float) -> Point:
    c, s = _direction(deg)
    return (center[0] + radius * c, center[1] + radius * s)


_BOWL = (0.5, 0.5)  # the round letters' circle: radius 0.5, from baseline to x-height
_DOT = (1.4, 1.55)  # the dot of i and j: a short stroke up, from v=1.4 to v=1.55


def _bowl_then_stem(top: float, bottom: float) -> _Pen:
    """The start of a, d, g and q: the bowl, then a stem at u=1 up to top, down to bottom.

    The bowl goes ccw from its upper right round to its right side, where the stem touches
    it.
    """
    return _Pen(_on(_BOWL, 0.5, 30.0)).arc(_BOWL, 330.0).line((1.0, top)).line((1.0, bottom))


def _build() -> dict[str, Glyph]:
    g: dict[str, Glyph] = {}
    g["a"] = _bowl_then_stem(1.0, 0.0).glyph("a", 1.0)
    g["b"] = (
        _Pen((0.0, 2.0)).line((0.0, 0.0)).line((0.0, 0.5)).arc(_BOWL, -180).arc(_BOWL, -180)
    ).glyph("b", 1.0)
    g["c"] = _Pen(_on(_BOWL, 0.5, 40.0)).arc(_BOWL, 280.0).glyph("c", 0.9)
    g["d"] = _bowl_then_stem(2.0, 0.0).glyph("d", 1.0)
    g["e"] = _Pen((0.0, 0.5)).line((1.0, 0.5)).arc(_BOWL, 320.0).glyph("e", 1.0)
    hook = (0.65, 1.65)  # f's hook, radius 0.35: its top at the ascender
    g["f"] = (
        _Pen(_on(hook, 0.35, 30.0))
        .arc(hook, 150.0)
        .line((0.3, 0.0))
        .move((0.0, 1.0))
        .line((0.75, 1.0))
    ).glyph("f", 0.95)
    g["g"] = _bowl_then_stem(1.0, -0.5).arc((0.5, -0.5), -160.0).glyph("g", 1.0)
    hump = (0.45, 0.45)  # h, n, u: radius 0.45
    g["h"] = (
        _Pen((0.0, 2.0)).line((0.0, 0.0)).line((0.0, 0.45)).arc(hump, -180).line((0.9, 0.0))
    ).glyph("h", 0.9)
    g["i"] = (
        _Pen((0.05, 1.0)).line((0.05, 0.0)).move((0.05, _DOT[0])).line((0.05, _DOT[1]))
    ).glyph("i", 0.1)
    g["j"] = (
        _Pen((0.7, 1.0))
        .line((0.7, -0.65))
        .arc((0.35, -0.65), -150.0)
        .move((0.7, _DOT[0]))
        .line((0.7, _DOT[1]))
    ).glyph("j", 0.75)
    # k: down the ascender, back up to the arm's foot, out along the arm, back to where
    # the leg leaves it and down the leg: one stroke.
    foot, tip = (0.0, 0.3), (0.8, 1.0)
    knee = (foot[0] + 0.4 * (tip[0] - foot[0]), foot[1] + 0.4 * (tip[1] - foot[1]))
    g["k"] = (
        _Pen((0.0, 2.0)).line((0.0, 0.0)).line(foot).line(tip).line(knee).line((0.85, 0.0))
    ).glyph("k", 0.85)
    g["l"] = _Pen((0.05, 2.0)).line((0.05, 0.0)).glyph("l", 0.1)
    m1, m2 = (0.35, 0.65), (1.05, 0.65)  # m's humps, radius 0.35
    g["m"] = (
        _Pen((0.0, 1.0))
        .line((0.0, 0.0))
        .line((0.0, 0.65))
        .arc(m1, -180)
        .line((0.7, 0.0))
        .line((0.7, 0.65))
        .arc(m2, -180)
        .line((1.4, 0.0))
    ).glyph("m", 1.4)
    g["n"] = (
        _Pen((0.0, 1.0)).line((0.0, 0.0)).line((0.0, 0.45)).arc(hump, -180).line((0.9, 0.0))
    ).glyph("n", 0.9)
    g["o"] = _Pen((0.5, 1.0)).arc(_BOWL, 180).arc(_BOWL, 180).glyph("o", 1.0)
    g["p"] = (
        _Pen((0.0, 1.0)).line((0.0, -1.0)).line((0.0, 0.5)).arc(_BOWL, -180).arc(_BOWL, -180)
    ).glyph("p", 1.0)
    g["q"] = _bowl_then_stem(1.0, -1.0).glyph("q", 1.0)
    g["r"] = (_Pen((0.0, 1.0)).line((0.0, 0.0)).line((0.0, 0.45)).arc(hump, -120)).glyph("r", 0.7)
    # s: two circles stacked at the spine, the upper ccw and the lower cw, so the pen
    # passes from one to the other in a straight line of travel
    upper, lower = (0.27, 0.76), (0.27, 0.26)  # radii 0.24 and 0.26: they touch at v=0.52
    g["s"] = _Pen(_on(upper, 0.24, 30.0)).arc(upper, 240.0).arc(lower, -240.0).glyph("s", 0.55)
    tail = (0.55, 0.25)  # t's hook, radius 0.25
    g["t"] = (
        _Pen((0.3, 1.6)).line((0.3, 0.25)).arc(tail, 150.0).move((0.0, 1.0)).line((0.7, 1.0))
    ).glyph("t", 0.8)
    g["u"] = (
        _Pen((0.0, 1.0)).line((0.0, 0.45)).arc(hump, 180).line((0.9, 1.0)).line((0.9, 0.0))
    ).glyph("u", 0.9)
    g["v"] = _Pen((0.0, 1.0)).line((0.45, 0.0)).line((0.9, 1.0)).glyph("v", 0.9)
    g["w"] = (
        _Pen((0.0, 1.0)).line((0.3, 0.0)).line((0.6, 1.0)).line((0.9, 0.0)).line((1.2, 1.0))
    ).glyph("w", 1.2)
    g["x"] = (_Pen((0.0, 1.0)).line((0.85, 0.0)).move((0.85, 1.0)).line((0.0, 0.0))).glyph(
        "x", 0.85
    )
    # y: down the left arm to the crotch, up the right arm, back down it to the descender
    g["y"] = (_Pen((0.0, 1.0)).line((0.5, 0.0)).line((0.9, 1.0)).line((0.1, -1.0))).glyph("y", 0.9)
    g["z"] = (_Pen((0.0, 1.0)).line((0.85, 1.0)).line((0.0, 0.0)).line((0.85, 0.0))).glyph(
        "z", 0.85
    )
    g[" "] = Glyph(" ", (), 0.6)
    return g


GLYPHS: Mapping[str, Glyph] = MappingProxyType(_build())
"""Every character of :data:`SUPPORTED` to its glyph (read-only)."""


def glyph(char: str) -> Glyph:
    """The glyph of one supported character.

    Raises:
        ValueError: ``char`` is not one of :data:`SUPPORTED`.

    """
    found = GLYPHS.get(char) if isinstance(char, str) else None
    if found is None:
        raise ValueError(f"char: the font has no {_shown(char)}; {_VALID}")
    return found


def check_text(text: object) -> str:
    """``text`` if the font can write it, else a ValueError saying what it accepts.

    Args:
        text: The caller's text: a str of 1 to :data:`MAX_TEXT` characters of
            :data:`SUPPORTED`, not only spaces.

    Returns:
        The text, as a plain str.

    Raises:
        ValueError: It is not a str, is empty or only spaces, is too long, or has
            characters the font lacks. The message echoes at most ~20 of its characters.

    """
    if not isinstance(text, str):
        raise ValueError(f"text: expected a str, got {_shown(text)}; {_VALID}")
    text = str.__str__(text)  # a plain str, whatever a subclass does
    problems: list[str] = []
    lacking = list(dict.fromkeys(c for c in text if c not in GLYPHS))
    if lacking:
        listed = ", ".join(repr(c) for c in lacking[:5]) + (", …" if len(lacking) > 5 else "")
        problems.append(f"has characters the font lacks ({listed})")
    if not text:
        problems.append("is empty")
    elif len(text) > MAX_TEXT:
        problems.append(f"has {len(text)} characters, more than {MAX_TEXT}")
    elif not text.strip(" ") and not lacking:
        problems.append("has only spaces")
    if problems:
        raise ValueError(f"text: {_shown(text)} {' and '.join(problems)}; {_VALID}")
    return text


def layout(
    text: str,
    x_height: float,
    origin: Sequence[float] = (0.0, 0.0),
    spacing: float = 0.35,
) -> tuple[Segment, ...]:
    """The whole text as one continuous chain of segments in the writing plane.

    The glyphs are scaled by ``x_height`` and set left to right on one line from
    ``origin`` (the first letter's baseline at u=0), each advancing by its width plus
    ``spacing``; a space only advances. A pen-up straight segment (``ink=False``) goes
    from each letter's last point to the next letter's first, unless they coincide.

    Args:
        text: What to write; checked by :func:`check_text`.
        x_height: The height of an x in the plane's units (metres, say); ascenders reach
            ``2 * x_height`` above the baseline and descenders ``x_height`` below it.
        origin: Where the baseline of the first character begins.
        spacing: Extra room between letters, in x-heights.

    Returns:
        The segments, first to last: starting and ending with ink.

    Raises:
        ValueError: The text is not writable (see :func:`check_text`), ``x_height`` is
            not a positive number, ``spacing`` is negative, or ``origin`` is not two
            finite numbers.

    """
    text = check_text(text)
    scale = _positive(x_height, "x_height")
    ou, ov = _point(origin, "origin")
    try:
        gap = float(spacing)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"spacing: expected a number >= 0, got {_shown(spacing)}") from exc
    if not (math.isfinite(gap) and gap >= 0.0):
        raise ValueError(f"spacing: expected a finite number >= 0, got {gap}")
    out: list[Segment] = []
    advance = 0.0
    for char in text:
        g = GLYPHS[char]
        if g.segments:
            here = (ou + scale * advance, ov)
            placed = [s.placed(here, scale) for s in g.segments]
            if out and math.dist(out[-1].end, placed[0].start) > _CHAIN_TOL * scale:
                out.append(Segment(out[-1].end, placed[0].start, ink=False))
            out.extend(placed)
        advance += g.width + gap
    return tuple(out)


def ink_length(segments: Iterable[Segment]) -> float:
    """The total length of the inked segments."""
    return math.fsum(s.length() for s in segments if s.ink)


def travel_length(segments: Iterable[Segment]) -> float:
    """The total length of the pen-up travel segments."""
    return math.fsum(s.length() for s in segments if not s.ink)


def bounds(segments: Iterable[Segment]) -> tuple[float, float, float, float]:
    """The box (umin, vmin, umax, vmax) around the segments, pen-up moves included.

    Exact for arcs: their extreme points (where they cross the horizontal and vertical
    through their centre) count as well as their ends.

    Raises:
        ValueError: There are no segments.

    """
    points: list[Point] = []
    for s in segments:
        points += (s.start, s.end)
        if s.center is not None:
            a0, sweep = s._angle(s.start), s.sweep
            lo, hi = (a0, a0 + sweep) if sweep > 0 else (a0 + sweep, a0)
            k = math.ceil(lo / (math.pi / 2))
            while k * math.pi / 2 <= hi:
                c, sn = _direction(90.0 * k)
                points.append((s.center[0] + s.radius * c, s.center[1] + s.radius * sn))
                k += 1
    if not points:
        raise ValueError("bounds: no segments")
    us, vs = [p[0] for p in points], [p[1] for p in points]
    return (min(us), min(vs), max(us), max(vs))
