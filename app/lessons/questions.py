"""A lesson's "predict, then reveal" questions, as the lesson files give them.

A question asks what a change will do before the class sees it::

    [[question]]
    text = "Double k_p^g. The path will be:"
    answers = ["straighter", "the same", "more bowed"]
    correct = 0
    changes = { k_pg = 60 }
    check = { metric = "max_path_deviation_m", below_before = 0.8 }

``changes`` is what the revealed run uses (relative to the scenario as loaded) and ``check``
is a claim in the steps' format (:mod:`app.lessons.checks`) that proves the correct answer:
the tests run it, so a question whose answer the physics does not bear out fails them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from gyrodemo.settings_tables import SETTABLE_FIELDS

from .checks import Check, parse_check

MIN_ANSWERS, MAX_ANSWERS = 2, 4
ANSWER_MAX_CHARS = 60
"""An answer must fit a phone's button."""


@dataclasses.dataclass(frozen=True)
class Question:
    """A question with 2-4 answers, the right one, and the run that reveals it."""

    text: str
    answers: tuple[str, ...]
    correct: int
    """Index of the right answer."""
    changes: Mapping[str, Any]
    """Scenario fields the revealed run sets (field name to value)."""
    check: Check | None
    """The claim that makes ``answers[correct]`` right (None: right by construction, as in
    a generated "which of these trails?" question, :mod:`app.classroom.trail_question`)."""


def parse_question(raw: object, where: str) -> Question:
    """Validate one ``[[question]]`` table.

    Raises:
        ValueError: A missing or unknown key, a wrong type, 2-4 answers not given, a
            ``correct`` out of range or an unknown scenario field; the message names it.

    """
    if not isinstance(raw, dict):
        raise ValueError(f"{where}: must be a table with text, answers, correct and check")
    valid = ("text", "answers", "correct", "changes", "check")
    unknown = sorted(set(raw) - set(valid))
    if unknown:
        raise ValueError(f"{where}: unknown key {unknown[0]!r}; valid keys: {', '.join(valid)}")
    for key in ("text", "answers", "correct", "check"):
        if key not in raw:
            raise ValueError(f"{where}: missing key {key!r}")
    text = raw["text"]
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{where}: text must be a non-empty string")
    answers = raw["answers"]
    if (
        not isinstance(answers, list)
        or not MIN_ANSWERS <= len(answers) <= MAX_ANSWERS
        or not all(isinstance(a, str) and 0 < len(a.strip()) <= ANSWER_MAX_CHARS for a in answers)
    ):
        raise ValueError(
            f"{where}: answers must be {MIN_ANSWERS} to {MAX_ANSWERS} strings of 1 to"
            f" {ANSWER_MAX_CHARS} characters"
        )
    if len(set(answers)) != len(answers):
        raise ValueError(f"{where}: two answers are the same")
    correct = raw["correct"]
    if isinstance(correct, bool) or not isinstance(correct, int):
        raise ValueError(f"{where}: correct must be an answer's index, 0 to {len(answers) - 1}")
    if not 0 <= correct < len(answers):
        raise ValueError(f"{where}: correct = {correct} is not an answer: 0 to {len(answers) - 1}")
    changes = raw.get("changes", {})
    if not isinstance(changes, dict):
        raise ValueError(f"{where}: changes must be a table of scenario fields")
    for field in changes:
        if field not in SETTABLE_FIELDS:
            raise ValueError(f"{where}: changes: unknown scenario field {field!r}")
    check = parse_check(raw["check"], where)
    if check is None:
        raise ValueError(f'{where}: a question needs a check that proves its answer, not "none"')
    return Question(text.strip(), tuple(a.strip() for a in answers), correct, changes, check)
