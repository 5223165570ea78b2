"""Each student's own experiment in the browser: "Try it yourself", its panel, its arm.

A viewer's "Try it yourself" forks the class run as it is now (``Session.checkpoint``)
into a sandbox of the :class:`~app.sandbox.pool.SandboxPool`. Only that viewer sees it:

- its arm and its ghost replace the class ones by name. Client-scoped frames named like the
  class arm's and ghost's link frames shadow them for that client alone, so the meshes
  (already in the browser) move with the sandbox and nothing heavy is sent again. The class
  trails and arrows are shadowed by hidden frames.
- its panel (a client-scoped folder) has the gain sliders, each registered with the gate
  for that viewer and checked again against the sandbox's own scenario before it is sent
  to the worker, and "Back to class", which drops the sandbox and its shadows.
- its charts: a client-scoped folder "My run: live plots" nested at the top of the class's
  plot tab (viser lets a client's element nest in a server container), above the class's
  own charts, so the student compares the two; the class status line is hidden for that
  student while their arm is shown (its "paused" would describe another run).

A presenter's "Bring everyone back" drops every sandbox; "Send my setup to everyone"
re-forks each from the class run as it is then; "Lock class" pauses them and takes their
shadows away (the students see the class) until unlocked, when they resume
where they were. A switch of the class to another arm ends every sandbox (the link frames
it shadows are another arm's), with a notice. Poses go as the class arm's do: at the drawing rate,
only the links that moved (:mod:`app.pose_deltas`).
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from typing import Any

import numpy as np
import viser

import gyrodemo as gd

from ..inbound import Gate
from ..kinematics import LinkPoser
from ..panel import scaled, shown_value, slider_range
from ..plots import Charts
from ..pose_deltas import SentPoses
from ..scene import Scene, goal_gizmo, goal_matters
from ..session import Session
from ..viser_compat import remove_once, set_props_for
from .pool import DEFAULT_MAX_SANDBOXES, PoolFull, SandboxPool
from .protocol import Notice

SANDBOX_SLIDERS: tuple[tuple[str, str, float, float, float], ...] = (
    ("K_p", "My K_p stiffness", 0.0, 100.0, 0.5),
    ("C_d", "My C_d damping", 0.0, 10.0, 0.05),
    ("k_pg", "My k_p^g gyro pos", 0.0, 300.0, 1.0),
    ("k_og", "My k_o^g gyro rot", 0.0, 100.0, 0.5),
)
"""The sandbox panel's sliders: (field, label, low, high, step)."""
STATUS_S = 0.25
FORK_EVERY_S = 2.0
"""Least time between one viewer's forks: each takes a checkpoint of the class run and a
worker's set-up, so Try / Back pressed in a loop is refused, to that viewer alone."""
"""How often the sandbox panel's time line is refreshed."""
HIDDEN_IN_SANDBOX = ("/trail", "/arrows")
"""Class nodes a sandbox's owner does not see (shadowed by hidden frames)."""


@dataclasses.dataclass
class _Owned:
    """One viewer's sandbox and everything drawn for it."""

    sandbox: int | None
    client: viser.ClientHandle
    folder: Any
    controls: list[Any] = dataclasses.field(default_factory=list)
    scenario: gd.Scenario | None = None
    shadows: list[Any] = dataclasses.field(default_factory=list)
    links: list[Any] = dataclasses.field(default_factory=list)
    ghost_links: list[Any] = dataclasses.field(default_factory=list)
    sent: SentPoses | None = None
    ghost_sent: SentPoses | None = None
    shown_t: float = math.nan
    goal: tuple[np.ndarray, np.ndarray] | None = None
    """The sandbox's goal (position, rotation) as last dragged; None: the fork's."""
    status: Any = None
    """The panel's line with the sandbox's own time and real-time factor."""
    status_at: float = 0.0
    forked_at: float = -math.inf
    """When this viewer last forked (monotonic seconds)."""
    plots: Any = None
    """The client-scoped folder of the sandbox's charts (None: none shown)."""
    charts: Charts | None = None
    rows_drawn: int = 0
    """Plot rows the sandbox had sent when its charts were last updated."""


