"""The presenter's panel (scenario and robot, simulation, gains, display) and the readout.

A :class:`Panel` is built on one GUI scope: a presenter's own (``client.gui``), so only
that client sees and drives it, or the server's. Every input is registered with the
inbound gate for its owner, so no other client can drive it. Several presenters' panels
agree because :meth:`Panel.sync` shows the truth (the running scenario with its pending
changes, the intent, the class's :class:`Shared` state) a few times a second, sending only
values that differ, and leaving alone a control its own presenter touched just now.

Callbacks only validate and write intent (:class:`app.live.session.Session.propose` and
``session.intent``). A value the library refuses is answered with a notification to the
client that sent it and the control snaps back; nothing reaches the session thread.
Programmatic updates (``event.client is None``: the panel syncing itself) are ignored, so
syncing never loops back into intent.

The :class:`Readout` (time, real-time factor, state, viewers, the scenario's description)
is server-scoped: every viewer sees it. Its status line is pinned (:data:`PINNED_CSS`): it
stays in view however far the panel is scrolled.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

import viser

import gyrodemo as gd
from gyrodemo import gains, orientations, paths

from ..classroom.candidate_trails import CandidateTrails
from ..classroom.quiz import Quiz
from ..classroom.quiz_panel import QuizControls
from ..live import catalog
from ..live.session import Session
from ..live.snapshot import Snapshot
from ..scene import Display
from ..wire.controls import Controls, OnChange
from ..wire.inbound import Gate
from ..wire.viser_compat import handle_uuid
from .explore_panel import ExploreControls, Explorer
from .history_panel import HistoryControls
from .readout import changed_html
from .replay_view import ReplayView
from .setting_controls import (
    PATH_FIELDS,
    SCHEDULE_FIELDS,
    in_labels,
    scaled,
    shown_value,
    slider_range,
)

T = TypeVar("T")

TOUCH_HOLD_S = 1.0
"""A control its presenter changed this recently is not overwritten by a sync."""


@dataclasses.dataclass
class Shared:
    """What every presenter's panel shows alike besides the scenario and the intent."""

    display: Display = dataclasses.field(default_factory=Display)
    locked: bool = False
    """The "lock class" switch: later parts (sandboxes, quiz) respect it."""
    quiz: Quiz = dataclasses.field(default_factory=Quiz)
    """The class's open question and its votes."""
    trails: CandidateTrails | None = None
    """Draws a trail question's candidates (set by the classroom)."""
    replay_view: ReplayView | None = None
    """Draws a replay with other gains beside the recorded run (set by the classroom)."""
    explorer: Explorer | None = None
    """The class's gain map and its background workers (set by the classroom)."""
    bring_back: Callable[[], None] = lambda: None
    """End every student's own experiment (set by the classroom)."""
    send_setup: Callable[[], None] = lambda: None
    """Re-fork every student's experiment from the class run (set by the classroom)."""


