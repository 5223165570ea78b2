"""Real-browser test of the presenter's panel on a projector's 1280×720 (issue 23, item 6).

Numbers from the DOM of headless Chromium: the panel's scrolled column and what lies inside
it, computed font sizes, the 3-D canvas's width against the window's. Screenshots go to
``SHOTS`` for a person to look at.
"""

from __future__ import annotations

import os

import pytest
from test_browser import SHOTS, button, launch
from tools.waits import wait_for

CHROMIUM = "/usr/bin/chromium"
WIDTH, HEIGHT = 1280, 720
TALLY_MIN_PX = 24.0
LABEL_MIN_PX = 16.0
TICK_MIN_PX = 14.0
GAINS_SHOWN = ("K_p stiffness", "C_d damping", "k_p^g gyro pos", "k_o^g gyro rot")
"""The Gains sliders presentation mode must show without scrolling (the lesson's four)."""

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium"),
]

FACTS_JS = """(names) => {
  const box = e => { const r = e.getBoundingClientRect();
    return {top: r.top, bottom: r.bottom, left: r.left, right: r.right, height: r.height}; };
  const status = document.querySelector('.gd-readout');  // the first: the status line
  const panel = status.closest('.mantine-ScrollArea-viewport');
  const view = box(panel);
  const inView = b => b.height > 0 && b.top >= view.top - 1
    && b.bottom <= Math.min(view.bottom, innerHeight) + 1;
  const own = e => Array.from(e.childNodes).filter(n => n.nodeType === 3)
    .map(n => n.textContent).join('').replace(/\\s+/g, ' ').trim();
  const texts = Array.from(panel.querySelectorAll('*'))
    .filter(e => own(e) && e.checkVisibility() && !e.closest('style'));
  const named = t => texts.find(e => own(e) === t
    || e.textContent.replace(/\\s+/g, '') === t.replace(/\\s+/g, ''));
  // in view and not under anything (the pinned status line): what is drawn at its
  // centre is itself
  const clear = e => { const r = e.getBoundingClientRect();
    const hit = document.elementFromPoint(r.left + r.width / 2, r.top + r.height / 2);
    return inView(box(e)) && (e.contains(hit) || (hit !== null && hit.contains(e))); };
  const where = t => { const e = named(t); if (!e) return null;
    return {...box(e), shown: clear(e)}; };
  const voted = texts.find(e => own(e).includes('viewers voted'));
  const tally = voted ? (voted.closest('.gd-tally') || voted.parentElement) : null;
  const px = e => parseFloat(getComputedStyle(e).fontSize);
  const ticks = texts.filter(e => e.className.toString().includes('Slider-markLabel'));
  const labels = texts.filter(e => !ticks.includes(e));
  const boxes = Array.from(panel.querySelectorAll('input'))
    .filter(e => e.checkVisibility() && e.type !== 'checkbox');
  let overlapping = 0;  // pairs of tick labels of one slider that overlap
  for (const slider of panel.querySelectorAll('.mantine-Slider-root')) {
    const marks = Array.from(slider.querySelectorAll('.mantine-Slider-markLabel')).map(box);
    for (let i = 0; i < marks.length; i++) for (let j = i + 1; j < marks.length; j++)
      if (marks[i].right > marks[j].left && marks[j].right > marks[i].left) overlapping++;
  }
  const lesson = document.querySelector('.gd-lesson');
  const canvas = document.querySelector('canvas').getBoundingClientRect();
  return {
    view, scrollTop: panel.scrollTop, scrollHeight: panel.scrollHeight,
    status: {...box(status), shown: inView(box(status)), px: px(status)},
    tally: tally ? {...box(tally), shown: inView(box(tally))
        && (tally.children.length ? Array.from(tally.children) : [tally]).every(clear),
      px: Math.min(...Array.from(tally.querySelectorAll('*')).concat([tally])
        .filter(e => own(e)).map(px))} : null,
    places: Object.fromEntries(names.map(t => [t, where(t)])),
    smallestLabel: labels.length ? Math.min(...labels.map(px)) : null,
    smallLabels: labels.filter(e => px(e) < 16).map(e => own(e).slice(0, 24)).slice(0, 8),
    smallestBox: boxes.length ? Math.min(...boxes.map(px)) : null,
    smallestTick: ticks.length ? Math.min(...ticks.map(px)) : null,
    overlappingTicks: overlapping,
    lessonWidth: lesson && lesson.checkVisibility() ? lesson.getBoundingClientRect().width : 0,
    canvasShare: canvas.width / innerWidth,
  };
}"""

