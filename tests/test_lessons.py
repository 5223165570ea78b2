"""Lessons: every scenario shows one, it renders, and its "try this" claims hold headless."""

from __future__ import annotations

import re

import pytest
from tools.marks import slow_but

import gyrodemo as gd
from gyrodemo.app.lessons import checks as lesson_checks
from gyrodemo.app.lessons import lesson as lessons
from gyrodemo.app.lessons import questions
from gyrodemo.app.live import catalog

ADAPTED = ("line-2dof@wam7", "wam7-gyro-axis@planar3")
"""Scenarios moved to another robot (the app's Robot dropdown): they show the default lesson."""

LABELS = {
    "K_p": "K_p stiffness",
    "C_d": "C_d damping",
    "k_pg": "k_p^g gyro pos",
    "k_og": "k_o^g gyro rot",
    "rho": "rho field",
    "lam": "lambda logcosh",
    "gamma": "gamma rot APE",
    "k_jg": "k_g joint gyro",
    "circle_radius": "r radius [m]",
    "alpha": "alpha pull",
    "beta": "beta travel",
    "control_rate_hz": "control [Hz] 0=all",
    "velocity_noise": "vel. noise [rad/s]",
    "ape": "APE shape",
    "orientation": "Orientation",
    "path": "Path",
    "orientation_ape": "Orientation APE",
    "lam_o": "lambda_o rot logcosh",
    "k_pg_mode": "k_p^g schedule",
    "k_pg_v_ref": "v_ref [m/s]",
    "k_pg_v_min": "v_min [m/s]",
    "coulomb": "Friction",
    "text": "Word to write",
    "x_height": "x-height [m]",
}
"""The panel's control for each scenario field a step may change."""


def adapted(name: str) -> gd.Scenario:
    base, robot = name.split("@")
    return catalog.choose(robot, base)


SHOWN = [*gd.scenario_names(), *ADAPTED]


@pytest.mark.parametrize("name", [*SHOWN, "no-such-scenario"])
def test_every_scenario_shows_a_lesson_that_renders(name):
    lesson = lessons.lesson_for(name)
    equations = [b for b in lesson.body if isinstance(b, lessons.Equation)]
    for large in (False, True):
        page = lessons.html(name, large=large)
        assert page.startswith("<div") and page.endswith("</div>")
        assert lesson.title in page
        images = re.findall(r'<img src="data:image/png;base64,[A-Za-z0-9+/=]+" width="\d+"', page)
        assert len(images) == sum(len(eq.lines) for eq in equations)
        assert page.count("max-width:100%") == len(images)
        assert page.count("<li") == len(lesson.steps)
    assert lessons.text(name).startswith(f"### {lesson.title}")


def test_presentation_mode_is_larger():
    small, large = lessons.html("line-2dof"), lessons.html("line-2dof", large=True)
    widths = [[int(w) for w in re.findall(r'width="(\d+)"', p)] for p in (small, large)]
    assert all(b > 1.5 * a for a, b in zip(*widths))
    assert "font-size:22px" in large and "font-size:14px" in small


def test_which_lesson_a_scenario_shows():
    assert lessons.lesson_name("line-2dof") == "line-2dof"
    assert lessons.lesson_name("line-wam4-goal2") == "line-wam4"  # same text holds for both
    assert lessons.lesson_name("line-2dof-filtered") == "line-2dof-chatter"  # also_for
    assert lessons.lesson_name("panda-gyro-axis") == "arm-gyro-axis"
    assert lessons.lesson_name("wam7-gyro-axis-kg0") == "kg0"  # the twin has no gyro arm
    assert lessons.lesson_name("line-wam4-goal2-kg0") == "kg0"
    assert lessons.lesson_name("joint-gyro-kg0") == "joint-gyro-kg0"  # its own
    assert lessons.lesson_name("wam7-gyro-axis@panda") == "default"
    assert lessons.lesson_name("no-such-scenario") == "default"
    # the name rule for twins fits the data: a twin is named after its base
    for name in gd.scenario_names():
        twin_of = gd.scenario(name).twin_of
        assert (twin_of != "") == name.endswith("-kg0")
        assert not twin_of or name == f"{twin_of}-kg0"


def test_every_lesson_file_is_shown_by_some_scenario():
    shown = {lessons.lesson_name(n) for n in SHOWN}
    assert shown == set(lessons.lessons())


def test_a_step_names_the_control_it_asks_for():
    for lesson in lessons.lessons().values():
        for step in lesson.steps:
            for field in step.changes:
                label = LABELS.get(field, "(no control: Exact value)")
                assert label in step.text or f"`{field} = " in step.text, (
                    f"{lesson.name}: step {step.text[:40]!r} changes {field} without naming"
                    f" {label!r} or typing `{field} = ...` in Exact value"
                )


@pytest.mark.parametrize("name", slow_but(SHOWN, "line-2dof"))
def test_try_this_steps_hold_headless(name):
    """Each checkable step, carried out on the scenario: its stated effect is measured."""
    sc = adapted(name) if "@" in name else gd.scenario(name)
    lesson = lessons.lesson_for(name)
    runs = lesson_checks.Runs()
    failed = []
    for i, step in enumerate(lesson.steps, 1):
        if step.check is None:
            continue
        verdicts = lesson_checks.evaluate(sc, step.changes, step.check, runs)
        failed += [f"{lesson.name} step {i}: {v}" for v in verdicts if not v.ok]
    assert not failed, "\n".join(failed)


def test_a_false_claim_fails():
    check = lesson_checks.parse_check(
        {"metric": "max_path_deviation_m", "below_before": 1.0, "duration_s": 3.0}, "here"
    )
    assert check is not None
    (verdict,) = lesson_checks.evaluate(gd.scenario("line-2dof"), {"k_pg": 0}, check)
    assert not verdict.ok and verdict.measured > verdict.reference > 0


