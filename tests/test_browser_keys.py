"""Real-browser test of the keyboard: the goal moved by keys, every control reached by Tab.

A presenter without a mouse: the arrow keys move the goal a centimetre across the view
(Shift: five), T turns it instead, the view itself is put back after viser's own arrow-key
orbit; Tab walks the controls with a focus ring that shows.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np
import pytest
from test_browser import CHROMIUM, launch
from tools.waits import wait_for

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium"),
]

FOCUS_JS = """() => {
  const e = document.activeElement;
  if (!e || e === document.body) return null;
  const s = getComputedStyle(e);
  const ring = (s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2)
    || (s.boxShadow && s.boxShadow !== 'none');
  return {tag: e.tagName, label: (e.getAttribute('aria-label') || e.textContent || '').slice(0, 30),
          ring: ring, visible: e.checkVisibility()};
}"""
"""What has the keyboard focus, and whether it shows a focus ring (outline ≥ 2 px or shadow)."""


def test_keys_move_and_turn_the_goal_and_tab_reaches_the_controls(live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app(scenario="wam7-gyro-axis")
    with sync_api.sync_playwright() as p:
        browser = launch(p)
        page = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
        page.goto(app.url)
        page.get_by_text("View", exact=True).first.wait_for(timeout=120_000)
        assert wait_for(lambda: app.scene._goal_keys, 60)  # the presenter's keys registered
        (client_id,) = app.scene._goal_keys
        client = app.server.get_clients()[client_id]
        app.session.intent.set_paused(True)
        assert wait_for(lambda: app.session.latest().paused, 30)
        page.mouse.click(300, 650)  # the 3-D view has the page's attention, as after a look
        # the view as the app framed it for this canvas (a framing lands a second after the
        # canvas's report): the keys must leave that view as it is
        view = app.views.views[client_id]
        assert wait_for(
            lambda: view.framed_aspect > 0 and not view.reframe_due and not view.reframe_pending,
            60,
        )
        camera_before = np.array(client.camera.position)

        def press(key: str, moves: int) -> None:
            page.keyboard.press(key)
            assert wait_for(lambda: app.scene.key_moves >= moves, 30), key

        def goal_settled(expected: np.ndarray) -> bool:
            return bool(np.allclose(app.session.latest().goal, expected, atol=1e-6))

        start = app.session.latest().goal.copy()
        camera = client.camera
        forward = np.array(camera.look_at) - np.array(camera.position)
        forward[2] = 0.0
        right = np.cross(forward / np.linalg.norm(forward), [0.0, 0.0, 1.0])
        press("ArrowRight", 1)
        assert wait_for(lambda: goal_settled(start + 0.01 * right), 30), app.session.latest().goal
        press("Shift+PageUp", 2)
        up = start + 0.01 * right + np.array([0.0, 0.0, 0.05])
        assert wait_for(lambda: goal_settled(up), 30), app.session.latest().goal

        # T: the same keys turn the goal, 5° a press, and leave it where it is (the cup's
        # axis tips towards the view's forward: the goal of this scenario is an axis)
        axis = app.session.latest().goal_rotation[:, 2].copy()
        page.keyboard.press("t")
        page.get_by_text("Keys turn the goal", exact=True).first.wait_for(timeout=30_000)
        press("ArrowUp", 3)

        def turned() -> float:
            now = app.session.latest().goal_rotation[:, 2]
            return math.degrees(math.acos(np.clip(float(axis @ now), -1.0, 1.0)))

        assert wait_for(lambda: abs(turned() - 5.0) < 1e-6, 30), turned()
        assert goal_settled(up)
        # viser orbits the camera with the arrow keys too: each burst's view is put back
        # (the restore ran); where the camera ends depends on how late the browser's own
        # camera reports reach the server, which CI's load made vary
        assert wait_for(lambda: not app.scene._kept_views, 30)
        assert wait_for(
            lambda: np.linalg.norm(np.array(client.camera.position) - camera_before) < 0.5, 30
        ), (client.camera.position, camera_before)

        # Tab reaches the panel's controls, each with a ring that shows
        seen = []
        for _ in range(25):
            page.keyboard.press("Tab")
            focus = page.evaluate(FOCUS_JS)
            if focus is not None:
                seen.append(focus)
        labels = " ".join(f["label"] for f in seen)
        assert "Step 10 ms" in labels and "Reset goal" in labels, labels
        assert seen and all(f["ring"] for f in seen), [f for f in seen if not f["ring"]]

        # the run told in words: a polite live region, new words at most every 2 s
        page.get_by_text("Describe the run", exact=True).first.evaluate("e => e.click()")
        live = page.locator('[role="status"][aria-live="polite"]')
        app.session.intent.set_paused(False)
        assert wait_for(lambda: "from the path" in (live.first.text_content() or ""), 30)
        sent, t0 = app.views.descriptions, time.monotonic()
        first = live.first.text_content()
        assert wait_for(lambda: live.first.text_content() != first, 30)  # it follows the run
        assert wait_for(lambda: app.views.descriptions >= sent + 3, 30)  # three more words
        assert time.monotonic() - t0 >= 2 * 2.0 - 0.05  # ... each at least 2 s after the last
        browser.close()