VOTER = 10_000
"""A vote cast on the server as a viewer's would be (no viewer's page: less to render)."""
PLACES = ("Reveal", "Class", "Gains", *GAINS_SHOWN)


def facts(page) -> dict:
    """What the presenter's panel shows now (see ``FACTS_JS``)."""
    return page.evaluate(FACTS_JS, list(PLACES))


def facts_once(page, ok, timeout: float = 30.0) -> dict:
    """The page's :func:`facts` once ``ok`` holds of them (the last ones if it never does).

    What the test waits on instead of letting the panels settle for a fixed time: the
    very facts it then asserts, so a slow software-WebGL page gets the time it needs.
    """
    seen: dict = {}

    def check() -> bool:
        nonlocal seen
        seen = facts(page)
        return bool(ok(seen))

    wait_for(check, timeout, dt=0.25)
    return seen


def scroll_panel(page, top: float) -> None:
    """Scroll the control panel's column to ``top`` px (clipped to its end)."""
    page.evaluate(
        "top => { document.querySelector('.gd-readout')"
        ".closest('.mantine-ScrollArea-viewport').scrollTop = top; }",
        top,
    )


LOADED_MS = 240_000
"""Software WebGL on a shared 2-core machine: a page can take minutes to come up."""


def presenter_at(browser, app, width: int, height: int):
    """A presenter's page at ``width``×``height`` that pressed Present.

    As ``test_browser.presenter_and_viewer`` (this machine presents with one press) without
    the viewer's page, with waits for a loaded machine, on the panel's text.
    """
    page = browser.new_context(viewport={"width": width, "height": height}).new_page()
    page.goto(app.url)
    page.get_by_text("Presenter", exact=True).first.wait_for(timeout=LOADED_MS)
    # a loaded page may rebuild its panel (a reconnect) between two steps: press on until
    # the server holds a panel for this presenter
    assert wait_for(lambda: _pressed_present(page, app), LOADED_MS / 1000, dt=1.0)
    page.get_by_text("Ask the class", exact=True).first.wait_for(
        state="attached", timeout=LOADED_MS
    )
    return page


def _pressed_present(page, app) -> bool:
    """Open the Presenter folder and press Present (once each); whether a panel exists now."""
    if app.classroom.panels:
        return True
    try:
        if button(page, "Present").count() == 0:
            page.get_by_text("Presenter", exact=True).first.evaluate(
                "e => e.click()", timeout=5_000
            )
            button(page, "Present").first.wait_for(timeout=20_000)
        button(page, "Present").first.evaluate("e => e.click()", timeout=5_000)
    except Exception:  # noqa: BLE001 - the panel was rebuilt under our feet: again
        return False
    return wait_for(lambda: bool(app.classroom.panels), 10.0)


