"""Predict, then reveal: the class's open question and its votes, one per device.

A presenter asks one of the lesson's questions (:mod:`app.lessons.questions`); every viewer gets
its answers as buttons; each viewer's first vote counts and any later one is refused with
the vote it already cast; the presenter watches the tally; "Reveal" shows the right answer
and the tally to everyone and plays the run that proves it. :class:`Quiz` is that state,
shared by the presenters' panels and the viewers' question folders; every method is safe
from any thread.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Hashable

from ..lessons.questions import Question


@dataclasses.dataclass(frozen=True)
class QuizState:
    """What the panels draw of the quiz.

    The open question (None: none), its tally, whether it is revealed, who voted; ``serial``
    changes with every question asked or ended, so a drawer sees a new one.
    """

    question: Question | None
    tally: tuple[int, ...]
    revealed: bool
    serial: int
    voters: frozenset[Hashable]


class Quiz:
    """The open question of a class and its votes."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._question: Question | None = None
        self._votes: dict[Hashable, int] = {}
        self._revealed = False
        self._serial = 0

    def ask(self, question: Question) -> int:
        """Open ``question`` (any open one is closed and its votes dropped); its serial."""
        with self._lock:
            self._question = question
            self._votes = {}
            self._revealed = False
            self._serial += 1
            return self._serial

    def vote(self, voter: Hashable, answer: int) -> str | None:
        """Count ``voter``'s vote for answer ``answer``; None if counted, else why not.

        The voter is a device (:mod:`gyrodemo.app.wire.devices`): its tabs vote once together,
        and a vote survives its tab's reconnect.

        A viewer votes once: a second vote (even for the same answer) is refused with the
        one it cast. No vote counts while no question is open or after the reveal.
        """
        with self._lock:
            question = self._question
            if question is None:
                return "No question is open."
            if self._revealed:
                return "The answer is out: voting has closed."
            if not 0 <= answer < len(question.answers):
                return f"Answer must be 1 to {len(question.answers)}."
            cast = self._votes.get(voter)
            if cast is not None:
                return f"You voted already: {question.answers[cast]!r}. One vote per device."
            self._votes[voter] = answer
            return None

    def vote_of(self, voter: Hashable) -> int | None:
        """The answer ``voter`` voted for in the open question (None: has not)."""
        with self._lock:
            return self._votes.get(voter)

    def reveal(self) -> Question | None:
        """Close the voting and show the answer; the question revealed (None if none)."""
        with self._lock:
            if self._question is not None:
                self._revealed = True
            return self._question

    def end(self) -> None:
        """Close the question; its folders go away."""
        with self._lock:
            self._question = None
            self._votes = {}
            self._revealed = False
            self._serial += 1

    def state(self) -> QuizState:
        """A consistent copy of the question, tally and reveal flag."""
        with self._lock:
            question = self._question
            tally = [0] * (len(question.answers) if question else 0)
            for answer in self._votes.values():
                tally[answer] += 1
            return QuizState(
                question, tuple(tally), self._revealed, self._serial, frozenset(self._votes)
            )


def tally_text(state: QuizState, viewers: int) -> str:
    """The tally as markdown: each answer with its votes, the right one marked if revealed."""
    question = state.question
    if question is None:
        return ""
    total = sum(state.tally)
    lines = []
    for i, (answer, count) in enumerate(zip(question.answers, state.tally)):
        mark = " ✔" if state.revealed and i == question.correct else ""
        share = f" ({100 * count / total:.0f} %)" if total else ""
        lines.append(f"{i + 1}. {answer}: **{count}**{share}{mark}")
    lines.append(f"{total} of {viewers} viewers voted.")
    return "  \n".join(lines)
