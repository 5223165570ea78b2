"""Screenshots of every classroom feature of issue 23 at the screen sizes a class uses.

A look, not a test: it starts a classroom server in-process (as ``tests/test_browser.py``'s
``serve_classroom()``: loopback, so this machine's browser presents with one press), opens a
presenter and a student in headless system Chromium at each size (a phone is a 390-wide
touch screen at device pixel ratio 2, with a 1280×720 laptop student connected as well, as in
a class), and leaves PNGs for a person to look at:

1. ``class-student``: the student's view of the class run (arm, goal, path framed);
2. ``write-student`` / ``write-presenter``: the ``write`` scenario once the word is written;
3. ``sandbox-student``: the student after *Try it yourself*, *My k_p^g* = 0 (its own trail);
4. ``locked-student``: the student while the presenter has locked the class;
5. ``question-presenter`` (a question open, one vote) and ``presentation-presenter``;
6. ``changed-presenter`` / ``changed-student``: the "changed from the preset" line;
7. ``dropdown-presenter``: the scenario dropdown opened;
8. ``trails-student``: a student with the "Which trail?" candidates shown.

DOM facts measured alongside (font sizes, what lies in the viewport, disabled inputs) go to
``facts-<size>.json`` and are printed. Run it from the repository's root:

    python -m tests.tools.screens --out /tmp/screens
    python -m tests.tools.screens --out /tmp/screens --sizes 1024x768,1920x1080,390x844

Every server and browser it starts is stopped when it ends, whatever happens.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path
from typing import Any

from gyrodemo.app.live.commands import Reload, Switch

from .pages import DISMISS_JS, button, launch, serve_classroom
from .waits import wait_for

PHONE_WIDTH = 600
"""Screens narrower than this are opened as phones (touch, is_mobile, pixel ratio 2)."""
LAPTOP = {"width": 1280, "height": 720}
WAIT_MS = 240_000
"""Software WebGL on a shared 2-core machine: a page can take minutes to come up."""
VOTER = 10_000
"""A vote cast on the server as a viewer's would be."""

FRAME_JS = """() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"""
"""Resolves once the page has drawn two more frames."""

PANEL_JS = """(names) => {
  const own = e => Array.from(e.childNodes).filter(n => n.nodeType === 3)
    .map(n => n.textContent).join('').replace(/\\s+/g, ' ').trim();
  const all = Array.from(document.querySelectorAll('body *'))
    .filter(e => own(e) && e.checkVisibility() && !e.closest('style'));
  const inView = e => { const r = e.getBoundingClientRect();
    if (r.height <= 0 || r.top < 0 || r.bottom > innerHeight + 1) return false;
    const hit = document.elementFromPoint(r.left + r.width / 2, r.top + r.height / 2);
    return e.contains(hit) || (hit !== null && hit.contains(e)); };
  const px = e => parseFloat(getComputedStyle(e).fontSize);
  const where = t => { const e = all.find(e => own(e) === t); if (!e) return null;
    const r = e.getBoundingClientRect();
    return {top: Math.round(r.top), bottom: Math.round(r.bottom), px: px(e), shown: inView(e)}; };
  const tally = document.querySelector('.gd-tally');
  const status = document.querySelector('.gd-status');
  const panel = status ? status.closest('.mantine-ScrollArea-viewport') : null;
  const labels = panel ? Array.from(panel.querySelectorAll('*'))
    .filter(e => own(e) && e.checkVisibility() && !e.closest('style')) : [];
  const big = Array.from(document.querySelectorAll('canvas')).map(e => e.getBoundingClientRect())
    .reduce((a, b) => (b.width * b.height > a.width * a.height ? b : a), {width: 0, height: 0});
  return {
    places: Object.fromEntries(names.map(t => [t, where(t)])),
    tally: tally ? {px: Math.min(...Array.from(tally.querySelectorAll('*')).concat([tally])
        .filter(e => own(e)).map(px)), shown: inView(tally),
        text: tally.innerText.slice(0, 80)} : null,
    statusPx: status ? px(status) : null,
    smallestLabel: labels.length ? Math.min(...labels.map(px)) : null,
    smallLabels: labels.filter(e => px(e) < 16).map(e => own(e).slice(0, 24)).slice(0, 6),
    canvas: {top: big.top, width: big.width, height: big.height,
      share: big.width / innerWidth},
  };
}"""
"""Where named texts are (and whether in view, uncovered), the tally, label sizes, canvas."""

