"""Predict, then reveal, over the websocket: one vote per viewer, the tally, the reveal."""

from __future__ import annotations

import pytest
from test_classroom import connect, notices, present
from tools.waits import dealt_with, wait_for

from gyrodemo.app.classroom.quiz import Quiz
from gyrodemo.app.lessons.lesson import lesson_for
from gyrodemo.app.live.commands import Switch


@pytest.fixture
def app(live_app):
    return live_app.classroom()


def test_a_vote_counts_once_per_viewer_and_the_reveal_plays_the_answer(app):
    presenter, v1, v2 = present(app), connect(app), connect(app)
    try:
        question = lesson_for(app.session.scenario.name).questions[0]
        right = f"{question.correct + 1}. {question.answers[question.correct]}"
        wrong_index = (question.correct + 1) % len(question.answers)
        wrong = f"{wrong_index + 1}. {question.answers[wrong_index]}"
        assert v1.uuid_of(right) is None  # no question yet
        assert wait_for(lambda: presenter.uuid_of("Ask the class") is not None)
        presenter.set_gui(presenter.uuid_of("Ask the class"), True)
        # every viewer gets the answers; the class run is frozen at its start
        assert wait_for(lambda: v1.uuid_of(right) and v2.uuid_of(wrong))
        assert wait_for(lambda: app.session.latest().paused and app.session.latest().t < 0.05)
        assert presenter.uuid_of(right) is None  # a presenter asks, it does not vote
        quiz: Quiz = app.classroom.shared.quiz
        v1.set_gui(v1.uuid_of(right), True)
        assert wait_for(lambda: quiz.state().tally[question.correct] == 1)
        v1.set_gui(v1.uuid_of(wrong), True)  # a second vote: refused, to v1 alone
        assert wait_for(lambda: any("voted already" in n for n in notices(v1)))
        assert not any("voted already" in n for n in notices(v2))
        # v2 replays v1's button: not its control, so nothing counts for anyone
        with dealt_with(app, v2):
            v2.set_gui(v1.uuid_of(right), True)
        assert sum(quiz.state().tally) == 1
        v2.set_gui(v2.uuid_of(wrong), True)
        assert wait_for(lambda: quiz.state().tally[wrong_index] == 1)
        tally = app.classroom.panels[presenter.client_id].quiz.tally
        assert wait_for(lambda: "2 of 2 viewers voted" in tally.content)
        # reveal: the answer on every screen, no more votes, the proving run plays
        presenter.set_gui(presenter.uuid_of("Reveal"), True)
        assert wait_for(lambda: quiz.state().revealed)
        answer = f"Answer: **{question.answers[question.correct]}**"

        def shows_answer(c) -> bool:
            return any(
                m["type"] == "GuiUpdateMessage" and answer in str(m.get("updates"))
                for m in c.messages()
            )

        assert wait_for(lambda: shows_answer(v1) and shows_answer(v2))
        assert "✔" in tally.content  # the presenter's tally marks the right answer
        assert wait_for(lambda: not app.session.latest().paused and app.session.latest().t > 0.2)
        changed = {k: getattr(app.session.scenario, k) for k in question.changes}
        assert changed == dict(question.changes)
        assert quiz.vote(v2.client_id, question.correct) is not None
        presenter.set_gui(presenter.uuid_of("End question"), True)
        assert wait_for(lambda: quiz.state().question is None)
    finally:
        for c in (presenter, v1, v2):
            c.close()


def test_a_question_ended_without_a_reveal_lets_the_class_run_go_on(app):
    presenter, viewer = present(app), connect(app)
    try:
        assert wait_for(lambda: presenter.uuid_of("Ask the class") is not None)
        presenter.set_gui(presenter.uuid_of("Ask the class"), True)
        quiz: Quiz = app.classroom.shared.quiz
        assert wait_for(lambda: quiz.state().question is not None)
        assert wait_for(lambda: app.session.latest().paused and app.session.latest().t < 0.05)
        changes_before = dict(app.session.scenario.__dict__)
        presenter.set_gui(presenter.uuid_of("End question"), True)
        assert wait_for(lambda: quiz.state().question is None)
        # frozen for the vote alone: it plays on, and none of the question's changes applied
        assert wait_for(lambda: not app.session.latest().paused and app.session.latest().t > 0.2)
        assert dict(app.session.scenario.__dict__) == changes_before
    finally:
        presenter.close()
        viewer.close()


def test_votes_are_refused_with_a_reason_outside_an_open_question() -> None:
    question = lesson_for("line-2dof").questions[0]
    quiz = Quiz()
    assert quiz.vote(1, 0) == "No question is open."
    quiz.ask(question)
    assert quiz.vote(1, 7) == f"Answer must be 1 to {len(question.answers)}."
    assert quiz.vote(1, 0) is None and quiz.vote(2, 0) is None
    assert "voted already" in (quiz.vote(1, 1) or "")
    assert quiz.state().tally[0] == 2
    quiz.reveal()
    assert quiz.vote(3, 0) == "The answer is out: voting has closed."
    quiz.ask(question)  # a new question: a new vote each
    assert quiz.state().tally == (0,) * len(question.answers)
    assert quiz.vote(1, 1) is None


