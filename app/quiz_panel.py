"""A presenter's quiz controls in the "Class" folder: choose, ask, reveal, end; the tally.

"Ask the class" opens the chosen question of the current scenario's lesson and freezes the
class run at its start (reset and paused), so nobody sees the answer before voting.
"Which trail?" asks instead which of 2-3 candidate runs (:mod:`app.trail_question`),
simulated headless and drawn as labelled dashed curves, the class's gains will draw.
"Reveal" closes the voting, applies the question's changes to the class run (checked like
any slider change) and plays it from the start: the run that proves the answer. "End
question" takes the folders away; the revealed changes stay (**Reload preset** undoes
them).
"""

from __future__ import annotations

import dataclasses
import re
from typing import Any

import viser

from . import trail_question
from .background import Background
from .candidate_trails import CandidateTrails
from .inbound import Gate
from .lessons import lesson_for
from .questions import Question
from .quiz import Quiz, tally_text
from .session import Session

NO_QUESTION = "(this scenario's lesson has no question)"
TRAILS_EVERY_S = 3.0
"""Least time between two "Which trail?" questions (each simulates 2-3 runs and redraws
the candidates for every viewer)."""

LABEL_CHARS = 70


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
        text = tally_text(state, viewers) if open_ else "No question open."
        if self.tally.content != text:
            self.tally.content = text

    def chosen(self) -> Question | None:
        """The question the dropdown shows (None if the lesson has none)."""
        for i, question in enumerate(self.questions):
            if question_label(i, question) == self.choose.value:
                return question
        return None


def _set(handle: Any, attribute: str, value: Any) -> None:
    if getattr(handle, attribute) != value:
        setattr(handle, attribute, value)


def add_quiz_controls(
    gui: Any,
    session: Session,
    gate: Gate,
    quiz: Quiz,
    owner: int | None,
    trails: CandidateTrails | None = None,
    background: Background | None = None,
) -> QuizControls:
    """Add the quiz controls to the folder being built and wire them to ``session``.

    ``trails`` draws a trail question's candidates (None: no "Which trail?" button works).
    """
    choose = gui.add_dropdown("Question", [NO_QUESTION], initial_value=NO_QUESTION)
    ask = gui.add_button("Ask the class", hint="Freeze the run at its start and ask")
    trail = gui.add_button(
        "Which trail?", hint="Draw 2-3 candidate runs as dashed trails and ask which one it is"
    )
    reveal = gui.add_button("Reveal", hint="Show the answer and the votes, and play the run")
    end = gui.add_button("End question")
    tally = gui.add_markdown("No question open.")
    controls = QuizControls(session, quiz, choose, ask, trail, reveal, end, tally)
    controls.refresh()
    gate.choice(choose, "Question", owner=owner)
    gate.button(ask, "Ask the class", owner=owner)
    gate.button(trail, "Which trail?", owner=owner)
    gate.button(reveal, "Reveal", owner=owner)
    gate.button(end, "End question", owner=owner)

    @ask.on_click
    def _(event: viser.GuiEvent) -> None:
        question = controls.chosen()
        if event.client is None or question is None:
            return
        quiz.ask(question)
        session.intent.request_reset(paused=True)

    @trail.on_click
    def _(event: viser.GuiEvent) -> None:
        if event.client is None or trails is None:
            return
        wait = trails.claim(TRAILS_EVERY_S)
        if wait > 0.0:
            event.client.add_notification(
                "One moment", f"Ask again in {wait:.1f} s.", color="yellow"
            )
            return
        sc = session.scenario
        try:  # the candidate runs simulate in a background worker, if there is one
            found = (
                background.run(trail_question.candidates, sc)
                if background is not None
                else trail_question.candidates(sc)
            )
        except trail_question.NoTrailQuestion as err:
            event.client.add_notification("No trail question", str(err), color="yellow")
            return
        serial = quiz.ask(trail_question.question(sc, found))
        trails.show(found, serial)
        session.intent.request_reset(paused=True)

    @reveal.on_click
    def _(event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        question = quiz.reveal()
        if question is None:
            return
        if question.changes:
            try:
                session.propose(**question.changes)
            except ValueError as err:
                event.client.add_notification(
                    "Not applied", f"The question's changes: {err}", color="red"
                )
        session.intent.request_reset()
        session.intent.set_paused(False)

    @end.on_click
    def _(event: viser.GuiEvent) -> None:
        if event.client is not None:
            quiz.end()

    return controls
