"""The GUI panel: scenario and robot, gains, simulation controls, display toggles, lesson.

Callbacks only validate and write intent (:class:`app.session.Session.propose` and
``session.intent``). A value the library refuses is answered with a notification to the
client that sent it and the control snaps back; nothing reaches the session thread.
Programmatic updates (``event.client is None``: the panel syncing itself to a new
scenario) are ignored, so syncing never loops back into intent.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable
from typing import Any

import viser

import gyrodemo as gd

from . import lessons
from .inbound import Gate
from .scene import Display
from .session import Session
from .snapshot import Snapshot

# field, label, UI low, UI high, step: clipped to gd.PARAM_RANGES below
GAIN_SLIDERS: tuple[tuple[str, str, float, float, float], ...] = (
    ("K_p", "K_p stiffness", 0.0, 100.0, 0.5),
    ("C_d", "C_d damping", 0.0, 10.0, 0.05),
    ("k_pg", "k_p^g gyro pos", 0.0, 300.0, 1.0),
    ("k_og", "k_o^g gyro rot", 0.0, 100.0, 0.5),
    ("rho", "rho field", 0.0, 200.0, 1.0),
    ("lam", "lambda logcosh", 0.5, 100.0, 0.5),
    ("gamma", "gamma rot APE", 0.0, 20.0, 0.1),
    ("k_jg", "k_g joint gyro", 0.0, 50.0, 0.5),
)
PATH_SLIDERS: tuple[tuple[str, str, float, float, float], ...] = (
    ("circle_radius", "r radius [m]", 0.02, 0.5, 0.01),
    ("alpha", "alpha pull", 0.0, 300.0, 1.0),
    ("beta", "beta travel", -20.0, 20.0, 0.5),
)
SIM_SLIDERS: tuple[tuple[str, str, float, float, float], ...] = (
    ("control_rate_hz", "control [Hz] 0=all", 0.0, 2000.0, 10.0),
    ("velocity_noise", "vel. noise [rad/s]", 0.0, 0.5, 0.005),
)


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


@dataclasses.dataclass
class Panel:
    """Every GUI handle, by name."""

    server: viser.ViserServer
    session: Session
    gate: Gate
    sliders: dict[str, viser.GuiSliderHandle] = dataclasses.field(default_factory=dict)
    dropdowns: dict[str, viser.GuiDropdownHandle] = dataclasses.field(default_factory=dict)
    toggles: dict[str, viser.GuiCheckboxHandle] = dataclasses.field(default_factory=dict)
    readout: viser.GuiMarkdownHandle | None = None
    lesson: viser.GuiMarkdownHandle | None = None
    description: viser.GuiMarkdownHandle | None = None
    play: viser.GuiButtonHandle | None = None
    toggles_friction: viser.GuiCheckboxHandle | None = None
    loop: viser.GuiCheckboxHandle | None = None
    _propose_lock: threading.Lock = dataclasses.field(default_factory=threading.Lock)

    def display(self) -> Display:
        """The display toggles as a :class:`Display`."""
        return Display(**{k: bool(h.value) for k, h in self.toggles.items()})

    # ------------------------------------------------------------------ changes
    def _refuse(self, event: viser.GuiEvent, err: Exception, handle: Any, old: Any) -> None:
        """A value the gate let through that the scenario does not take: put it back.

        viser has already shown it to everyone, so the old value goes to everyone; the
        notice goes to the sender only, rate-limited by the gate.
        """
        _show(handle, old)
        if event.client is not None:
            self.gate.tell(event.client.client_id, handle.label, str(err))

    def _bind(
        self, handle: Any, make_changes: Callable[[Any], dict[str, Any]], current: Callable[[], Any]
    ) -> None:
        @handle.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is None:
                return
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
        value = shown_value(getattr(sc, field))
        lo, hi = slider_range(field, lo, hi, value)
        h = self.server.gui.add_slider(label, min=lo, max=hi, step=step, initial_value=value)
        self.gate.number(h, label, *gd.PARAM_RANGES[field])  # the library's range, not the UI's
        self.sliders[field] = h
        self._bind(
            h,
            lambda v: {field: scaled(getattr(self._pending_scenario(), field), v)},
            lambda: shown_value(getattr(self.session.scenario, field)),
        )

    def _pending_scenario(self) -> gd.Scenario:
        return gd.with_changes(self.session.scenario, **self.session.intent.pending_changes())

    # ------------------------------------------------------------------ sync
    def sync(self, snap: Snapshot) -> None:
        """Show a (new) scenario's values; programmatic, so no intent is written."""
        sc = snap.scenario
        for field, h in self.sliders.items():
            value = shown_value(getattr(sc, field))
            if value > h.max:
                h.max = value
            if value < h.min:
                h.min = value
            _show(h, value)
        names = gd.scenario_names()
        dd = self.dropdowns
        dd["scenario"].options = names if sc.name in names else [*names, sc.name]
        _show(dd["scenario"], sc.name)
        _show(dd["robot"], sc.robot)
        dd["orientation"].options = (
            ("none", "planar") if snap.robot.planar else ("none", "full", "axis")
        )
        for key in ("ape", "orientation", "path"):
            _show(dd[key], getattr(sc, key))
        assert self.toggles_friction is not None
        _show(self.toggles_friction, shown_value(sc.coulomb) > 0.0)
        if self.description is not None:
            self.description.content = f"*{sc.description or sc.name}*  \n{snap.robot.description}"
        if self.lesson is not None:
            self.lesson.content = lessons.text(sc.name)

    def show_status(self, snap: Snapshot, clients: int) -> None:
        """Update the readout: simulated time, real-time factor, state."""
        if self.readout is None:
            return
        rtf = "–" if snap.rtf != snap.rtf else f"{snap.rtf:.2f}"
        state = "paused" if snap.paused else "running"
        if snap.replay_in_s is not None and not snap.paused:
            state = f"settled, replay in {snap.replay_in_s:.1f} s"
        if snap.status == "diverged":
            state = "**diverged: press Reset**"
        warn = "  \n⚠️ **goal out of reach**" if not snap.reachable else ""
        self.readout.content = (
            f"t = **{snap.t:.2f} s** · real-time ×{rtf} · {state} · {clients} viewer(s){warn}"
        )
        if self.play is not None:
            self.play.label = "Play" if snap.paused else "Pause"


