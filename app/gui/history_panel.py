"""A presenter's "History" folder: a timeline to scrub back through the run, and Fork here.

The slider says how far back to go, in seconds before the latest checkpoint (0: the
present), over the :data:`~app.live.history.KEEP_S` the history keeps: a fixed range the server
never moves while the run goes on, so a time being typed into its box is not overwritten.
Moving it pauses the run at the checkpoint at or before that time (arm, trails and plots
as they were then, :mod:`app.live.history`). *Fork here* (or Play, a drag, a
slider) goes on from that moment with the settings as they are now; the later history
and the later inputs on the tape are dropped. The line below says what the history holds
and its cap.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Literal

import viser

import gyrodemo as gd
from gyrodemo.demo_file import settings_of

from ..jobs.publish import MAX_SECONDS
from ..live.commands import Fork, Play, Scrub
from ..live.history import KEEP_S
from ..live.session import Session
from ..live.snapshot import Snapshot
from ..wire.controls import Controls
from ..wire.inbound import Gate
from .demo_panel import MIN_TAPE_S, demo_tape
from .replay_view import ReplayView


@dataclasses.dataclass
class HistoryControls:
    """One presenter's history handles."""

    timeline: Any
    fork: Any
    status: Any

    def sync(self, snap: Snapshot, put: Any) -> None:
        """Back at 0 once the run is live again; the history line; Fork's state."""
        if snap.scrubbed_t is None:
            put(self.timeline, 0.0)
        disabled = snap.scrubbed_t is None
        if self.fork.disabled != disabled:
            self.fork.disabled = disabled
        if self.status.content != snap.history_text:
            self.status.content = snap.history_text


def add_history_folder(
    gui: Any,
    session: Session,
    gate: Gate,
    owner: int | None,
    replay_view: ReplayView | None = None,
) -> tuple[Any, HistoryControls]:
    """Add the folder to the panel being built; its controls are registered for ``owner``.

    ``replay_view`` draws "Replay my motion with these gains" (None: no such button works).
    """
    controls = Controls(gui, gate, owner)

    def go_back(_client: viser.ClientHandle, seconds: float) -> None:
        end = session.latest().history_end
        session.intent.put(Scrub(max(0.0, end - float(seconds))))

    def fork_here(_client: viser.ClientHandle) -> None:
        # disabled while live, but a client may press a disabled button by its uuid
        if session.scrubbed_t is not None:
            session.intent.put(Fork())
            session.intent.set_paused(False)

    def again(client: viser.ClientHandle) -> None:
        if replay_view is None:
            return
        if not replay_view.busy.acquire(blocking=False):
            client.add_notification("One moment", "A replay is being prepared.", color="yellow")
            return
        try:
            replay_again(client)
        finally:
            replay_view.busy.release()

    def replay_again(client: viser.ClientHandle) -> None:
        assert replay_view is not None
        tape = demo_tape(session)
        if tape.duration_s < MIN_TAPE_S:
            client.add_notification("Nothing to replay", "Let the run go first.", color="yellow")
            return
        if tape.duration_s > MAX_SECONDS:
            client.add_notification(
                "Too long", f"Replays take runs of up to {MAX_SECONDS:g} s.", color="yellow"
            )
            return
        held = settings_of(session.scenario, tape.scenario)
        if not held:
            client.add_notification(
                "Same gains",
                "Change a gain first: the replay holds what the sliders say.",
                color="yellow",
            )
            return
        # both runs are simulated in the background first: seconds, more on a busy machine
        note = client.add_notification(
            "Preparing the replay",
            "Simulating the recorded motion with these gains, and as recorded…",
            loading=True,
            with_close_button=False,
        )
        try:
            summary = replay_view.show(tape, held)
        except gd.InvalidScenario as err:
            _settle(note, "Not replayed", str(err), "red")
            return
        except (TimeoutError, RuntimeError) as err:  # the worker timed out, or died
            _settle(note, "Not replayed", f"The background simulation failed: {err}", "red")
            return
        session.intent.put(Play(tape, held))
        _settle(note, "Replaying", summary.replace("**", ""), "green")

    with gui.add_folder("History", expand_by_default=False) as folder:
        timeline = controls.slider(
            "Go back (s)",
            0.0,
            KEEP_S,
            0.1,
            0.0,
            go_back,
            hint="Seconds back from the latest moment: see the run as it was then",
        )
        fork = controls.button(
            "Fork here",
            fork_here,
            disabled=True,
            hint="Go on from the moment shown, with the gains as they are",
        )
        status = gui.add_markdown("")
        controls.button(
            "Replay my motion with these gains",
            again,
            hint="The last run's drags and changes again, with the gains the sliders say now",
        )
    return folder, HistoryControls(timeline, fork, status)


def _settle(note: Any, title: str, body: str, color: Literal["green", "red"]) -> None:
    """Turn the "Preparing" notification into the outcome (one notification, not two)."""
    note.title, note.body = title, body
    note.loading, note.with_close_button, note.color = False, True, color