def scene_names(c, prefix: str, kinds: tuple[str, ...]) -> list[str]:
    """Names under ``prefix`` of the scene messages of ``kinds`` that ``c`` was sent."""
    return [
        str(m.get("name"))
        for m in c.messages()
        if m["type"] in kinds and str(m.get("name", "")).startswith(prefix)
    ]


def test_which_trail_draws_the_candidates_for_everyone_and_ends_with_the_question(app):
    presenter, viewer = present(app), connect(app)
    try:
        assert wait_for(lambda: presenter.uuid_of("Which trail?") is not None)
        presenter.set_gui(presenter.uuid_of("Which trail?"), True)
        quiz: Quiz = app.classroom.shared.quiz
        assert wait_for(lambda: quiz.state().question is not None, 30)
        question = quiz.state().question
        assert question.answers[0] == "Trail A" and 2 <= len(question.answers) <= 3
        # the dashed candidates and their letters reach the viewer; the run waits at its start
        drawn = ("LineSegmentsMessage", "LabelMessage")
        assert wait_for(lambda: "/quiz/trails/A" in scene_names(viewer, "/quiz/", drawn))
        assert wait_for(lambda: "/quiz/trails/B/label" in scene_names(viewer, "/quiz/", drawn))
        assert wait_for(lambda: app.session.latest().paused and app.session.latest().t < 0.05)
        answer = f"{question.correct + 1}. {question.answers[question.correct]}"
        assert wait_for(lambda: viewer.uuid_of(answer) is not None)
        viewer.set_gui(viewer.uuid_of(answer), True)
        assert wait_for(lambda: quiz.state().tally[question.correct] == 1)
        # reveal plays the class run with the gains as they are; the candidates stay
        presenter.set_gui(presenter.uuid_of("Reveal"), True)
        assert wait_for(lambda: not app.session.latest().paused and app.session.latest().t > 0.2)
        assert app.classroom.shared.trails.serial == quiz.state().serial
        presenter.set_gui(presenter.uuid_of("End question"), True)
        removed = ("RemoveSceneNodeMessage",)
        assert wait_for(lambda: "/quiz/trails/A" in scene_names(viewer, "/quiz/", removed))
        assert app.classroom.shared.trails.serial is None
    finally:
        presenter.close()
        viewer.close()


def test_which_trail_is_refused_with_a_reason_where_no_path_is_followed(app):
    presenter = present(app)
    try:
        app.session.intent.put(Switch("scenario", "joint-gyro"))
        assert wait_for(lambda: app.session.scenario.name == "joint-gyro", 30)
        assert wait_for(lambda: presenter.uuid_of("Which trail?") is not None)
        presenter.set_gui(presenter.uuid_of("Which trail?"), True)
        assert wait_for(lambda: any("follows no path" in n for n in notices(presenter)))
        assert app.classroom.shared.quiz.state().question is None
    finally:
        presenter.close()


def test_one_device_votes_once_whatever_its_tabs_and_reconnects(app):
    from test_classroom import new_device

    presenter = present(app)
    phone = new_device()
    tab1, tab2, other = connect(app, phone), connect(app, phone), connect(app)
    try:
        question = lesson_for(app.session.scenario.name).questions[0]
        right = f"{question.correct + 1}. {question.answers[question.correct]}"
        assert wait_for(lambda: presenter.uuid_of("Ask the class") is not None)
        presenter.set_gui(presenter.uuid_of("Ask the class"), True)
        assert wait_for(lambda: tab1.uuid_of(right) and tab2.uuid_of(right))
        quiz: Quiz = app.classroom.shared.quiz
        tab1.set_gui(tab1.uuid_of(right), True)
        assert wait_for(lambda: sum(quiz.state().tally) == 1)
        tab2.set_gui(tab2.uuid_of(right), True)  # the same phone's other tab
        assert wait_for(lambda: any("voted already" in n for n in notices(tab2)))
        tally = app.classroom.panels[presenter.client_id].quiz.tally
        assert wait_for(lambda: "1 of 2 viewers voted" in tally.content)  # two devices watch
        # vote, leave, come back, vote again: still one vote, and it is shown as the phone's
        tab1.close()
        tab2.close()
        again = connect(app, phone)
        assert wait_for(lambda: again.uuid_of(right) is not None)
        yours = f"Your vote: **{question.answers[question.correct]}**"
        assert wait_for(lambda: any(yours in str(m.get("updates") or m.get("props"))
                                    for m in again.messages()))  # fmt: skip
        again.set_gui(again.uuid_of(right), True)
        assert wait_for(lambda: any("voted already" in n for n in notices(again)))
        assert sum(quiz.state().tally) == 1
        other.set_gui(other.uuid_of(right), True)  # another device: counted
        assert wait_for(lambda: sum(quiz.state().tally) == 2)
        assert wait_for(lambda: "2 of 2 viewers voted" in tally.content)
        again.close()
    finally:
        for c in (presenter, other):
            c.close()
