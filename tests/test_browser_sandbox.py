"""Real-browser test of "Try it yourself": a forked student's own run on a laptop and a phone.

Screenshots go to :data:`test_browser.SHOTS` for a person to look at: the student's own arm,
trail (red where it bows off the line: *My k_p^g* = 0), path and goal, and none of the class
run; then the class again after *Back to class*.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from test_browser import CHROMIUM, SHOTS, button, launch
from tools.pages import DISMISS_JS
from tools.waits import wait_for

from gyrodemo.app.live.commands import Reset

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium"),
]


TRAIL_RED = np.array([178, 0, 9])
"""How the browser renders the trail's full red (palette.STANDARD.trail_off, 165, 30, 15:
over 5 cm off the line), measured in a screenshot of this machine's Chromium."""


def red_share(path, box) -> float:
    """Share of the 3-D canvas's pixels in the trail's full red."""
    from PIL import Image

    pixels = np.asarray(Image.open(path).convert("RGB")).astype(int)
    x0, y0 = int(box["x"]), int(box["y"])
    canvas = pixels[y0 : y0 + int(box["height"]), x0 : x0 + int(box["width"])]
    return float((np.abs(canvas - TRAIL_RED).max(axis=2) < 20).mean())


def red_shown(page, shot, box, ok, timeout: float = 60.0) -> float:
    """:func:`red_share` of a new screenshot of ``page`` (saved to ``shot``), once ``ok``
    holds of it (the last share if it never does).

    What the test waits on instead of a fixed time for the slow software-WebGL page to
    catch up: the very picture it then asserts on.
    """
    share = math.nan

    def check() -> bool:
        nonlocal share
        page.screenshot(path=str(shot), timeout=120_000)
        share = red_share(shot, box)
        return bool(ok(share))

    wait_for(check, timeout, dt=0.5)
    return share


def scene_canvas(page) -> dict:
    """The bounding box of the 3-D view: the largest canvas on the page."""
    boxes = [
        page.locator("canvas").nth(i).bounding_box() for i in range(page.locator("canvas").count())
    ]
    return max((b for b in boxes if b), key=lambda b: b["width"] * b["height"])


def my_slider(page, label: str):
    row = page.get_by_text(label, exact=True).first.locator(
        "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]"
    )
    return row.locator("input").last


def fork_and_zero_k_pg(app, page, tap: bool = False):
    """Press Try it yourself, then type 0 into My k_p^g; the student's sandbox state."""
    sandboxes = app.classroom.sandboxes
    try_it = button(page, "Try it yourself").first
    try_it.wait_for(timeout=60_000)
    forked = lambda: any(o.sandbox is not None for o in sandboxes._owned.values())  # noqa: E731
    try:
        if not tap:
            raise TimeoutError
        try_it.tap(timeout=30_000)  # a finger; software WebGL may keep the page too busy
    except Exception:  # noqa: BLE001 - playwright's TimeoutError, or a click was asked
        if not wait_for(forked, 2.0):  # a slow tap may have landed all the same
            try_it.evaluate("e => e.click()")
    page.get_by_text("My k_p^g gyro pos", exact=True).first.wait_for(timeout=60_000)
    (owned,) = [o for o in sandboxes._owned.values() if o.sandbox is not None]  # the one
    sid = owned.sandbox
    assert wait_for(lambda: sandboxes.pool.latest(sid) is not None, 30)
    epoch = sandboxes.pool.latest(sid).epoch
    box = my_slider(page, "My k_p^g gyro pos")
    box.fill("0")
    box.press("Enter")
    assert wait_for(lambda: owned.scenario is not None and owned.scenario.k_pg == 0.0, 20)

    def new_run_at(t: float) -> bool:
        frame = sandboxes.pool.latest(sid)
        return frame.epoch != epoch and frame.t > t

    # the new run's bow drawn (its first 1.5 s), then a still sandbox for the picture
    assert wait_for(lambda: new_run_at(1.5), 30)
    sandboxes.pool.pause(sid)  # a still sandbox: the page draws it, then the picture
    return owned


