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

import math
import threading
import time
from collections.abc import Callable
from typing import Any

import viser

import gyrodemo as gd

from ..gui.plots import Charts
from ..gui.setting_controls import scaled, shown_value, slider_range
from ..live.kinematics import LinkPoser
from ..live.session import Session
from ..scene import Scene
from ..wire.controls import Controls, OnChange
from ..wire.devices import device_of, local_tab
from ..wire.inbound import Gate
from ..wire.viser_compat import remove_once
from .owned import (
    FORK_EVERY_S,
    LOCKED,
    LOCKED_REFUSAL,
    NOTE,
    SANDBOX_SLIDERS,
    Owned,
    fork_refusal,
)
from .pool import DEFAULT_MAX_SANDBOXES, PoolFull, SandboxPool
from .protocol import Notice
from .shadow import SandboxScene


class Sandboxes(SandboxScene):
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
        self._owned: dict[int, Owned] = {}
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
            owned = Owned(None, client, folder)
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
                    with self.owner_may_leave(owned):
                        owned.charts.update(rows)

    # ------------------------------------------------------------------ inside
    def _offer_button(self, owned: Owned) -> None:
        self._clear_controls(owned)
        gui, add = owned.client.gui, self._controls_of(owned)
        with owned.folder:
            owned.note = gui.add_markdown(NOTE[(False, self._locked)])
            button = add.button("Try it yourself", lambda client: self._fork(owned, client))
        owned.controls = [owned.note, button]
        owned.inputs = [button]
        self._show_lock(owned)

    def _show_lock(self, owned: Owned) -> None:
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

    def _controls_of(self, owned: Owned) -> Controls:
        """Adds controls to a student's panel, refused at the gate while the class is locked.

        The gate tells the sender alone, naming the control ("My K_p stiffness: the
        presenter locked the class; ...").
        """
        client = owned.client
        return Controls(client.gui, self.gate, client.client_id, guard=self._lock_refusal)

    def _lock_refusal(self) -> str | None:
        return LOCKED_REFUSAL if self._locked else None

    def _fork(self, owned: Owned, sender: viser.ClientHandle) -> None:
        if sender.client_id != owned.client.client_id:
            return
        client = owned.client
        with self._lock:
            if owned.sandbox is not None:
                return
            same_device = [o for o in self._owned.values() if o.device == owned.device]
            refusal = fork_refusal(
                same_device,
                locked=self._locked,
                scene_up=self.scene.version >= 0,
                compiling=self.session.compiling,
                wait_s=max(o.forked_at for o in same_device) + FORK_EVERY_S - self.clock(),
            )
            if refusal is not None:
                client.add_notification(*refusal, color="yellow")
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

    def _sandbox_panel(self, owned: Owned) -> None:
        self._clear_controls(owned)
        gui, add = owned.client.gui, self._controls_of(owned)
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
                valid = gd.PARAM_RANGES[field]
                change = self._changer(owned, field)
                inputs.append(add.slider(label, low, high, step, value, change, valid=valid))
            inputs.append(add.button("Back to class", lambda client: self._back(owned, client)))
        owned.controls = controls + inputs
        owned.inputs = inputs
        self._show_lock(owned)
        if self.plots_tab is not None:
            nv = self.session.latest().robot.nv
            with self.plots_tab, gui.add_folder("My run: live plots", order=-1.0) as folder:
                owned.plots = folder
                owned.charts = Charts(gui, sc, nv)
            owned.rows_drawn = 0

    def _changer(self, owned: Owned, field: str) -> OnChange[float]:
        def change(sender: viser.ClientHandle, value: float) -> None:
            if sender.client_id != owned.client.client_id:
                return
            with self._lock:
                if owned.sandbox is None or owned.scenario is None or self._pool is None:
                    return
                if self._locked:  # passed the gate just before the lock
                    return
                changes = {field: scaled(owned.scenario.value(field), value)}
                try:
                    owned.scenario = gd.with_changes(owned.scenario, **changes)
                except gd.InvalidScenario as err:
                    owned.client.add_notification("Not applied", str(err), color="red")
                    return
                self._pool.change(owned.sandbox, **changes)

        return change

    def _back(self, owned: Owned, sender: viser.ClientHandle) -> None:
        if sender.client_id != owned.client.client_id:
            return
        with self._lock:
            if self._locked:
                return
            self._end(owned)
            self._offer_button(owned)

    def _end(self, owned: Owned) -> None:
        if owned.sandbox is not None and self._pool is not None:
            self._pool.drop(owned.sandbox)
        owned.sandbox = None
        owned.scenario = None
        owned.goal = None
        self._unshadow(owned)

    def _clear_controls(self, owned: Owned) -> None:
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
