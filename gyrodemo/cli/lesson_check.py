"""``gyrodemo check-lesson``: run a lecturer's lesson's claims before class."""

from __future__ import annotations

import argparse
from pathlib import Path

from gyrodemo.cli.own_files import scenario_from


def cmd_check_lesson(args: argparse.Namespace) -> int:
    """Run every claim and question of a ``FILE.lesson.toml`` on its scenario; print which hold.

    Returns:
        0 when every claim holds, 1 when one fails.

    Raises:
        ValueError: The lesson or its scenario file is missing or malformed.

    """
    from gyrodemo.app.lessons import own  # type: ignore[import-not-found]  # app/ is mapped in

    lesson_file = Path(args.lesson).expanduser()
    if not lesson_file.name.endswith(own.LESSON_SUFFIX) or not lesson_file.is_file():
        raise ValueError(f"{args.lesson}: give a lesson file, NAME{own.LESSON_SUFFIX}")
    scenario_file = Path(args.scenario) if args.scenario else own.scenario_beside(lesson_file)
    if not scenario_file.is_file():
        raise ValueError(
            f"{lesson_file.name}: no scenario {scenario_file.name} beside it (or give --scenario)"
        )
    sc = scenario_from(str(scenario_file))
    lesson = own.read(lesson_file, sc.name)
    claims = own.check(lesson, sc)
    print(f"{lesson_file.name} ({lesson.title}) on {sc.name}, robot {sc.robot}:")
    print(own.report(claims))
    return 0 if all(c.holds for c in claims) else 1