def test_the_presenters_panel_at_1280x720_puts_the_task_first_and_the_readout_in_view(live_app):
    sync_api = pytest.importorskip("playwright.sync_api")
    from gyrodemo.app.gui.layouts import COMPACT
    from gyrodemo.app.lessons.lesson import lesson_for

    app = live_app.classroom()
    question = lesson_for(app.session.scenario.name).questions[0]
    SHOTS.mkdir(exist_ok=True)
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            app.session.intent.set_paused(True)  # a still scene: less for software WebGL
            presenter = presenter_at(browser, app, WIDTH, HEIGHT)
            (cid,) = app.classroom.panels
            assert wait_for(lambda: app.views.views[cid].layout == COMPACT, 60)
            assert wait_for(lambda: facts(presenter)["canvasShare"] > 0.6, 60)

            # the readout stays in view wherever the panel is scrolled
            seen = facts_once(presenter, lambda f: f["scrollHeight"] > 2 * f["view"]["height"])
            assert seen["scrollHeight"] > 2 * seen["view"]["height"]  # a panel that scrolls
            for share in (0.0, 0.33, 0.66, 1.0):
                top = share * seen["scrollHeight"]
                scroll_panel(presenter, top)
                scrolled = min(top, seen["scrollHeight"] - seen["view"]["height"]) - 2
                now = facts_once(presenter, lambda f, at=scrolled: f["scrollTop"] >= at, 10)
                assert now["status"]["shown"], (share, now["scrollTop"], now["status"])
            scroll_panel(presenter, 0)

            # a question open: its tally, large, and Reveal come first, with no scrolling
            button(presenter, "Ask the class").first.evaluate("e => e.click()")
            assert wait_for(lambda: app.classroom.shared.quiz.state().question is not None)
            assert app.classroom.shared.quiz.vote(VOTER, question.correct) is None
            presenter.get_by_text("1 of 0 viewers voted", exact=False).first.wait_for(
                timeout=LOADED_MS
            )

            def question_first(f: dict) -> bool:
                tally, reveal, folder = f["tally"], f["places"]["Reveal"], f["places"]["Class"]
                return (
                    bool(tally and tally["shown"] and reveal and reveal["shown"] and folder)
                    and max(tally["top"], reveal["top"]) < folder["top"]
                )

            asked = facts_once(presenter, question_first)
            presenter.screenshot(path=str(SHOTS / "panel-question-1280x720.png"))
            assert asked["tally"] is not None and asked["tally"]["shown"], asked
            assert asked["tally"]["px"] >= TALLY_MIN_PX, asked["tally"]
            assert asked["places"]["Reveal"]["shown"], asked["places"]["Reveal"]
            first_folder = asked["places"]["Class"]["top"]
            assert asked["tally"]["top"] < first_folder
            assert asked["places"]["Reveal"]["top"] < first_folder
            assert asked["status"]["shown"]
            button(presenter, "End question").first.evaluate("e => e.click()")
            assert wait_for(lambda: app.classroom.shared.quiz.state().question is None)

            # presentation mode: Gains in view, every label large, the 3-D view ≥ 65 %
            app.views.set_presentation(cid, True)  # what the P key does
            assert wait_for(lambda: facts(presenter)["status"]["px"] >= 22.0, 30)

            def presenting(f: dict) -> bool:
                places = [f["places"][label] for label in ("Gains", *GAINS_SHOWN)]
                return all(place is not None and place["shown"] for place in places) and (
                    f["smallestLabel"] >= LABEL_MIN_PX and f["canvasShare"] >= 0.65
                )

            shown = facts_once(presenter, presenting)
            presenter.screenshot(path=str(SHOTS / "panel-presentation-1280x720.png"))
            for label in ("Gains", *GAINS_SHOWN):
                place = shown["places"][label]
                assert place is not None and place["shown"], (label, place, shown["view"])
            assert shown["smallestLabel"] >= LABEL_MIN_PX, shown["smallLabels"]
            assert shown["smallestBox"] >= LABEL_MIN_PX, shown["smallestBox"]
            assert shown["smallestTick"] >= TICK_MIN_PX and shown["overlappingTicks"] == 0
            assert shown["canvasShare"] >= 0.65, shown["canvasShare"]
            assert shown["status"]["shown"]

            # a question open in presentation mode still comes first (asked as its button
            # does: presentation mode hides the folder that holds it)
            app.classroom.shared.quiz.ask(question)
            presenter.locator(".gd-tally").first.wait_for(timeout=LOADED_MS)
            asked = facts_once(
                presenter,
                lambda f: (
                    f["tally"] is not None
                    and f["tally"]["shown"]
                    and f["places"]["Reveal"] is not None
                    and f["places"]["Reveal"]["shown"]
                ),
            )
            presenter.screenshot(path=str(SHOTS / "panel-presentation-question-1280x720.png"))
            assert asked["tally"]["shown"] and asked["tally"]["px"] >= TALLY_MIN_PX
            assert asked["places"]["Reveal"]["shown"] and asked["status"]["shown"]

            # the lesson opened beside the column: the 3-D view keeps half the width
            presenter.locator("[aria-label='Expand column']").first.evaluate("e => e.click()")
            assert wait_for(lambda: facts(presenter)["lessonWidth"] > 150, 30)
            opened = facts_once(presenter, lambda f: f["canvasShare"] >= 0.5)
            presenter.screenshot(path=str(SHOTS / "panel-presentation-lesson-1280x720.png"))
            assert opened["canvasShare"] >= 0.5, opened["canvasShare"]
            browser.close()
        assert not app.draw_errors and not app.session.errors
    finally:
        app.stop()