def test_an_unknown_metric_is_refused_with_the_valid_ones():
    check = lesson_checks.parse_check({"metric": "max_wobble", "below": 1.0}, "here")
    assert check is not None
    sc = gd.with_changes(gd.scenario("line-2dof"), duration_s=0.05)
    with pytest.raises(ValueError, match="max_wobble.*valid: .*max_path_deviation_m"):
        lesson_checks.evaluate(sc, {}, check)


GOOD = """
title = "A lesson"
[[body]]
text = "Some text."
[[body]]
tex = 'x^2'
[[step]]
text = "Set **k_p^g gyro pos** to 0."
changes = { k_pg = 0 }
check = { metric = "max_path_deviation_m", above_before = 2.0 }
"""


def test_a_good_file_parses():
    lesson = lessons.parse(GOOD, "good")
    assert lesson.body == ("Some text.", lessons.Equation(("x^2",)))
    assert lesson.steps[0].check == lesson_checks.Check(
        (lesson_checks.Condition("max_path_deviation_m", "above_before", 2.0),)
    )


@pytest.mark.parametrize(
    "bad, message",
    [
        (GOOD.replace("title", "titel"), r"unknown key 'titel'; valid keys: title"),
        (GOOD + "[[quiz]]\nprompt = 'x'\n", r"unknown key 'quiz'"),
        (GOOD + "[[question]]\nprompt = 'x'\n", r"question\[0\]: unknown key 'prompt'"),
        (GOOD.replace('title = "A lesson"', "title = 3"), r"title must be a str"),
        (GOOD.replace("changes", "change"), r"step\[0\]: unknown key 'change'"),
        (
            GOOD.replace("k_pg = 0", "k_gp = 0"),
            r"step\[0\]: changes: unknown scenario field 'k_gp'",
        ),
        (GOOD.replace("above_before", "abov"), r"step\[0\]: unknown check key 'abov'"),
        (GOOD.replace("above_before = 2.0", "below = 'x'"), r"step\[0\]: check below must be"),
        (GOOD.replace("check = {", "chek = {"), r"step\[0\]: unknown key 'chek'"),
        (
            GOOD.replace('check = { metric = "max_path_deviation_m", above_before = 2.0 }', ""),
            r"step\[0\]: missing key 'check'",
        ),
        (GOOD.replace("tex = 'x^2'", "tex = 'x^2'\ntext = 'y'"), r"body\[1\]: needs exactly one"),
        (GOOD.replace("tex = 'x^2'", "tex = []"), r"body\[1\]: tex must be a string or a list"),
        (GOOD.replace("above_before = 2.0", "above_before = 2.0, below = 1"), r"exactly one of"),
        (GOOD.replace("above_before = 2.0", "above_before = 2.0, duration_s = -1"), r"> 0"),
        (
            GOOD.replace(
                'check = { metric = "max_path_deviation_m", above_before = 2.0 }', "check = []"
            ),
            r'check must be "none", a table',
        ),
        (GOOD.replace("[[body]]", "[[body]", 1), r"not valid TOML"),
    ],
)
def test_a_malformed_file_is_refused_naming_file_and_key(bad, message):
    with pytest.raises(ValueError, match=r"lesson bad\.toml: .*" + message):
        lessons.parse(bad, "bad")


def test_an_equation_mathtext_cannot_read_is_refused_quoting_it():
    with pytest.raises(ValueError, match=r"cannot typeset '\\\\frac\{'"):
        lessons.equation_png(r"\frac{", 12.0)


def test_paragraph_markdown_is_escaped_then_formatted():
    assert lessons._inline("a <b> **k** *i* `x < y`") == (
        "a &lt;b&gt; <strong>k</strong> <em>i</em> <code>x &lt; y</code>"
    )


@pytest.mark.parametrize("name", slow_but(SHOWN, "line-2dof"))
def test_every_question_has_its_answer_borne_out_headless(name):
    """Each lesson's predict-then-reveal question: the run with its changes proves the answer."""
    sc = adapted(name) if "@" in name else gd.scenario(name)
    lesson = lessons.lesson_for(name)
    assert 1 <= len(lesson.questions) <= 2, f"{lesson.name} needs one or two questions"
    runs = lesson_checks.Runs()
    failed = []
    for i, question in enumerate(lesson.questions, 1):
        verdicts = lesson_checks.evaluate(sc, question.changes, question.check, runs)
        failed += [f"{lesson.name} question {i}: {v}" for v in verdicts if not v.ok]
    assert not failed, "\n".join(failed)


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"answers": ["a"], "correct": 0}, "2 to 4 strings"),
        ({"answers": ["a", "b", "c", "d", "e"], "correct": 0}, "2 to 4 strings"),
        ({"answers": ["a", "a"], "correct": 0}, "two answers are the same"),
        ({"answers": ["a", "b"], "correct": 2}, "correct = 2 is not an answer: 0 to 1"),
        ({"answers": ["a", "b"], "correct": True}, "correct must be an answer's index"),
        ({"answers": ["a", "b"], "correct": 0, "check": "none"}, "needs a check"),
        ({"answers": ["a", "b"], "correct": 0, "changes": {"kpg": 1}}, "unknown scenario field"),
        ({"answers": ["a", "b"], "correct": 0, "votes": 3}, "unknown key 'votes'"),
    ],
)
def test_a_malformed_question_is_refused_by_name(table, message):
    raw = {"text": "Which?", "check": {"metric": "max_path_deviation_m", "below": 1.0}}
    raw.update(table)
    with pytest.raises(ValueError, match=message):
        questions.parse_question(raw, "lesson x.toml: question[0]")
