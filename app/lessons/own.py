"""The operator's own lesson: ``FILE.lesson.toml`` beside a scenario file ``FILE.toml``.

The same format as the shipped lessons (:mod:`.lesson`): a title, a body, "try this" steps
with their claims and predict-then-reveal questions. ``gyrodemo serve --scenario FILE.toml``
shows it for that scenario; ``gyrodemo check-lesson FILE.lesson.toml`` runs every claim and
question headless, as the tests run the shipped ones (:func:`check`), so a lecturer knows
before class that what the lesson promises is what the class will see.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import gyrodemo as gd

from . import checks
from .lesson import Lesson, parse, register_own

LESSON_SUFFIX = ".lesson.toml"
MAX_LESSON_BYTES = 1_000_000
"""A lesson file larger than this is refused unread (the shipped ones are under 6 kB)."""


def lesson_beside(scenario_file: Path) -> Path:
    """Where the lesson of ``scenario_file`` lies: ``our-arm.toml`` → ``our-arm.lesson.toml``."""
    return scenario_file.with_name(scenario_file.name.removesuffix(".toml") + LESSON_SUFFIX)


def scenario_beside(lesson_file: Path) -> Path:
    """The scenario file a lesson file belongs to."""
    return lesson_file.with_name(lesson_file.name.removesuffix(LESSON_SUFFIX) + ".toml")


def read(path: Path, scenario: str) -> Lesson:
    """The lesson in ``path``, shown for ``scenario``.

    Raises:
        ValueError: Unreadable, too large, not TOML, or malformed (the key named).

    """
    if path.stat().st_size > MAX_LESSON_BYTES:
        raise ValueError(f"{path.name}: over {MAX_LESSON_BYTES // 1000} kB, not a lesson")
    try:
        return parse(path.read_text(encoding="utf-8"), scenario)
    except ValueError as err:
        raise ValueError(f"{path.name}: {err}") from None


def show_beside(scenario_file: Path, scenario: str) -> Path | None:
    """Show the lesson beside ``scenario_file`` for ``scenario``, if there is one.

    Returns:
        The lesson file shown, or None when there is none.

    Raises:
        ValueError: The lesson file is malformed.

    """
    path = lesson_beside(scenario_file)
    if not path.is_file():
        return None
    register_own(read(path, scenario))
    return path


@dataclasses.dataclass(frozen=True)
class Claim:
    """One claim of a lesson, carried out: where it is, and each condition measured."""

    where: str
    """``step 2`` or ``question 1``."""
    text: str
    verdicts: tuple[checks.Verdict, ...]
    error: str = ""
    """Why the claim could not be measured (a metric that does not apply), or ''."""

    @property
    def holds(self) -> bool:
        """Every condition met."""
        return not self.error and all(v.ok for v in self.verdicts)


def check(lesson: Lesson, sc: gd.Scenario) -> list[Claim]:
    """Run every step's claim and every question's on ``sc``, as the tests run them.

    Steps marked ``check = "none"`` (only a student can do them) are left out.
    """
    runs = checks.Runs()
    items = [(f"step {i}", s.text, s.changes, s.check) for i, s in enumerate(lesson.steps, 1)]
    items += [
        (f"question {i}", f"{q.text} → {q.answers[q.correct]}", q.changes, q.check)
        for i, q in enumerate(lesson.questions, 1)
    ]
    claims = []
    for where, text, changes, claim in items:
        if claim is None:
            continue
        try:
            verdicts = tuple(checks.evaluate(sc, changes, claim, runs))
        except (ValueError, gd.SimulationDiverged) as err:
            claims.append(Claim(where, text, (), str(err)))
            continue
        claims.append(Claim(where, text, verdicts))
    return claims


def report(claims: list[Claim]) -> str:
    """The claims as lines a lecturer reads: which hold, with the numbers."""
    lines = []
    for claim in claims:
        mark = "holds" if claim.holds else "FAILS"
        head = claim.text.replace("\n", " ")
        lines.append(f"{claim.where}: {mark}: {head[:90]}{'…' if len(head) > 90 else ''}")
        if claim.error:
            lines.append(f"    {claim.error}")
        lines += [f"    {v}" for v in claim.verdicts]
    held = sum(c.holds for c in claims)
    lines.append(f"{held} of {len(claims)} claims hold.")
    return "\n".join(lines)
