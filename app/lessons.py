"""Lesson texts: one markdown file per scenario in app/lessons, with a generic fallback.

The files ship as package data of ``gyrodemo.app`` and are read through
:mod:`importlib.resources`, so an installed wheel finds them from any directory.
"""

from __future__ import annotations

import importlib.resources

_SUFFIXES = ("-kg0", "-goal2", "-chatter", "-filtered")


def _lesson_files() -> dict[str, str]:
    folder = importlib.resources.files(__package__ or "gyrodemo.app") / "lessons"
    return {
        entry.name.removesuffix(".md"): entry.read_text(encoding="utf-8")
        for entry in folder.iterdir()
        if entry.name.endswith(".md")
    }


def text(scenario: str) -> str:
    """The lesson markdown for ``scenario``.

    Its own file, else its base preset's (twins such as ``-kg0`` share their base's),
    else ``default.md``.
    """
    lessons = _lesson_files()
    name = scenario.split("@")[0]
    while True:
        if name in lessons:
            return lessons[name]
        for suffix in _SUFFIXES:
            if name.endswith(suffix):
                name = name[: -len(suffix)]
                break
        else:
            return lessons["default"]
