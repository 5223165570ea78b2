"""The live simulation session: one thread owns the physics and publishes snapshots.

The thread applies the viewers' commands (:mod:`app.live.commands`) in the order they came,
between steps; steps the gyroscopic arm and its k^g = 0 ghost in real time (a batch of
physics steps per wall-clock tick, at a chosen slow-motion factor); keeps trails and plot
histories in ring buffers; and publishes a
:class:`~app.live.snapshot.Snapshot` at display rate. Nothing a user does stops it: a bad
request is refused with a message, a diverging run pauses and waits for a reset.
"""

from __future__ import annotations

import collections
import math
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any, Literal

import numpy as np

import gyrodemo as gd
from gyrodemo import diagnostics, kernel_prep
from gyrodemo.control import only_law
from gyrodemo.demo_file import settings_of
from gyrodemo.orientations.base import FrameGoal
from gyrodemo.replay import place_goal
from gyrodemo.sim_state import SimState
from gyrodemo.tape import ChangeEvent, Event, GoalEvent, Tape, TapeRecorder

from . import catalog, probe
from .arms import REPLAY_AFTER_S, TRAIL_DT_S, TRAIL_LEN, LiveArm, settled
from .commands import (
    GOES_ON,
    LOADS,
    TAKES_OVER,
    Change,
    Command,
    Fork,
    MoveGoal,
    Play,
    Reload,
    Reset,
    RestoreGoal,
    Scrub,
    Step,
    Switch,
)
from .history import History, Moment
from .intent import ASKED_OF_THE_RUN, Batch, Intent, Levels
from .kinematics import reach_estimate
from .pacing import Pacer
from .playback import TapePlayer
from .ring import Ring
from .snapshot import Snapshot

NoticeColor = Literal["red", "yellow", "green", "blue", "gray"]
"""The notification colours the app uses (a subset of viser's)."""

Notify = Callable[[str, str, NoticeColor], None]
"""(title, body, colour) -> None: tell every connected client."""

TICK_S = 1.0 / 60.0
PUBLISH_S = 1.0 / 30.0
PLOT_LEN = 300


