"""How the arm's trail looks: coloured by its deviation from the path, wide off it.

The colour runs from the palette's on-path colour to its off-path one, fully off at
:func:`trail_red_m` (scaled to the arm); past :data:`OFF_PATH_SHARE` of that the trail is
also drawn wide (:class:`app.scene.trails.OffPath`), so a student who cannot tell the two
colours apart still sees where it left the path. A writing path's pen-up moves are faint.
:func:`key_html` says all of it above the plots.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from gyrodemo.palette import STANDARD, Palette, hex_of

from ..live.snapshot import Snapshot
from .framing import workspace
from .trails import OffPath

TRAIL_DEV_RED_M = 0.05
"""Path deviation drawn fully red, at most (an arm a metre across)."""
TRAIL_RED_SHARE = 0.15
"""A smaller arm's trail is fully red this share of its workspace radius off the path."""
PEN_UP_RGB = np.array(STANDARD.pen_up)
"""The trail where a writing path's pen was up: faint on the ground, so the ink stands out."""
OFF_PATH_SHARE = 0.5
"""The trail is drawn wide where its deviation passes this share of :func:`trail_red_m`
(where its colour is halfway to the off-path end): off the path is shown without colour."""


def trail_red_m(snap: Snapshot) -> float:
    """How far off the path the arm's trail is fully red [m]: scaled to the arm's workspace.

    5 cm for the WAM and the industrial arms, 4 cm for a desk arm whose whole workspace
    is 27 cm across in radius: the same share of the screen, whatever the arm.
    """
    return min(TRAIL_DEV_RED_M, TRAIL_RED_SHARE * workspace(snap)[1])


def off_path(snap: Snapshot, look: Palette = STANDARD) -> OffPath:
    """Where the arm's trail counts as off the path, and how wide it is drawn there."""
    return OffPath(OFF_PATH_SHARE * trail_red_m(snap), look.line_px * look.off_path_width)


def deviation_colors(red_m: float, look: Palette = STANDARD) -> Callable[[np.ndarray], np.ndarray]:
    """The trail's colouring by deviation, fully off-path coloured ``red_m`` off the path."""
    return functools.partial(_deviation_colors, red_m=red_m, look=look)


def _deviation_colors(
    dev: np.ndarray, red_m: float = TRAIL_DEV_RED_M, look: Palette = STANDARD
) -> np.ndarray:
    s = np.clip(dev / red_m, 0.0, 1.0)[:, None]
    on, off = np.array(look.trail_on), np.array(look.trail_off)
    colors = (1 - s) * on + s * off
    colors[dev < 0.0] = look.pen_up  # the session marks pen-up rows with a negative deviation
    return colors.astype(np.uint8)


def _line(rgb: tuple[int, int, int], px: float, dashed: bool = False) -> str:
    dash = ' stroke-dasharray="5 3"' if dashed else ""
    return (
        '<svg width="22" height="10" aria-hidden="true" style="vertical-align:middle">'
        f'<line x1="1" y1="5" x2="21" y2="5" stroke="{hex_of(rgb)}" stroke-width="{px:g}"'
        f' stroke-linecap="round"{dash}/></svg>'
    )


def key_html(snap: Snapshot, look: Palette = STANDARD) -> str:
    """The scene's key: the trail thin on the path and wide off it, the ghost, the path.

    Off the path is said by width as well as colour, for a student who cannot tell the
    trail's two ends apart (:mod:`gyrodemo.palette`); the width starts where the scene's
    does (:func:`off_path`).
    """
    off_cm = 100.0 * off_path(snap, look).from_m
    items = [
        f"{_line(look.trail_on, 2)} on path",
        f"{_line(look.trail_off, 5)} <b>wide</b>: &gt; {off_cm:.1f} cm off",
        f"{_line(look.ghost, 2)} ghost",
    ]
    if len(snap.path) >= 2:
        items.append(f"{_line(look.path, 2)} path")
    if snap.scenario.path == "strokes":
        items.append(f"{_line(look.pen_up, 2)} pen up")
    # above the charts, enlarged with their legends in presentation mode
    style = "font-size:13px;line-height:1.5;margin:0 0 6px 8px"
    return f'<div class="gd-legend gd-key" style="{style}">{" &nbsp;·&nbsp; ".join(items)}</div>'