@dataclasses.dataclass
class Panel:
    """Every handle of one presenter's panel, by name.

    Args:
        gui: The GUI scope it lives in (``client.gui`` of its presenter, or ``server.gui``).
        session: The class run it drives.
        gate: The inbound gate; each input is registered for ``owner``.
        shared: The class's display toggles and lock, shared by every presenter.
        owner: The presenter's client id (None: the server-scoped panel, any client).

    """

    gui: Any
    session: Session
    gate: Gate
    shared: Shared
    owner: int | None = None
    sliders: dict[str, viser.GuiSliderHandle] = dataclasses.field(default_factory=dict)
    dropdowns: dict[str, viser.GuiDropdownHandle] = dataclasses.field(default_factory=dict)
    toggles: dict[str, viser.GuiCheckboxHandle] = dataclasses.field(default_factory=dict)
    play: viser.GuiButtonHandle | None = None
    slowmo: viser.GuiSliderHandle | None = None
    toggles_friction: viser.GuiCheckboxHandle | None = None
    loop: viser.GuiCheckboxHandle | None = None
    lock: viser.GuiCheckboxHandle | None = None
    word: viser.GuiTextHandle | None = None
    """The word a writing path writes (shown while the path is one)."""
    write: viser.GuiButtonHandle | None = None
    """Writes the word typed in :attr:`word`."""
    _word_shown: str = ""
    """The class's word the box last showed: a draft being typed stays until it changes."""
    viewers: viser.GuiMarkdownHandle | None = None
    changed: viser.GuiHtmlHandle | None = None
    """What the run changed from its preset, atop Gains (hidden when nothing)."""
    quiz: QuizControls | None = None
    """The quiz controls of the "Class" folder (classroom only)."""
    history: HistoryControls | None = None
    """The timeline and Fork here."""
    explore: ExploreControls | None = None
    """The gain map's progress and picture."""
    folders: list[Any] = dataclasses.field(default_factory=list)
    commands: list[Any] = dataclasses.field(default_factory=list)
    """Keyboard shortcuts (viser's command palette entries)."""
    others: list[Any] = dataclasses.field(default_factory=list)
    """What else the panel added at its top level (its style sheet, the open question's
    folder, which shows and hides itself and so is not among :attr:`folders`)."""
    _touched: dict[str, float] = dataclasses.field(default_factory=dict)
    _propose_lock: threading.Lock = dataclasses.field(default_factory=threading.Lock)
    controls: Controls = dataclasses.field(init=False)
    """Adds the panel's controls, gated for :attr:`owner` and touched on input."""

    def __post_init__(self) -> None:
        self.controls = Controls(self.gui, self.gate, self.owner, touch=self._touch)

    def remove(self) -> None:
        """Take the panel off its presenter's screen."""
        for handle in (*self.folders, *self.commands, *self.others):
            handle.remove()
        self.folders.clear()
        self.commands.clear()
        self.others.clear()

    # ------------------------------------------------------------------ changes
    def _touch(self, handle: Any) -> None:
        self._touched[handle_uuid(handle)] = time.monotonic()

    def _refuse(self, client: viser.ClientHandle, err: Exception, handle: Any, old: Any) -> None:
        """A value the gate let through that the scenario does not take: put it back.

        The notice goes to the sender only, rate-limited by the gate.
        """
        set_shown(handle, old)
        self.gate.tell(client.client_id, handle.label, in_labels(str(err)))

    def _proposing(
        self,
        add: Callable[[OnChange[Any]], T],
        make_changes: Callable[[Any], dict[str, Any]],
        current: Callable[[], Any],
    ) -> T:
        """Add a control with ``add(on_change)`` whose changes are proposed to the run.

        A change the library refuses snaps the control back to ``current()`` and tells
        its sender why.
        """

        def on_change(client: viser.ClientHandle, _value: Any) -> None:
            # viser runs callbacks on a thread pool, in any order: read the value and
            # propose it under one lock, so whichever callback runs last proposes the
            # latest value (reading first and proposing later let an older value win)
            with self._propose_lock:
                try:
                    self.session.propose(**make_changes(handle.value))
                except Exception as err:  # noqa: BLE001 - refuse anything, never raise
                    self._refuse(client, err, handle, current())

        handle: Any = add(on_change)
        return handle

    def _add_slider(self, field: str, label: str, lo: float, hi: float, step: float) -> None:
        value = shown_value(self.session.scenario.value(field))
        lo, hi = slider_range(field, lo, hi, value)
        valid = gd.PARAM_RANGES[field]  # the library's range, not the UI's
        self.sliders[field] = self._proposing(
            lambda on: self.controls.slider(label, lo, hi, step, value, on, valid=valid),
            lambda v: {field: scaled(self._pending_value(field), v)},
            lambda: shown_value(self.session.scenario.value(field)),
        )

    def _pending_scenario(self) -> gd.Scenario:
        return gd.with_changes(self.session.scenario, **self.session.intent.pending_changes())

    def _pending_value(self, field: str) -> Any:
        """A setting's value with the changes queued (one lookup, no new scenario)."""
        pending = self.session.intent.pending_changes()
        return pending[field] if field in pending else self.session.scenario.value(field)

    # ------------------------------------------------------------------ sync
    def _put(self, handle: Any, value: object) -> None:
        """Show ``value`` unless it is shown already or the presenter is at this control."""
        if handle.value == value:
            return
        uuid = handle_uuid(handle)
        # the gate's stamp comes first: viser applies a value before the callback runs
        touched = max(self._touched.get(uuid, -1e9), self.gate.input_at(self.owner, uuid))
        if time.monotonic() - touched < TOUCH_HOLD_S:
            return
        set_shown(handle, value)

    def sync(self, snap: Snapshot, viewers: int = 0) -> None:
        """Show the class's truth; programmatic, so no intent is written."""
        try:
            sc = self._pending_scenario()
        except ValueError:
            sc = snap.scenario
        own = declared_names(sc)
        if self.word is not None and self.write is not None:
            writes = "text" in own
            if self.word.visible != writes:
                self.word.visible = self.write.visible = writes
            word = str(sc.value("text")) if writes else ""
            if writes and word != self._word_shown:
                self._word_shown = word
                set_shown(self.word, word)
        for field, h in self.sliders.items():
            if field in PATH_FIELDS or field in SCHEDULE_FIELDS:
                visible = field in own
                if h.visible != visible:
                    h.visible = visible
            value = shown_value(sc.value(field))
            if value > h.max:
                h.max = value
            if value < h.min:
                h.min = value
            self._put(h, value)
        dd = self.dropdowns
        entries = catalog.menu_for(sc)
        options = tuple(title for title, _ in entries)
        if tuple(dd["scenario"].options) != options:
            dd["scenario"].options = options
        self._put(dd["scenario"], title_in(entries, sc.name))
        self._put(dd["robot"], sc.robot)
        orient = orientations.modes_for(planar=snap.robot.planar)
        if tuple(dd["orientation"].options) != orient:
            dd["orientation"].options = orient
        for key in ("ape", "orientation", "orientation_ape", "path", "k_pg_mode"):
            self._put(dd[key], getattr(sc, key))
        assert self.toggles_friction is not None and self.loop is not None
        self._put(self.toggles_friction, shown_value(sc.coulomb) > 0.0)
        self._put(self.loop, self.session.intent.loop)
        if self.slowmo is not None:
            self._put(self.slowmo, round(self.session.intent.slowmo, 2))
        for key, toggle in self.toggles.items():
            self._put(toggle, getattr(self.shared.display, key))
        if self.lock is not None:
            self._put(self.lock, self.shared.locked)
        if self.play is not None:
            label = "Play" if snap.paused else "Pause"
            if self.play.label != label:
                self.play.label = label
        if self.changed is not None:
            line = catalog.changed_from_preset(snap.scenario)
            content = changed_html(line) + (" <i>Reload preset</i> undoes it." if line else "")
            if self.changed.content != content:
                self.changed.content = content
                self.changed.visible = bool(line)
        if self.viewers is not None:
            text = f"**{viewers}** viewer(s) connected"
            if self.viewers.content != text:
                self.viewers.content = text
        if self.quiz is not None:
            self.quiz.sync(viewers)
        if self.history is not None:
            self.history.sync(snap, self._put)
        if self.explore is not None:
            self.explore.sync()


def title_in(entries: tuple[tuple[str, str], ...], name: str) -> str:
    """The menu title of scenario ``name``."""
    return next(title for title, entry in entries if entry == name)


def set_shown(handle: Any, value: object) -> None:
    """Set a handle's value from the server (viser's typing hides the ``value`` setter)."""
    handle.value = value


def declared_names(sc: gd.Scenario) -> set[str]:
    """The flat names the scenario's path and gain schedule declare."""
    names = {p.name for p in paths.path_type(sc.path).params_declared}
    return names | {p.name for p in gains.gain_schedule(sc.k_pg_mode).params_declared}
