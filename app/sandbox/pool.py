"""Worker processes for the students' sandboxes, managed one by one.

Sandbox physics must not share the server's interpreter lock with the class run, so each
sandbox lives in a worker process (several per worker, the workers sized to the cores).
The workers are plain ``multiprocessing`` processes, not a ``ProcessPoolExecutor``: an
executor breaks as a whole when one worker dies, while here a dead worker takes only its
own sandboxes. Their owners get a :class:`~app.sandbox.protocol.Notice` ("worker died")
and the worker is replaced, so they can fork again.

One reader thread waits on every worker's pipe and process sentinel at once; it keeps the
latest frame of each sandbox, its last :data:`PLOT_ROWS` plot rows (for its charts), the
trails of its arm and ghost and its desired path (:class:`Trails`, for its owner's scene),
and hands notices to ``on_notice``.
"""

from __future__ import annotations

import dataclasses
import itertools
import multiprocessing
import os
import threading
import time
from collections.abc import Callable
from multiprocessing.connection import Connection, wait
from typing import Any

import numpy as np

from gyrodemo import own_arm
from gyrodemo.lifeline import lifeline
from gyrodemo.sim_state import SimState

from ..live.arms import TRAIL_LEN
from ..live.ring import Ring
from . import protocol, worker

DEFAULT_MAX_SANDBOXES = 40
"""Sandboxes a pool takes by default. Each viewer forking a wam7 sandbox (arm and ghost)
and receiving its charts, the load test held 40 on this 2-core machine (class run 0.999,
sandboxes 0.999 at the lowest) and not 48 (sandboxes 0.92):
`python -m tests.tools.loadtest --sandboxes N`."""


PLOT_ROWS = 100
"""Plot rows kept per sandbox: 10 s at the worker's :data:`~app.sandbox.worker.PLOT_ROW_S`."""
STOP_GRACE_S = 2.0
"""How long the workers, all together, get to end after STOP before they are killed."""


class PoolFull(RuntimeError):
    """Every sandbox place is taken; the message says how many there are."""


@dataclasses.dataclass(frozen=True)
class Trails:
    """What a sandbox's owner sees drawn of its run besides the arms (copies)."""

    main: np.ndarray
    """The arm's last :data:`~app.live.arms.TRAIL_LEN` trail rows (n, 4), oldest first."""
    main_count: int
    """Rows the arm's trail received since the run (re)started (``ChunkedTrail.draw``)."""
    ghost: np.ndarray
    """The same of the ghost (m, 4)."""
    ghost_count: int
    epoch: int
    """Changes whenever the run starts over."""
    path: np.ndarray
    """The desired path in the world (k, 3); empty when there is none."""


class _Drawn:
    """The trails and path of one sandbox as the reader receives them."""

    def __init__(self) -> None:
        self.rings = (Ring(TRAIL_LEN, 4), Ring(TRAIL_LEN, 4))
        self.counts = [0, 0]
        self.epoch = 0
        self.path = np.zeros((0, 3))

    def take(self, frame: protocol.Frame) -> None:
        if frame.epoch != self.epoch:  # started over: the last run's trails go
            self.epoch = frame.epoch
            for ring in self.rings:
                ring.clear()
            self.counts = [0, 0]
        for i, rows in enumerate((frame.trail, frame.ghost_trail)):
            for row in rows:
                self.rings[i].push(row)
            self.counts[i] += len(rows)
        if frame.path is not None:
            self.path = frame.path

    def copy(self) -> Trails:
        main, ghost = self.rings
        return Trails(
            main.rows(), self.counts[0], ghost.rows(), self.counts[1], self.epoch, self.path
        )


@dataclasses.dataclass
class _Worker:
    process: Any
    conn: Connection
    sandboxes: set[int] = dataclasses.field(default_factory=set)
    lock: threading.Lock = dataclasses.field(default_factory=threading.Lock)


