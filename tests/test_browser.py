"""Real-browser test: headless system Chromium loads the app, moves a slider, screenshots."""

from __future__ import annotations

import math
import os
import re
import time
from pathlib import Path

import numpy as np
import pytest
from tools.pages import CHROMIUM, PASSCODE, arm_share, button, launch, still_picture
from tools.waits import free_port, wait_for

README_PICTURE = Path(__file__).resolve().parents[1] / "docs" / "screenshot.png"
"""Rewritten only when GYRODEMO_UPDATE_SCREENSHOT=1, so a test run leaves the tree clean."""


def control(page, label: str):
    """Elements reading exactly ``label`` outside the lesson (whose steps name controls)."""
    return page.locator(
        "xpath=//*[not(ancestor-or-self::*[contains(@class,'gd-lesson')])]"
        f"[normalize-space(.)='{label}']"
    )


pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium"),
]


def test_page_loads_sliders_reach_the_server_and_screenshot(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app()
    with sync_api.sync_playwright() as p:
        browser = launch(p)
        page = browser.new_page(viewport={"width": 1600, "height": 900})
        page.goto(app.url)
        page.wait_for_selector("canvas", timeout=60_000)
        for label in (
            "K_p stiffness",
            "C_d damping",
            "k_p^g gyro pos",
            "k_o^g gyro rot",
            "rho field",
            "lambda logcosh",
            "gamma rot APE",
            "Slow motion ×",
        ):
            control(page, label).first.wait_for(timeout=60_000)
        assert page.locator(".uplot").count() >= 4  # live plots rendered

        # type into k_p^g's number box and press Enter, as a user does
        label = control(page, "k_p^g gyro pos").first
        row = label.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
        box = row.locator("input.mantine-NumberInput-input")
        box.fill("42")
        box.press("Enter")
        deadline = time.monotonic() + 10
        while app.session.sim.controller.k_pg != 42.0 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert app.session.sim.controller.k_pg == 42.0

        # put the gain back, restart the run and take the README screenshot mid-motion
        box.fill("30")
        box.press("Enter")
        reset = page.locator("button:visible").filter(has_text=re.compile(r"^Reset$")).first
        close = page.locator("button.mantine-Notification-closeButton")
        # DOM clicks: software WebGL keeps the page busy, so Playwright's
        # wait-until-stable pointer clicks can time out on this machine
        for i in range(close.count()):
            close.nth(i).evaluate("e => e.click()")
        for _ in range(3):  # the first click may only blur the number box
            reset.evaluate("e => e.click()")
            deadline = time.monotonic() + 3
            while app.session.latest().t > 1.0 and time.monotonic() < deadline:
                time.sleep(0.02)
            if app.session.latest().t < 1.0:
                break
        assert app.session.latest().t < 1.0
        # mid-motion (arms apart, trails half drawn): near-freeze the run there, so the
        # slow software-WebGL page catches up before the picture is taken
        deadline = time.monotonic() + 10
        while app.session.latest().t < 1.1 and time.monotonic() < deadline:
            time.sleep(0.01)
        app.session.intent.set_slowmo(0.02)
        time.sleep(3.0)
        update = os.environ.get("GYRODEMO_UPDATE_SCREENSHOT") == "1"
        shot = README_PICTURE if update else tmp_path / "screenshot.png"
        page.screenshot(path=str(shot), timeout=120_000)
        app.session.intent.set_slowmo(1.0)
        browser.close()
    assert shot.stat().st_size > 20_000
    assert not app.draw_errors and not app.session.errors


def test_a_presenter_and_a_viewer_in_two_browsers(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app(
        host="127.0.0.1",
        classroom=True,
        passcode=PASSCODE,
        urls=("http://192.0.2.7:8080",),
        local_presenter=False,  # this machine's browser types the passcode too
    )
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            viewer = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
            presenter = browser.new_context(viewport={"width": 1600, "height": 900}).new_page()
            for page in (viewer, presenter):
                page.goto(app.url)
                page.wait_for_selector("canvas", timeout=60_000)
                page.get_by_text("Presenter", exact=True).first.wait_for(timeout=60_000)

            # the presenter opens the Presenter folder, types the passcode, presses Present
            presenter.get_by_text("Presenter", exact=True).first.evaluate("e => e.click()")
            type_on_keypad(presenter, PASSCODE)
            SHOTS.mkdir(exist_ok=True)
            presenter.screenshot(path=str(SHOTS / "keypad-typed-1600x900.png"), timeout=120_000)
            assert PASSCODE[:4] not in presenter.inner_text("body")  # dots, never digits
            present = presenter.locator("button:visible").filter(has_text=re.compile(r"^Present$"))
            present.first.evaluate("e => e.click()")
            # a panel in under 2 s on a quiet machine; CI's may be loaded (30 s ran out once)
            control(presenter, "k_p^g gyro pos").first.wait_for(timeout=120_000)
            assert len(app.classroom.panels) == 1

            # the viewer has no control that changes the class run, and no gizmo (its own
            # panel is whole: its last folder has come)
            viewer.get_by_text("View", exact=True).first.wait_for(timeout=60_000)
            for label in ("k_p^g gyro pos", "Reset", "Scenario", "Lock class"):
                assert control(viewer, label).count() == 0, label
            assert app.scene.gizmo_of(next(iter(app.classroom.panels))) is not None

            # the presenter pauses; the viewer's readout says so
            pause = presenter.locator("button:visible").filter(has_text=re.compile(r"^Pause$"))
            pause.first.evaluate("e => e.click()")
            viewer.get_by_text("paused", exact=False).first.wait_for(timeout=20_000)
            assert app.session.intent.paused

            # the viewer opens the join panel: the URL and its QR code
            viewer.get_by_text("Join this class", exact=True).first.evaluate("e => e.click()")
            viewer.get_by_text("http://192.0.2.7:8080", exact=False).first.wait_for(timeout=20_000)
            time.sleep(1.0)
            viewer.screenshot(path=str(tmp_path / "viewer.png"), timeout=120_000)
            presenter.screenshot(path=str(tmp_path / "presenter.png"), timeout=120_000)
            if os.environ.get("GYRODEMO_UPDATE_SCREENSHOT") == "1":
                viewer.screenshot(path="/tmp/gyrodemo-viewer.png", timeout=120_000)
                presenter.screenshot(path="/tmp/gyrodemo-presenter.png", timeout=120_000)
            browser.close()
        assert (tmp_path / "viewer.png").stat().st_size > 20_000
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()


SHOTS = Path("/tmp/gyrodemo-shots")
"""Where the layout test leaves its screenshots for a person to look at."""


def _canvas_and_readout(page) -> tuple[float, bool, float]:
    """(canvas width / viewport width, readout fully on screen, readout font size px)."""
    return page.evaluate(
        """() => {
        const c = document.querySelector('canvas').getBoundingClientRect();
        const r = document.querySelector('.gd-readout').getBoundingClientRect();
        const px = parseFloat(getComputedStyle(document.querySelector('.gd-readout')).fontSize);
        const onScreen = r.width > 0 && r.top >= 0 && r.bottom <= innerHeight
            && r.left >= 0 && r.right <= innerWidth + 1;
        return [c.width / innerWidth, onScreen, px];
    }"""
    )


@pytest.mark.parametrize("width, height", [(1280, 720), (1024, 768), (1600, 900)])
def test_the_3d_view_keeps_most_of_a_projector_or_tablet_screen(width, height, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")
    from gyrodemo.app.gui.layouts import COMPACT, WIDE

    app = live_app()
    with sync_api.sync_playwright() as p:
        browser = launch(p)
        page = browser.new_page(viewport={"width": width, "height": height})
        page.goto(app.url)
        page.wait_for_selector(".gd-readout", timeout=60_000)
        want = WIDE if width >= 1600 else COMPACT
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            views = list(app.views.views.values())
            if views and views[0].layout == want and _canvas_and_readout(page)[0] > 0.45:
                break
            time.sleep(0.2)
        # the panels settle: the canvas and the readout as they are asserted
        least = 0.45 if want == WIDE else 0.60
        wait_for(lambda: _canvas_and_readout(page)[0] >= least and _canvas_and_readout(page)[1])
        fraction, readout_visible, font_px = _canvas_and_readout(page)
        SHOTS.mkdir(exist_ok=True)
        page.screenshot(path=str(SHOTS / f"layout-{width}x{height}.png"), timeout=120_000)
        assert fraction >= least, fraction
        assert readout_visible

        # presentation mode (the P key): large text for the back row, this client only
        page.mouse.click(width // 4, height // 2)
        page.keyboard.press("p")
        assert wait_for(lambda: _canvas_and_readout(page)[2] >= 22.0, timeout=20.0)
        page.screenshot(path=str(SHOTS / f"present-{width}x{height}.png"), timeout=120_000)
        assert _canvas_and_readout(page)[1]
        browser.close()
    assert not app.draw_errors and not app.session.errors


CLOSE_NOTICES_JS = """() => { for (const b of document.querySelectorAll(
  '.mantine-Notification-root button.mantine-Notification-closeButton')) b.click(); }"""
"""Closes every notice a page shows (the presenter's own come and go by themselves)."""


def type_on_keypad(page, passcode: str) -> None:
    """Press the login keypad's keys for ``passcode``; wait for a dot per digit."""
    from gyrodemo.app.classroom.login import DOT

    for n, digit in enumerate(passcode, start=1):
        button(page, digit).first.evaluate("e => e.click()")
        page.get_by_text(DOT * n, exact=True).first.wait_for(timeout=30_000)


def presenter_and_viewer(browser, app):
    """(presenter at 1600x900, viewer at 1280x720) pages; the presenter pressed Present."""
    viewer = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
    presenter = browser.new_context(viewport={"width": 1600, "height": 900}).new_page()
    for page in (viewer, presenter):
        page.goto(app.url)
        page.wait_for_selector("canvas", timeout=60_000)
        page.get_by_text("Presenter", exact=True).first.wait_for(timeout=60_000)
    presenter.get_by_text("Presenter", exact=True).first.evaluate("e => e.click()")
    button(presenter, "Present").first.wait_for(timeout=60_000)
    button(presenter, "Present").first.evaluate("e => e.click()")  # this machine: no passcode
    return presenter, viewer


def test_a_question_asked_in_one_browser_is_answered_in_another(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")
    from gyrodemo.app.lessons.lesson import lesson_for

    app = live_app.classroom()
    question = lesson_for(app.session.scenario.name).questions[0]
    right = question.answers[question.correct]
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            presenter, viewer = presenter_and_viewer(browser, app)
            button(presenter, "Ask the class").first.wait_for(timeout=30_000)

            button(presenter, "Ask the class").first.evaluate("e => e.click()")
            answer = f"{question.correct + 1}. {right}"
            button(viewer, answer).first.wait_for(timeout=30_000)
            assert wait_for(lambda: app.session.latest().paused)
            SHOTS.mkdir(exist_ok=True)
            viewer.screenshot(path=str(SHOTS / "quiz-viewer-asked-1280x720.png"), timeout=120_000)
            button(viewer, answer).first.evaluate("e => e.click()")
            assert wait_for(lambda: sum(app.classroom.shared.quiz.state().tally) == 1)
            presenter.get_by_text("1 of 1 viewers voted", exact=False).first.wait_for(
                timeout=20_000
            )
            presenter.screenshot(
                path=str(SHOTS / "quiz-presenter-tally-1600x900.png"), timeout=120_000
            )
            button(presenter, "Reveal").first.evaluate("e => e.click()")
            viewer.get_by_text("You were right.", exact=False).first.wait_for(timeout=20_000)
            time.sleep(1.0)
            viewer.screenshot(
                path=str(SHOTS / "quiz-viewer-revealed-1280x720.png"), timeout=120_000
            )
            presenter.screenshot(
                path=str(SHOTS / "quiz-presenter-revealed-1600x900.png"), timeout=120_000
            )
            assert not app.session.latest().paused  # the run that proves it plays
            browser.close()
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()


def test_a_students_own_run_changes_nothing_on_the_presenters_screen(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")
    from PIL import Image, ImageChops

    app = live_app.classroom()
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            presenter, viewer = presenter_and_viewer(browser, app)
            button(presenter, "Pause").first.wait_for(timeout=30_000)
            button(presenter, "Pause").first.evaluate("e => e.click()")  # a still class run
            assert wait_for(lambda: app.session.latest().paused)

            button(viewer, "Try it yourself").first.evaluate("e => e.click()")
            viewer.get_by_text("My k_p^g gyro pos", exact=True).first.wait_for(timeout=60_000)
            sandboxes = app.classroom.sandboxes
            sid = sandboxes.sandbox_of(next(iter(sandboxes._owned)))
            assert sid is not None
            # the presenter's own screen settles first: its "Presenting" notice closes and
            # its readout of the paused run stops quoting speeds (measured over a window)
            presenter.evaluate(CLOSE_NOTICES_JS)
            presenter.wait_for_function(
                "() => !document.querySelector('.mantine-Notification-root')", timeout=30_000
            )
            assert wait_for(lambda: math.isnan(app.session.latest().rtf), 30)
            readout = presenter.locator(".gd-status").first
            assert wait_for(
                lambda: "×–" in readout.inner_text() and "speed" not in readout.inner_text(), 30
            )
            before = tmp_path / "presenter-before.png"
            assert still_picture(presenter, before)  # the paused class, drawn
            row = viewer.get_by_text("My k_p^g gyro pos", exact=True).first.locator(
                "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]"
            )
            box = row.locator("input").last
            box.fill("0")
            box.press("Enter")
            owned = next(iter(sandboxes._owned.values()))
            assert wait_for(lambda: owned.scenario is not None and owned.scenario.k_pg == 0.0)
            # the student's new run goes on and a second of drawing passes sends it: what
            # would leak to the presenter's screen has been sent by then
            draws = sandboxes.draws
            assert wait_for(lambda: sandboxes.draws >= draws + 30, 30)
            after = tmp_path / "presenter-after.png"
            still_picture(presenter, after)
            SHOTS.mkdir(exist_ok=True)
            viewer.screenshot(path=str(SHOTS / "sandbox-viewer-1280x720.png"), timeout=120_000)
            presenter.screenshot(
                path=str(SHOTS / "sandbox-presenter-1600x900.png"), timeout=120_000
            )
            browser.close()
        # the presenter's screen: the same picture before and after the student's change
        diff = ImageChops.difference(
            Image.open(before).convert("RGB"), Image.open(after).convert("RGB")
        )
        changed = int(np.count_nonzero(np.asarray(diff).max(axis=2) > 24))
        assert changed < 0.002 * diff.width * diff.height, changed
        assert app.session.scenario.k_pg != 0.0
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()


def test_which_trail_shows_dashed_candidates_in_the_viewers_browser(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app.classroom()
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            presenter, viewer = presenter_and_viewer(browser, app)
            button(presenter, "Which trail?").first.wait_for(timeout=30_000)
            button(presenter, "Which trail?").first.evaluate("e => e.click()")
            button(viewer, "1. Trail A").first.wait_for(timeout=60_000)
            question = app.classroom.shared.quiz.state().question
            assert question is not None
            time.sleep(1.5)
            SHOTS.mkdir(exist_ok=True)
            viewer.screenshot(path=str(SHOTS / "trails-viewer-asked-1280x720.png"), timeout=120_000)
            right = f"{question.correct + 1}. {question.answers[question.correct]}"
            button(viewer, right).first.evaluate("e => e.click()")
            assert wait_for(lambda: sum(app.classroom.shared.quiz.state().tally) == 1)
            button(presenter, "Reveal").first.evaluate("e => e.click()")
            viewer.get_by_text("You were right.", exact=False).first.wait_for(timeout=20_000)
            assert wait_for(lambda: app.session.latest().t > 4.0, 30)
            viewer.screenshot(
                path=str(SHOTS / "trails-viewer-revealed-1280x720.png"), timeout=120_000
            )
            presenter.screenshot(
                path=str(SHOTS / "trails-presenter-revealed-1600x900.png"), timeout=120_000
            )
            browser.close()
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()


SHEET_JS = """() => {
  const sheet = Array.from(document.querySelectorAll('.mantine-Paper-root'))
    .find(e => getComputedStyle(e).position === 'fixed');
  const box = sheet.getBoundingClientRect();
  const rights = Array.from(sheet.querySelectorAll('*')).filter(e => e.checkVisibility())
    .map(e => e.getBoundingClientRect().right);
  return {left: box.left, right: box.right, widest: Math.max(...rights)};
}"""
"""A phone's control sheet: its left and right edges, and the rightmost edge of its contents."""


def test_a_phone_shows_the_arm_above_its_control_sheet_and_votes_from_it(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    from gyrodemo.app.lessons.lesson import lesson_for

    app = live_app.classroom()
    question = lesson_for(app.session.scenario.name).questions[0]
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            phone = browser.new_context(
                viewport={"width": 390, "height": 844}, is_mobile=True, has_touch=True
            ).new_page()
            phone.goto(app.url)
            phone.wait_for_selector("canvas", timeout=60_000)
            button(phone, "Try it yourself").first.wait_for(timeout=60_000)
            # the camera framed for the phone's canvas: the arm is drawn in the top half,
            # which the control sheet leaves free (a software-WebGL page takes a while)
            shot = tmp_path / "phone.png"
            top = slice(0, 844 // 2)
            assert wait_for(lambda: arm_share(phone, shot, rows=top) > 0.02, 90, dt=1.0), arm_share(
                phone, shot, rows=top
            )
            SHOTS.mkdir(exist_ok=True)
            phone.screenshot(path=str(SHOTS / "phone-viewer-390x844.png"), timeout=120_000)
            # the control sheet spans the phone's width (viser's own is 20 em, right-aligned),
            # and nothing in it runs past the right edge
            sheet = phone.evaluate(SHEET_JS)
            assert sheet["left"] <= 1 and sheet["right"] >= 389 and sheet["widest"] <= 390, sheet
            app.classroom.shared.quiz.ask(question)
            answer = f"{question.correct + 1}. {question.answers[question.correct]}"
            button(phone, answer).first.wait_for(timeout=30_000)
            box = button(phone, answer).first.bounding_box()
            assert box is not None and box["y"] + box["height"] <= 844 and box["height"] >= 20
            button(phone, answer).first.tap()
            assert wait_for(lambda: sum(app.classroom.shared.quiz.state().tally) == 1)
            phone.screenshot(path=str(SHOTS / "phone-voted-390x844.png"), timeout=120_000)
            browser.close()
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()


def test_a_published_demo_plays_from_a_plain_static_server(tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    import subprocess
    import sys

    from test_replay import drive

    import gyrodemo as gd
    from gyrodemo import demo_file
    from gyrodemo.cli import main

    sc = gd.scenario("wam7-gyro-axis")
    tape, _ = drive(sc, gd.load_robot(sc.robot))
    demo = tmp_path / "demo.json"
    demo_file.save(demo_file.Demo(tape), str(demo))
    out = tmp_path / "site"
    assert main(["export", str(demo), "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} >= {
        "index.html",
        "player.html",
        "recording.viser",
        "plots.png",
        "LICENSE-viser",
        "README.txt",
    }
    port = free_port()
    static = subprocess.Popen(
        [sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1", "-d", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            page = browser.new_page(viewport={"width": 1600, "height": 900})
            assert wait_for(lambda: _answers(f"http://127.0.0.1:{port}/"), 10)
            page.goto(f"http://127.0.0.1:{port}/")
            player = page.frame_locator("#player")
            player.locator("canvas").first.wait_for(timeout=60_000)
            SHOTS.mkdir(exist_ok=True)
            shot = tmp_path / "published.png"
            view = slice(0, 1000)  # the 3-D view, left of the player's plots

            # the recording loads and plays: the arm is drawn, from the recording alone
            assert wait_for(lambda: arm_share(page, shot, cols=view) > 0.01, 90, dt=1.0), arm_share(
                page, shot, cols=view
            )
            page.screenshot(path=str(SHOTS / "published-1600x900.png"), timeout=120_000)
            browser.close()
    finally:
        static.terminate()
        static.wait(timeout=10)


def _answers(url: str) -> bool:
    import urllib.request

    try:
        with urllib.request.urlopen(url, timeout=2) as reply:
            return reply.status == 200
    except OSError:
        return False


def test_a_demo_saved_and_opened_in_the_browser_plays(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")
    from gyrodemo import demo_file

    app = live_app()
    with sync_api.sync_playwright() as p:
        browser = launch(p)
        page = browser.new_context(
            viewport={"width": 1280, "height": 720}, accept_downloads=True
        ).new_page()
        page.goto(app.url)
        page.wait_for_selector("canvas", timeout=60_000)
        page.get_by_text("Demo & export", exact=True).first.evaluate("e => e.click()")
        button(page, "Save demo").first.wait_for(timeout=30_000)
        assert wait_for(lambda: app.session.latest().t > 1.5, 30)
        with page.expect_download(timeout=30_000) as saving:
            button(page, "Save demo").first.evaluate("e => e.click()")
        saved = tmp_path / "saved.json"
        saving.value.save_as(saved)
        demo = demo_file.load(str(saved))
        assert demo.tape.scenario == app.session.scenario and demo.view is not None
        with page.expect_file_chooser(timeout=30_000) as choosing:
            button(page, "Open demo").first.evaluate("e => e.click()")
        choosing.value.set_files(str(saved))
        assert wait_for(lambda: app.session.playing is not None, 30)
        page.get_by_text("Demo playing", exact=True).first.wait_for(timeout=20_000)
        SHOTS.mkdir(exist_ok=True)
        page.screenshot(path=str(SHOTS / "demo-opened-1280x720.png"), timeout=120_000)
        browser.close()
    assert app.session.playing is not None and app.session.playing.steps == demo.tape.steps
    assert not app.draw_errors and not app.session.errors


def test_the_timeline_goes_back_and_forks_in_the_browser(tmp_path, live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app()
    app.session.intent.set_loop(False)  # no replay from the start under the test's feet
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            page = browser.new_page(viewport={"width": 1600, "height": 900})
            page.goto(app.url)
            page.wait_for_selector("canvas", timeout=60_000)
            assert wait_for(lambda: app.session.latest().t > 2.5, 30)
            page.get_by_text("History", exact=True).first.evaluate("e => e.click()")
            row = page.get_by_text("Go back (s)", exact=True).first.locator(
                "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]"
            )
            box = row.locator("input").last
            box.fill("2")  # two seconds back
            box.press("Enter")
            assert wait_for(lambda: app.session.scrubbed_t is not None, 20)
            end = app.session.history.span[1]
            assert end - 2.0 - 0.11 < app.session.scrubbed_t <= end - 2.0 + 1e-9
            assert wait_for(lambda: app.session.latest().paused, 20)
            back_at = app.session.scrubbed_t
            page.get_by_text("Fork here", exact=True).first.wait_for(timeout=10_000)
            time.sleep(1.5)
            SHOTS.mkdir(exist_ok=True)
            page.screenshot(path=str(SHOTS / "history-back-1600x900.png"), timeout=120_000)
            button(page, "Fork here").first.evaluate("e => e.click()")
            assert wait_for(
                lambda: app.session.scrubbed_t is None and not app.session.latest().paused
            )
            assert app.session.latest().t < end  # going on from back then, not from the end
            assert app.session.history.span[1] < back_at + 0.5
            browser.close()
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()


def drafted(app, word: str) -> bool:
    """Some panel's word box holds ``word`` on the server (a draft is not yet written)."""
    for client_id in list(app.classroom.panels):
        try:
            panel = app.panel_of(client_id)
        except KeyError:  # it left meanwhile
            continue
        if panel.word is not None and panel.word.value == word:
            return True
    return False


def on_strokes(app, ctrl) -> bool:
    """The pen is within 3 cm of the word's strokes (it had moved there from the last)."""
    pen = app.session.latest().main.ee[None]
    return float(ctrl.path.deviation(pen)[0]) < 0.03


def test_a_typed_word_is_written_and_a_word_the_font_lacks_is_refused(live_app):
    sync_api = pytest.importorskip("playwright.sync_api")

    app = live_app(scenario="write")
    SHOTS.mkdir(exist_ok=True)
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            for width, height in ((1600, 900), (1280, 720)):
                page = browser.new_page(viewport={"width": width, "height": height})
                page.goto(app.url)
                page.wait_for_selector("canvas", timeout=60_000)
                control(page, "Word to write").first.wait_for(timeout=60_000)
                shown = app.session.scenario.value("text")  # the box shows the class's word
                box = page.get_by_role("textbox").filter(has_text="")
                boxes = [box.nth(i) for i in range(box.count())]
                (box,) = [b for b in boxes if b.input_value() == shown]
                word = "gyro" if width == 1600 else "hi"
                box.fill(word)
                assert wait_for(lambda w=word: drafted(app, w))  # the draft reached the server
                assert box.input_value() == word  # and stays in the box
                write = page.locator("button:visible").filter(has_text=re.compile(r"^Write it$"))
                write.first.evaluate("e => e.click()")
                ctrl = app.session.sim.controller
                assert wait_for(lambda c=ctrl, w=word: c.scenario.value("text") == w, 10)
                # the arm writes: the pen comes onto the new word's strokes
                assert wait_for(lambda c=ctrl: on_strokes(app, c), 30)
                page.screenshot(path=str(SHOTS / f"write-{word}-{width}.png"))
                box.fill("Hi!")
                assert wait_for(lambda: drafted(app, "Hi!"))
                write.first.evaluate("e => e.click()")
                notice = page.locator(".mantine-Notification-root").filter(has_text="Word to write")
                notice.first.wait_for(timeout=10_000)
                assert (
                    "a-z" in notice.first.inner_text() or "cannot take" in notice.first.inner_text()
                )
                assert app.session.scenario.value("text") == word  # nothing lost
                page.screenshot(path=str(SHOTS / f"write-refused-{width}.png"))
                page.close()
            browser.close()
    finally:
        app.server.stop()
