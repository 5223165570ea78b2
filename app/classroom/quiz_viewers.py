"""Each viewer's question folder: the question, its answers as buttons, then the answer.

When a presenter asks a question, every viewer gets a client-scoped "Question" folder at
the top of its panel: the question and one button per answer, registered with the inbound
gate for that viewer alone (another client's press of those uuids is dropped). A press
votes (:meth:`app.classroom.quiz.Quiz.vote`); the reply, counted or refused, goes to that viewer
only, and the buttons grey out. After the reveal the folder shows the right answer, whether
the viewer had it, and the tally. Presenters (the projector among them) see the tally live
in their "Class" folder, the right answer marked once revealed.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Collection, Iterable
from typing import Any

import viser

from ..wire.controls import Controls
from ..wire.devices import device_of, local_tab
from ..wire.inbound import Gate
from .quiz import Quiz, QuizState, tally_text

AWAY = "It is about the **class run**: *Back to class* shows it, and any curves it draws."
"""Told to a viewer in their own sandbox while a question is open."""


@dataclasses.dataclass
class _Shown:
    serial: int
    folder: Any
    text: Any
    buttons: list[Any]
    shown_text: str = ""


class QuizViewers:
    """The viewers' question folders for one :class:`~app.classroom.quiz.Quiz`.

    Args:
        server: The viser server.
        gate: Where each viewer's answer buttons are registered for that viewer.
        quiz: The class's question.

    """

    def __init__(self, server: viser.ViserServer, gate: Gate, quiz: Quiz):
        self.server, self.gate, self.quiz = server, gate, quiz
        self._shown: dict[int, _Shown] = {}
        self._lock = threading.Lock()

    def sync(
        self,
        viewers: Iterable[viser.ClientHandle],
        viewer_count: int,
        in_sandbox: Collection[int] = (),
    ) -> None:
        """Bring every viewer's folder to the quiz's state.

        Args:
            viewers: Who answers (every client but the presenters).
            viewer_count: How many that is (the tally's denominator).
            in_sandbox: Of them, those watching their own run, who are told the question is
                about the class's (its curves are not drawn over their sandbox).

        """
        state = self.quiz.state()
        here = {client.client_id: client for client in viewers}
        with self._lock:
            for cid in [c for c in self._shown if c not in here]:
                self._drop(cid)
            for cid, client in here.items():
                shown = self._shown.get(cid)
                if state.question is None or (shown and shown.serial != state.serial):
                    self._drop(cid)
                    shown = None
                if state.question is not None and shown is None:
                    shown = self._shown[cid] = self._build(client, state)
                if shown is not None:
                    self._update(cid, shown, state, viewer_count, cid in in_sandbox)

    def forget(self, client_id: int) -> None:
        """A client left, or became a presenter: its folder goes."""
        with self._lock:
            self._drop(client_id)

    # ------------------------------------------------------------------ inside
    def _build(self, client: viser.ClientHandle, state: QuizState) -> _Shown:
        assert state.question is not None
        gui, owner = client.gui, client.client_id
        folder = gui.add_folder("Question", order=-1000.0, expand_by_default=True)
        with folder:
            text = gui.add_markdown(f"**{state.question.text}**")
            buttons = []
            add = Controls(gui, self.gate, owner)
            for i, answer in enumerate(state.question.answers):
                label = f"{i + 1}. {answer}"
                buttons.append(add.button(label, self._voter(client, i), name=f"Answer {i + 1}"))
        return _Shown(state.serial, folder, text, buttons)

    def _voter(
        self, client: viser.ClientHandle, answer: int
    ) -> Callable[[viser.ClientHandle], None]:
        def vote(sender: viser.ClientHandle) -> None:
            if sender.client_id != client.client_id:
                return
            device = device_of(self.server, client.client_id)
            if device is None:  # it left meanwhile
                return
            refused = self.quiz.vote(device, answer)
            if refused is None:
                client.add_notification(
                    "Vote counted", "Wait for the reveal.", color="green", auto_close_seconds=3
                )
            else:
                client.add_notification(
                    "Not counted", refused, color="yellow", auto_close_seconds=5
                )

        return vote

    def _update(
        self, cid: int, shown: _Shown, state: QuizState, viewer_count: int, away: bool
    ) -> None:
        question = state.question
        assert question is not None
        cast = self.quiz.vote_of(device_of(self.server, cid) or local_tab(cid))
        lines = [f"**{question.text}**"]
        if state.revealed:
            lines.append(f"Answer: **{question.answers[question.correct]}**")
            if cast is not None:
                lines.append("You were right." if cast == question.correct else "Not this time.")
            lines.append(tally_text(state, viewer_count))
        elif cast is not None:
            lines.append(f"Your vote: **{question.answers[cast]}**. Wait for the reveal.")
        else:
            lines.append("Predict, then press your answer: one vote each.")
        if away:
            lines.append(AWAY)
        text = "\n\n".join(lines)
        if text != shown.shown_text:
            shown.text.content = text
            shown.shown_text = text
        closed = cast is not None or state.revealed
        for button in shown.buttons:
            if button.disabled != closed:
                button.disabled = closed

    def _drop(self, cid: int) -> None:
        shown = self._shown.pop(cid, None)
        if shown is not None:
            for button in shown.buttons:
                self.gate.unregister(button)
            shown.folder.remove()
