r"""Lessons: one TOML file per scenario in app/lessons, with typeset equations.

A lesson file (every key checked at load; an unknown key or a wrong type is refused with
the file and key named)::

    title = "A straight line with a 2-DoF arm"   # required
    thesis = "Fig 3.7"                           # optional: where in the thesis
    also_for = ["line-2dof-filtered"]            # optional: more scenarios that show it

    [[body]]                                     # in order, each a paragraph or an equation
    text = "Inline markdown: **bold**, *italic*, `code`."
    [[body]]
    tex = '\hat{U} = \frac{1}{2} K_p \Vert \bar{x} - x \Vert^2'  # matplotlib mathtext,
    caption = "quadratic APE (3.2)"              # or a list of lines; caption optional

    [[step]]                                     # "Try this", in order
    text = "Set **k_p^g gyro pos** to 0 and press **Reset**: ..."
    changes = { k_pg = 0 }                       # optional: scenario fields the step sets
    check = { metric = "max_path_deviation_m", above_before = 2.0 }  # or "none"

``check`` is the step's claim, carried out headless by :mod:`lesson_checks`; ``"none"``
marks a step only a student can do (drag the goal). A later ``[[question]]`` section
(predict, then reveal) can reuse ``changes`` and ``check`` to reveal the answer by a run.

Which lesson a scenario shows: the file of its name or one listing it in ``also_for``;
else a ``-kg0`` twin shows ``kg0.toml`` (its base's lesson speaks of a gyroscopic arm
that the twin does not have); else ``-goal2``, ``-chatter``, ``-filtered`` fall back to
their base; else ``default.toml``. A scenario moved to another robot (``name@robot``)
shows the default lesson: the others speak of their own arm and the thesis's numbers.
The files ship as package data of ``gyrodemo.app.lessons`` (read with :mod:`importlib.resources`).
"""

from __future__ import annotations

import base64
import dataclasses
import functools
import html as html_lib
import importlib.resources
import io
import re
import sys
import threading
from collections.abc import Mapping
from typing import Any

from matplotlib import mathtext
from matplotlib.font_manager import FontProperties

from gyrodemo.settings_tables import SETTABLE_FIELDS

from .checks import Check, parse_check
from .questions import Question, parse_question

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_SUFFIXES = ("-goal2", "-chatter", "-filtered")
_TWIN = "-kg0"
_TOP_KEYS = {
    "title": str,
    "thesis": str,
    "also_for": list,
    "body": list,
    "step": list,
    "question": list,
}
_REQUIRED = ("title",)
TRY_THIS = "**Try this**, each step from the preset (**Reload preset** first):"
"""The heading of the steps: a step's changes are relative to the scenario as loaded."""
_DPI = 192
"""Equations are drawn at twice the CSS pixel density, then shown at half their pixels."""
_INK = "#1a1b1e"
"""The colour of equations: viser's light theme text colour."""


@dataclasses.dataclass(frozen=True)
class Equation:
    """A displayed equation: lines of matplotlib mathtext (without ``$``), an optional caption."""

    lines: tuple[str, ...]
    caption: str = ""


@dataclasses.dataclass(frozen=True)
class Step:
    """A "try this" step: what the student reads and does, and the claim it makes."""

    text: str
    changes: Mapping[str, Any]
    """Scenario fields the step sets (field name to value)."""
    check: Check | None
    """The machine-checkable claim; None where only a student can carry it out."""


@dataclasses.dataclass(frozen=True)
class Lesson:
    """One lesson file, validated."""

    name: str
    title: str
    thesis: str
    also_for: tuple[str, ...]
    body: tuple[str | Equation, ...]
    """Paragraphs (inline markdown) and equations, in reading order."""
    steps: tuple[Step, ...]
    questions: tuple[Question, ...] = ()
    """Predict-then-reveal questions (see :mod:`app.lessons.questions`)."""


def _typed(table: Mapping[str, Any], key: str, kind: type, where: str) -> Any:
    value = table[key]
    if not isinstance(value, kind) or (isinstance(value, str) and not value.strip()):
        raise ValueError(f"{where}: {key} must be a non-empty {kind.__name__}, got {value!r}")
    return value


