"""The single-stroke font: glyph chains, segment geometry, layout and text checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gyrodemo import font, font_segments
from gyrodemo.font_segments import Glyph, Segment

LETTERS = [c for c in font.SUPPORTED if c != " "]
ASCENDERS = "bdfhklt"
DESCENDERS = "gjpqy"
X_HEIGHT_ONLY = "acemnorsuvwxz"


def samples(segments: tuple[Segment, ...], n: int = 200) -> np.ndarray:
    return np.vstack([s.sample(n) for s in segments])


def assert_chain(segments: tuple[Segment, ...], tol: float = 1e-9) -> None:
    for i, (a, b) in enumerate(zip(segments, segments[1:])):
        assert math.dist(a.end, b.start) <= tol, f"gap after segment {i}: {a.end} -> {b.start}"


def all_segments() -> list[Segment]:
    out = [s for c in LETTERS for s in font.GLYPHS[c].segments]
    out += [
        font_segments.arc((0.3, -0.2), 0.7, 10.0, 300.0, ccw=True),  # more than half a turn
        font_segments.arc((0.3, -0.2), 0.7, 10.0, 300.0, ccw=False),  # the rest of it, clockwise
        font_segments.arc((0.0, 0.0), 2.0, 0.0, 359.0),  # nearly a full circle
        font_segments.line((1.0, 2.0), (-3.0, 0.5), ink=False),
    ]
    return out


def test_supported_is_a_to_z_and_space_and_every_character_has_a_glyph() -> None:
    assert font.SUPPORTED == "abcdefghijklmnopqrstuvwxyz "
    assert set(font.GLYPHS) == set(font.SUPPORTED)
    for c in font.SUPPORTED:
        assert font.glyph(c).char == c
    assert font.GLYPHS[" "].segments == ()
    assert font.GLYPHS[" "].width > 0
    with pytest.raises(ValueError, match="a-z"):
        font.glyph("A")


@pytest.mark.parametrize("char", LETTERS)
def test_each_letter_is_one_chain_of_valid_segments_with_at_most_one_pen_lift(char: str) -> None:
    g = font.GLYPHS[char]
    assert g.segments, char
    assert_chain(g.segments)
    assert g.segments[0].ink and g.segments[-1].ink
    assert sum(not s.ink for s in g.segments) <= 1
    assert g.pen_lifts <= 1
    assert g.start == g.segments[0].start and g.end == g.segments[-1].end
    for s in g.segments:
        assert s.length() > 0
        if s.center is not None:
            assert math.dist(s.start, s.center) == pytest.approx(s.radius, abs=1e-9)
            assert math.dist(s.end, s.center) == pytest.approx(s.radius, abs=1e-9)
            assert 0 < abs(s.sweep) < 2 * math.pi
            assert (s.sweep > 0) == s.ccw


def test_only_the_letters_a_hand_lifts_the_pen_in_have_a_pen_up_move() -> None:
    lifted = {c for c in LETTERS if font.GLYPHS[c].pen_lifts}
    assert lifted <= set("ijtfxk")
    assert {"i", "j"} <= lifted  # the dots


@pytest.mark.parametrize("char", LETTERS)
def test_each_letter_stays_in_its_box(char: str) -> None:
    g = font.GLYPHS[char]
    pts = samples(g.segments)
    u, v = pts[:, 0], pts[:, 1]
    assert u.min() >= -0.05 and u.max() <= g.width + 0.05, (u.min(), u.max(), g.width)
    assert v.min() >= -1.05 and v.max() <= 2.05
    ink = samples(tuple(s for s in g.segments if s.ink))
    if char in ASCENDERS:
        assert ink[:, 1].max() >= 1.5
    if char in DESCENDERS:
        assert ink[:, 1].min() <= -0.5
    if char in X_HEIGHT_ONLY:
        assert ink[:, 1].min() >= -0.05 and ink[:, 1].max() <= 1.05
    if char not in ASCENDERS + DESCENDERS + "ij":
        assert ink[:, 1].min() >= -0.05 and ink[:, 1].max() <= 1.05
    # every letter sits on the baseline or goes through it, and reaches the x-height
    assert ink[:, 1].min() <= 0.05 and ink[:, 1].max() >= 0.95


def test_the_round_letters_are_made_with_arcs_and_the_straight_ones_without() -> None:
    for c in "abcdegopqsu" + "hmnr" + "fjt":
        assert any(s.is_arc for s in font.GLYPHS[c].segments), c
    for c in "iklvwxyz":
        assert not any(s.is_arc for s in font.GLYPHS[c].segments), c


@pytest.mark.parametrize("seg", all_segments(), ids=lambda s: f"{s.start}->{s.end}")
def test_point_tangent_and_length_agree(seg: Segment) -> None:
    assert np.array_equal(seg.point(0.0), seg.start)
    assert np.array_equal(seg.point(1.0), seg.end)
    pts = seg.sample(20001)
    assert pts.shape == (20001, 2)
    assert np.array_equal(pts[0], seg.start) and np.array_equal(pts[-1], seg.end)
    polyline = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    assert polyline == pytest.approx(seg.length(), rel=1e-3)
    # equal arc-length steps
    steps = np.hypot(*np.diff(seg.sample(50), axis=0).T)
    assert np.allclose(steps, steps[0], rtol=1e-6)
    h = 1e-6
    for s in (0.0, 0.13, 0.5, 0.87, 1.0):
        t = seg.tangent(s)
        assert float(np.hypot(*t)) == pytest.approx(1.0, abs=1e-12)
        lo, hi = max(0.0, s - h), min(1.0, s + h)
        fd = (seg.point(hi) - seg.point(lo)) / ((hi - lo) * seg.length())
        assert np.allclose(fd, t, atol=1e-5), (s, fd, t)


def test_arcs_go_the_way_their_direction_says() -> None:
    ccw = font_segments.arc((0.0, 0.0), 1.0, 0.0, 90.0, ccw=True)
    cw = font_segments.arc((0.0, 0.0), 1.0, 0.0, 90.0, ccw=False)
    assert ccw.start == cw.start == (1.0, 0.0) and ccw.end == cw.end == (0.0, 1.0)
    assert ccw.sweep == pytest.approx(math.pi / 2)
    assert cw.sweep == pytest.approx(-3 * math.pi / 2)
    assert ccw.length() == pytest.approx(math.pi / 2)
    assert cw.length() == pytest.approx(3 * math.pi / 2)
    assert np.allclose(ccw.point(0.5), [math.sqrt(0.5), math.sqrt(0.5)])
    assert np.allclose(cw.point(0.5), [-math.sqrt(0.5), -math.sqrt(0.5)])
    assert np.allclose(ccw.tangent(0.0), [0.0, 1.0])
    assert np.allclose(cw.tangent(0.0), [0.0, -1.0])
    assert ccw.radius == pytest.approx(1.0)
    straight = font_segments.line((0, 0), (3, 4))
    assert straight.length() == 5.0 and straight.sweep == 0.0 and straight.radius == math.inf


def test_invalid_segments_are_refused() -> None:
    with pytest.raises(ValueError, match="full circle"):
        Segment((1.0, 0.0), (1.0, 0.0), (0.0, 0.0))
    with pytest.raises(ValueError, match="full circle"):
        font_segments.arc((0, 0), 1.0, 0.0, 360.0)
    with pytest.raises(ValueError, match="different distances"):
        Segment((1.0, 0.0), (0.0, 2.0), (0.0, 0.0))
    with pytest.raises(ValueError, match="no length"):
        font_segments.line((1, 1), (1, 1))
    with pytest.raises(ValueError, match="finite"):
        Segment((0.0, math.nan), (1.0, 0.0))
    with pytest.raises(ValueError, match="two numbers"):
        Segment((0.0, 0.0, 0.0), (1.0, 0.0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="two numbers"):
        Segment((0.0, 10**5000), (1.0, 0.0))
    seg = font_segments.line((0, 0), (1, 0))
    for s in (-0.1, 1.5, math.nan, "half"):
        with pytest.raises(ValueError, match=r"\[0, 1\]"):
            seg.point(s)  # type: ignore[arg-type]
    for n in (1, 0, 2.5, True):
        with pytest.raises(ValueError, match="n:"):
            seg.sample(n)  # type: ignore[arg-type]


def test_placed_translates_and_scales() -> None:
    seg = font_segments.arc((0.5, 0.5), 0.5, 180.0, 0.0, ccw=False, ink=False)
    moved = seg.placed((2.0, -1.0), 0.1)
    assert moved.start == pytest.approx((2.0, -0.95))
    assert moved.end == pytest.approx((2.1, -0.95))
    assert moved.center == pytest.approx((2.05, -0.95))
    assert moved.ccw is False and moved.ink is False
    assert moved.length() == pytest.approx(0.1 * seg.length())
    assert moved.sweep == pytest.approx(seg.sweep)
    assert np.allclose(moved.sample(9), np.array([2.0, -1.0]) + 0.1 * seg.sample(9))
    for bad in (0.0, -1.0, math.inf):
        with pytest.raises(ValueError, match="scale"):
            seg.placed((0, 0), bad)


def test_glyphs_refuse_broken_chains() -> None:
    a, b = font_segments.line((0, 0), (1, 0)), font_segments.line((1, 1e-6), (1, 1))
    with pytest.raises(ValueError, match="not where segment 0 ends"):
        Glyph("?", (a, b), 1.0)
    with pytest.raises(ValueError, match="pen-up"):
        Glyph("?", (font_segments.line((0, 0), (1, 0), ink=False),), 1.0)


def test_layout_of_hello_is_one_chain_five_centimetres_high() -> None:
    segs = font.layout("hello", 0.05)
    assert_chain(segs)
    assert segs[0].ink and segs[-1].ink
    umin, vmin, umax, vmax = font.bounds(segs)
    assert umin == pytest.approx(0.0, abs=1e-12)
    assert vmin == pytest.approx(0.0, abs=1e-12)
    assert vmax == pytest.approx(0.10)  # the ascenders of h and l
    widths = sum(font.GLYPHS[c].width for c in "hello") + 4 * 0.35
    assert umax <= 0.05 * widths + 1e-9
    assert font.ink_length(segs) > 0
    assert font.travel_length(segs) > 0
    # no letter of hello lifts the pen, so the pen-up moves are exactly the 4 between letters
    travel = [s for s in segs if not s.ink]
    assert len(travel) == 4
    assert all(s.center is None for s in travel)
    letters: list[list[Segment]] = [[]]
    for s in segs:
        if s.ink:
            letters[-1].append(s)
        else:
            letters.append([])
    assert [len(group) for group in letters] == [len(font.GLYPHS[c].segments) for c in "hello"]
    boxes = [font.bounds(group) for group in letters]
    for left, right in zip(boxes, boxes[1:]):
        assert right[0] > left[2] + 0.01, (left, right)
    # ink and travel lengths add up to the whole path
    total = sum(s.length() for s in segs)
    assert font.ink_length(segs) + font.travel_length(segs) == pytest.approx(total)
    ink_glyphs = sum(s.length() for c in "hello" for s in font.GLYPHS[c].segments)
    assert font.ink_length(segs) == pytest.approx(0.05 * ink_glyphs)


def test_layout_places_the_first_letter_at_the_origin_and_spaces_advance() -> None:
    (only,) = font.layout("l", 2.0, origin=(1.0, -3.0))
    assert only.start == pytest.approx((1.1, 1.0)) and only.end == pytest.approx((1.1, -3.0))
    spaced = font.layout(" l", 1.0)
    assert spaced[0].start[0] == pytest.approx(font.GLYPHS[" "].width + 0.35 + 0.05)
    both = font.layout("hi there", 0.05)
    assert_chain(both)
    # 7 letters: 6 moves between them, plus the pen lifts for the dot of i and the bar of t
    assert sum(not s.ink for s in both) == 6 + 2
    wide, tight = font.layout("mm", 1.0, spacing=1.0), font.layout("mm", 1.0, spacing=0.1)
    assert font.bounds(wide)[2] - font.bounds(tight)[2] == pytest.approx(0.9)


def test_layout_joins_letters_that_meet_without_a_travel_move() -> None:
    segs = font.layout("vv", 1.0, spacing=0.0)  # the first v ends where the second starts
    assert all(s.ink for s in segs) and len(segs) == 4
    assert_chain(segs)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"x_height": 0.0},
        {"x_height": -0.05},
        {"x_height": math.nan},
        {"x_height": "big"},
        {"x_height": 0.05, "spacing": -0.1},
        {"x_height": 0.05, "spacing": math.inf},
        {"x_height": 0.05, "origin": (0.0,)},
        {"x_height": 0.05, "origin": (0.0, math.inf)},
    ],
)
def test_layout_refuses_bad_numbers(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        font.layout("hi", **kwargs)  # type: ignore[arg-type]


def test_bounds_are_exact_for_arcs_and_contain_the_samples() -> None:
    seg = font_segments.arc((1.0, 2.0), 0.5, 45.0, 315.0)  # through the top, left and bottom
    assert font.bounds((seg,)) == pytest.approx((0.5, 1.5, 1.0 + 0.5 * math.sqrt(0.5), 2.5))
    for c in LETTERS:
        segs = font.GLYPHS[c].segments
        umin, vmin, umax, vmax = font.bounds(segs)
        pts = samples(segs, 50)
        assert umin <= pts[:, 0].min() + 1e-12 and pts[:, 0].max() <= umax + 1e-12
        assert vmin <= pts[:, 1].min() + 1e-12 and pts[:, 1].max() <= vmax + 1e-12
        assert pts[:, 1].max() == pytest.approx(vmax, abs=1e-3)
    with pytest.raises(ValueError):
        font.bounds(())


@pytest.mark.parametrize(
    "text",
    ["", "   ", "Hello", "hé", "a" * 13, 5, None, b"abc", "x" * 10**6, ["h", "i"], 10**5000],
    ids=[
        "empty",
        "spaces",
        "capital",
        "accent",
        "13",
        "int",
        "None",
        "bytes",
        "huge",
        "list",
        "bigint",
    ],
)
def test_check_text_refuses_what_the_font_cannot_write(text: object) -> None:
    with pytest.raises(ValueError) as info:
        font.check_text(text)
    message = str(info.value)
    assert len(message) < 200
    assert message.startswith("text:")
    assert "a-z and spaces" in message and "1 to 12 characters" in message
    with pytest.raises(ValueError):
        font.layout(text, 0.05)  # type: ignore[arg-type]


def test_check_text_names_the_characters_the_font_lacks() -> None:
    with pytest.raises(ValueError) as info:
        font.check_text("Hé!")
    assert "('H', 'é', '!')" in str(info.value)
    with pytest.raises(ValueError, match=r"13 characters, more than 12"):
        font.check_text("a" * 13)


def test_check_text_accepts_lower_case_words_and_spaces() -> None:
    assert font.check_text("hello") == "hello"
    assert font.check_text("hi there") == "hi there"
    assert font.check_text("a" * font.MAX_TEXT) == "a" * font.MAX_TEXT

    class Shouty(str):
        def __str__(self) -> str:
            return "HELLO"

    checked = font.check_text(Shouty("hello"))
    assert checked == "hello" and type(checked) is str


def test_every_glyph_renders(tmp_path: object) -> None:
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 9, figsize=(9, 4))
    for ax, c in zip(axes.flat, font.SUPPORTED):
        for s in font.GLYPHS[c].segments:
            pts = s.sample(40)
            ax.plot(pts[:, 0], pts[:, 1], "k-" if s.ink else "r:")
        ax.set_xlim(-0.2, 1.5)
        ax.set_ylim(-1.1, 2.1)
        ax.set_aspect("equal")
        ax.set_title(repr(c))
        ax.axis("off")
    out = tmp_path / "font-glyphs.png"  # type: ignore[operator]
    fig.savefig(out, dpi=50)
    plt.close(fig)
    assert out.stat().st_size > 0
