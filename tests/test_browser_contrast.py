"""Real-browser test of *High contrast*: one browser's dark scene, thicker lines, its own key.

Screenshots go to :data:`test_browser.SHOTS` for a person to look at: the browser that chose
high contrast (black background, dark ground, the trails and path wide and light), the other
browser beside it unchanged, and the first one back to the standard look.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from test_browser import CHROMIUM, SHOTS, launch
from test_browser_sandbox import scene_canvas
from tools.pages import DISMISS_JS
from tools.waits import wait_for

from gyrodemo.palette import HIGH_CONTRAST, STANDARD, hex_of

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium"),
]


def dark_share(page, shot) -> float:
    """Share of the 3-D view's pixels that are near black, in a new screenshot."""
    from PIL import Image

    page.evaluate(DISMISS_JS)
    page.screenshot(path=str(shot), timeout=120_000)
    box = scene_canvas(page)
    pixels = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    x0, y0 = int(box["x"]), int(box["y"])
    canvas = pixels[y0 : y0 + int(box["height"]), x0 : x0 + int(box["width"])]
    return float((canvas.max(axis=2) < 60).mean())


KEY_COLOURS_JS = """() => [...document.querySelectorAll('.gd-key')]
  .filter(e => e.checkVisibility())
  .map(e => [...e.querySelectorAll('line')].map(l => l.getAttribute('stroke')).join(' '))"""
"""The stroke colours of each visible scene key (one per key shown)."""


def test_high_contrast_darkens_only_the_browser_that_chose_it_and_comes_back(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app(scenario="wam7-gyro-axis")
    layers = app.scene.contrast
    SHOTS.mkdir(exist_ok=True)
    with sync_api.sync_playwright() as p:
        browser = launch(p)
        pages = [
            browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
            for _ in range(2)
        ]
        chooser, other = pages
        for page in pages:
            page.goto(app.url)
        view = chooser.get_by_text("View", exact=True).first
        view.wait_for(timeout=120_000)
        assert wait_for(lambda: app.session.latest().t > 1.5, 60)  # a trail to draw
        app.session.intent.set_paused(True)
        assert wait_for(lambda: app.session.latest().paused, 30)
        standard = [dark_share(page, tmp_path / f"before-{i}.png") for i, page in enumerate(pages)]
        assert max(standard) < 0.05, standard  # the light ground and white background

        view.evaluate("e => e.click()")
        box = chooser.get_by_text("High contrast", exact=True).first
        box.wait_for(timeout=30_000)
        box.evaluate("e => e.click()")
        assert wait_for(lambda: len(layers.drawn) == 1, 30)  # one browser's layer, drawn
        (layer,) = layers.drawn.values()
        assert wait_for(lambda: layer.frames >= 2, 30)
        shots = [SHOTS / "contrast-chooser.png", SHOTS / "contrast-other.png"]
        assert wait_for(lambda: dark_share(chooser, shots[0]) > 0.5, 60)
        assert dark_share(other, shots[1]) < 0.05  # the other browser: untouched
        # the chooser's key is in its own colours, the other's in the standard ones
        assert wait_for(
            lambda: (
                chooser.evaluate(KEY_COLOURS_JS)
                == [
                    " ".join(hex_of(c) for c in (HIGH_CONTRAST.trail_on, HIGH_CONTRAST.trail_off))
                    + f" {hex_of(HIGH_CONTRAST.ghost)} {hex_of(HIGH_CONTRAST.path)}"
                ]
            ),
            30,
        ), chooser.evaluate(KEY_COLOURS_JS)
        assert other.evaluate(KEY_COLOURS_JS) == [
            " ".join(hex_of(c) for c in (STANDARD.trail_on, STANDARD.trail_off))
            + f" {hex_of(STANDARD.ghost)} {hex_of(STANDARD.path)}"
        ]

        box.evaluate("e => e.click()")  # off again: the class's look comes back
        assert wait_for(lambda: not layers.drawn, 30)
        back = SHOTS / "contrast-back.png"
        assert wait_for(lambda: dark_share(chooser, back) < 0.05, 60)
        assert len(chooser.evaluate(KEY_COLOURS_JS)) == 1
        browser.close()