def _only_keys(table: Mapping[str, Any], valid: tuple[str, ...], where: str) -> None:
    unknown = sorted(set(table) - set(valid))
    if unknown:
        raise ValueError(f"{where}: unknown key {unknown[0]!r}; valid keys: {', '.join(valid)}")


def _block(raw: object, where: str) -> str | Equation:
    if not isinstance(raw, dict):
        raise ValueError(f"{where}: must be a table with text, or tex and caption")
    _only_keys(raw, ("text", "tex", "caption"), where)
    if ("text" in raw) == ("tex" in raw):
        raise ValueError(f"{where}: needs exactly one of text (a paragraph) or tex (an equation)")
    if "text" in raw:
        if "caption" in raw:
            raise ValueError(f"{where}: caption belongs to an equation (tex), not to text")
        return str(_typed(raw, "text", str, where))
    caption = _typed(raw, "caption", str, where) if "caption" in raw else ""
    tex = raw["tex"]
    lines = [tex] if isinstance(tex, str) else tex
    if not isinstance(lines, list) or not lines or not all(isinstance(t, str) for t in lines):
        raise ValueError(f"{where}: tex must be a string or a list of strings, got {tex!r}")
    if not all(t.strip() for t in lines):
        raise ValueError(f"{where}: tex has an empty line")
    return Equation(tuple(lines), caption)


def _step(raw: object, where: str) -> Step:
    if not isinstance(raw, dict):
        raise ValueError(f"{where}: must be a table with text, changes and check")
    _only_keys(raw, ("text", "changes", "check"), where)
    for key in ("text", "check"):
        if key not in raw:
            raise ValueError(f'{where}: missing key {key!r} (check = "none" if not checkable)')
    changes = raw.get("changes", {})
    if not isinstance(changes, dict):
        raise ValueError(f"{where}: changes must be a table of scenario fields")
    for field in changes:
        if field not in SETTABLE_FIELDS:
            raise ValueError(
                f"{where}: changes: unknown scenario field {field!r};"
                f" valid: {', '.join(SETTABLE_FIELDS)}"
            )
    return Step(_typed(raw, "text", str, where), changes, parse_check(raw["check"], where))


def parse(source: str, name: str) -> Lesson:
    """Validate a lesson file's text.

    Args:
        source: The TOML text.
        name: The lesson's name (its file name without ``.toml``), for messages.

    Returns:
        The lesson.

    Raises:
        ValueError: Bad TOML, an unknown key, a missing key or a wrong type; the message
            names the file and the key.

    """
    where = f"lesson {name}.toml"
    try:
        raw = tomllib.loads(source)
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{where}: not valid TOML: {err}") from err
    _only_keys(raw, tuple(_TOP_KEYS), where)
    for key in _REQUIRED:
        if key not in raw:
            raise ValueError(f"{where}: missing key {key!r}")
    for key, kind in _TOP_KEYS.items():
        if key in raw and not isinstance(raw[key], kind):
            raise ValueError(f"{where}: {key} must be a {kind.__name__}, got {raw[key]!r}")
    also_for = raw.get("also_for", [])
    if not all(isinstance(s, str) and s for s in also_for):
        raise ValueError(f"{where}: also_for must be a list of scenario names")
    return Lesson(
        name=name,
        title=_typed(raw, "title", str, where),
        thesis=_typed(raw, "thesis", str, where) if "thesis" in raw else "",
        also_for=tuple(also_for),
        body=tuple(_block(b, f"{where}: body[{i}]") for i, b in enumerate(raw.get("body", []))),
        steps=tuple(_step(s, f"{where}: step[{i}]") for i, s in enumerate(raw.get("step", []))),
        questions=tuple(
            parse_question(q, f"{where}: question[{i}]")
            for i, q in enumerate(raw.get("question", []))
        ),
    )


_OWN: dict[str, Lesson] = {}
"""Lessons of the operator's own scenarios, by scenario name (:mod:`.own`)."""


