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
import html
import math
import re
import threading
import time
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any

import viser

import gyrodemo as gd
from gyrodemo import ape, gains, orientations, paths
from gyrodemo.messages import quote
from gyrodemo.preset_changes import CHOICE_LABELS

from ..classroom.candidate_trails import CandidateTrails
from ..classroom.quiz import Quiz
from ..classroom.quiz_panel import QuizControls, add_open_question_folder, add_quiz_controls
from ..jobs.background import Background
from ..live import catalog
from ..live.commands import Reload, Reset, RestoreGoal, Step, Switch
from ..live.session import Session
from ..live.snapshot import Snapshot
from ..scene import Display
from ..wire.inbound import Gate
from ..wire.viser_compat import handle_uuid
from .demo_panel import add_demo_folder
from .explore_panel import ExploreControls, Explorer, add_explore_folder
from .history_panel import HistoryControls, add_history_folder
from .replay_view import ReplayView
from .views import PRESENTER_COLUMN_CSS

if TYPE_CHECKING:
    from viser._messages import HotkeyKey

SliderSpec = tuple[str, str, float, float, float]
"""(field, label, UI low, UI high, step): a setting's declared slider (``gd.SLIDERS``)."""


def declared_sliders(fields: Iterable[str], prefix: str = "") -> tuple[SliderSpec, ...]:
    """The sliders of ``fields`` as the settings declare them (labels after ``prefix``).

    The ends are the UI's; the valid range (``gd.PARAM_RANGES``) is the gate's and the
    library's. The presenter's panel and a student's sandbox both build theirs from here.
    """
    return tuple(
        (field, prefix + s.label, s.low, s.high, s.step)
        for field, s in ((field, gd.SLIDERS[field]) for field in fields)
    )


GAIN_SLIDERS = declared_sliders(("K_p", "C_d", "k_pg", "k_og", "lam", "gamma", "lam_o", "k_jg"))
PATH_SLIDERS = declared_sliders(name for name, p in paths.path_params().items() if p.slider)
"""Every registered path's sliders, from the parameters each path declares."""
PATH_FIELDS = frozenset(field for field, *_ in PATH_SLIDERS)
SCHEDULE_SLIDERS = declared_sliders(name for name, p in gains.gain_params().items() if p.slider)
"""Every registered k_p^g schedule's sliders, shown while that schedule is chosen."""
SCHEDULE_FIELDS = frozenset(field for field, *_ in SCHEDULE_SLIDERS)
SIM_SLIDERS = declared_sliders(("control_rate_hz", "velocity_noise"))
LABELS: dict[str, str] = {
    **{
        field: label
        for field, label, *_ in (*GAIN_SLIDERS, *SCHEDULE_SLIDERS, *PATH_SLIDERS, *SIM_SLIDERS)
    },
    **CHOICE_LABELS,
}
"""Each slider's and dropdown's scenario field and the label the student sees."""


def in_labels(message: str) -> str:
    """A library message in the panel's words.

    ``k_pg=-5 is out of range`` becomes ``-5 is out of range`` (the notice's title names
    the control), and a field named elsewhere in it gets its label, in quotes.
    """
    for field, label in LABELS.items():
        message = re.sub(rf"\b{re.escape(field)}=", "", message, count=1)
        message = re.sub(rf"\b{re.escape(field)}\b", f"“{label}”", message)
    return message


EXACT_LABEL = "Exact value"
EXACT_MAX_CHARS = 64
WORD_LABEL = "Word to write"
WORD_MAX_CHARS = 64
"""What the gate lets through; the path's own check then says what it writes (a-z, 12)."""


def parse_exact(text: str) -> tuple[str, float]:
    """Parse an "Exact value" entry, ``NAME = NUMBER``, to (scenario field, value).

    NAME is a scenario field (``k_pg``) or a slider's label (``k_p^g gyro pos``), any
    case; NUMBER is any finite float Python reads (``1000``, ``1e3``, ``2.5e1``).

    Raises:
        ValueError: Not of that form, an unknown name or not a finite number; the message
            says what is valid.

    """
    name, sep, number = text.rpartition("=")  # a label may hold "=" ("0=all")
    if not sep:
        raise ValueError("type NAME = NUMBER, e.g. k_pg = 1000")
    key = " ".join(name.split()).casefold()
    fields = {f.casefold(): f for f in LABELS} | {lb.casefold(): f for f, lb in LABELS.items()}
    if key not in fields:
        raise ValueError(f"{quote(name.strip())} is not a slider; use one of {', '.join(LABELS)}")
    try:
        value = float(number.strip())
    except ValueError:
        raise ValueError(f"{quote(number.strip())} is not a number (e.g. 1000 or 1e3)") from None
    if not math.isfinite(value):
        raise ValueError(f"{quote(number.strip())} is not a finite number")
    return fields[key], value