class Session:
    """One simulation shared by every viewer.

    Args:
        scenario: What to run first (see :func:`gyrodemo.app.live.catalog.choose`).
        notify: Called from the session thread to tell every client something.

    """

    def __init__(
        self,
        scenario: gd.Scenario,
        notify: Notify | None = None,
        kernels: kernel_prep.Preparation | None = None,
    ):
        self.kernels = kernels
        """Compiles the kernels in the background while the run goes on interpreted (None:
        compiled in the foreground on first use, the library's default)."""
        self._kernel_modules: list[str] = []
        self.intent = Intent()
        self.notify: Notify = notify or (lambda title, body, color: None)
        self.version = 0
        self.status = "running"
        self.rtf = math.nan
        """Real-time factor: simulated time over the time asked for (slow motion counted)."""
        self.playback = math.nan
        """Simulated seconds per wall-clock second actually achieved (the slow-motion speed)."""
        self.errors: collections.deque[str] = collections.deque(maxlen=50)
        """The latest errors' tracebacks (bounded)."""
        self._snapshot: Snapshot | None = None
        self._snap_lock = threading.Lock()
        self._step_lock = threading.Lock()
        """Held while a tick changes or steps the run (see checkpoint)."""
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._serial = 0
        self._settled_s = 0.0
        self._motion_t0 = 0.0
        self._simulated_s = 0.0
        """Simulated seconds stepped in total (for the real-time factor)."""
        self.resets = 0
        """Runs restarted from the start (Reset, the loop, a first viewer)."""
        self.ticks = 0
        """Ticks the session thread has finished: what was asked before one began is applied
        once the count has gone up twice (tests wait for that, not for a time)."""
        self.loops = 0
        """Of those, the loop's own restarts (the motion over, a tape at its end)."""
        self.last_run_s = math.nan
        """Simulated time at which the last reset ended the run [s]."""
        self.history = History()
        """The current run's checkpoints, trail points and plot rows (scrubbing)."""
        self._history_text_at = -math.inf
        self._history_described = ""
        self._scrubbed: Moment | None = None
        """The past moment shown while scrubbing (None: the run's present)."""
        self._player: TapePlayer | None = None
        """The tape being played, with the settings held over it (None: the run is live)."""
        self.last_tape: Tape | None = None
        """The input tape of the run the last reset ended (None: none since the switch)."""
        self._recorder: TapeRecorder
        self._robot: gd.Robot
        self._scenario: gd.Scenario
        self.preset: gd.Scenario
        """The scenario as loaded (Reload preset returns to it)."""
        self._main: LiveArm
        self._ghost: LiveArm
        self._dt: float
        self._trail_every: int
        self._load(scenario)
        self._publish(Levels())

    # ------------------------------------------------------------------ public
    @property
    def scenario(self) -> gd.Scenario:
        """The scenario now running (gains as last applied)."""
        return self._scenario

    @property
    def robot(self) -> gd.Robot:
        """The robot now running."""
        return self._robot

    @property
    def sim(self) -> gd.Simulator:
        """The gyroscopic simulator (read it only while the thread is stopped, or in tests)."""
        return self._main.sim

    @property
    def ghost(self) -> gd.Simulator:
        """The k^g = 0 ghost simulator."""
        return self._ghost.sim

    def propose(self, **changes: object) -> gd.Scenario:
        """Validate changes against the current scenario plus pending ones; queue them.

        Raises:
            ValueError: Unknown field, value out of range, or a setting this robot cannot
                take; nothing is queued.

        """
        # the changes on top of those queued, in one pass (it checks only the changed fields)
        candidate = gd.with_changes(self._scenario, **{**self.intent.pending_changes(), **changes})
        if not only_law(changes) or not _scalar(candidate, changes):
            # what depends on the arm (entry counts, modes it takes) needs a controller
            gd.Controller(self._robot, candidate)  # own Data: safe off the session thread
        self.intent.put(Change(changes))
        return candidate

    def checkpoint(self) -> tuple[SimState, SimState]:
        """The class run's whole state now, between two ticks: (arm, ghost), as a fork takes."""
        with self._step_lock:
            return self._main.sim.state(), self._ghost.sim.state()

    def latest(self) -> Snapshot:
        """The most recent snapshot (never None once constructed)."""
        with self._snap_lock:
            assert self._snapshot is not None
            return self._snapshot

    def start(self) -> None:
        """Start the session thread."""
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="gyrodemo-session", daemon=True)
            self._thread.start()

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the session thread and wait for it (and the background compile)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        if self.kernels is not None:
            self.kernels.close()

    def run_headless(self, seconds: float) -> Snapshot:
        """Step ``seconds`` of simulated time on this thread, publishing as the thread does.

        ``seconds`` 0 applies what is pending and publishes, without a step.

        For tests and headless checks: the session thread must not be running.

        Raises:
            RuntimeError: The session thread is running.

        """
        if self.alive:
            raise RuntimeError("run_headless needs the session thread stopped")
        batch = self.intent.take()
        self._apply(batch)
        every = max(1, round(PUBLISH_S / self._dt))
        if seconds <= 0.0:  # apply what is pending, publish, step nothing
            self._guard(self._publish, batch.levels)
            return self.latest()
        for _ in range(max(1, round(seconds / self._dt / every))):
            if self.status != "running":
                break
            self._guard(self._advance, every)
            self._guard(self._publish, batch.levels)
        return self.latest()

    @property
    def simulated_s(self) -> float:
        """Simulated seconds stepped since the session started (resets do not rewind it)."""
        return self._simulated_s

    @property
    def alive(self) -> bool:
        """True while the session thread runs."""
        return self._thread is not None and self._thread.is_alive()

    # ------------------------------------------------------------------ the thread
    def _run(self) -> None:
        last = next_tick = last_pub = time.perf_counter()
        pacer = Pacer()
        # wall start, simulated so far, wall time asked for (x slow motion), wall time running
        window = [last, self._simulated_s, 0.0, 0.0]
        batch: Batch
        while not self._stop.is_set():
            now = time.perf_counter()
            wall, last = now - last, now
            with self._step_lock:  # a fork reads the state between two ticks
                batch = self.intent.take()
                levels, resets = batch.levels, self.resets
                self._apply(batch)
                if self.resets != resets:  # a run starts from its beginning: owe nothing
                    pacer.forgive()
                    last = time.perf_counter()
                if self.kernels is not None:
                    self._guard(self._need_kernels)  # a setting may have changed the law's
                    self._guard(self.kernels.poll)
                # (a pause the inputs themselves asked for, a question frozen at its start,
                # holds from this tick on)
                paused = levels.paused or self.intent.paused
                running = not paused and self.status == "running"
                self._guard(self._record_pause, not running)
                if running:
                    self._guard(self._advance, pacer.due(wall, levels.slowmo, self._dt))
                    window[2] += wall * levels.slowmo
                    window[3] += wall
                    if levels.loop:
                        self._guard(self._maybe_replay, wall)
                if not (running and levels.loop):
                    self._settled_s = 0.0
                if not running:
                    pacer.forgive()
                if now - window[0] >= 1.0:
                    sim_dt = self._simulated_s - window[1]  # resets and replays don't count
                    # over half a second of running: slow motion at 0.02 still gets a factor
                    self.rtf = sim_dt / window[2] if window[3] > 0.5 and window[2] > 0 else math.nan
                    self.playback = sim_dt / window[3] if window[3] > 0.05 else math.nan
                    window[:] = [now, self._simulated_s, 0.0, 0.0]
                if now - last_pub >= PUBLISH_S or batch.steps:
                    last_pub = now
                    self._guard(self._publish, levels)
                self.ticks += 1
            next_tick += TICK_S
            delay = next_tick - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            else:
                next_tick = time.perf_counter()

    def _need_kernels(self) -> None:
        """Tell the preparation which kernels the run uses now (on a new one: compiled then)."""
        if self.kernels is None:
            return
        sims = [self._main.sim, self._ghost.sim]
        modules = kernel_prep.step_modules(sims)
        if modules != self._kernel_modules:
            self._kernel_modules = modules
            self.kernels.need(sims)

    @property
    def compiling(self) -> float | None:
        """How far the background compile has come (0..1); None: the kernels are compiled."""
        return None if self.kernels is None else self.kernels.fraction

    def _guard(self, fn: Callable, *args: object) -> None:
        """Run one part of a tick; any error pauses with a message instead of killing us."""
        try:
            fn(*args)
        except gd.SimulationDiverged as err:
            self._diverged(str(err))
        except Exception as err:  # noqa: BLE001 - the session must survive anything
            msg = f"{type(err).__name__}: {err}"
            self.errors.append(traceback.format_exc())
            self.notify("Error", msg, "red")

    def _diverged(self, message: str) -> None:
        self.status = "diverged"
        self.intent.set_paused(True)
        self.notify(
            "Simulation diverged", f"{message}. Paused; lower the gains or press Reset.", "red"
        )

    def _advance(self, n: int) -> None:
        main, ghost = self._main, self._ghost
        every = self._trail_every
        done = 0
        while done < n:
            # batched up to the next trail point: one call per arm, not one per step
            chunk = min(n - done, every - main.sim.step_count % every)
            to_event = self._steps_to_next_event()
            if to_event is not None:
                chunk = min(chunk, to_event)
            main.sim.advance(chunk)
            ghost.sim.advance(chunk)
            done += chunk
            self._play_due()
            if main.sim.step_count % every == 0:
                for i, arm in enumerate((main, ghost)):
                    row = arm.push_trail()
                    if row is not None:
                        self.history.trail_point(i, main.sim.t, np.asarray(row))
            if self.history.due(main.sim.t):
                self.history.record(main.sim.state(), ghost.sim.state())
        if n:
            self._plots_due = True
            self._simulated_s += n * self._dt

    def _maybe_replay(self, wall_s: float) -> None:
        """The loop: once the motion is over for REPLAY_AFTER_S, run it again from the start.

        A tape being played loops at its own end instead.
        """
        if self._player is not None:
            return
        self._settled_s = self._settled_s + wall_s if self.motion_over() else 0.0
        if self._settled_s >= REPLAY_AFTER_S:
            self._reset()
            self.loops += 1

    @property
    def requested_resets(self) -> int:
        """Restarts someone asked for (Reset, a first viewer, a switch), not the loop's."""
        return self.resets - self.loops

    def motion_over(self) -> bool:
        """True once both arms settled at the goal, or the scenario's duration passed.

        The duration counts from the last reset or goal move; it ends runs that never
        settle (an unreachable goal, friction holding an arm short of it).
        """
        if self._main.sim.t - self._motion_t0 >= self._scenario.duration_s:
            return True
        return all(settled(arm.sim) for arm in (self._main, self._ghost))

    # ------------------------------------------------------------------ commands
    def _apply(self, batch: Batch) -> None:
        """Apply the commands the callbacks queued, in the order they came, between ticks.

        After a divergence any change recovers: a switch loads the new run; a gain change,
        a goal drag or Reset start the arms over from the start (the diverged state is not
        worth keeping). The status and the pause then agree again: running. A load (switch,
        reload) drops what was asked of the run it replaced and came with it. A command
        that fails is reported and the ones after it still apply.
        """
        if self._scrubbed is not None and not batch.levels.paused:
            self._guard(self._fork_here)  # resumed: going on from the moment shown
        loaded = False
        for command in batch.commands:
            if loaded and isinstance(command, ASKED_OF_THE_RUN):
                continue  # asked of the run the load replaced
            self._guard(self._apply_one, command, batch.levels)
            loaded = loaded or isinstance(command, LOADS)

    def _apply_one(self, command: Command, levels: Levels) -> None:
        diverged = self.status == "diverged"
        if self._scrubbed is not None and isinstance(command, GOES_ON):
            self._fork_here()  # going on from the moment shown, with the settings as they are
        if self._player is not None and isinstance(command, TAKES_OVER):
            self._player = None  # someone took over: the run goes on from here, recorded
        match command:
            case Play(tape, held):
                self._start_playing(tape, dict(held))
            case Switch() | Reload():
                self._load_asked(command, diverged)
            case Change(changes):
                self._apply_changes(dict(changes))
                if diverged:
                    self._reset()
            case Reset(then_pause):
                self._reset()
                if then_pause:
                    self.intent.set_paused(True)
            case MoveGoal(position, rotation):
                if diverged:
                    self._reset()
                self._set_goal(position, rotation)
            case RestoreGoal():
                if diverged:
                    self._reset()
                self._restore_goal()
            case Scrub(t):
                self._scrub_to(t)
            case Step(n):
                if (levels.paused or self.intent.paused) and self.status == "running":
                    self._record_pause(True)  # the tape has the pause before the steps
                    self._advance(n)
            case Fork():
                pass  # (going on from the moment shown, above)
            case _:
                raise TypeError(f"not a command of the run: {command!r}")

    def _load_asked(self, command: Switch | Reload, diverged: bool) -> None:
        """Load the run a switch or reload asks for (a switch to the run here: nothing)."""
        if isinstance(command, Reload):
            sc, name = self.preset, self.preset.name
        else:
            here = self._scenario.name if command.kind == "scenario" else self._robot.name
            if command.name == here:
                return
            name = command.name
            if command.kind == "scenario":
                sc = gd.scenario(name)
            else:
                sc = catalog.scenario_for_robot(name)
        try:
            self._load(sc)
        except Exception as err:
            raise ValueError(f"cannot switch to {name}: {err}") from err
        if diverged:
            self.status = "running"
            self.intent.set_paused(False)

    def _new_tape(self) -> None:
        """Start recording the run from its start (step 0), with the goal it has."""
        sim = self._main.sim
        self._recorder = TapeRecorder(sim.scenario, self._robot.name, sim.dt)
        self._record_goal()

    def _record_goal(self) -> None:
        ctrl = self._main.sim.controller
        self._recorder.goal(self._main.sim.step_count, ctrl.goal, ctrl.path.params)

    def tape(self) -> Tape:
        """The current run's input tape so far (from its last reset or switch)."""
        with self._step_lock:
            return self._recorder.tape(self._main.sim.step_count)

    def _apply_changes(self, changes: dict[str, Any]) -> None:
        law_before = self._scenario.law
        sc = self._main.sim.apply_changes(**changes)  # checks only what changed
        self._recorder.change(self._main.sim.step_count, changes)
        ghost_changes = catalog.ghost_changes(changes)
        if ghost_changes:  # the ghost keeps its gyroscopic gains at zero
            self._ghost.sim.apply_changes(**ghost_changes)
        if sc.law != law_before:  # other plots: a new history, a rebuilt scene
            self._plots = Ring(PLOT_LEN, probe.row_width(sc.law, self._robot.nv))
            self.version += 1
        self._scenario = sc
        self._dt = self._main.sim.dt
        self._trail_every = max(1, round(TRAIL_DT_S / self._dt))
        self._settled_s = 0.0

    # ------------------------------------------------------------------ history
    @property
    def scrubbed_t(self) -> float | None:
        """The past time shown while scrubbing (None: the present)."""
        return None if self._scrubbed is None else self._scrubbed.t

    def _record_pause(self, paused: bool) -> None:
        """Note a pause on the tape (not while a past moment is shown: it is not the run's)."""
        if self._scrubbed is None:
            self._recorder.pause(self._main.sim.step_count, paused)

    def _history_text(self) -> str:
        """The history's description, refreshed once a second (it sums every array)."""
        now = time.monotonic()
        if now - self._history_text_at >= 1.0 or self._scrubbed is not None:
            self._history_text_at = now
            self._history_described = self.history.describe()
        return self._history_described

    def _scrub_to(self, t: float) -> None:
        """Show the run as it was at the latest checkpoint at or before ``t``, paused."""
        moment = self.history.at(t)
        if moment is None:
            return
        self._player = None  # scrubbing a demo stops it playing
        self._main.sim.restore(moment.main)
        self._ghost.sim.restore(moment.ghost)
        for i, arm in enumerate((self._main, self._ghost)):
            arm.show_trail(self.history.trail_until(i, moment.t, TRAIL_LEN))
        width = probe.row_width(self._scenario.law, self._robot.nv)
        rows = self.history.plots_until(moment.t, PLOT_LEN, width)
        self._plots.clear()
        for row in rows:
            self._plots.push(row)
        self._scrubbed = moment
        self.status = "running"
        self.intent.set_paused(True)

    def _fork_here(self) -> None:
        """Go on from the moment shown: later history and inputs dropped, today's settings."""
        moment = self._scrubbed
        assert moment is not None
        self._scrubbed = None
        self.history.forget_after(moment.t)
        self._recorder.truncate(moment.main.step_count)
        now = self._scenario  # what the sliders say; the checkpoint ran with its own
        self._scenario = self._main.sim.scenario
        changes = settings_of(now, self._main.sim.scenario)
        if changes:
            self._apply_changes(changes)
        self._motion_t0 = self._main.sim.t
        self._settled_s = 0.0

    # ------------------------------------------------------------------ playing a tape
    @property
    def playing(self) -> Tape | None:
        """The tape being played (None: the run is live)."""
        return None if self._player is None else self._player.tape

    @property
    def held(self) -> dict[str, Any]:
        """Settings held over the tape being played (empty: it plays as recorded)."""
        return dict(self._player.held) if self._player is not None else {}

    def _start_playing(self, tape: Tape, held: dict[str, Any] | None = None) -> None:
        """Load the tape's scenario, start at step 0 and play its events as they come.

        ``held``: settings set from the start and kept (see :class:`.playback.TapePlayer`).
        """
        if tape.robot != self._robot.name or tape.scenario.name != self._scenario.name:
            self._load(tape.scenario)  # another arm or preset: meshes and panel anew
        else:
            back = settings_of(tape.scenario, self._scenario)  # the same one, other settings
            if back:
                self._apply_changes(back)
        player = TapePlayer(tape, held)
        if player.held:
            self._apply_changes(player.held)
        self._reset()
        self._player = player
        self._play_due()

    def _play_due(self) -> None:
        """Apply the tape's events due at this step (the step the live run applied them).

        At the tape's end the run starts again with the tape's first settings. A tape
        whose event cannot be applied stops playing (the run goes on live) rather than
        failing every tick.
        """
        player = self._player
        if player is None:
            return
        try:
            self._apply_events(player.due(self._main.sim.step_count))
            if player.at_end(self._main.sim.step_count):  # again from the start
                back = settings_of(player.start_settings, self._scenario)
                if back:
                    self._apply_changes(back)
                self._reset()
                self.loops += 1
                self._player = player
                player.rewind()
                self._apply_events(player.due(0))  # the step-0 events (a tape has a step)
        except Exception:
            self._player = None
            raise

    def _apply_events(self, events: list[Event]) -> None:
        for event in events:
            if isinstance(event, GoalEvent):
                for arm in (self._main, self._ghost):
                    place_goal(arm.sim.controller, event)
                self._record_goal()
                self._motion_t0 = self._main.sim.t
            elif isinstance(event, ChangeEvent):
                self._apply_changes(dict(event.changes))

    def _steps_to_next_event(self) -> int | None:
        """Physics steps until the tape's next event or its end (None: not playing)."""
        if self._player is None:
            return None
        return self._player.steps_to_next(self._main.sim.step_count)

    def _restore_goal(self) -> None:
        """Both arms retarget the scenario's own goal from where they are."""
        preset = gd.Controller(self._robot, self._scenario)  # the goal the scenario sets
        for arm in (self._main, self._ghost):
            arm.sim.controller.set_goal(
                preset.goal_position, preset.R_goal, preset.goal_axis, theta=preset.goal_theta
            )
        self._record_goal()
        self._motion_t0 = self._main.sim.t
        self._settled_s = 0.0

    def _set_goal(self, position: np.ndarray, rotation: np.ndarray | None) -> None:
        position = self.reach.clamp(position)  # a far drag aims at the edge of the reach
        pos = position[:2] if self._robot.planar else position
        # the mode says what a turned gizmo sets: R̄ (full), ā (axis), θ̄ (planar pose)
        mode = gd.orientation_mode(self._scenario.orientation)
        goal = mode.from_frame(rotation) if rotation is not None else FrameGoal()
        for arm in (self._main, self._ghost):
            arm.sim.controller.set_goal(pos, goal.rotation, goal.axis, theta=goal.theta)
        self._record_goal()
        # retargeted online: a new motion starts here, the loop waits for it to settle
        self._motion_t0 = self._main.sim.t
        self._settled_s = 0.0

    def _reset(self) -> None:
        """Both arms back to the start at rest; the goal stays, the path re-anchors."""
        self.last_run_s = self._main.sim.t
        if self._main.sim.step_count:
            self.last_tape = self._recorder.tape(self._main.sim.step_count)
        for arm in (self._main, self._ghost):
            arm.sim.reset()
            arm.clear_trail()
        self._new_tape()
        self.history.clear()
        self._scrubbed = None
        self._plots.clear()
        self._plots_due = True
        self.resets += 1
        self._motion_t0 = 0.0
        self._settled_s = 0.0
        self.status = "running"
        self.intent.set_paused(False)

    def _load(self, sc: gd.Scenario) -> None:
        robot = gd.load_robot(sc.robot, ee_frame=sc.ee_frame or None)
        main, ghost = LiveArm(robot, sc), LiveArm(robot, catalog.ghost_of(sc))
        self._robot, self._scenario, self._main, self._ghost = robot, sc, main, ghost
        self._need_kernels()
        self.last_tape = None
        self._new_tape()
        self.history.clear()
        self._scrubbed = None
        self.reach = reach_estimate(robot)
        self._dt = main.sim.dt
        self._trail_every = max(1, round(TRAIL_DT_S / self._dt))
        self._plots = Ring(PLOT_LEN, probe.row_width(sc.law, robot.nv))
        self._plots_due = True
        self.preset = sc
        self._motion_t0 = 0.0
        self._settled_s = 0.0
        self.status = "running"
        self.version += 1

    # ------------------------------------------------------------------ publishing
    def _publish(self, levels: Levels) -> None:
        main, ghost = self._main, self._ghost
        ctrl = main.sim.controller
        controlled = ctrl.last is not None or ctrl.joint_law  # the law has run (or needs none)
        if self._plots_due and controlled:
            row = probe.plot_row(main.sim, ghost.sim)
            self._plots.push(row)
            self.history.plot_row(np.asarray(row))
            self._plots_due = False
        view = main.view()
        forces = diagnostics.step_forces(ctrl, main.sim.v, main.sim.q) if controlled else {}
        theta = ctrl.task_point(view.ee, view.R)[-1] if ctrl.planar_pose else 0.0
        goal = probe.to_world(ctrl.goal_position, self._robot.planar)[0]
        self._serial += 1
        snap = Snapshot(
            serial=self._serial,
            version=self.version,
            robot=self._robot,
            scenario=self._scenario,
            t=main.sim.t,
            rtf=self.rtf,
            playback=self.playback,
            paused=levels.paused or self.status != "running",
            status=self.status,
            main=view,
            ghost=ghost.view(),
            path=probe.path_points(ctrl),
            goal=goal,
            goal_rotation=goal_frame(ctrl),
            reachable=ctrl.joint_law
            or bool(np.linalg.norm(goal - self.reach.centre) <= 0.98 * self.reach.outer),
            reach=self.reach,
            forces=forces,
            field=probe.field_arrows(ctrl, view.ee, theta) if levels.want_field else None,
            plots=self._plots.rows(),
            replay_in_s=(
                max(0.0, REPLAY_AFTER_S - self._settled_s) if self._settled_s > 0 else None
            ),
            playing_demo=self._player is not None,
            scrubbed_t=self.scrubbed_t,
            history_end=self.history.span[1] if self.history.moments else 0.0,
            history_text=self._history_text(),
            compiling=self.compiling,
        )
        with self._snap_lock:
            self._snapshot = snap


def _scalar(sc: gd.Scenario, changes: dict[str, object]) -> bool:
    """Every changed setting of ``sc`` is one number: its range check says all there is."""
    return all(isinstance(sc.value(name), float) for name in changes)


def goal_frame(ctrl: gd.Controller) -> np.ndarray:
    """The goal gizmo's frame: the goal rotation, or a frame on the axis or the angle."""
    return ctrl.mode.frame(ctrl.orientation_goal)
