"""A presenter's quiz controls in the "Class" folder: choose, ask, reveal, end; the tally.

"Ask the class" opens the chosen question of the current scenario's lesson and freezes the
class run at its start (reset and paused), so nobody sees the answer before voting.
"Which trail?" asks instead which of 2-3 candidate runs (:mod:`app.classroom.trail_question`),
simulated headless and drawn as labelled dashed curves, the class's gains will draw.
"Reveal" closes the voting, applies the question's changes to the class run (checked like
any slider change) and plays it from the start: the run that proves the answer. "End
question" takes the folders away; the revealed changes stay (**Reload preset** undoes
them). Ended without a reveal, the class run, frozen for the vote, plays on unchanged.

While a question is open, what the presenter does next is the first thing in their panel:
an "Open question" folder at the top holds *Reveal*, the live tally in type large enough
to read from the back of a room (:data:`TALLY_PX`), *End question* and the question's
text; it is hidden while no question is open.
"""

from __future__ import annotations

import dataclasses
import html
import re
from typing import Any

import viser

from ..jobs.background import Background
from ..lessons.lesson import lesson_for
from ..lessons.questions import Question
from ..live.commands import Reset
from ..live.session import Session
from ..wire.controls import Controls
from ..wire.inbound import Gate
from . import trail_question
from .candidate_trails import CandidateTrails
from .quiz import Quiz, QuizState

NO_QUESTION = "(this scenario's lesson has no question)"
TRAILS_EVERY_S = 3.0
"""Least time between two "Which trail?" questions (each simulates 2-3 runs and redraws
the candidates for every viewer)."""

LABEL_CHARS = 70
OPEN_LABEL = "Open question"
OPEN_ORDER = -999.0
"""The "Open question" folder's place: first in a presenter's panel (viewers' question
folders take -1000, and a presenter has none)."""
TALLY_PX = 24
"""The tally's smallest type (px): read from the back of a room on a projector."""
BAR = "rgba(214, 39, 40, 0.22)"
RIGHT_BAR = "rgba(47, 158, 68, 0.35)"


def tally_html(state: QuizState, viewers: int) -> str:
    """The live tally as HTML: each answer, a bar of its share, its votes; who voted.

    Every line is at least :data:`TALLY_PX`; the right answer is ticked once revealed.
    """
    question = state.question
    if question is None:
        return ""
    total = sum(state.tally)
    rows = []
    for i, (answer, count) in enumerate(zip(question.answers, state.tally)):
        right = state.revealed and i == question.correct
        share = 100 * count / total if total else 0.0
        bar = f"linear-gradient(90deg, {RIGHT_BAR if right else BAR} {share:.0f}%, transparent 0)"
        mark = " ✔" if right else ""
        rows.append(
            f'<div style="display:flex;gap:.4em;align-items:baseline;padding:1px 4px;'
            f'background:{bar}"><span style="flex:1">{i + 1}. {html.escape(answer)}{mark}</span>'
            f"<b>{count}</b></div>"
        )
    rows.append(f'<div style="padding:2px 4px">{total} of {viewers} viewers voted.</div>')
    style = f"font-size:{TALLY_PX}px;line-height:1.25;margin:4px 0;padding:0 0.4em"
    return f'<div class="gd-tally" style="{style}">{"".join(rows)}</div>'


def question_label(index: int, question: Question) -> str:
    """The dropdown label of a question: its number and its text, plain and trimmed."""
    plain = re.sub(r"[*`]", "", " ".join(question.text.split()))
    label = f"{index + 1}. {plain}"
    return label if len(label) <= LABEL_CHARS else label[: LABEL_CHARS - 1] + "…"


