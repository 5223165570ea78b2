"""The settings reference (``docs/settings.md``), written from the settings' own declarations.

Every setting is declared once: a :class:`gyrodemo.scenario_fields.Scenario` field (its
section, range and unit in :func:`gyrodemo.scenario_fields.setting`, its meaning in the
docstring under it) or a plug-in's :class:`gyrodemo.params.Param`. This module turns those
declarations into the reference page, so the page cannot drift from the code; a test fails
when the committed page differs from what this writes. Rewrite it with::

    python -m gyrodemo.settings_doc docs/settings.md
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import sys
from pathlib import Path

from gyrodemo import params
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_tables import PARAM_RANGES, SECTIONS, UNITS, choices, kind_of

SECTION_ORDER = ("about", "run", "start", "goal", "law", "orientation", "path", "plant", "thesis")
"""The parts of a run, in the order the page lists them."""

SECTION_TITLES = {
    "about": "About the run (names and notes; no effect on the physics)",
    "run": "Run (duration, step, seed)",
    "start": "Start (robot, end-effector frame, start state)",
    "goal": "Goal",
    "law": "Law (the control law and its gains)",
    "orientation": "Orientation mode",
    "path": "Path (the desired path and each path's own parameters)",
    "plant": "Plant (the digital controller, friction and sensors)",
    "thesis": "Thesis (what the thesis reports for the run)",
}


def field_docs() -> dict[str, str]:
    """The first line of each Scenario field's docstring (the string literal under it)."""
    tree = ast.parse(inspect.getsource(sys.modules[Scenario.__module__]))
    cls = next(
        node
        for node in tree.body
        if isinstance(node, ast.ClassDef) and node.name == Scenario.__name__
    )
    docs: dict[str, str] = {}
    body = cls.body
    for node, after in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = " ".join(after.value.value.split())
    return docs


def _default_text(value: object) -> str:
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple):
        return "()" if not value else ",".join(_default_text(v) for v in value)
    return str(value) if value != "" else '""'


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def settings_markdown() -> str:
    """The whole reference page, as Markdown."""
    docs = field_docs()
    defaults: dict[str, object] = {}
    for f in dataclasses.fields(Scenario):
        if f.default is not dataclasses.MISSING:
            defaults[f.name] = f.default
    for name, p in params.declared().items():
        docs.setdefault(name, p.doc)
        defaults.setdefault(name, p.default)
    lines = [
        "# Settings",
        "",
        "<!-- Written by `python -m gyrodemo.settings_doc docs/settings.md` from the settings'",
        "     declarations; tests/test_docs.py fails when it is stale. -->",
        "",
        "Every setting has one flat name, the same in a scenario file, in `--set NAME=VALUE`, in",
        "`gd.with_changes` and in `sc.value(name)`. Each is declared once, with its valid range",
        "and unit (`gd.PARAM_RANGES`, `gyrodemo.settings_tables.UNITS`), and belongs to one part",
        "of the run (`gyrodemo.settings_tables.SECTIONS`); `sc.law_settings`, `sc.plant_settings`,",
        "`sc.run_settings`, `sc.start_settings` and `sc.goal_settings` give a part as a typed",
        "frozen value (`gyrodemo.sections`), which is what the controller and the simulator read.",
        "A path's own parameters are declared by its plug-in (`gyrodemo/paths/`).",
    ]
    for section in SECTION_ORDER:
        names = [n for n, s in SECTIONS.items() if s == section and n != "plugin_params"]
        if not names:
            continue
        lines += ["", f"## {SECTION_TITLES[section]}", ""]
        lines += [
            "| name | kind | valid | unit | default | what it sets |",
            "|---|---|---|---|---|---|",
        ]
        for name in names:
            lo_hi = PARAM_RANGES.get(name)
            valid = f"[{lo_hi[0]:g}, {lo_hi[1]:g}]" if lo_hi is not None else ""
            if kind_of(name) == "choice":
                valid = ", ".join(choices(name))
            default = _default_text(defaults[name]) if name in defaults else "(required)"
            row = (
                f"`{name}`",
                kind_of(name),
                valid,
                UNITS.get(name, ""),
                f"`{default}`",
                docs.get(name, ""),
            )
            lines.append("| " + " | ".join(_cell(c) for c in row) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write the page to the path given (default: standard output)."""
    args = sys.argv[1:] if argv is None else argv
    text = settings_markdown()
    if args:
        Path(args[0]).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