def shown_value(value: float | tuple[float, ...]) -> float:
    """A per-axis gain as one slider value: its largest entry."""
    return float(max(value)) if isinstance(value, tuple) else float(value)


def scaled(current: float | tuple[float, ...], value: float) -> float | tuple[float, ...]:
    """Apply a slider value to a gain: a per-axis tuple is scaled so its largest entry = value."""
    if not isinstance(current, tuple):
        return float(value)
    top = max(current)
    if top <= 0.0:
        return tuple(float(value) for _ in current)
    return tuple(c * float(value) / top for c in current)


def slider_range(field: str, lo: float, hi: float, value: float) -> tuple[float, float]:
    """UI range clipped to the library's valid range, widened to show ``value``."""
    plo, phi = gd.PARAM_RANGES[field]
    return max(plo, min(lo, value)), min(phi, max(hi, value))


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


PINNED_CSS = """<style>
.mantine-ScrollArea-viewport div[style*="overflow: hidden"]:has(.gd-status) {
  overflow: clip !important; }
div:has(> .gd-status) { position: sticky; top: 0; bottom: 0; z-index: 20;
  background: var(--mantine-color-body); box-shadow: 0 1px 0 rgba(0, 0, 0, 0.08); }
div:has(> .mantine-Slider-root [data-disabled]) > .mantine-NumberInput-root {
  visibility: hidden; }
@media (max-width: 36em) {
  .mantine-Paper-root[style*="position: fixed"][style*="width: 20em"],
  .mantine-Paper-root[style*="position: fixed"][style*="width: 20em"] div[style="width: 20em;"] {
    width: 100% !important; } }
</style>"""
"""Pins the status line in its panel (viser 1.1's DOM: each GUI element in a ``div`` of the
panel's scrolled column; a folder's ``overflow: hidden`` body made a scroll container
that held a sticky element still, ``clip`` clips the same without). Also hides the number
box beside a disabled slider: viser 1.1 disables the slider but leaves its box typeable
(a locked student's sandbox sliders; hidden, it is out of the Tab order too). And on a phone
(viser's mobile breakpoint, 36 em) the control sheet spans the screen's width: viser fixes it
at 20 em of its own type, right-aligned, which left a third of a 390-px screen beside it
empty and clipped presentation mode's larger type at the right edge."""