@dataclasses.dataclass
class QuizControls:
    """One presenter's handles of the quiz."""

    session: Session
    quiz: Quiz
    choose: Any
    ask: Any
    trail: Any
    reveal: Any
    end: Any
    tally: Any
    live: Any
    """The "Open question" folder (Reveal, the tally, End question): shown while one is."""
    asked: Any
    """The open question's text, below the tally."""
    scenario: str = ""
    questions: tuple[Question, ...] = ()

    def refresh(self) -> None:
        """Offer the questions of the current scenario's lesson (after a switch)."""
        name = self.session.scenario.name
        if name != self.scenario:
            self.scenario = name
            self.questions = lesson_for(name).questions
            labels = [question_label(i, q) for i, q in enumerate(self.questions)]
            self.choose.options = labels or [NO_QUESTION]
            self.choose.value = (labels or [NO_QUESTION])[0]

    def sync(self, viewers: int) -> None:
        """The questions of the current scenario, the buttons that apply, the live tally."""
        self.refresh()
        state = self.quiz.state()
        open_ = state.question is not None
        _set(self.ask, "disabled", not self.questions)
        _set(self.trail, "disabled", not trail_question.steers(self.session.scenario))
        _set(self.reveal, "disabled", not open_ or state.revealed)
        _set(self.end, "disabled", not open_)
        _set(self.live, "visible", open_)
        text = "" if state.question is None else re.sub(r"[*`]", "", state.question.text)
        _set(self.asked, "content", _ASKED.format(html.escape(" ".join(text.split()))))
        _set(self.tally, "content", tally_html(state, viewers))

    def chosen(self) -> Question | None:
        """The question the dropdown shows (None if the lesson has none)."""
        for i, question in enumerate(self.questions):
            if question_label(i, question) == self.choose.value:
                return question
        return None


_ASKED = '<div style="font-size:0.95em;margin:2px 0 4px;padding:0 0.6em;opacity:.8">{}</div>'
"""The asked question under the tally (the panel's own type: presentation mode enlarges it)."""


def _set(handle: Any, attribute: str, value: Any) -> None:
    if getattr(handle, attribute) != value:
        setattr(handle, attribute, value)


def add_open_question_folder(gui: Any) -> Any:
    """The (hidden) "Open question" folder at the top of a presenter's panel.

    Made before the folder that holds the other quiz controls, so it is not inside it.
    """
    return gui.add_folder(OPEN_LABEL, order=OPEN_ORDER, expand_by_default=True, visible=False)


def add_quiz_controls(
    gui: Any,
    session: Session,
    gate: Gate,
    quiz: Quiz,
    owner: int | None,
    live: Any,
    trails: CandidateTrails | None = None,
    background: Background | None = None,
) -> QuizControls:
    """Add the quiz controls to the folder being built and wire them to ``session``.

    Choosing and asking go in the folder being built; *Reveal*, the tally and *End
    question* in ``live`` (:func:`add_open_question_folder`). ``trails`` draws a trail
    question's candidates (None: no "Which trail?" button works).
    """
    add = Controls(gui, gate, owner)

    def ask_it(_client: viser.ClientHandle) -> None:
        question = controls.chosen()
        if question is None:
            return
        quiz.ask(question)
        session.intent.put(Reset(then_pause=True))

    def which_trail(client: viser.ClientHandle) -> None:
        if trails is None:
            return
        wait = trails.claim(TRAILS_EVERY_S)
        if wait > 0.0:
            client.add_notification("One moment", f"Ask again in {wait:.1f} s.", color="yellow")
            return
        sc = session.scenario
        try:  # the candidate runs simulate in a background worker, if there is one
            found = (
                background.run(trail_question.candidates, sc)
                if background is not None
                else trail_question.candidates(sc)
            )
        except trail_question.NoTrailQuestion as err:
            client.add_notification("No trail question", str(err), color="yellow")
            return
        serial = quiz.ask(trail_question.question(sc, found))
        trails.show(found, serial)
        session.intent.put(Reset(then_pause=True))

    def reveal_it(client: viser.ClientHandle) -> None:
        question = quiz.reveal()
        if question is None:
            return
        if question.changes:
            try:
                session.propose(**question.changes)
            except ValueError as err:
                client.add_notification(
                    "Not applied", f"The question's changes: {err}", color="red"
                )
        session.intent.put(Reset())
        session.intent.set_paused(False)

    def end_it(_client: viser.ClientHandle) -> None:
        revealed = quiz.state().revealed
        quiz.end()
        if not revealed:  # the run was frozen for the vote alone: let it go on as it is
            session.intent.set_paused(False)

    # choosing only picks what Ask the class asks
    choose = add.dropdown("Question", [NO_QUESTION], NO_QUESTION, lambda _client, _title: None)
    ask = add.button("Ask the class", ask_it, hint="Freeze the run at its start and ask")
    trail = add.button(
        "Which trail?",
        which_trail,
        hint="Draw 2-3 candidate runs as dashed trails and ask which one it is",
    )
    with live:  # the question's text last: the room has it on their own screens
        reveal = add.button(
            "Reveal", reveal_it, hint="Show the answer and the votes, and play the run"
        )
        tally = gui.add_html("")
        end = add.button("End question", end_it)
        asked = gui.add_html("")
    controls = QuizControls(session, quiz, choose, ask, trail, reveal, end, tally, live, asked)
    controls.refresh()
    return controls