MY_INPUTS_JS = """() => {
  const own = e => Array.from(e.childNodes).filter(n => n.nodeType === 3)
    .map(n => n.textContent).join('').trim();
  const rows = Array.from(document.querySelectorAll('*'))
    .filter(e => /^My (K_p|C_d|k_p|k_o)/.test(own(e)) && e.checkVisibility());
  return rows.map(e => {
    const row = e.closest('.mantine-Flex-root') || e.parentElement;
    const slider = row.querySelector('.mantine-Slider-root');
    const box = row.querySelector('input.mantine-NumberInput-input');
    return [own(e), {
      slider: slider ? slider.querySelector('[role=slider]')?.getAttribute('aria-disabled')
        === 'true' : null,
      box: box ? box.disabled || !box.checkVisibility({visibilityProperty: true}) : null}];
  });
}"""
"""[label, {slider: disabled, box: its number box disabled or hidden}] for each "My …"
sandbox control (None where the row has none)."""


def all_off(rows: list) -> bool:
    """Every "My …" control's slider and number box disabled."""
    return bool(rows) and all(d["slider"] is not False and d["box"] is not False for _, d in rows)


def slider_off(rows: list) -> bool:
    """Every "My …" control's slider disabled (its number box aside)."""
    return bool(rows) and all(d["slider"] for _, d in rows)


def none_off(rows: list) -> bool:
    return bool(rows) and not any(d["slider"] or d["box"] for _, d in rows)


def control_row(page, label: str):
    """The row (label, slider, number box) of the visible control reading exactly ``label``."""
    return (
        page.get_by_text(label, exact=True)
        .locator("visible=true")
        .first.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]")
    )


def press(locator) -> None:
    """A DOM click: software WebGL keeps pages busy, so pointer clicks can time out."""
    deadline = time.monotonic() + WAIT_MS / 1000
    while True:  # the panel may be rebuilt between the wait and the click: again
        try:
            locator.first.wait_for(timeout=WAIT_MS)
            locator.first.evaluate("e => e.click()", timeout=60_000)
            return
        except Exception:  # noqa: BLE001
            if time.monotonic() > deadline:
                raise


def settle(page, extra_s: float = 1.5) -> None:
    """Let the page draw what the server sent: two frames, then a little more.

    The extra time is for the websocket backlog a busy software-WebGL page works through
    (no fact on the page tells when it has); kept short.
    """
    page.evaluate(FRAME_JS)
    time.sleep(extra_s)
    page.evaluate(FRAME_JS)


def size_of(text: str) -> tuple[int, int]:
    w, h = text.lower().split("x")
    return int(w), int(h)


def new_context(browser, width: int, height: int):
    if width < PHONE_WIDTH:
        return browser.new_context(
            viewport={"width": width, "height": height},
            is_mobile=True,
            has_touch=True,
            device_scale_factor=2,
        )
    return browser.new_context(viewport={"width": width, "height": height})


def open_page(app, context) -> tuple[Any, int]:
    """A page of ``app`` in ``context`` and its viser client id."""
    before = set(app.server.get_clients())
    page = context.new_page()
    page.goto(app.url)
    assert wait_for(lambda: set(app.server.get_clients()) - before, WAIT_MS / 1000, 0.1)
    (cid,) = set(app.server.get_clients()) - before
    return page, cid


def framed(app, cid: int) -> bool:
    """The client's camera is framed for its canvas as last reported, none pending."""
    view = app.views.views.get(cid)
    return (
        view is not None
        and view.framed_aspect > 0
        and not view.reframe_pending
        and abs(view.aspect / view.framed_aspect - 1) < 0.05
    )


def present(app, page) -> None:
    """Open the Presenter folder and press Present until the server holds a panel."""

    def pressed() -> bool:
        if app.classroom.panels:
            return True
        try:
            if button(page, "Present").count() == 0:
                page.get_by_text("Presenter", exact=True).first.evaluate("e => e.click()")
                button(page, "Present").first.wait_for(timeout=20_000)
            button(page, "Present").first.evaluate("e => e.click()")
        except Exception:  # noqa: BLE001 - the panel was rebuilt under our feet: again
            return False
        return wait_for(lambda: bool(app.classroom.panels), 10.0)

    page.get_by_text("Presenter", exact=True).first.wait_for(timeout=WAIT_MS)
    assert wait_for(pressed, WAIT_MS / 1000, dt=1.0), "Present never took"
    page.get_by_text("Ask the class", exact=True).first.wait_for(state="attached", timeout=WAIT_MS)


