"""Each student's own experiment in the browser: "Try it yourself", its panel, its arm.

A viewer's "Try it yourself" forks the class run as it is now (``Session.checkpoint``)
into a sandbox of the :class:`~app.sandbox.pool.SandboxPool`. Only that viewer sees it:

- its scene replaces the class's by name (viser shows a client-scoped node instead of the
  server's of the same name, to that client alone, and hides what hangs below a hidden one):
  client-scoped frames named like the class arm's and ghost's link frames, so the meshes
  (already in the browser) move with the sandbox and nothing heavy is sent again; its own
  desired path (``/path``: re-anchored where its goal moved), cup (``/cup``), goal gizmo
  (``/goal``, the class marker's ball and ring riding on it; its own badge) and obstacle;
  hidden frames over the class's trails, arrows and replay comparison (``/trail``,
  ``/arrows``, ``/replay``: every chunk below them with them); and its own trails under
  ``/sandbox/trail``, arm and ghost, coloured as the class's (the arm's by its deviation,
  the pen-up rows of a word faint), from the trail points its worker sends. Nothing of the
  class run shows in that browser but the floor; "Back to class" removes it all.
- its panel (a client-scoped folder) has the gain sliders, each registered with the gate
  for that viewer and checked again against the sandbox's own scenario before it is sent
  to the worker (a change starts the run over, so the trail shows it from the first step),
  and "Back to class", which drops the sandbox and its shadows.
- its charts: a client-scoped folder "My run: live plots" nested at the top of the class's
  plot tab (viser lets a client's element nest in a server container), above the class's
  own charts, so the student compares the two; the class status line is hidden for that
  student while their arm is shown (its "paused" would describe another run).

A presenter's "Bring everyone back" drops every sandbox; "Send my setup to everyone"
re-forks each from the class run as it is then; "Lock class" pauses them and takes their
shadows away (the students see the class) until unlocked, when they resume where they
were. Every student is told of the lock and its end; while locked their panel says so, its
controls are disabled, and the gate refuses a value sent anyway, naming the control, to
that student alone. A switch of the class to another arm ends every sandbox (the link frames
it shadows are another arm's), with a notice. Poses go as the class arm's do: at the drawing rate,
only the links that moved (:mod:`app.scene.pose_deltas`).
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import viser

import gyrodemo as gd
from gyrodemo.rotations import wxyz_from_matrix

from ..gui.panel import declared_sliders, scaled, shown_value, slider_range
from ..gui.plots import Charts
from ..live.kinematics import LinkPoser
from ..live.session import Session
from ..live.snapshot import Snapshot
from ..scene import GHOST_RGB, Scene, goal_gizmo, goal_kind, goal_matters
from ..scene.draw import _deviation_colors
from ..scene.obstacle import OBSTACLE_RGB, sphere_of
from ..scene.pose_deltas import SentPoses
from ..scene.trails import ChunkedTrail, segments
from ..wire.devices import Device, device_of, local_tab
from ..wire.inbound import Gate, Refusal, number_check, press
from ..wire.viser_compat import remove_once, set_props_for
from .pool import DEFAULT_MAX_SANDBOXES, PoolFull, SandboxPool
from .protocol import Notice

SANDBOX_SLIDERS = declared_sliders(("K_p", "C_d", "k_pg", "k_og"), prefix="My ")
"""The sandbox panel's sliders, declared with the settings as the presenter's are."""
STATUS_S = 0.25
FORK_EVERY_S = 2.0
"""Least time between one viewer's forks: each takes a checkpoint of the class run and a
worker's set-up, so Try / Back pressed in a loop is refused, to that viewer alone."""
"""How often the sandbox panel's time line is refreshed."""
HIDDEN_IN_SANDBOX = ("/trail", "/arrows", "/replay", "/quiz")
"""Class nodes a sandbox's owner does not see: hidden frames of the same names hide them
and everything below (each chunk of the class trails; a question's candidate curves, which
are trails of the class run, not of the sandbox's)."""
OWN_ROOT = "/sandbox"
"""Where the sandbox's own nodes without a class namesake (its trails) hang."""
TRAIL_RGB = (20, 170, 70)
PATH_RGB = (240, 160, 0)
CUP_RGB = (250, 250, 250)
"""As the class scene draws them (:mod:`app.scene`)."""
LOCKED = "The presenter locked the class"
LOCKED_REFUSAL = "the presenter locked the class; it works again once they unlock it"
"""Why the gate refuses a locked student's sandbox control (after its label)."""
NOTE = {
    (False, False): "Fork the class run and change it: only you see it.",
    (False, True): f"**{LOCKED}.** Everyone watches the class run; *Try it yourself* comes"
    " back when it is unlocked.",
    (True, False): "**Your own run**: these sliders move only it; each change starts it over.",
    (True, True): f"**{LOCKED}.** You see the class run; yours is paused where it was and its"
    " controls are off until it is unlocked.",
}
"""The panel's first line by (has a sandbox, locked)."""