class SandboxPool:
    """Sandboxes in worker processes.

    Args:
        workers: Worker processes (default: the machine's cores, at least 1).
        max_sandboxes: Most sandboxes at once (a fork beyond raises :class:`PoolFull`).
        on_notice: Called from the reader thread with each sandbox's notice.

    """

    def __init__(
        self,
        workers: int | None = None,
        max_sandboxes: int = DEFAULT_MAX_SANDBOXES,
        on_notice: Callable[[protocol.Notice], None] | None = None,
    ):
        self.max_sandboxes = max_sandboxes
        self.on_notice = on_notice or (lambda notice: None)
        self._context = multiprocessing.get_context("spawn")  # the server runs threads
        self._workers = [self._start() for _ in range(max(1, workers or os.cpu_count() or 1))]
        self._where: dict[int, _Worker] = {}
        self._frames: dict[int, protocol.Frame] = {}
        self._frames_seen: dict[int, int] = {}
        self._rows: dict[int, Ring] = {}
        self._rows_seen: dict[int, int] = {}
        """Plot rows received per sandbox (so a reader knows when there are new ones)."""
        self._drawn: dict[int, _Drawn] = {}
        self._ids = itertools.count(1)
        self._mutex = threading.Lock()
        self._closed = False
        self._reader = threading.Thread(target=self._read, name="sandbox-reader", daemon=True)
        self._reader.start()

    # ------------------------------------------------------------------ commands
    def fork(self, state: SimState, ghost: SimState | None = None) -> int:
        """A new sandbox continuing from ``state`` (and its ghost from ``ghost``); its id.

        Raises:
            PoolFull: :attr:`max_sandboxes` sandboxes already run.

        """
        with self._mutex:
            if len(self._where) >= self.max_sandboxes:
                raise PoolFull(
                    f"all {self.max_sandboxes} sandboxes are taken; watch the class run,"
                    " or try again when someone goes back to class"
                )
            target = min(self._workers, key=lambda w: len(w.sandboxes))
            sid = next(self._ids)
            target.sandboxes.add(sid)
            self._where[sid] = target
        self._send(target, (protocol.FORK, sid, state, ghost))
        return sid

    def change(self, sandbox: int, **changes: Any) -> None:
        """Change settings of one sandbox by flat name (values checked by the caller)."""
        self._to(sandbox, (protocol.CHANGE, sandbox, changes))

    def set_goal(
        self,
        sandbox: int,
        position: Any,
        rotation: Any = None,
        axis: Any = None,
        theta: float | None = None,
    ) -> None:
        """Move one sandbox's goal (checked values; None keeps the current one)."""
        self._to(sandbox, (protocol.GOAL, sandbox, position, rotation, axis, theta))

    def pause(self, sandbox: int) -> None:
        """Stop stepping one sandbox; it keeps its state."""
        self._to(sandbox, (protocol.PAUSE, sandbox))

    def resume(self, sandbox: int) -> None:
        """Step a paused sandbox again from where it was."""
        self._to(sandbox, (protocol.RESUME, sandbox))

    def pause_all(self) -> None:
        """Pause every sandbox (the class is locked)."""
        for sid in self.sandboxes():
            self.pause(sid)

    def resume_all(self) -> None:
        """Resume every sandbox where it was (the class is unlocked)."""
        for sid in self.sandboxes():
            self.resume(sid)

    def drop(self, sandbox: int) -> None:
        """End one sandbox (its owner went back to class)."""
        with self._mutex:
            target = self._where.pop(sandbox, None)
            self._forget(sandbox)
            if target is not None:
                target.sandboxes.discard(sandbox)
        if target is not None:
            self._send(target, (protocol.DROP, sandbox))

    def drop_all(self) -> None:
        """End every sandbox (bring everyone back)."""
        for sid in self.sandboxes():
            self.drop(sid)

    # ------------------------------------------------------------------ reading
    def sandboxes(self) -> list[int]:
        """The ids of the running sandboxes."""
        with self._mutex:
            return sorted(self._where)

    def latest(self, sandbox: int) -> protocol.Frame | None:
        """The last frame a sandbox's worker published (None before its first)."""
        with self._mutex:
            return self._frames.get(sandbox)

    def frames_seen(self, sandbox: int) -> int:
        """How many frames a sandbox's worker has published.

        Its worker runs on while this count goes up: tests wait on it, not on a time.
        """
        with self._mutex:
            return self._frames_seen.get(sandbox, 0)

    def plot_rows(self, sandbox: int) -> tuple[np.ndarray, int]:
        """A sandbox's last plot rows, oldest first, and how many it has sent in all."""
        with self._mutex:
            ring = self._rows.get(sandbox)
            if ring is None:
                return np.zeros((0, 0)), 0
            return ring.rows(), self._rows_seen[sandbox]

    def trails(self, sandbox: int) -> Trails | None:
        """A sandbox's trails and desired path as received (None before its first frame)."""
        with self._mutex:
            drawn = self._drawn.get(sandbox)
            return None if drawn is None else drawn.copy()

    def worker_pids(self) -> list[int]:
        """The process id of each worker (for the load test, and a test that kills one)."""
        return [w.process.pid for w in self._workers]

    def worker_of(self, sandbox: int) -> int | None:
        """The process id of the worker a sandbox runs in."""
        with self._mutex:
            target = self._where.get(sandbox)
        return None if target is None else target.process.pid

    def close(self) -> None:
        """Stop every worker and the reader."""
        self._closed = True
        for w in self._workers:
            self._send(w, (protocol.STOP,))
        # one grace period for all of them: a worker busy in a long step (a compile on a
        # cold cache) reads its STOP late, and the server's exit must not wait for each
        deadline = time.monotonic() + STOP_GRACE_S
        for w in self._workers:
            w.process.join(timeout=max(0.0, deadline - time.monotonic()))
        for w in self._workers:
            if w.process.is_alive():
                w.process.kill()
                w.process.join(timeout=1.0)
            w.conn.close()
        self._reader.join(timeout=max(0.5, deadline - time.monotonic()))

    # ------------------------------------------------------------------ inside
    def _start(self) -> _Worker:
        ours, theirs = self._context.Pipe()
        process = self._context.Process(
            target=worker.run,
            args=(theirs, lifeline(), own_arm.registered()),
            name="gyrodemo-sandbox",
            daemon=True,
        )
        process.start()
        theirs.close()
        return _Worker(process, ours)

    def _to(self, sandbox: int, command: tuple[Any, ...]) -> None:
        with self._mutex:
            target = self._where.get(sandbox)
        if target is not None:
            self._send(target, command)

    @staticmethod
    def _send(target: _Worker, command: tuple[Any, ...]) -> None:
        with target.lock:
            try:
                target.conn.send(command)
            except (BrokenPipeError, OSError):
                pass  # a dead worker: the reader reports its sandboxes

    def _read(self) -> None:
        while not self._closed:
            with self._mutex:
                workers = list(self._workers)
            by_handle: dict[Any, _Worker] = {}
            for w in workers:
                by_handle[w.conn] = w
                by_handle[w.process.sentinel] = w
            for ready in wait(list(by_handle), timeout=0.2):
                w = by_handle[ready]
                if ready is w.conn:
                    self._drain(w)
                elif not self._closed:
                    self._replace(w)

    def _drain(self, w: _Worker) -> None:
        try:
            while w.conn.poll():
                message = w.conn.recv()
                if isinstance(message, protocol.Frame):
                    with self._mutex:
                        if message.sandbox in self._where:
                            self._keep(message)
                elif isinstance(message, protocol.Notice):
                    with self._mutex:
                        self._where.pop(message.sandbox, None)
                        self._forget(message.sandbox)
                        w.sandboxes.discard(message.sandbox)
                    self.on_notice(message)
        except (EOFError, OSError):
            if not self._closed:
                self._replace(w)

    def _keep(self, frame: protocol.Frame) -> None:
        """Keep a frame, its plot rows and its trail points (the mutex held)."""
        sid = frame.sandbox
        self._frames[sid] = frame
        self._frames_seen[sid] = self._frames_seen.get(sid, 0) + 1
        drawn = self._drawn.setdefault(sid, _Drawn())
        if frame.epoch != drawn.epoch and sid in self._rows:
            self._rows[sid].clear()  # started over: its charts begin again, as its trails
        drawn.take(frame)
        if len(frame.rows):
            ring = self._rows.get(sid)
            if ring is None:
                ring = self._rows[sid] = Ring(PLOT_ROWS, frame.rows.shape[1])
                self._rows_seen[sid] = 0
            for row in frame.rows:
                ring.push(row)
            self._rows_seen[sid] += len(frame.rows)

    def _forget(self, sandbox: int) -> None:
        """Forget a sandbox's frame, plot rows and trails (the mutex held)."""
        self._frames.pop(sandbox, None)
        self._frames_seen.pop(sandbox, None)
        self._drawn.pop(sandbox, None)
        self._rows.pop(sandbox, None)
        self._rows_seen.pop(sandbox, None)

    def _replace(self, dead: _Worker) -> None:
        """A worker died: report its sandboxes and start another in its place."""
        with self._mutex:
            if dead not in self._workers:
                return
            lost = sorted(dead.sandboxes)
            for sid in lost:
                self._where.pop(sid, None)
                self._forget(sid)
            self._workers[self._workers.index(dead)] = self._start()
        dead.conn.close()
        dead.process.join(timeout=1.0)
        for sid in lost:
            self.on_notice(
                protocol.Notice(
                    sid, "worker died", "this sandbox's worker process stopped; fork again"
                )
            )