def shoot(page, out: Path, name: str, size: str, shots: list[str]) -> None:
    page.evaluate(DISMISS_JS)
    page.evaluate(FRAME_JS)
    path = out / f"{name}-{size}.png"
    page.screenshot(path=str(path), timeout=WAIT_MS)
    shots.append(str(path))
    print(f"  {path}", flush=True)


def step(facts: dict, name: str, fn) -> None:
    """Run one item; an item that fails is noted and the next one still runs."""
    t0 = time.monotonic()
    try:
        fn()
        facts.setdefault("took_s", {})[name] = round(time.monotonic() - t0, 1)
    except Exception as exc:  # noqa: BLE001 - a look: note it, go on
        facts.setdefault("failed", {})[name] = f"{type(exc).__name__}: {exc}"[:400]
        print(f"  {name} FAILED: {exc}", flush=True)


def one_size(sync_api, out: Path, size: str, only: str = "") -> dict:
    """Every screenshot at one size, with its own server; the facts measured."""
    from gyrodemo.app.lessons.lesson import lesson_for

    width, height = size_of(size)
    facts: dict[str, Any] = {"size": size, "shots": []}
    shots: list[str] = facts["shots"]
    app = serve_classroom()
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            try:
                _items(app, browser, out, size, width, height, facts, shots, lesson_for, only)
            finally:
                browser.close()
        facts["server_errors"] = len(app.draw_errors) + len(app.session.errors)
    finally:
        app.stop()
    return facts


