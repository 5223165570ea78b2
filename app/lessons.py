"""Lesson texts: one markdown file per scenario in app/lessons, with a generic fallback."""

from __future__ import annotations

from pathlib import Path

LESSON_DIR = Path(__file__).resolve().parent / "lessons"
_SUFFIXES = ("-kg0", "-goal2", "-chatter", "-filtered")


def text(scenario: str) -> str:
    """The lesson markdown for ``scenario``.

    Its own file, else its base preset's (twins such as ``-kg0`` share their base's),
    else ``default.md``.
    """
    name = scenario.split("@")[0]
    while True:
        path = LESSON_DIR / f"{name}.md"
        if path.is_file():
            return path.read_text(encoding="utf-8")
        for suffix in _SUFFIXES:
            if name.endswith(suffix):
                name = name[: -len(suffix)]
                break
        else:
            return (LESSON_DIR / "default.md").read_text(encoding="utf-8")