@dataclasses.dataclass
class _Owned:
    """One viewer's sandbox and everything drawn for it."""

    sandbox: int | None
    client: viser.ClientHandle
    folder: Any
    controls: list[Any] = dataclasses.field(default_factory=list)
    inputs: list[Any] = dataclasses.field(default_factory=list)
    """The panel's sliders and buttons (disabled while the class is locked)."""
    note: Any = None
    """The panel's first line (it says when the class is locked)."""
    scenario: gd.Scenario | None = None
    shadows: list[Any] = dataclasses.field(default_factory=list)
    """The client-scoped nodes that stand in for the class's (children go with them)."""
    trails: tuple[ChunkedTrail, ChunkedTrail] | None = None
    """The sandbox's trails, arm and ghost, under :data:`OWN_ROOT`."""
    device: Device = ""
    """The device the viewer connects from: one sandbox per device, whatever its tabs."""
    path: Any = None
    path_drawn: np.ndarray | None = None
    cup: Any = None
    badge: Any = None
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
        self.clock: Callable[[], float] = time.monotonic
        """Monotonic seconds of the fork pace (:data:`FORK_EVERY_S`; tests move it on)."""
        self._workers = workers
        self._pool: SandboxPool | None = None
        self._warming = False
        """Whether the workers are started (or starting) ahead of the first fork."""
        self._closed = False
        self._owned: dict[int, _Owned] = {}
        self._lock = threading.RLock()
        self._locked = False
        self._draws = 0
        """Calls of :meth:`draw` (trails go every third)."""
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
            owned.device = device_of(self.server, client.client_id) or local_tab(client.client_id)
            self._owned[client.client_id] = owned
            self._offer_button(owned)
            first = not self._warming
            self._warming = True
        if first:
            threading.Thread(target=self._warm, name="sandbox-warm", daemon=True).start()

    def _warm(self) -> None:
        """Start the workers, and have each build a run of the class's, before anyone forks.

        A worker process imports the library and loads the compiled step for its arm: seconds
        a student pressing *Try it yourself* would otherwise wait for, the first time. Done
        once the first student arrives (a room with no students starts no workers), and after
        the class run's first step and once its kernels are compiled (on a fresh install, in
        the background): the workers then load them from Numba's cache instead of compiling
        them once more each.
        """
        while self.session.simulated_s <= 0.0 or self.session.compiling is not None:
            if self._closed or self.session.errors:
                return
            time.sleep(0.1)
        pool = SandboxPool(self._workers, self.max_sandboxes, self._notice)
        with self._lock:
            if self._pool is not None or self._closed:
                pool.close()
                return
            self._pool = pool
        try:
            state, ghost = self.session.checkpoint()
            # the least busy worker takes each fork: one for each worker, then all dropped
            for sid in [pool.fork(state, ghost) for _ in pool.worker_pids()]:
                pool.drop(sid)
        except PoolFull:  # students forked meanwhile: those workers are warm anyway
            pass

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
        """Lock: pause every sandbox and show the class; unlock: resume where they were.

        Every student is told; their panel says so and its controls are disabled while
        locked (the gate refuses what is sent anyway: see :meth:`_unless_locked`).
        """
        with self._lock:
            if locked == self._locked:
                return
            self._locked = locked
            for owned in self._owned.values():
                pool, sid = self._pool, owned.sandbox
                running = pool is not None and sid is not None
                if pool is not None and sid is not None:
                    if locked:
                        pool.pause(sid)
                        self._unshadow(owned)
                    else:
                        self._shadow(owned)
                        pool.resume(sid)
                self._show_lock(owned)
                if locked:
                    body = f"{LOCKED}: everyone watches the class run."
                    if running:
                        body += " Your own run is paused where it was."
                    owned.client.add_notification("Class locked", body, color="yellow")
                else:
                    body = (
                        "Your own run goes on where it was."
                        if running
                        else "You may try it yourself again."
                    )
                    owned.client.add_notification("Class unlocked", body, color="blue")

    def counts(self) -> tuple[int, float]:
        """(sandboxes running, their lowest real-time factor; NaN if none has one)."""
        with self._lock:
            pool, sids = self._pool, [o.sandbox for o in self._owned.values() if o.sandbox]
        if pool is None:
            return 0, math.nan
        rtfs = [f.rtf for s in sids if (f := pool.latest(s)) is not None and f.rtf == f.rtf]
        return len(sids), min(rtfs) if rtfs else math.nan

    @property
    def draws(self) -> int:
        """How many drawing passes over the sandboxes began (about 30 a second while any runs).

        Tests wait on it, not on a time: once it has gone up twice, one whole pass ran.
        """
        return self._draws

    def sandbox_of(self, client_id: int) -> int | None:
        """The sandbox a viewer runs (None: it watches the class)."""
        with self._lock:
            owned = self._owned.get(client_id)
            return None if owned is None else owned.sandbox

    @property
    def pool(self) -> SandboxPool | None:
        """The worker pool (None until the first student arrives)."""
        return self._pool

    def close(self) -> None:
        """Stop the workers."""
        with self._lock:
            self._closed = True
            pool = self._pool
        if pool is not None:
            pool.close()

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
            self._draws += 1
            for owned in self._owned.values():
                if owned.sandbox is None or owned.sent is None:
                    continue
                if self._draws % 3 == 0:  # 10 Hz, as the class's trails
                    self._draw_trails(owned, owned.sandbox)
                frame = self._pool.latest(owned.sandbox)
                if frame is None:
                    continue
                now = time.monotonic()
                if owned.status is not None and now - owned.status_at >= STATUS_S:
                    owned.status_at = now  # checked on: the last frame before a pause shows
                    rtf = "–" if math.isnan(frame.rtf) else f"{frame.rtf:.2f}"
                    text = f"t = **{frame.t:.2f} s** · real-time factor {rtf}"
                    if owned.status.content != text:
                        owned.status.content = text
                if frame.t == owned.shown_t:
                    continue
                owned.shown_t = frame.t
                arms = [(frame.q, owned.sent, owned.links)]
                if frame.ghost_q is not None and owned.ghost_sent is not None:
                    arms.append((frame.ghost_q, owned.ghost_sent, owned.ghost_links))
                for q, sent, links in arms:
                    wxyz, position = self._poser.poses(q)
                    for i in sent.due(wxyz, position):
                        links[i].wxyz, links[i].position = wxyz[i], position[i]
                if owned.cup is not None and owned.cup.visible:
                    owned.cup.position = frame.ee + frame.R[:, 2] * 0.06
                    owned.cup.wxyz = wxyz_from_matrix(frame.R)

    def _draw_trails(self, owned: _Owned, sandbox: int) -> None:
        """Send what is new of the sandbox's trails, and its path if it moved."""
        assert self._pool is not None
        drawn = self._pool.trails(sandbox)
        if drawn is None or owned.trails is None:
            return
        main, ghost = owned.trails
        main.draw(drawn.main, drawn.main_count, drawn.epoch)
        ghost.draw(drawn.ghost, drawn.ghost_count, drawn.epoch)
        if owned.path is not None and (
            owned.path_drawn is None or not np.array_equal(drawn.path, owned.path_drawn)
        ):
            owned.path.points = segments(drawn.path)
            owned.path_drawn = drawn.path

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
            owned.note = gui.add_markdown(NOTE[(False, self._locked)])
            button = gui.add_button("Try it yourself")
        self._register(button, "Try it yourself", press, cid, button=True)
        button.on_click(lambda event: self._fork(owned, event))
        owned.controls = [owned.note, button]
        owned.inputs = [button]
        self._show_lock(owned)

    def _show_lock(self, owned: _Owned) -> None:
        """The panel's first line, its controls and its own plots as the lock has them."""
        if owned.note is not None:
            text = NOTE[(owned.sandbox is not None, self._locked)]
            if owned.note.content != text:
                owned.note.content = text
        for handle in owned.inputs:
            if handle.disabled != self._locked:
                handle.disabled = self._locked
        if owned.plots is not None and owned.plots.visible == self._locked:
            # locked, everyone watches the class run: its plots, not the paused own run's
            owned.plots.visible = not self._locked

    def _register(
        self, handle: Any, label: str, check: Any, owner: int, button: bool = False
    ) -> None:
        """Register a sandbox control with the gate, refused while the class is locked."""
        self.gate.register(handle, label, self._unless_locked(check), owner, button=button)

    def _unless_locked(self, check: Any) -> Any:
        """``check``, but refusing every value while the class is locked.

        The gate tells the sender alone, naming the control ("My K_p stiffness: the
        presenter locked the class; ...").
        """

        def guarded(value: Any) -> Any:
            if self._locked:
                raise Refusal(LOCKED_REFUSAL)
            return check(value)

        return guarded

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
            if self.scene.version < 0:  # the class scene, whose arm a fork shadows, is not up
                client.add_notification(
                    "One moment", "The class scene is still loading: try again.", color="yellow"
                )
                return
            compiling = self.session.compiling
            if compiling is not None:  # workers would each compile them again, meanwhile
                client.add_notification(
                    "One moment",
                    f"The fast kernels are still being prepared ({100 * compiling:.0f} %):"
                    " try again in a few seconds.",
                    color="yellow",
                )
                return
            same_device = [o for o in self._owned.values() if o.device == owned.device]
            if any(o.sandbox is not None for o in same_device):
                client.add_notification(
                    "One experiment per device",
                    "Another tab or window of this device runs one: press Back to class"
                    " there first.",
                    color="yellow",
                )
                return
            last = max(o.forked_at for o in same_device)  # its tabs share the pace
            wait = last + FORK_EVERY_S - self.clock()
            if wait > 0.0:
                client.add_notification(
                    "One moment",
                    f"A new experiment every {FORK_EVERY_S:g} s: try again in {wait:.1f} s.",
                    color="yellow",
                )
                return
            if self._pool is None:
                self._pool = SandboxPool(self._workers, self.max_sandboxes, self._notice)
            owned.forked_at = self.clock()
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
        inputs: list[Any] = []
        with owned.folder:
            owned.note = gui.add_markdown(NOTE[(True, self._locked)])
            controls.append(owned.note)
            owned.status = gui.add_markdown("starting…")
            controls.append(owned.status)
            for field, label, lo, hi, step in SANDBOX_SLIDERS:
                value = shown_value(sc.value(field))
                low, high = slider_range(field, lo, hi, value)
                slider = gui.add_slider(label, min=low, max=high, step=step, initial_value=value)
                self._register(slider, label, number_check(*gd.PARAM_RANGES[field]), cid)
                slider.on_update(self._changer(owned, field, slider))
                inputs.append(slider)
            back = gui.add_button("Back to class")
            self._register(back, "Back to class", press, cid, button=True)
            back.on_click(lambda event: self._back(owned, event))
            inputs.append(back)
        owned.controls = controls + inputs
        owned.inputs = inputs
        self._show_lock(owned)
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
                if self._locked:  # passed the gate just before the lock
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
            if self._locked:
                return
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
        """Draw the sandbox for its owner in place of the class run (see the module doc)."""
        scene, cid = owned.client.scene, owned.client.client_id
        snap = self.session.latest()
        sc = owned.scenario
        assert sc is not None and owned.sandbox is not None and self._pool is not None
        owned.shadows = [
            scene.add_frame(name, show_axes=False, visible=False) for name in HIDDEN_IN_SANDBOX
        ]
        owned.shadows.append(scene.add_frame(OWN_ROOT, show_axes=False))
        owned.trails = (
            ChunkedTrail(scene, f"{OWN_ROOT}/trail/main", TRAIL_RGB, 4.0, _deviation_colors),
            ChunkedTrail(scene, f"{OWN_ROOT}/trail/ghost", GHOST_RGB, 3.0),
        )
        drawn = self._pool.trails(owned.sandbox)
        path = snap.path if drawn is None else drawn.path  # at the fork: the class's
        owned.path = scene.add_line_segments(
            "/path",
            segments(path),
            PATH_RGB,
            thickness=3.0,
            thickness_units="screen",
            visible=goal_matters(sc),
        )
        owned.path_drawn = path
        at = dataclasses.replace(snap, scenario=sc)
        owned.cup = scene.add_cylinder(
            "/cup", radius=0.035, height=0.08, color=CUP_RGB, visible=goal_kind(at) == "axis"
        )
        owned.shadows += [owned.path, owned.cup, self._obstacle(owned, at)]
        if drawn is not None:
            self._draw_trails(owned, owned.sandbox)
        names = self.scene.link_frame_names("arm")
        ghost_names = self.scene.link_frame_names("ghost")
        owned.links = [scene.add_frame(name, show_axes=False) for name in names]
        owned.ghost_links = [scene.add_frame(name, show_axes=False) for name in ghost_names]
        owned.sent = SentPoses(len(names))
        owned.ghost_sent = SentPoses(len(ghost_names))
        owned.shown_t = math.nan
        if self.class_status is not None:
            set_props_for(self.server, cid, self.class_status, visible=False)
        if goal_matters(sc):
            # its own goal gizmo: shadows the class's "/goal" marker, drives only this run;
            # the marker's ball and ring ride on it, its badge speaks of this goal
            if owned.goal is None:
                owned.goal = (snap.goal.copy(), snap.goal_rotation.copy())
            at = dataclasses.replace(at, goal=owned.goal[0], goal_rotation=owned.goal[1])
            self.gate.gizmo("/goal", snap.reach.bound(), owner=cid)  # (before it is sent)
            owned.shadows.append(goal_gizmo(owned.client, at, self._goal_mover(owned)))
            owned.badge = scene.add_label(
                "/goal/badge",
                self._badge_text(owned.goal[0]),
                position=(0.0, 0.0, self.scene.ring_radius),
                anchor="bottom-center",
                font_screen_scale=0.9,
                depth_test=False,
            )
        else:  # no goal in this run: none of the class's either
            owned.shadows.append(scene.add_frame("/goal", show_axes=False, visible=False))

    def _badge_text(self, goal: np.ndarray) -> str:
        """The goal badge's words for the sandbox's goal (as the class's: app.scene)."""
        reach = self.session.latest().reach
        far = np.linalg.norm(goal - reach.centre) > 0.98 * reach.outer
        return "goal: out of reach" if far else "goal"

    def _obstacle(self, owned: _Owned, at: Snapshot) -> Any:
        """The sandbox's obstacle over the class's "/obstacle" (a hidden frame: none)."""
        scene, found = owned.client.scene, sphere_of(at)
        if found is None:
            return scene.add_frame("/obstacle", show_axes=False, visible=False)
        center, radius = found
        return scene.add_icosphere(
            "/obstacle",
            radius=radius,
            color=OBSTACLE_RGB,
            opacity=0.55,
            scale=(1.0, 1.0, 0.05) if at.robot.planar else 1.0,
            position=center,
        )

    def _goal_mover(self, owned: _Owned) -> Any:
        def move(goal: np.ndarray, rotation: np.ndarray) -> None:
            with self._lock:
                sc, sid = owned.scenario, owned.sandbox
                if sc is None or sid is None or self._pool is None:
                    return
                owned.goal = (goal.copy(), rotation.copy())
                if owned.badge is not None:
                    text = self._badge_text(goal)
                    if owned.badge.text != text:
                        owned.badge.text = text
                frame = gd.orientation_mode(sc.orientation).from_frame(rotation)
                planar = self.session.latest().robot.planar
                position = goal[:2] if planar else goal
                self._pool.set_goal(sid, position, frame.rotation, frame.axis, frame.theta)

        return move

    def _unshadow(self, owned: _Owned) -> None:
        if owned.links and self.class_status is not None:
            set_props_for(self.server, owned.client.client_id, self.class_status, visible=True)
        anchors = {link.name.rsplit("/", 1)[0] for link in owned.links + owned.ghost_links}
        for node in owned.shadows + owned.links + owned.ghost_links:
            node.remove()  # and what hangs below it in the client's scope (trails, badge)
        for name in anchors - {""}:  # the frames viser made above the link frames ("/arm")
            owned.client.scene.remove_by_name(name)
        if owned.shadows:
            self.gate.unregister_gizmo("/goal", owner=owned.client.client_id)
        owned.shadows, owned.links, owned.ghost_links = [], [], []
        owned.sent = owned.ghost_sent = None
        owned.trails = owned.path = owned.path_drawn = owned.cup = owned.badge = None

    def _clear_controls(self, owned: _Owned) -> None:
        for handle in owned.controls:
            self.gate.unregister(handle)
            handle.remove()
        owned.controls, owned.inputs, owned.note = [], [], None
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
