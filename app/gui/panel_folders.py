"""The presenter's panel built: each folder, and each control bound to the class run.

The folders: class, scenario and robot, simulation, gains, display, history, explore and
demo.
Every control is added through :class:`app.wire.controls.Controls`, which registers it with
the inbound gate for the presenter and binds its callback in one call; a callback only
validates and writes intent (:meth:`app.live.session.Session.propose`, ``session.intent``).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import viser

import gyrodemo as gd
from gyrodemo import ape, gains, orientations, paths
from gyrodemo.preset_changes import CHOICE_LABELS

from ..classroom.quiz_panel import add_open_question_folder, add_quiz_controls
from ..jobs.background import Background
from ..live import catalog
from ..live.commands import Reload, Reset, RestoreGoal, Step, Switch
from ..live.session import Session
from ..wire.controls import OnChange
from ..wire.inbound import Gate
from .demo_panel import add_demo_folder
from .explore_panel import add_explore_folder
from .history_panel import add_history_folder
from .panel import Panel, Shared, declared_names, set_shown, title_in
from .setting_controls import (
    EXACT_LABEL,
    EXACT_MAX_CHARS,
    GAIN_SLIDERS,
    PATH_SLIDERS,
    SCHEDULE_SLIDERS,
    SIM_SLIDERS,
    WORD_LABEL,
    WORD_MAX_CHARS,
    in_labels,
    parse_exact,
    scaled,
    shown_value,
)
from .styles import PRESENTER_COLUMN_CSS

if TYPE_CHECKING:
    from viser._messages import HotkeyKey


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
    controls = panel.controls
    sc = session.scenario
    panel.others.append(gui.add_html(PRESENTER_COLUMN_CSS, order=-1e6))
    if classroom:
        live = add_open_question_folder(gui)
        panel.others.append(live)
        with gui.add_folder("Class", expand_by_default=True) as folder:
            panel.folders.append(folder)
            panel.viewers = gui.add_markdown("")

            def lock(_client: viser.ClientHandle, on: bool) -> None:
                shared.locked = bool(on)

            panel.lock = controls.checkbox(
                "Lock class",
                shared.locked,
                lock,
                hint="Pause and hide students' own experiments until unlocked",
            )
            controls.button(
                "Bring everyone back",
                lambda _client: shared.bring_back(),
                hint="End every student's own run",
            )
            controls.button(
                "Send my setup to everyone",
                lambda _client: shared.send_setup(),
                hint="Restart every student's run from this one",
            )
            background = shared.explorer.background if shared.explorer is not None else None
            panel.quiz = add_quiz_controls(
                gui, session, gate, shared.quiz, owner, live, shared.trails, background
            )

    with gui.add_folder("Scenario & robot") as folder:
        panel.folders.append(folder)
        entries = catalog.menu_for(sc)

        def switch_scenario(_client: viser.ClientHandle, title: str) -> None:
            # even to the current one: it cancels a held switch; the gate let through
            # only a title on offer, and this is the scenario it names
            running = session.scenario
            name = dict(catalog.menu_for(running)).get(title, running.name)
            session.intent.put(Switch("scenario", name))

        panel.dropdowns["scenario"] = controls.dropdown(
            "Scenario",
            [title for title, _ in entries],
            title_in(entries, sc.name),
            switch_scenario,
            hint="In the thesis's order; the ghost arm runs each one's k^g = 0 twin",
        )
        panel.dropdowns["robot"] = controls.dropdown(
            "Robot",
            gd.robot_names(),
            sc.robot,
            lambda _client, name: session.intent.put(Switch("robot", name)),
        )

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
            panel.dropdowns[key] = panel._proposing(
                functools.partial(controls.dropdown, CHOICE_LABELS[key], options, getattr(sc, key)),
                _change_of(key),
                _current_of(session, key),
            )
        for spec in (*SCHEDULE_SLIDERS, *PATH_SLIDERS):
            panel._add_slider(*spec)
        _exact_value_box(panel)
        _word_box(panel)
    with gui.add_folder("Display") as folder:
        panel.folders.append(folder)
        for key, label in DISPLAY_TOGGLES:
            panel.toggles[key] = controls.checkbox(
                label, getattr(shared.display, key), _display_setter(panel, key)
            )
        gui.add_markdown(
            "Arrows: **black** velocity · **navy** APE · **lavender** damping · "
            "**vermilion** gyroscopic. Trail: thin teal on the path → wide red off it."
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

    def apply(client: viser.ClientHandle, text: str) -> None:
        if not text.strip():
            return
        with panel._propose_lock:
            try:
                field, value = parse_exact(text)
                current = panel._pending_value(field)
                panel.session.propose(**{field: scaled(current, value)})
            except Exception as err:  # noqa: BLE001 - refuse anything, never raise
                panel.gate.tell(client.client_id, EXACT_LABEL, in_labels(str(err)))
                return  # the text stays, so it can be corrected
        set_shown(box, "")  # applied: the slider shows the value (widened to it)

    box = panel.controls.text(
        EXACT_LABEL,
        "",
        EXACT_MAX_CHARS,
        apply,
        hint="NAME = NUMBER, e.g. k_pg = 1000 or rho = 2.5e1 (a slider's box reads 1e9 as 19)",
    )


def _word_box(panel: Panel) -> None:
    """The word of a writing path: typed in a box, written when **Write it** is pressed.

    A button rather than the box's own updates, which arrive as the presenter types: "h",
    "he", "hel" would each restart the writing.
    """
    sc = panel.session.scenario
    writes = "text" in declared_names(sc)
    # the box is only touched as it is typed in (which holds the class's word off it)
    box = panel.controls.text(
        WORD_LABEL,
        str(sc.value("text")) if writes else "",
        WORD_MAX_CHARS,
        None,
        hint="lower-case a-z and spaces, up to 12 characters, then Write it",
        visible=writes,
    )
    panel._word_shown = str(box.value)

    def write(client: viser.ClientHandle) -> None:
        panel._touch(box)
        with panel._propose_lock:
            try:
                panel.session.propose(text=box.value)
            except Exception as err:  # noqa: BLE001 - refuse anything, never raise
                panel.gate.tell(client.client_id, WORD_LABEL, in_labels(str(err)))

    panel.word, panel.write = box, panel.controls.button("Write it", write, visible=writes)


def _run(action: Callable[[], None]) -> Callable[[Any], None]:
    """A press's callback that runs ``action`` (who pressed says nothing more)."""
    return lambda _event: action()


