"""Real-browser test: every screen of a class frames the whole workspace, phones included.

A presenter and a laptop student are connected when two phones join, as in a class. For
one scenario of each kind (the joint law, a planar arm, writing, the WAM, a desk arm) the
arm at its start and on its way to the goal, the goal and the desired path are projected
with each client's camera as its browser reports it, and must lie inside its canvas: on a
phone, above viser's control sheet, whose height is measured here. ``test_framing.py``
checks every shipped scenario on the same geometry headless.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from test_browser import CHROMIUM, launch, presenter_and_viewer
from tools.camera import project
from tools.waits import wait_for

import gyrodemo as gd
from gyrodemo.app.live.commands import Switch

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium"),
]

PHONES = ({"width": 390, "height": 844}, {"width": 360, "height": 740})
MARGIN = 0.01
"""Points this close to a canvas edge (a fraction of it) count as cut off."""

SHEET_TOP = """() => {
  const tops = [...document.querySelectorAll('div')]
    .filter(e => getComputedStyle(e).position === 'fixed')
    .map(e => e.getBoundingClientRect())
    .filter(r => r.height > 40 && r.bottom >= window.innerHeight - 1 && r.top > 0)
    .map(r => r.top);
  const canvas = [...document.querySelectorAll('canvas')]
    .map(e => e.getBoundingClientRect())
    .reduce((a, b) => (b.width * b.height > a.width * a.height ? b : a));
  return [Math.min(...tops), canvas.top, canvas.height];
}"""
"""(top of viser's mobile control sheet, the 3-D canvas's top, its height), CSS pixels."""


ONE_OF_EACH_KIND = ("joint-gyro", "line-2dof", "write", "wam7-gyro-axis", "so100-gyro-axis")
"""Scenarios whose framings differ in kind: no goal, planar, a word, 3-D arms large and small."""


def test_the_kinds_are_shipped_scenarios():
    assert set(ONE_OF_EACH_KIND) <= set(gd.scenario_names())


def must_show(app) -> np.ndarray:
    """What the class must see: the arm now and on its way, the goal and the path."""
    from gyrodemo.app.scene.framing import _reach_points, goal_matters, joints_on_the_way

    snap = app.session.latest()
    if not goal_matters(snap.scenario):
        return np.vstack([snap.main.joint_position, _reach_points(snap)])
    return np.vstack([joints_on_the_way(snap), snap.goal[None], snap.path.reshape(-1, 3)])


def outside(camera, points: np.ndarray, bottom: float) -> str:
    """'' if every point lies on the canvas above ``bottom`` (a fraction), else what not."""
    u, v, depth = project(camera, points)
    bad = (depth <= 0) | (u < MARGIN) | (u > 1 - MARGIN) | (v < MARGIN) | (v > bottom - MARGIN)
    if not bad.any():
        return ""
    return (
        f"{int(bad.sum())} of {len(points)} points off: u {u.min():.2f}..{u.max():.2f}, "
        f"v {v.min():.2f}..{v.max():.2f} (free above {bottom:.2f})"
    )


def new_client(app, before: set[int]) -> int:
    assert wait_for(lambda: set(app.server.get_clients()) - before, 180)
    (cid,) = set(app.server.get_clients()) - before
    return cid


def test_every_screen_of_a_class_frames_the_whole_workspace(live_app):
    sync_api = pytest.importorskip("playwright.sync_api")
    app = live_app.classroom()
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            presenter, laptop = presenter_and_viewer(browser, app)
            assert wait_for(lambda: len(app.roles.presenters()) == 1, 60)
            phones: dict[int, object] = {}
            for size in PHONES:
                before = set(app.server.get_clients())
                # at a phone's own pixel ratio (2-3) software WebGL draws 4-9 times the
                # pixels, and the four pages starved each other (a phone's screenshot took
                # 13-16 s); the framing is in CSS pixels, the same at any ratio
                page = browser.new_context(
                    viewport=size, is_mobile=True, has_touch=True, device_scale_factor=1
                ).new_page()
                page.goto(app.url)
                phones[new_client(app, before)] = page
            clients = app.server.get_clients()
            screens = {cid: 1.0 for cid in clients}  # how far down each canvas is free
            for cid, page in phones.items():
                page.get_by_text("Try it yourself", exact=True).first.wait_for(timeout=180_000)
                sheet, top, height = page.evaluate(SHEET_TOP)
                screens[cid] = min(0.4, (sheet - top) / height)  # the sheet grows to 60 %
                assert screens[cid] > 0.3, (sheet, top, height)

            failures = []
            for name in ONE_OF_EACH_KIND:
                version = app.session.latest().version
                app.session.intent.put(Switch("scenario", name))
                assert wait_for(lambda v=version: app.scene.version > v, 60), name
                points = must_show(app)

                def framed(points: np.ndarray = points) -> bool:
                    return not any(
                        outside(c.camera, points, screens[cid]) for cid, c in clients.items()
                    )

                if not wait_for(framed, 30):
                    for cid, c in clients.items():
                        why = outside(c.camera, points, screens[cid])
                        if why:
                            size = f"{c.camera.image_width}x{c.camera.image_height}"
                            failures.append(f"{name} on {size}: {why}")
            for cid, page in phones.items():
                page.screenshot(path=f"/tmp/framing-phone-{cid}.png", timeout=120_000)
            browser.close()
        assert not failures, "\n".join(failures)
        assert not app.draw_errors and not app.session.errors and not app.views.errors
    finally:
        app.stop()
