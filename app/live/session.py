"""The live simulation session: one thread owns the physics and publishes snapshots.

The thread applies the viewers' commands (:mod:`app.live.commands`) in the order they came,
between steps; steps the gyroscopic arm and its k^g = 0 ghost in real time (a batch of
physics steps per wall-clock tick, at a chosen slow-motion factor); keeps trails and plot
histories in ring buffers; and publishes a
:class:`~app.live.snapshot.Snapshot` at display rate. Nothing a user does stops it: a bad
request is refused with a message, a diverging run pauses and waits for a reset.

:class:`Session` is the thread, its public face and the commands' dispatch; its parts,
each run on the same thread: :mod:`.run_changes` (load, settings, goal, reset),
:mod:`.tapes` (recording the run, playing a tape), :mod:`.scrubbing` (the history) and
:mod:`.publishing` (the snapshot).
"""

from __future__ import annotations

import collections
import math
import threading
import time
import traceback
from collections.abc import Callable
from typing import Literal

import numpy as np

import gyrodemo as gd
from gyrodemo.law import kernel_prep
from gyrodemo.law.control import only_law
from gyrodemo.sim_state import SimState
from gyrodemo.tape import Tape, TapeRecorder

from .arms import REPLAY_AFTER_S, LiveArm, settled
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
from .pacing import Pacer
from .playback import TapePlayer
from .publishing import Publishing
from .run_changes import RunChanges
from .scrubbing import Scrubbing
from .snapshot import Snapshot
from .tapes import TapeDeck

NoticeColor = Literal["red", "yellow", "green", "blue", "gray"]
"""The notification colours the app uses (a subset of viser's)."""

Notify = Callable[[str, str, NoticeColor], None]
"""(title, body, colour) -> None: tell every connected client."""

TICK_S = 1.0 / 60.0
PUBLISH_S = 1.0 / 30.0


class Session(RunChanges, TapeDeck, Scrubbing, Publishing):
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


def _scalar(sc: gd.Scenario, changes: dict[str, object]) -> bool:
    """Every changed setting of ``sc`` is one number: its range check says all there is."""
    return all(isinstance(sc.value(name), float) for name in changes)
