"""Every pair of colours that must be told apart is, in normal and colour-blind vision."""

from __future__ import annotations

import numpy as np
import pytest
from tools.colour_vision import VISIONS, ciede2000, difference

from gyrodemo import palette


def worst_pairs(p: palette.Palette, pairs) -> dict[str, tuple[float, str, str]]:
    """The closest pair of ``pairs`` in each vision: (difference, name, name)."""
    return {
        v: min(
            (difference(palette.color_of(p, a), palette.color_of(p, b), v), a, b) for a, b in pairs
        )
        for v in VISIONS
    }


SHARMA = [  # Sharma, Wu and Dalal (2005), the formula's published test data (some pairs)
    ((50.0, 2.6772, -79.7751), (50.0, 0.0, -82.7485), 2.0425),
    ((50.0, 3.1571, -77.2803), (50.0, 0.0, -82.7485), 2.8615),
    ((50.0, 0.0, 0.0), (50.0, -1.0, 2.0), 2.3669),
    ((50.0, -1.0, 2.0), (50.0, 0.0, 0.0), 2.3669),
    ((50.0, 2.49, -0.001), (50.0, -2.49, 0.0009), 7.1792),
    ((50.0, 2.49, -0.001), (50.0, -2.49, 0.0011), 7.2195),
    ((50.0, 2.5, 0.0), (73.0, 25.0, -18.0), 27.1492),
    ((50.0, 2.5, 0.0), (61.0, -5.0, 29.0), 22.8977),
    ((60.2574, -34.0099, 36.2677), (60.4626, -34.1751, 39.4387), 1.2644),
    ((22.7233, 20.0904, -46.694), (23.0331, 14.973, -42.5619), 2.0373),
    ((90.9257, -0.5406, -0.9208), (88.6381, -0.8985, -0.7239), 1.5381),
    ((2.0776, 0.0795, -1.135), (0.9033, -0.0636, -0.5514), 0.9082),
]


@pytest.mark.parametrize(("lab1", "lab2", "expected"), SHARMA)
def test_the_difference_is_ciede2000(lab1, lab2, expected):
    assert ciede2000(np.array(lab1), np.array(lab2)) == pytest.approx(expected, abs=1e-4)


def test_simulated_deuteranopia_takes_red_from_green():
    # the check can fail: the old trail's green and red are 72 apart to most eyes, 8 to a
    # deuteranope, and a tritanope confuses blue with green
    green, red = (20, 170, 70), (220, 40, 30)
    assert difference(green, red, "normal") > 60
    assert difference(green, red, "deuteranopia") < 12
    assert difference((20, 170, 70), (60, 120, 255), "tritanopia") < 20


@pytest.mark.parametrize("name", sorted(palette.PALETTES))
def test_every_scene_pair_that_must_be_told_apart_is_in_every_vision(name):
    worst = worst_pairs(palette.PALETTES[name], palette.MUST_DIFFER)
    for vision, (value, a, b) in worst.items():
        assert value >= palette.MIN_DIFFERENCE, f"{name}, {vision}: {a} and {b} {value:.1f} apart"


def test_every_plot_series_is_apart_from_the_others_of_its_chart_in_every_vision():
    worst = worst_pairs(palette.STANDARD, palette.PLOT_MUST_DIFFER)
    for vision, (value, a, b) in worst.items():
        assert value >= palette.MIN_DIFFERENCE, f"{vision}: {a} and {b} {value:.1f} apart"


def test_a_torque_colour_is_reused_only_with_a_dash():
    styles = palette.STANDARD.torque_styles(7)
    assert len(set(styles)) == 7
    solid = [c for c, dashed in styles if not dashed]
    for i, a in enumerate(solid):
        for b in solid[i + 1 :]:
            for vision in VISIONS:
                assert difference(a, b, vision) >= palette.MIN_DIFFERENCE


def test_the_pairs_name_colours_the_palette_has():
    for a, b in palette.MUST_DIFFER + palette.PLOT_MUST_DIFFER:
        for n in (a, b):
            assert len(palette.color_of(palette.STANDARD, n)) == 3
    assert ("trail_on", "trail_off") in palette.MUST_DIFFER
    assert ("ape", "gyro") in palette.MUST_DIFFER


def test_what_every_browser_shares_has_one_colour_in_both_looks():
    # drawn once for the whole class (meshes, a question's candidates, a replay), so each
    # must read on the dark ground as on the light one: the pair tests above see both
    for field in ("ghost", "candidates", "recorded", "obstacle", "tool", "arm_light", "arm_dark"):
        assert getattr(palette.HIGH_CONTRAST, field) == getattr(palette.STANDARD, field), field
    assert palette.HIGH_CONTRAST.line_px > palette.STANDARD.line_px