def lessons() -> dict[str, Lesson]:
    """Every lesson by name: the shipped files, then the operator's own.

    Raises:
        ValueError: A shipped file is malformed (see :func:`shipped_lessons`).

    """
    return {**shipped_lessons(), **_OWN}


def register_own(lesson: Lesson) -> None:
    """Show ``lesson`` for the operator's scenario of the same name.

    Raises:
        ValueError: A shipped lesson has that name.

    """
    if lesson.name in shipped_lessons():
        raise ValueError(f"a shipped lesson is named {lesson.name!r}: name your scenario otherwise")
    _OWN[lesson.name] = lesson
    _render.cache_clear()  # (a lesson read again is drawn again)


def forget_own(name: str) -> None:
    """Withdraw an operator's lesson (tests)."""
    _OWN.pop(name, None)
    _render.cache_clear()


@functools.lru_cache(maxsize=1)
def shipped_lessons() -> dict[str, Lesson]:
    """Every lesson file shipped, by name.

    Raises:
        ValueError: A file is malformed, ``default.toml`` or ``kg0.toml`` is missing, or
            two files claim the same scenario.

    """
    folder = importlib.resources.files(__package__ or "gyrodemo.app.lessons")
    found = {
        entry.name.removesuffix(".toml"): parse(
            entry.read_text(encoding="utf-8"), entry.name.removesuffix(".toml")
        )
        for entry in folder.iterdir()
        if entry.name.endswith(".toml")
    }
    for needed in ("default", "kg0"):
        if needed not in found:
            raise ValueError(f"app/lessons has no {needed}.toml")
    owner: dict[str, str] = {}
    for lesson in found.values():
        for scenario in lesson.also_for:
            other = owner.setdefault(scenario, lesson.name)
            if other != lesson.name or scenario in found:
                raise ValueError(
                    f"lesson {lesson.name}.toml: also_for {scenario!r} is already"
                    f" the lesson of {other if other != lesson.name else scenario}.toml"
                )
    return found


def lesson_name(scenario: str) -> str:
    """The name of the lesson ``scenario`` shows (rules in the module docstring)."""
    if "@" in scenario:
        return "default"
    found = lessons()
    claimed = {s: lesson.name for lesson in found.values() for s in lesson.also_for}
    name = scenario
    while True:
        if name in found:
            return name
        if name in claimed:
            return claimed[name]
        if name.endswith(_TWIN):
            return "kg0"
        base = next((name[: -len(s)] for s in _SUFFIXES if name.endswith(s)), None)
        if base is None:
            return "default"
        name = base


def lesson_for(scenario: str) -> Lesson:
    """The lesson ``scenario`` shows."""
    return lessons()[lesson_name(scenario)]


# ------------------------------------------------------------------ rendering
def _inline(text: str) -> str:
    """Inline markdown to HTML: ``code``, **bold**, *italic*; everything else escaped."""
    out = html_lib.escape(" ".join(text.split()), quote=False)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    out = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", out)
    return re.sub(r"\*(.+?)\*", r"<em>\1</em>", out)


_TYPESETTING = threading.Lock()
"""One equation typeset at a time: the render thread and GUI callbacks both ask for them."""


@functools.lru_cache(maxsize=256)
def equation_png(tex: str, size_pt: float) -> tuple[bytes, int, int]:
    """An equation typeset by matplotlib's mathtext (a bare Figure, saved by Agg; no pyplot).

    Args:
        tex: The equation in mathtext (no surrounding ``$``).
        size_pt: Font size in points, at 96 CSS pixels per inch.

    Returns:
        (PNG bytes, width, height): drawn at twice the CSS density, so the sizes are in
        device pixels and the image is shown at half of them.

    Raises:
        ValueError: mathtext cannot parse ``tex``; the message quotes it.

    """
    buf = io.BytesIO()
    try:
        with _TYPESETTING:  # matplotlib's mathtext parser is not thread-safe
            mathtext.math_to_image(
                f"${tex}$",
                buf,
                prop=FontProperties(size=size_pt),
                dpi=_DPI,
                format="png",
                color=_INK,
            )
    except ValueError as err:
        raise ValueError(f"cannot typeset {tex!r}: {err}") from err
    png = buf.getvalue()
    width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    return png, width, height