@dataclasses.dataclass
class Readout:
    """The server-scoped status line and scenario description every viewer sees.

    HTML with the class ``gd-readout``, which presentation mode enlarges per client; the
    status line also has ``gd-status``, by which :data:`PINNED_CSS` keeps it in view.
    """

    status: viser.GuiHtmlHandle
    description: viser.GuiHtmlHandle
    changes: viser.GuiHtmlHandle
    """What the run changed from its preset (hidden when nothing): for everyone."""
    pin: viser.GuiHtmlHandle | None = None
    """The style sheet that pins :attr:`status` (no box of its own)."""
    shown_scenario: str = ""
    shown_changes: str = ""

    @classmethod
    def build(cls, server: viser.ViserServer) -> Readout:
        """Add the readout at the top of the server's panel."""
        return cls(
            server.gui.add_html(_readout_html("t = 0.00 s", status=True)),
            server.gui.add_html(_readout_html("")),
            server.gui.add_html(_readout_html(""), visible=False),
            server.gui.add_html(PINNED_CSS, order=-1e6),
        )

    def show(self, snap: Snapshot, viewers: int | None) -> None:
        """Time, playback speed, real-time factor, state, viewers (a class); the scenario."""
        rtf = "–" if math.isnan(snap.rtf) else f"{snap.rtf:.2f}"
        if snap.rtf < 0.95:
            rtf += " <b>(falling behind)</b>"
        speed = "" if math.isnan(snap.playback) else f"speed ×{snap.playback:.2f} · "
        state = "paused" if snap.paused else "running"
        if snap.replay_in_s is not None and not snap.paused:
            state = f"settled, replay in {snap.replay_in_s:.1f} s"
        if snap.playing_demo and not snap.paused:
            state = "playing a demo (drag or change a gain to take over)"
        if snap.scrubbed_t is not None:
            state = f"back at t = {snap.scrubbed_t:.2f} s: <b>Fork here</b> or Play goes on from it"
        if snap.status == "diverged":
            state = "<b>diverged: press Reset</b>"
        if snap.compiling is not None:  # the run goes on uncompiled meanwhile
            state += f" · preparing fast kernels, {100 * snap.compiling:.0f} %"
        who = "" if viewers is None else f" · {viewers} viewer(s)"
        warn = "<br>⚠️ <b>goal out of reach</b>" if not snap.reachable else ""
        content = _readout_html(
            f"t = <b>{snap.t:.2f} s</b> · {speed}keeping up ×{rtf} · {state}{who}{warn}",
            status=True,
        )
        if self.status.content != content:
            self.status.content = content
        sc = snap.scenario
        if sc.name != self.shown_scenario:
            self.shown_scenario = sc.name
            text = html.escape(sc.description or sc.name)
            self.description.content = _readout_html(
                f"<i>{text}</i><br>{html.escape(snap.robot.description)}"
            )
        changed = catalog.changed_from_preset(sc)
        if changed != self.shown_changes:
            self.shown_changes = changed
            self.changes.content = _readout_html(changed_html(changed))
            self.changes.visible = bool(changed)


def changed_html(changed: str) -> str:
    """The "changed from the preset" line as the readout and the panel show it."""
    return f"⚠️ <b>Changed from the preset:</b> {html.escape(changed)}" if changed else ""