class Sandboxes:
    """The sandboxes of a class and their drawing.

    Args:
        server: The viser server.
        session: The class run (forks read its checkpoint).
        scene: The class scene (its arm's link frame names).
        gate: Each viewer's sandbox controls are registered for that viewer.
        max_sandboxes: Most sandboxes at once; a viewer beyond is told so and stays a viewer.
        workers: Worker processes (default: the cores); started at the first fork.
        plots_tab: The class's plot tab, at whose top each sandbox's charts go (None: no
            sandbox charts).
        class_status: The class's status line, hidden for a student whose arm is shown.

    """

    def __init__(
        self,
        server: viser.ViserServer,
        session: Session,
        scene: Scene,
        gate: Gate,
        max_sandboxes: int = DEFAULT_MAX_SANDBOXES,
        workers: int | None = None,
        plots_tab: Any = None,
        class_status: Any = None,
    ):
        self.server, self.session, self.scene, self.gate = server, session, scene, gate
        self.plots_tab, self.class_status = plots_tab, class_status
        self.max_sandboxes = max_sandboxes
        self._workers = workers
        self._pool: SandboxPool | None = None
        self._owned: dict[int, _Owned] = {}
        self._lock = threading.RLock()
        self._locked = False
        robot = session.latest().robot
        self._robot = robot.name
        """The class's arm: a switch to another ends the sandboxes (see draw)."""
        self._poser = LinkPoser(robot)

    # ------------------------------------------------------------------ viewers
    def offer(self, client: viser.ClientHandle) -> None:
        """Give a viewer the "Try it yourself" button (none with ``max_sandboxes`` 0)."""
        if self.max_sandboxes <= 0:
            return
        with self._lock:
            if client.client_id in self._owned:
                return
            gui = client.gui
            folder = gui.add_folder("My own experiment", order=-900.0, expand_by_default=True)
            owned = _Owned(None, client, folder)
            self._owned[client.client_id] = owned
            self._offer_button(owned)

    def withdraw(self, client_id: int) -> None:
        """A viewer left or became a presenter: its sandbox and folder go."""
        with self._lock:
            owned = self._owned.pop(client_id, None)
            if owned is None:
                return
            self._end(owned)
            self._clear_controls(owned)
            owned.folder.remove()

    def bring_back_all(self) -> None:
        """End every sandbox: everyone watches the class again."""
        with self._lock:
            for owned in self._owned.values():
                if owned.sandbox is not None:
                    self._end(owned)
                    self._offer_button(owned)
                    owned.client.add_notification(
                        "Back to class", "The presenter brought everyone back.", color="blue"
                    )

    def send_class_setup(self) -> None:
        """Re-fork every sandbox from the class run as it is now (the presenter's setup)."""
        with self._lock:
            if self._pool is None:
                return
            states = None
            for owned in self._owned.values():
                if owned.sandbox is None:
                    continue
                states = states or self.session.checkpoint()
                self._pool.drop(owned.sandbox)
                owned.sandbox = self._pool.fork(*states)  # the place just freed
                owned.scenario = states[0].scenario
                owned.goal = None
                if not self._locked:
                    self._unshadow(owned)
                    self._shadow(owned)  # the gizmo back at the class's goal
                self._sandbox_panel(owned)
                if self._locked:
                    self._pool.pause(owned.sandbox)
                owned.client.add_notification(
                    "New setup", "Your run now starts from the presenter's setup.", color="blue"
                )

    def set_locked(self, locked: bool) -> None:
        """Lock: pause every sandbox and show the class; unlock: resume where they were."""
        with self._lock:
            if locked == self._locked:
                return
            self._locked = locked
            for owned in self._owned.values():
                if owned.sandbox is None or self._pool is None:
                    continue
                if locked:
                    self._pool.pause(owned.sandbox)
                    self._unshadow(owned)
                else:
                    self._shadow(owned)
                    self._pool.resume(owned.sandbox)

    def counts(self) -> tuple[int, float]:
        """(sandboxes running, their lowest real-time factor; NaN if none has one)."""
        with self._lock:
            pool, sids = self._pool, [o.sandbox for o in self._owned.values() if o.sandbox]
        if pool is None:
            return 0, math.nan
        rtfs = [f.rtf for s in sids if (f := pool.latest(s)) is not None and f.rtf == f.rtf]
        return len(sids), min(rtfs) if rtfs else math.nan

    def sandbox_of(self, client_id: int) -> int | None:
        """The sandbox a viewer runs (None: it watches the class)."""
        with self._lock:
            owned = self._owned.get(client_id)
            return None if owned is None else owned.sandbox

    @property
    def pool(self) -> SandboxPool | None:
        """The worker pool (None until the first fork)."""
        return self._pool

    def close(self) -> None:
        """Stop the workers."""
        if self._pool is not None:
            self._pool.close()

    # ------------------------------------------------------------------ drawing
    def draw(self) -> None:
        """Move every sandbox's shadow arm to its latest frame (the render thread, 30 Hz)."""
        snap = self.session.latest()
        with self._lock:
            if snap.robot.name != self._robot:
                # another arm: its link frames, and so the shadows' names, are new
                self._robot = snap.robot.name
                self._poser = LinkPoser(snap.robot)
                for owned in self._owned.values():
                    if owned.sandbox is not None:
                        self._end(owned)
                        self._offer_button(owned)
                        owned.client.add_notification(
                            "Back to class", "The class switched to another arm.", color="blue"
                        )
            if self._pool is None or self._locked or self._poser is None:
                return
            for owned in self._owned.values():
                if owned.sandbox is None or owned.sent is None:
                    continue
                frame = self._pool.latest(owned.sandbox)
                if frame is None or frame.t == owned.shown_t:
                    continue
                owned.shown_t = frame.t
                now = time.monotonic()
                if owned.status is not None and now - owned.status_at >= STATUS_S:
                    owned.status_at = now
                    rtf = "–" if math.isnan(frame.rtf) else f"{frame.rtf:.2f}"
                    owned.status.content = f"t = **{frame.t:.2f} s** · real-time factor {rtf}"
                arms = [(frame.q, owned.sent, owned.links)]
                if frame.ghost_q is not None and owned.ghost_sent is not None:
                    arms.append((frame.ghost_q, owned.ghost_sent, owned.ghost_links))
                for q, sent, links in arms:
                    wxyz, position = self._poser.poses(q)
                    for i in sent.due(wxyz, position):
                        links[i].wxyz, links[i].position = wxyz[i], position[i]

    def update_plots(self) -> None:
        """Send each sandbox's new plot rows to its owner's charts (the render thread, 5 Hz)."""
        with self._lock:
            if self._pool is None:
                return
            for owned in self._owned.values():
                if owned.sandbox is None or owned.charts is None:
                    continue
                rows, seen = self._pool.plot_rows(owned.sandbox)
                if seen != owned.rows_drawn:
                    owned.rows_drawn = seen
                    owned.charts.update(rows)

    # ------------------------------------------------------------------ inside
    def _offer_button(self, owned: _Owned) -> None:
        self._clear_controls(owned)
        gui, cid = owned.client.gui, owned.client.client_id
        with owned.folder:
            note = gui.add_markdown("Fork the class run and change it: only you see it.")
            button = gui.add_button("Try it yourself")
        self.gate.button(button, "Try it yourself", owner=cid)
        button.on_click(lambda event: self._fork(owned, event))
        owned.controls = [note, button]

    def _fork(self, owned: _Owned, event: viser.GuiEvent) -> None:
        if event.client is None or event.client.client_id != owned.client.client_id:
            return
        client = owned.client
        with self._lock:
            if owned.sandbox is not None:
                return
            if self._locked:
                client.add_notification(
                    "Class locked", "The presenter has locked the class.", color="yellow"
                )
                return
            wait = owned.forked_at + FORK_EVERY_S - time.monotonic()
            if wait > 0.0:
                client.add_notification(
                    "One moment",
                    f"A new experiment every {FORK_EVERY_S:g} s: try again in {wait:.1f} s.",
                    color="yellow",
                )
                return
            if self._pool is None:
                self._pool = SandboxPool(self._workers, self.max_sandboxes, self._notice)
            owned.forked_at = time.monotonic()
            state, ghost = self.session.checkpoint()
            try:
                owned.sandbox = self._pool.fork(state, ghost)
            except PoolFull as err:
                client.add_notification("No room", str(err), color="yellow")
                return
            owned.scenario = state.scenario
            self._shadow(owned)
            self._sandbox_panel(owned)

    def _sandbox_panel(self, owned: _Owned) -> None:
        self._clear_controls(owned)
        gui, cid = owned.client.gui, owned.client.client_id
        sc = owned.scenario
        assert sc is not None
        controls: list[Any] = []
        with owned.folder:
            controls.append(gui.add_markdown("**Your own run**: these sliders move only it."))
            owned.status = gui.add_markdown("starting…")
            controls.append(owned.status)
            for field, label, lo, hi, step in SANDBOX_SLIDERS:
                value = shown_value(sc.value(field))
                low, high = slider_range(field, lo, hi, value)
                slider = gui.add_slider(label, min=low, max=high, step=step, initial_value=value)
                self.gate.number(slider, label, *gd.PARAM_RANGES[field], owner=cid)
                slider.on_update(self._changer(owned, field, slider))
                controls.append(slider)
            back = gui.add_button("Back to class")
            self.gate.button(back, "Back to class", owner=cid)
            back.on_click(lambda event: self._back(owned, event))
            controls.append(back)
        owned.controls = controls
        if self.plots_tab is not None:
            nv = self.session.latest().robot.nv
            with self.plots_tab, gui.add_folder("My run: live plots", order=-1.0) as folder:
                owned.plots = folder
                owned.charts = Charts(gui, sc, nv)
            owned.rows_drawn = 0

    def _changer(self, owned: _Owned, field: str, slider: Any) -> Any:
        def change(event: viser.GuiEvent) -> None:
            if event.client is None or event.client.client_id != owned.client.client_id:
                return
            with self._lock:
                if owned.sandbox is None or owned.scenario is None or self._pool is None:
                    return
                changes = {field: scaled(owned.scenario.value(field), slider.value)}
                try:
                    owned.scenario = gd.with_changes(owned.scenario, **changes)
                except gd.InvalidScenario as err:
                    owned.client.add_notification("Not applied", str(err), color="red")
                    return
                self._pool.change(owned.sandbox, **changes)

        return change

    def _back(self, owned: _Owned, event: viser.GuiEvent) -> None:
        if event.client is None or event.client.client_id != owned.client.client_id:
            return
        with self._lock:
            self._end(owned)
            self._offer_button(owned)

    def _end(self, owned: _Owned) -> None:
        if owned.sandbox is not None and self._pool is not None:
            self._pool.drop(owned.sandbox)
        owned.sandbox = None
        owned.scenario = None
        owned.goal = None
        self._unshadow(owned)

    def _shadow(self, owned: _Owned) -> None:
        scene, cid = owned.client.scene, owned.client.client_id
        owned.shadows = [
            scene.add_frame(name, show_axes=False, visible=False) for name in HIDDEN_IN_SANDBOX
        ]
        names = self.scene.link_frame_names("arm")
        ghost_names = self.scene.link_frame_names("ghost")
        owned.links = [scene.add_frame(name, show_axes=False) for name in names]
        owned.ghost_links = [scene.add_frame(name, show_axes=False) for name in ghost_names]
        owned.sent = SentPoses(len(names))
        owned.ghost_sent = SentPoses(len(ghost_names))
        owned.shown_t = math.nan
        if self.class_status is not None:
            set_props_for(self.server, cid, self.class_status, visible=False)
        snap = self.session.latest()
        if goal_matters(snap.scenario):
            # its own goal gizmo: shadows the class's "/goal" marker, drives only this run
            if owned.goal is None:
                owned.goal = (snap.goal.copy(), snap.goal_rotation.copy())
            at = dataclasses.replace(snap, goal=owned.goal[0], goal_rotation=owned.goal[1])
            owned.shadows.append(goal_gizmo(owned.client, at, self._goal_mover(owned)))
            self.gate.gizmo("/goal", snap.reach.bound(), owner=cid)

    def _goal_mover(self, owned: _Owned) -> Any:
        def move(goal: np.ndarray, rotation: np.ndarray) -> None:
            with self._lock:
                sc, sid = owned.scenario, owned.sandbox
                if sc is None or sid is None or self._pool is None:
                    return
                owned.goal = (goal.copy(), rotation.copy())
                frame = gd.orientation_mode(sc.orientation).from_frame(rotation)
                planar = self.session.latest().robot.planar
                position = goal[:2] if planar else goal
                self._pool.set_goal(sid, position, frame.rotation, frame.axis, frame.theta)

        return move

    def _unshadow(self, owned: _Owned) -> None:
        if owned.links and self.class_status is not None:
            set_props_for(self.server, owned.client.client_id, self.class_status, visible=True)
        for node in owned.shadows + owned.links + owned.ghost_links:
            node.remove()
        if owned.shadows:
            self.gate.unregister_gizmo("/goal", owner=owned.client.client_id)
        owned.shadows, owned.links, owned.ghost_links = [], [], []
        owned.sent = owned.ghost_sent = None

    def _clear_controls(self, owned: _Owned) -> None:
        for handle in owned.controls:
            self.gate.unregister(handle)
            handle.remove()
        owned.controls = []
        if owned.plots is not None:
            remove_once(owned.plots)
        owned.plots = owned.charts = None

    def _notice(self, notice: Notice) -> None:
        """A sandbox ended in its worker (diverged, failed, the worker died)."""
        with self._lock:
            for owned in self._owned.values():
                if owned.sandbox == notice.sandbox:
                    owned.sandbox = None
                    self._unshadow(owned)
                    self._offer_button(owned)
                    owned.client.add_notification(
                        f"Your run stopped: {notice.kind}",
                        f"{notice.message}. Press Try it yourself to fork the class again.",
                        color="red",
                    )
