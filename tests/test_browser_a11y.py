"""An accessibility audit in real Chromium: axe-core on the pages a class sees.

The single-user page, a presenter's page and a viewer's page with a question open: no
serious or critical violation in what gyrodemo renders. What viser itself renders and
gyrodemo cannot reach (its icon buttons without names, its scroll areas) is listed in
:data:`VISER_OWN`, in the README and in ``docs/accessibility.md``; a violation there is
counted, never hidden.
"""

from __future__ import annotations

import os
import re

import pytest
from test_browser import CHROMIUM, launch
from test_browser_panel import presenter_at
from tools.waits import wait_for

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium"),
]

VISER_OWN: dict[str, re.Pattern[str]] = {
    # the notifications' close button and the control panel's header icons: icon buttons
    # viser draws without an accessible name
    "button-name": re.compile(r"mantine-(Notification-closeButton|CloseButton-root|ActionIcon)"),
    # the panel's scroll area: a div with overflow, which Mantine does not make focusable
    "scrollable-region-focusable": re.compile(r"mantine-ScrollArea-viewport"),
    # a slider's thumb, which viser gives an empty aria-label (its label names the row)
    "aria-input-field-name": re.compile(r'role="slider"|\[role="slider"\]|aria-value'),
    # the number box beside each slider and viser's text inputs, whose label points
    # elsewhere
    "label": re.compile(r"mantine-(NumberInput|TextInput|PinInput)-input|#mantine-"),
}
"""Serious or critical violations in viser's own parts of the page: rule id -> its nodes
(matched against the node's selector and opening tag; axe shortens long class lists)."""


def audit(page) -> tuple[list[str], list[str]]:
    """axe-core's serious and critical violations on ``page``: (gyrodemo's, viser's own)."""
    from axe_playwright_python.sync_playwright import Axe

    ours, theirs = [], []
    for violation in Axe().run(page).response["violations"]:
        if violation["impact"] not in ("serious", "critical"):
            continue
        for node in violation["nodes"]:
            own = VISER_OWN.get(violation["id"])
            where = f"{violation['id']}: {node['target']} {node['html'][:120]}"
            seen = f"{node['target']} {node['html']}"
            (theirs if own is not None and own.search(seen) else ours).append(where)
    return ours, theirs


def by_rule(nodes: list[str]) -> dict[str, int]:
    """How many nodes of each rule (for the report)."""
    counts: dict[str, int] = {}
    for node in nodes:
        rule = node.split(":", 1)[0]
        counts[rule] = counts.get(rule, 0) + 1
    return counts


def test_the_single_user_page_has_no_serious_violation_of_its_own(live_app):
    pytest.importorskip("axe_playwright_python")
    sync_api = pytest.importorskip("playwright.sync_api")
    app = live_app()
    with sync_api.sync_playwright() as p:
        browser = launch(p)
        page = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
        page.goto(app.url)
        page.get_by_text("Reset goal", exact=True).first.wait_for(timeout=120_000)
        page.get_by_text("Path deviation", exact=True).first.wait_for(timeout=60_000)
        ours, theirs = audit(page)
        print(f"single-user page: {len(ours)} of gyrodemo's, viser's {by_rule(theirs)}")
        assert ours == []
        browser.close()


def test_a_presenter_and_a_viewer_with_a_question_have_no_serious_violation_of_their_own(
    live_app,
):
    pytest.importorskip("axe_playwright_python")
    sync_api = pytest.importorskip("playwright.sync_api")
    from gyrodemo.app.lessons.lesson import lesson_for

    app = live_app.classroom()
    question = lesson_for(app.session.scenario.name).questions[0]
    with sync_api.sync_playwright() as p:
        browser = launch(p)
        app.session.intent.set_paused(True)  # a still scene: less for software WebGL
        presenter = presenter_at(browser, app, 1280, 720)
        viewer = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
        viewer.goto(app.url)
        viewer.get_by_text("Try it yourself", exact=True).first.wait_for(timeout=120_000)
        ours, theirs = audit(presenter)
        print(f"presenter's page: {len(ours)} of gyrodemo's, viser's {by_rule(theirs)}")
        assert ours == []

        app.classroom.shared.quiz.ask(question)
        assert wait_for(lambda: app.classroom.shared.quiz.state().question is not None, 30)
        viewer.get_by_text(question.answers[0], exact=False).first.wait_for(timeout=60_000)
        ours, theirs = audit(viewer)
        print(f"viewer with a question: {len(ours)} of gyrodemo's, viser's {by_rule(theirs)}")
        assert ours == []
        browser.close()