def _readout_html(inner: str, status: bool = False) -> str:
    style = "font-size:15px;margin:2px 0 6px 0;padding:0 0.6em"
    classes = "gd-readout gd-status" if status else "gd-readout"
    return f'<div class="{classes}" style="{style}">{inner}</div>'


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

    def _refuse(self, event: viser.GuiEvent, err: Exception, handle: Any, old: Any) -> None:
        """A value the gate let through that the scenario does not take: put it back.

        The notice goes to the sender only, rate-limited by the gate.
        """
        _show(handle, old)
        if event.client is not None:
            self.gate.tell(event.client.client_id, handle.label, in_labels(str(err)))

    def _bind(
        self, handle: Any, make_changes: Callable[[Any], dict[str, Any]], current: Callable[[], Any]
    ) -> None:
        @handle.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is None:
                return
            self._touch(handle)
            # viser runs callbacks on a thread pool, in any order: read the value and
            # propose it under one lock, so whichever callback runs last proposes the
            # latest value (reading first and proposing later let an older value win)
            with self._propose_lock:
                try:
                    self.session.propose(**make_changes(handle.value))
                except Exception as err:  # noqa: BLE001 - refuse anything, never raise
                    self._refuse(event, err, handle, current())

    def _add_slider(self, field: str, label: str, lo: float, hi: float, step: float) -> None:
        sc = self.session.scenario
        value = shown_value(sc.value(field))
        lo, hi = slider_range(field, lo, hi, value)
        h = self.gui.add_slider(label, min=lo, max=hi, step=step, initial_value=value)
        # the library's range, not the UI's
        self.gate.number(h, label, *gd.PARAM_RANGES[field], owner=self.owner)
        self.sliders[field] = h
        self._bind(
            h,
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
        _show(handle, value)

    def sync(self, snap: Snapshot, viewers: int = 0) -> None:
        """Show the class's truth; programmatic, so no intent is written."""
        try:
            sc = self._pending_scenario()
        except ValueError:
            sc = snap.scenario
        own = _declared_names(sc)
        if self.word is not None and self.write is not None:
            writes = "text" in own
            if self.word.visible != writes:
                self.word.visible = self.write.visible = writes
            word = str(sc.value("text")) if writes else ""
            if writes and word != self._word_shown:
                self._word_shown = word
                _show(self.word, word)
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
        self._put(dd["scenario"], _title_in(entries, sc.name))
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


def _title_in(entries: tuple[tuple[str, str], ...], name: str) -> str:
    """The menu title of scenario ``name``."""
    return next(title for title, entry in entries if entry == name)


def _show(handle: Any, value: object) -> None:
    """Set a handle's value from the server (viser's typing hides the ``value`` setter)."""
    handle.value = value


def _change_of(key: str) -> Callable[[Any], dict[str, Any]]:
    """A control's value as the scenario change it proposes."""
    return lambda value: {key: value}


def _current_of(session: Session, key: str) -> Callable[[], Any]:
    """The running scenario's value of ``key`` (what a refused control snaps back to)."""
    return lambda: getattr(session.scenario, key)


DISPLAY_TOGGLES = (
    ("ghost", "Ghost arm (k^g = 0)"),
    ("trails", "Trails"),
    ("path", "Desired path"),
    ("field", "Field arrows v̄"),
    ("forces", "Force arrows at EEF"),
)


def make_panel(
    gui: Any,
    session: Session,
    gate: Gate,
    shared: Shared,
    owner: int | None = None,
    classroom: bool = False,
) -> Panel:
    """Build every folder of a presenter's panel and wire its callbacks to ``session``.

    Every input is registered with ``gate`` for ``owner``, which checks each value before
    viser applies it: a control that is not registered takes no input at all.

    Args:
        gui: ``client.gui`` of the presenter (or ``server.gui``).
        session: The class run.
        gate: The inbound gate.
        shared: The class's display toggles and lock.
        owner: The presenter's client id (None for a server-scoped panel).
        classroom: Add the "Class" folder (viewer count, lock).

    """
    panel = Panel(gui, session, gate, shared, owner)
    sc = session.scenario
    panel.others.append(gui.add_html(PRESENTER_COLUMN_CSS, order=-1e6))
    if classroom:
        live = add_open_question_folder(gui)
        panel.others.append(live)
        with gui.add_folder("Class", expand_by_default=True) as folder:
            panel.folders.append(folder)
            panel.viewers = gui.add_markdown("")
            panel.lock = gui.add_checkbox(
                "Lock class",
                initial_value=shared.locked,
                hint="Pause and hide students' own experiments until unlocked",
            )
            gate.toggle(panel.lock, "Lock class", owner=owner)

            @panel.lock.on_update
            def _(event: viser.GuiEvent) -> None:
                assert panel.lock is not None
                if event.client is not None:
                    panel._touch(panel.lock)
                    shared.locked = bool(panel.lock.value)

            back = gui.add_button("Bring everyone back", hint="End every student's own run")
            gate.button(back, "Bring everyone back", owner=owner)

            @back.on_click
            def _(event: viser.GuiEvent) -> None:
                if event.client is not None:
                    shared.bring_back()

            send = gui.add_button(
                "Send my setup to everyone", hint="Restart every student's run from this one"
            )
            gate.button(send, "Send my setup to everyone", owner=owner)

            @send.on_click
            def _(event: viser.GuiEvent) -> None:
                if event.client is not None:
                    shared.send_setup()

            background = shared.explorer.background if shared.explorer is not None else None
            panel.quiz = add_quiz_controls(
                gui, session, gate, shared.quiz, owner, live, shared.trails, background
            )

    with gui.add_folder("Scenario & robot") as folder:
        panel.folders.append(folder)
        entries = catalog.menu_for(sc)
        dd_sc = gui.add_dropdown(
            "Scenario",
            [title for title, _ in entries],
            initial_value=_title_in(entries, sc.name),
            hint="In the thesis's order; the ghost arm runs each one's k^g = 0 twin",
        )
        dd_robot = gui.add_dropdown("Robot", gd.robot_names(), initial_value=sc.robot)
        panel.dropdowns.update(scenario=dd_sc, robot=dd_robot)
        gate.choice(dd_sc, "Scenario", owner=owner)
        gate.choice(dd_robot, "Robot", owner=owner)

        @dd_sc.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is not None:  # even to the current one: it cancels a held switch
                panel._touch(dd_sc)
                # the gate let through only a title on offer; the scenario it names
                running = session.scenario
                name = dict(catalog.menu_for(running)).get(dd_sc.value, running.name)
                session.intent.put(Switch("scenario", name))

        @dd_robot.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is not None:
                panel._touch(dd_robot)
                session.intent.put(Switch("robot", dd_robot.value))

    _simulation_folder(panel)
    with gui.add_folder("Gains", expand_by_default=True) as folder:
        panel.folders.append(folder)
        panel.changed = gui.add_html("", visible=False)
        for spec in GAIN_SLIDERS:
            panel._add_slider(*spec)
        for key, options in (
            ("ape", ape.ape_kinds()),
            ("orientation", orientations.modes_for(planar=session.robot.planar)),
            ("orientation_ape", ape.ape_kinds()),
            ("path", paths.path_kinds()),
            ("k_pg_mode", gains.gain_kinds()),
        ):
            label = CHOICE_LABELS[key]
            h = gui.add_dropdown(label, options, initial_value=getattr(sc, key))
            gate.choice(h, label, owner=owner)
            panel.dropdowns[key] = h
            panel._bind(h, _change_of(key), _current_of(session, key))
        for spec in (*SCHEDULE_SLIDERS, *PATH_SLIDERS):
            panel._add_slider(*spec)
        _exact_value_box(panel)
        _word_box(panel)
    with gui.add_folder("Display") as folder:
        panel.folders.append(folder)
        for key, label in DISPLAY_TOGGLES:
            h = gui.add_checkbox(label, initial_value=getattr(shared.display, key))
            panel.toggles[key] = h
            gate.toggle(h, label, owner=owner)
            h.on_update(_display_setter(panel, key, h))
        gui.add_markdown(
            "Arrows: **black** velocity · **green** APE · **purple** damping · "
            "**red** gyroscopic. Trail: green on the path → red off it."
        )
    folder, panel.history = add_history_folder(gui, session, gate, owner, shared.replay_view)
    panel.folders.append(folder)
    if shared.explorer is not None:
        folder, panel.explore = add_explore_folder(gui, session, gate, owner, shared.explorer)
        panel.folders.append(folder)
    background = shared.explorer.background if shared.explorer is not None else Background()
    panel.folders.append(add_demo_folder(gui, session, gate, owner, background))
    return panel


def _exact_value_box(panel: Panel) -> None:
    """A text field the server parses: exact and large values a slider's box mangles."""
    box = panel.gui.add_text(
        EXACT_LABEL,
        initial_value="",
        hint="NAME = NUMBER, e.g. k_pg = 1000 or rho = 2.5e1 (a slider's box reads 1e9 as 19)",
    )
    panel.gate.text(box, EXACT_LABEL, EXACT_MAX_CHARS, owner=panel.owner)

    @box.on_update
    def _(event: viser.GuiEvent) -> None:
        text = box.value
        if event.client is None or not text.strip():
            return
        with panel._propose_lock:
            try:
                field, value = parse_exact(text)
                current = panel._pending_value(field)
                panel.session.propose(**{field: scaled(current, value)})
            except Exception as err:  # noqa: BLE001 - refuse anything, never raise
                panel.gate.tell(event.client.client_id, EXACT_LABEL, in_labels(str(err)))
                return  # the text stays, so it can be corrected
        _show(box, "")  # applied: the slider shows the value (widened to it)


def _word_box(panel: Panel) -> None:
    """The word of a writing path: typed in a box, written when **Write it** is pressed.

    A button rather than the box's own updates, which arrive as the presenter types: "h",
    "he", "hel" would each restart the writing.
    """
    sc = panel.session.scenario
    writes = "text" in _declared_names(sc)
    box = panel.gui.add_text(
        WORD_LABEL,
        initial_value=str(sc.value("text")) if writes else "",
        hint="lower-case a-z and spaces, up to 12 characters, then Write it",
        visible=writes,
    )
    panel.gate.text(box, WORD_LABEL, WORD_MAX_CHARS, owner=panel.owner)
    panel._word_shown = str(box.value)
    button = panel.gui.add_button("Write it", visible=writes)
    panel.gate.button(button, "Write it", owner=panel.owner)
    panel.word, panel.write = box, button

    @box.on_update
    def _(event: viser.GuiEvent) -> None:
        if event.client is not None:
            panel._touch(box)  # hold the class's word off the box while it is typed in

    @button.on_click
    def _(event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        panel._touch(box)
        with panel._propose_lock:
            try:
                panel.session.propose(text=box.value)
            except Exception as err:  # noqa: BLE001 - refuse anything, never raise
                panel.gate.tell(event.client.client_id, WORD_LABEL, in_labels(str(err)))


def _declared_names(sc: gd.Scenario) -> set[str]:
    """The flat names the scenario's path and gain schedule declare."""
    names = {p.name for p in paths.path_type(sc.path).params_declared}
    return names | {p.name for p in gains.gain_schedule(sc.k_pg_mode).params_declared}


def _run(action: Callable[[], None]) -> Callable[[Any], None]:
    """A click or shortcut callback that runs ``action`` (the event says nothing more)."""
    return lambda _event: action()


def _display_setter(panel: Panel, key: str, handle: Any) -> Callable[[viser.GuiEvent], None]:
    """A display toggle's callback: the class's display changes for every presenter."""

    def on_update(event: viser.GuiEvent) -> None:
        if event.client is None:
            return
        panel._touch(handle)
        on = bool(handle.value)
        panel.shared.display = dataclasses.replace(panel.shared.display, **{key: on})
        if key == "field":
            panel.session.intent.set_want_field(on)

    return on_update


def _simulation_folder(panel: Panel) -> None:
    gui, session, gate, owner = panel.gui, panel.session, panel.gate, panel.owner
    with gui.add_folder("Simulation") as folder:
        panel.folders.append(folder)
        panel.play = gui.add_button("Pause")
        step = gui.add_button("Step 10 ms")
        reset = gui.add_button("Reset", hint="Both arms back to the start; the goal stays")
        reset_goal = gui.add_button(
            "Reset goal", hint="Put the goal back where the scenario puts it (undo drags)"
        )
        reload = gui.add_button(
            "Reload preset", hint="The whole scenario as shipped: gains, goal, start"
        )
        slowmo = gui.add_slider(
            "Slow motion ×", min=0.05, max=1.0, step=0.05, initial_value=session.intent.slowmo
        )
        panel.slowmo = slowmo
        for spec in SIM_SLIDERS:
            panel._add_slider(*spec)
        panel.toggles_friction = gui.add_checkbox(
            "Friction", initial_value=shown_value(session.scenario.coulomb) > 0.0
        )
        panel.loop = gui.add_checkbox(
            "Loop",
            initial_value=session.intent.loop,
            hint="Replay from the start once both arms have settled (a demo that keeps going)",
        )
    gate.button(panel.play, "Play/Pause", owner=owner)
    gate.button(step, "Step 10 ms", owner=owner)
    gate.button(reset, "Reset", owner=owner)
    gate.button(reset_goal, "Reset goal", owner=owner)
    gate.button(reload, "Reload preset", owner=owner)
    gate.number(slowmo, "Slow motion ×", 0.05, 1.0, owner=owner)
    gate.toggle(panel.toggles_friction, "Friction", owner=owner)
    gate.toggle(panel.loop, "Loop", owner=owner)

    def play_pause() -> None:
        session.intent.set_paused(not session.intent.paused)

    def step_once() -> None:
        session.intent.set_paused(True)
        session.intent.put(Step(max(1, round(0.01 / session.sim.dt))))

    actions: tuple[tuple[Any, str, HotkeyKey | None, Callable[[], None]], ...] = (
        (panel.play, "Play / pause", "space", play_pause),
        (step, "Step 10 ms", "S", step_once),
        (reset, "Reset", "R", lambda: session.intent.put(Reset())),
        (reset_goal, "Reset goal", "G", lambda: session.intent.put(RestoreGoal())),
        (reload, "Reload preset", None, lambda: session.intent.put(Reload())),
    )
    for button, label, key, action in actions:
        button.on_click(_run(action))
        if key is not None:
            command = gui.add_command(label, hotkey=key, description=button.hint)
            gate.command(command, label, owner=owner)
            command.on_trigger(_run(action))
            panel.commands.append(command)

    @panel.loop.on_update
    def _(event: viser.GuiEvent) -> None:
        assert panel.loop is not None
        if event.client is not None:
            panel._touch(panel.loop)
            session.intent.set_loop(panel.loop.value)

    @slowmo.on_update
    def _(event: viser.GuiEvent) -> None:
        if event.client is not None:
            panel._touch(slowmo)
            session.intent.set_slowmo(slowmo.value)

    def friction(on: bool) -> dict[str, Any]:
        preset = session.preset.coulomb
        return {"coulomb": (preset if shown_value(preset) > 0 else 0.05) if on else 0.0}

    panel._bind(
        panel.toggles_friction, friction, lambda: shown_value(session.scenario.coulomb) > 0.0
    )
