"""Every pair of colours that must be told apart is, in normal and colour-blind vision."""

from __future__ import annotations

import warnings

import colour  # colour-science, a test extra: the CVD simulation and CIEDE2000
import numpy as np
import pytest

from gyrodemo import palette

VISIONS = ("normal", "protanopia", "deuteranopia", "tritanopia")
_MACHADO = {
    "protanopia": "Protanomaly",
    "deuteranopia": "Deuteranomaly",
    "tritanopia": "Tritanomaly",
}


def seen_lab(rgb: palette.RGB, vision: str) -> np.ndarray:
    """CIELAB of ``rgb`` as a viewer with ``vision`` sees it (Machado 2009, severity 1)."""
    linear = colour.models.eotf_sRGB(np.asarray(rgb, dtype=float) / 255.0)
    if vision != "normal":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # colour-science notes that SciPy is absent
            matrix = colour.blindness.matrix_cvd_Machado2009(_MACHADO[vision], 1.0)
        linear = np.clip(matrix @ linear, 0.0, 1.0)
    return colour.XYZ_to_Lab(colour.RGB_to_XYZ(linear, colour.RGB_COLOURSPACES["sRGB"]))


def difference(a: palette.RGB, b: palette.RGB, vision: str) -> float:
    """CIEDE2000 between two colours as seen with ``vision``."""
    return float(colour.delta_E(seen_lab(a, vision), seen_lab(b, vision), method="CIE 2000"))


def worst_pairs(p: palette.Palette, pairs) -> dict[str, tuple[float, str, str]]:
    """The closest pair of ``pairs`` in each vision: (difference, name, name)."""
    return {
        v: min(
            (difference(palette.color_of(p, a), palette.color_of(p, b), v), a, b) for a, b in pairs
        )
        for v in VISIONS
    }


def test_the_difference_is_ciede2000():
    # Sharma, Wu and Dalal (2005), the formula's published test data: pairs 1, 7 and 17
    data = [
        ((50.0, 2.6772, -79.7751), (50.0, 0.0, -82.7485), 2.0425),
        ((50.0, 0.0, 0.0), (50.0, -1.0, 2.0), 2.3669),
        ((50.0, 2.5, 0.0), (73.0, 25.0, -18.0), 27.1492),
    ]
    for a, b, expected in data:
        assert colour.delta_E(np.array(a), np.array(b), method="CIE 2000") == pytest.approx(
            expected, abs=1e-4
        )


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