def _show(handle: Any, value: object) -> None:
    """Set a handle's value from the server (viser's typing hides the ``value`` setter)."""
    handle.value = value


def _change_of(key: str) -> Callable[[Any], dict[str, Any]]:
    """A control's value as the scenario change it proposes."""
    return lambda value: {key: value}


def _current_of(session: Session, key: str) -> Callable[[], Any]:
    """The running scenario's value of ``key`` (what a refused control snaps back to)."""
    return lambda: getattr(session.scenario, key)


def make_panel(server: viser.ViserServer, session: Session, gate: Gate) -> Panel:
    """Build every folder of the panel and wire its callbacks to ``session``.

    Every input is registered with ``gate``, which checks each client's value before viser
    applies it: a control that is not registered takes no input at all.
    """
    gui = server.gui
    panel = Panel(server, session, gate)
    sc = session.scenario
    panel.readout = gui.add_markdown("t = 0.00 s")
    with gui.add_folder("Scenario & robot"):
        names = gd.scenario_names()
        dd_sc = gui.add_dropdown(
            "Scenario", names if sc.name in names else [*names, sc.name], initial_value=sc.name
        )
        dd_robot = gui.add_dropdown("Robot", gd.robot_names(), initial_value=sc.robot)
        panel.description = gui.add_markdown("")
        panel.dropdowns.update(scenario=dd_sc, robot=dd_robot)
        gate.choice(dd_sc, "Scenario")
        gate.choice(dd_robot, "Robot")

        @dd_sc.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is not None:  # even to the current one: it cancels a held switch
                session.intent.request_switch("scenario", dd_sc.value)

        @dd_robot.on_update
        def _(event: viser.GuiEvent) -> None:
            if event.client is not None:
                session.intent.request_switch("robot", dd_robot.value)

    _simulation_folder(panel)
    with gui.add_folder("Gains", expand_by_default=True):
        for spec in GAIN_SLIDERS:
            panel._add_slider(*spec)
        for key, label, options in (
            ("ape", "APE shape", ("quadratic", "logcosh")),
            (
                "orientation",
                "Orientation",
                ("none", "full", "axis") if not session.robot.planar else ("none", "planar"),
            ),
            ("path", "Path", ("line", "circle", "none")),
        ):
            h = gui.add_dropdown(label, options, initial_value=getattr(sc, key))
            gate.choice(h, label)
            panel.dropdowns[key] = h
            panel._bind(h, _change_of(key), _current_of(session, key))
        for spec in PATH_SLIDERS:
            panel._add_slider(*spec)
    with gui.add_folder("Display"):
        for key, label, on in (
            ("ghost", "Ghost arm (k^g = 0)", True),
            ("trails", "Trails", True),
            ("path", "Desired path", True),
            ("field", "Field arrows v̄", False),
            ("forces", "Force arrows at EEF", True),
        ):
            panel.toggles[key] = gui.add_checkbox(label, initial_value=on)
            gate.toggle(panel.toggles[key], label)
        gui.add_markdown(
            "Arrows: **black** velocity · **green** APE · **purple** damping · "
            "**red** gyroscopic. Trail: green on the path → red off it."
        )

        @panel.toggles["field"].on_update
        def _(_: viser.GuiEvent) -> None:
            session.intent.set_want_field(panel.toggles["field"].value)

    return panel


def _simulation_folder(panel: Panel) -> None:
    gui, session, gate = panel.server.gui, panel.session, panel.gate
    with gui.add_folder("Simulation"):
        panel.play = gui.add_button("Pause")
        step = gui.add_button("Step 10 ms")
        reset = gui.add_button("Reset")
        slowmo = gui.add_slider("Slow motion ×", min=0.05, max=1.0, step=0.05, initial_value=1.0)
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
    gate.button(panel.play, "Play/Pause")
    gate.button(step, "Step 10 ms")
    gate.button(reset, "Reset")
    gate.number(slowmo, "Slow motion ×", 0.05, 1.0)
    gate.toggle(panel.toggles_friction, "Friction")
    gate.toggle(panel.loop, "Loop")

    @panel.play.on_click
    def _(_: viser.GuiEvent) -> None:
        session.intent.set_paused(not session.intent.paused)

    @step.on_click
    def _(_: viser.GuiEvent) -> None:
        session.intent.set_paused(True)
        session.intent.request_step(max(1, round(0.01 / session.sim.dt)))

    @reset.on_click
    def _(_: viser.GuiEvent) -> None:
        session.intent.request_reset()

    @panel.loop.on_update
    def _(_: viser.GuiEvent) -> None:
        assert panel.loop is not None
        session.intent.set_loop(panel.loop.value)

    @slowmo.on_update
    def _(_: viser.GuiEvent) -> None:
        session.intent.set_slowmo(slowmo.value)

    def friction(on: bool) -> dict[str, Any]:
        preset = session.preset.coulomb
        return {"coulomb": (preset if shown_value(preset) > 0 else 0.05) if on else 0.0}

    panel._bind(
        panel.toggles_friction, friction, lambda: shown_value(session.scenario.coulomb) > 0.0
    )