def _image(tex: str, large: bool) -> str:
    png, width, _ = equation_png(tex, 22.0 if large else 13.0)
    src = "data:image/png;base64," + base64.b64encode(png).decode("ascii")
    return (
        f'<img src="{src}" width="{width // (_DPI // 96)}" alt="{html_lib.escape(tex)}"'
        ' style="display:block;max-width:100%;height:auto;margin:.25em 0">'
    )


def _figure(eq: Equation, large: bool) -> str:
    caption = f'<figcaption style="opacity:.7;font-size:.85em">{_inline(eq.caption)}</figcaption>'
    images = "".join(_image(tex, large) for tex in eq.lines)
    return (
        f'<figure style="margin:.6em 0;overflow:hidden">{images}'
        f"{caption if eq.caption else ''}</figure>"
    )


@functools.lru_cache(maxsize=128)
def _render(name: str, large: bool) -> str:
    lesson = lessons()[name]
    try:
        parts = [f'<h3 style="margin:.2em 0 .3em;font-size:1.3em">{_inline(lesson.title)}</h3>']
        if lesson.thesis:
            parts.append(f'<p style="margin:0;opacity:.7">Thesis {_inline(lesson.thesis)}</p>')
        for block in lesson.body:
            parts.append(
                _figure(block, large) if isinstance(block, Equation) else f"<p>{_inline(block)}</p>"
            )
    except ValueError as err:
        raise ValueError(f"lesson {name}.toml: {err}") from err
    if lesson.steps:
        items = "".join(f'<li style="margin:.3em 0">{_inline(s.text)}</li>' for s in lesson.steps)
        parts.append(f'<p style="margin:.8em 0 0">{_inline(TRY_THIS)}</p><ol>{items}</ol>')
    style = "font-size:22px;line-height:1.45" if large else "font-size:14px;line-height:1.5"
    box = f"{style};padding:0 16px 8px 12px;overflow-wrap:anywhere"
    return f'<div style="{box}">{"".join(parts)}</div>'


def html(scenario: str, large: bool = False) -> str:
    """The lesson of ``scenario`` as HTML for viser's ``gui.add_html``.

    Equations are PNG data URLs typeset by mathtext; they shrink to the panel's width and
    never clip. Renders are cached.

    Args:
        scenario: A scenario name (twins and ``name@robot`` fall back; module docstring).
        large: Presentation mode: larger text and equations, readable from a back row.

    Returns:
        One ``<div>`` with the title, paragraphs, equations and the "Try this" steps.

    """
    return _render(lesson_name(scenario), large)


def wrapped(scenario: str, large: bool = False) -> str:
    """:func:`html` inside a ``<div class="gd-lesson">``.

    By that class the app's views and tests tell the lesson (whose steps name controls)
    from the controls themselves.
    """
    return f'<div class="gd-lesson">{html(scenario, large)}</div>'


def text(scenario: str) -> str:
    """The lesson of ``scenario`` as plain markdown; equations as their mathtext source.

    For places without HTML (a terminal, viser's markdown); the app shows :func:`html`.
    """
    lesson = lesson_for(scenario)
    lines = [f"### {lesson.title}", ""]
    if lesson.thesis:
        lines += [f"*Thesis {lesson.thesis}*", ""]
    for block in lesson.body:
        if isinstance(block, Equation):
            caption = f"  ({block.caption})" if block.caption else ""
            lines += [" ".join(f"`{tex}`" for tex in block.lines) + caption, ""]
        else:
            lines += [" ".join(block.split()), ""]
    if lesson.steps:
        lines += [TRY_THIS, ""]
        lines += [f"{i}. {' '.join(s.text.split())}" for i, s in enumerate(lesson.steps, 1)]
    return "\n".join(lines).strip() + "\n"