def _items(app, browser, out, size, width, height, facts, shots, lesson_for, only) -> None:
    presenter, pid = open_page(app, new_context(browser, width, height))
    present(app, presenter)
    student, sid = open_page(app, new_context(browser, width, height))
    if width < PHONE_WIDTH:  # a class: a laptop student is connected as well
        open_page(app, browser.new_context(viewport=LAPTOP))
    student.get_by_text("Try it yourself", exact=True).first.wait_for(timeout=WAIT_MS)
    sandboxes = app.classroom.sandboxes

    def class_view() -> None:
        assert wait_for(lambda: framed(app, sid), 60, 0.2), "the student's camera never framed"
        assert wait_for(lambda: app.session.latest().t > 1.0, 60)
        settle(student)
        facts["class"] = student.evaluate(PANEL_JS, ["Try it yourself"])
        shoot(student, out, "1-class-student", size, shots)

    def which_trail() -> None:
        press(button(presenter, "Which trail?"))
        button(student, "1. Trail A").first.wait_for(timeout=WAIT_MS)
        settle(student)
        shoot(student, out, "8-trails-student", size, shots)
        shoot(presenter, out, "8-trails-presenter", size, shots)
        press(button(presenter, "End question"))
        assert wait_for(lambda: app.classroom.shared.quiz.state().question is None, 30)

    def question() -> None:
        q = lesson_for(app.session.scenario.name).questions[0]
        press(button(presenter, "Ask the class"))
        answer = f"{q.correct + 1}. {q.answers[q.correct]}"
        press(button(student, answer))
        assert wait_for(lambda: sum(app.classroom.shared.quiz.state().tally) >= 1, 30)
        presenter.get_by_text("viewers voted", exact=False).first.wait_for(timeout=WAIT_MS)
        settle(presenter, 1.0)
        facts["question"] = presenter.evaluate(PANEL_JS, ["Reveal", "End question", "Gains"])
        shoot(presenter, out, "5a-question-presenter", size, shots)
        shoot(student, out, "5a-question-student", size, shots)
        press(button(presenter, "End question"))
        assert wait_for(lambda: app.classroom.shared.quiz.state().question is None, 30)

    def presentation() -> None:
        app.views.set_presentation(pid, True)  # what the P key does, for this client
        assert wait_for(
            lambda: (presenter.evaluate(PANEL_JS, [])["statusPx"] or 0) >= 22.0, 60, 0.5
        )
        settle(presenter)
        names = ["Gains", "K_p stiffness", "C_d damping", "k_p^g gyro pos", "k_o^g gyro rot"]
        facts["presentation"] = presenter.evaluate(PANEL_JS, names)
        shoot(presenter, out, "5b-presentation-presenter", size, shots)
        app.views.set_presentation(pid, False)
        assert wait_for(
            lambda: (presenter.evaluate(PANEL_JS, [])["statusPx"] or 99) < 22.0, 60, 0.5
        )

    def changed() -> None:
        row = control_row(presenter, "k_o^g gyro rot")
        box = row.locator("input.mantine-NumberInput-input")
        box.fill("0", timeout=WAIT_MS)
        box.press("Enter", timeout=WAIT_MS)
        assert wait_for(lambda: app.session.sim.controller.k_og == 0.0, 30)
        presenter.get_by_text("Changed from the preset", exact=False).first.wait_for(
            timeout=WAIT_MS
        )
        student.get_by_text("Changed from the preset", exact=False).first.wait_for(timeout=WAIT_MS)
        settle(presenter, 1.0)
        lines = student.get_by_text("Changed from the preset", exact=False)
        facts["changed"] = {
            "presenter": presenter.evaluate(PANEL_JS, ["Gains"]),
            "texts": [t.strip()[:120] for t in lines.all_inner_texts()],
        }
        shoot(presenter, out, "6-changed-presenter", size, shots)
        shoot(student, out, "6-changed-student", size, shots)
        app.session.intent.put(Reload())  # Reload preset: the next items from the preset
        assert wait_for(lambda: app.session.sim.controller.k_og != 0.0, 30)

    def dropdown() -> None:
        if (
            control_row(presenter, "Scenario").count() == 0
            or not control_row(presenter, "Scenario").first.is_visible()
        ):
            press(presenter.get_by_text("Scenario & robot", exact=True))
        row = control_row(presenter, "Scenario")
        row.first.wait_for(timeout=WAIT_MS)
        box = row.locator("input").first
        box.scroll_into_view_if_needed(timeout=30_000)
        try:
            box.click(timeout=60_000, force=True)
        except Exception:  # noqa: BLE001 - a busy page: a DOM click then
            box.evaluate("e => { e.focus(); e.click(); }")
        listbox = presenter.locator("[role=listbox]:visible, .mantine-Combobox-dropdown:visible")
        opened_by = "a click on the Scenario box"
        try:
            listbox.first.wait_for(timeout=60_000)
        except Exception:  # noqa: BLE001 - a combobox opens on ArrowDown too
            opened_by = "ArrowDown in the Scenario box"
            box.evaluate("e => e.focus()")
            box.press("ArrowDown", timeout=WAIT_MS)
            listbox.first.wait_for(timeout=WAIT_MS)
        facts["dropdown_opened_by"] = opened_by
        settle(presenter, 0.5)
        facts["dropdown"] = presenter.evaluate(
            """() => { const l = document.querySelector('[role=listbox]');
              if (!l) return null;
              const o = Array.from(l.querySelectorAll('[role=option]'));
              const g = Array.from(l.querySelectorAll('.mantine-Combobox-groupLabel'));
              return {options: o.length, first: o.slice(0, 4).map(e => e.innerText),
                groups: g.map(e => e.innerText)}; }"""
        )
        shoot(presenter, out, "7-dropdown-presenter", size, shots)
        presenter.keyboard.press("Escape")

    def sandbox() -> None:
        press(button(student, "Try it yourself"))
        student.get_by_text("My k_p^g gyro pos", exact=True).first.wait_for(timeout=WAIT_MS)
        (owned,) = [o for c, o in sandboxes._owned.items() if c == sid]
        assert wait_for(lambda: owned.sandbox is not None, 60)
        box_id = owned.sandbox
        assert wait_for(lambda: sandboxes.pool.latest(box_id) is not None, 60)
        epoch = sandboxes.pool.latest(box_id).epoch
        box = control_row(student, "My k_p^g gyro pos").locator("input").last
        box.fill("0", timeout=WAIT_MS)
        box.press("Enter", timeout=WAIT_MS)
        assert wait_for(lambda: owned.scenario is not None and owned.scenario.k_pg == 0.0, 90)

        def new_run_at(t: float) -> bool:
            frame = sandboxes.pool.latest(box_id)
            return frame is not None and frame.epoch != epoch and frame.t > t

        assert wait_for(lambda: new_run_at(2.0), 60)
        settle(student, 2.0)
        shoot(student, out, "3-sandbox-student", size, shots)

    def locked() -> None:
        lock = control_row(presenter, "Lock class").locator("input[type=checkbox]")
        try:
            press(lock)
            assert wait_for(lambda: app.classroom.shared.locked, 30)
            facts["lock_by"] = "the presenter's Lock class checkbox"
        except Exception:  # noqa: BLE001 - the checkbox missed: as the server would
            app.classroom.shared.locked = True
            facts["lock_by"] = "shared.locked = True (the checkbox click did not take)"
        try:
            student.get_by_text("The presenter locked the class", exact=False).first.wait_for(
                timeout=WAIT_MS
            )

            def mine() -> list:
                return student.evaluate(MY_INPUTS_JS)

            wait_for(lambda: slider_off(mine()), 30, 0.3)
            wait_for(lambda: all_off(mine()), 5, 0.3)
            settle(student)
            facts["locked"] = {
                "my_inputs_disabled": mine(),
                "told": student.get_by_text(
                    "The presenter locked the class", exact=False
                ).first.inner_text()[:200],
                "back_to_class_disabled": button(student, "Back to class").first.evaluate(
                    "e => e.disabled"
                ),
            }
            shoot(student, out, "4-locked-student", size, shots)
            assert all_off(mine()), f"sandbox controls still enabled while locked: {mine()}"
        finally:  # never leave the class locked for the items after
            try:
                if app.classroom.shared.locked:
                    press(lock)
                    wait_for(lambda: not app.classroom.shared.locked, 30)
            except Exception:  # noqa: BLE001
                pass
            if app.classroom.shared.locked:
                app.classroom.shared.locked = False
            wait_for(lambda: none_off(student.evaluate(MY_INPUTS_JS)), 30, 0.3)
            facts["unlocked_inputs_disabled"] = student.evaluate(MY_INPUTS_JS)
            press(button(student, "Back to class"))
            button(student, "Try it yourself").first.wait_for(timeout=WAIT_MS)

    def write() -> None:
        if button(student, "Back to class").count():  # an item before left it in its own run
            press(button(student, "Back to class"))
            button(student, "Try it yourself").first.wait_for(timeout=WAIT_MS)
        version = app.session.latest().version
        app.session.intent.put(Switch("scenario", "write"))
        assert wait_for(lambda: app.scene.version > version, 60)
        assert wait_for(lambda: app.session.scenario.name == "write", 60)
        app.session.intent.set_paused(False)  # a question before paused the class
        # the word written: the run settles (or, at the latest, a while into it)
        wait_for(lambda: app.session.latest().replay_in_s is not None, 90, 0.2)
        app.session.intent.set_paused(True)
        assert wait_for(lambda: app.session.latest().paused, 30)
        assert wait_for(lambda: framed(app, sid), 60, 0.2)
        settle(student, 2.0)
        facts["write_t"] = round(app.session.latest().t, 2)
        shoot(student, out, "2-write-student", size, shots)
        shoot(presenter, out, "2-write-presenter", size, shots)

    for name, fn in (
        ("1 class", class_view),
        ("8 which trail", which_trail),
        ("5a question", question),
        ("5b presentation", presentation),
        ("6 changed", changed),
        ("7 dropdown", dropdown),
        ("3 sandbox", sandbox),
        ("4 locked", locked),
        ("2 write", write),
    ):
        if only and name.split()[0] not in only.split(","):
            continue
        print(f" {size}: {name}", flush=True)
        step(facts, name, fn)


def _terminate(signum, frame) -> None:  # noqa: ARG001 - a signal handler's signature
    raise SystemExit(128 + signum)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="/tmp/screens", help="where the PNGs go")
    parser.add_argument(
        "--sizes",
        default="1024x768,1920x1080,390x844,1280x720",
        help="comma-separated WxH; under 600 wide opens a phone",
    )
    parser.add_argument(
        "--only",
        default="",
        help="comma-separated item numbers (1,2,3,4,5a,5b,6,7,8); all if empty",
    )
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, _terminate)  # a kill runs the finally blocks too
    from playwright import sync_api

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    failed = 0
    for size in [s.strip() for s in args.sizes.split(",") if s.strip()]:
        t0 = time.monotonic()
        print(f"{size}:", flush=True)
        facts = one_size(sync_api, out, size, args.only)
        facts["took_s_total"] = round(time.monotonic() - t0, 1)
        (out / f"facts-{size}.json").write_text(json.dumps(facts, indent=1))
        print(json.dumps({k: v for k, v in facts.items() if k != "shots"}, indent=1), flush=True)
        failed += len(facts.get("failed", {}))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