MY_ROW_JS = """e => {
  const row = e.closest('.mantine-Flex-root');
  const slider = row.querySelector('.mantine-Slider-root');
  const box = row.querySelector('input.mantine-NumberInput-input');
  box.focus();
  return {slider: slider.querySelector('[role=slider]').getAttribute('aria-disabled') === 'true',
          box: box.checkVisibility({visibilityProperty: true}),
          focusable: document.activeElement === box};
}"""
"""The "My …" row of a label: its slider disabled, its number box visible and focusable."""


def assert_lock_disables_my_controls(app, page, shot) -> None:
    """Lock the class: the student is told, no "My …" control can be used, not even by
    typing into the number box beside a slider (viser 1.1 leaves that one enabled), and the
    own run's plots give way to the class's; unlock: all back."""
    label = page.get_by_text("My k_p^g gyro pos", exact=True).first
    app.classroom.shared.locked = True  # (the presenter's checkbox: tests/test_classroom.py)
    page.get_by_text("The presenter locked the class", exact=False).first.wait_for(timeout=60_000)
    locked = {"slider": True, "box": False, "focusable": False}
    assert wait_for(lambda: label.evaluate(MY_ROW_JS) == locked, 30, 0.3), label.evaluate(MY_ROW_JS)
    own_plots = page.get_by_text("My run: live plots", exact=True)
    assert wait_for(lambda: not own_plots.first.is_visible(), 30, 0.3)  # the class's plots
    page.screenshot(path=str(shot), timeout=120_000)
    app.classroom.shared.locked = False
    unlocked = {"slider": False, "box": True, "focusable": True}
    assert wait_for(lambda: label.evaluate(MY_ROW_JS) == unlocked, 30, 0.3), label.evaluate(
        MY_ROW_JS
    )
    assert wait_for(lambda: own_plots.first.is_visible(), 30, 0.3)


def test_a_forked_student_sees_their_own_run_on_a_laptop_and_a_phone(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app.classroom()
    try:
        SHOTS.mkdir(exist_ok=True)
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            viewer = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
            viewer.goto(app.url)
            viewer.wait_for_selector("canvas", state="attached", timeout=120_000)
            # the class waits mid-motion (as a presenter's Pause does): its own trail is a
            # short arc near the start, its arm there
            app.session.intent.put(Reset())
            assert wait_for(lambda: app.session.latest().t < 0.3, 30)
            assert wait_for(lambda: app.session.latest().t > 0.4, 30)
            app.session.intent.set_paused(True)
            assert wait_for(lambda: app.session.latest().paused)

            owned = fork_and_zero_k_pg(app, viewer)
            laptop = SHOTS / "sandbox-own-run-1280x720.png"
            box = scene_canvas(viewer)
            own_bow = red_shown(viewer, laptop, box, lambda share: share > 5e-4)
            assert own_bow > 5e-4  # the student's own bow, in the trail's red
            assert_lock_disables_my_controls(app, viewer, SHOTS / "sandbox-locked-1280x720.png")

            button(viewer, "Back to class").first.evaluate("e => e.click()")
            assert wait_for(lambda: owned.sandbox is None, 20)
            button(viewer, "Try it yourself").first.wait_for(timeout=60_000)
            back = SHOTS / "sandbox-back-to-class-1280x720.png"
            gone = red_shown(viewer, back, box, lambda share: share < own_bow / 4)
            assert gone < own_bow / 4  # the bow is gone
            viewer.context.close()

            phone = browser.new_context(
                viewport={"width": 390, "height": 844}, is_mobile=True, has_touch=True
            ).new_page()
            phone.goto(app.url)
            phone.wait_for_selector("canvas", state="attached", timeout=120_000)
            fork_and_zero_k_pg(app, phone, tap=True)
            phone.evaluate(DISMISS_JS)  # headless Chromium's own notice, over the arm
            shot = SHOTS / "sandbox-own-run-phone-390x844.png"
            # a phone frames the workspace into the top 40 % of its screen (app/scene/framing.py
            # PHONE_SHOWN): fewer of its pixels are the bow's
            on_phone = red_shown(phone, shot, scene_canvas(phone), lambda share: share > 2e-4)
            assert on_phone > 2e-4
            browser.close()
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()