def _display_setter(panel: Panel, key: str) -> OnChange[bool]:
    """A display toggle's callback: the class's display changes for every presenter."""

    def on_change(_client: viser.ClientHandle, value: bool) -> None:
        on = bool(value)
        panel.shared.display = dataclasses.replace(panel.shared.display, **{key: on})
        if key == "field":
            panel.session.intent.set_want_field(on)

    return on_change


def _simulation_folder(panel: Panel) -> None:
    session, controls = panel.session, panel.controls
    intent = session.intent

    def play_pause() -> None:
        intent.set_paused(not intent.paused)

    def step_once() -> None:
        intent.set_paused(True)
        intent.put(Step(max(1, round(0.01 / session.sim.dt))))

    def friction(on: bool) -> dict[str, Any]:
        preset = session.preset.coulomb
        return {"coulomb": (preset if shown_value(preset) > 0 else 0.05) if on else 0.0}

    # (label, what the gate calls it, its shortcut and the shortcut's name, action, hint)
    actions: tuple[tuple[str, str, HotkeyKey | None, str, Callable[[], None], str | None], ...] = (
        ("Pause", "Play/Pause", "space", "Play / pause", play_pause, None),
        ("Step 10 ms", "Step 10 ms", "S", "Step 10 ms", step_once, None),
        ("Reset", "Reset", "R", "Reset", lambda: intent.put(Reset()), RESET_HINT),
        (
            "Reset goal",
            "Reset goal",
            "G",
            "Reset goal",
            lambda: intent.put(RestoreGoal()),
            RESET_GOAL_HINT,
        ),
        ("Reload preset", "Reload preset", None, "", lambda: intent.put(Reload()), RELOAD_HINT),
    )
    with panel.gui.add_folder("Simulation") as folder:
        panel.folders.append(folder)
        for label, name, key, shortcut, action, hint in actions:
            button = controls.button(label, _run(action), name=name, hint=hint)
            if panel.play is None:
                panel.play = button  # the first: its label says what a press does
            if key is not None:
                panel.commands.append(controls.command(shortcut, key, _run(action), hint))
        panel.slowmo = controls.slider(
            "Slow motion ×", 0.05, 1.0, 0.05, intent.slowmo, lambda _c, v: intent.set_slowmo(v)
        )
        for spec in SIM_SLIDERS:
            panel._add_slider(*spec)
        panel.toggles_friction = panel._proposing(
            lambda on: controls.checkbox(
                "Friction", shown_value(session.scenario.coulomb) > 0.0, on
            ),
            friction,
            lambda: shown_value(session.scenario.coulomb) > 0.0,
        )
        panel.loop = controls.checkbox(
            "Loop",
            intent.loop,
            lambda _c, on: intent.set_loop(on),
            hint="Replay from the start once both arms have settled (a demo that keeps going)",
        )


RESET_HINT = "Both arms back to the start; the goal stays"
RESET_GOAL_HINT = "Put the goal back where the scenario puts it (undo drags)"
RELOAD_HINT = "The whole scenario as shipped: gains, goal, start"
