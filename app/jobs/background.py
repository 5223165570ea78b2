"""The app's one scheduler for background work: worker processes at the lowest priority.

Headless work goes here, never on the server's own interpreter (its GIL draws every
client and steps the class run): gain maps' cells (:mod:`app.jobs.explore`) in the *bulk*
lane, one worker per core; and the short jobs a presenter waits for (a published page, a
trail question's candidates, a replay's comparison, a map's picture) in the *quick* lane,
one worker of its own, so they need not queue behind a map's hundreds of cells. The
workers start on first use and lower their own priority, so the class run, the server and
the students' sandboxes get the cores first: the bulk lane to nice :data:`NICE`, which
takes only the cores no one else wants; the quick lane to nice :data:`QUICK_NICE`, which
still gets about a tenth of a core when the class keeps both busy, so what a presenter
waits for (seconds of work) arrives in a minute at worst rather than never.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from multiprocessing.connection import Connection
from typing import Any

from gyrodemo import own_arm
from gyrodemo.lifeline import end_pool, hold_on, lifeline
from gyrodemo.robots import RobotSpec

NICE = 19
"""The bulk lane's priority: the lowest (a share of 15 against a normal process's 1024)."""

QUICK_NICE = 10
"""The quick lane's priority: a share of 110 against a normal process's 1024."""


def _start_worker(line: Connection, arms: dict[str, RobotSpec], nice: int) -> None:
    """In each worker: die with the server, know the operator's arms, yield the cores.

    See :mod:`gyrodemo.lifeline` and :mod:`gyrodemo.own_arm`.
    """
    hold_on(line)
    own_arm.adopt(arms)
    try:
        os.nice(nice)
    except OSError:  # pragma: no cover - a platform without nice
        pass


class BackgroundPool:
    """Low-priority worker processes, shared by every background job of the app.

    Args:
        workers: Worker processes (default: the cores).
        nice: How much the workers lower their priority (``os.nice``'s increment).

    """

    def __init__(self, workers: int | None = None, nice: int = NICE):
        self.workers = workers or os.cpu_count() or 1
        self.nice = nice
        self._pool: ProcessPoolExecutor | None = None
        self._lock = threading.Lock()

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future[Any]:
        """Run ``fn(*args)`` in a worker (``fn`` must be a top-level function)."""
        with self._lock:
            for _ in range(2):
                if self._pool is None:
                    self._pool = ProcessPoolExecutor(
                        max_workers=self.workers,
                        mp_context=multiprocessing.get_context("spawn"),  # the server has threads
                        initializer=_start_worker,
                        initargs=(lifeline(), own_arm.registered(), self.nice),
                    )
                try:
                    return self._pool.submit(fn, *args)
                except BrokenProcessPool:  # a worker died: the executor is done for; anew
                    self._pool.shutdown(wait=False, cancel_futures=True)
                    self._pool = None
            raise RuntimeError("the background workers cannot start")

    def close(self) -> None:
        """Stop the workers (pending work is cancelled)."""
        with self._lock:
            pool, self._pool = self._pool, None
        if pool is None:
            return
        end_pool(pool)  # a running cell or question would hold its worker seconds more


class Background:
    """The app's two lanes of background work (see the module docs)."""

    def __init__(self, workers: int | None = None):
        self.bulk = BackgroundPool(workers)
        self.quick = BackgroundPool(1, nice=QUICK_NICE)

    def run(self, fn: Callable[..., Any], *args: Any, timeout_s: float = 180.0) -> Any:
        """``fn(*args)`` in the quick lane, waited for (from a callback thread, not the GIL)."""
        return self.quick.submit(fn, *args).result(timeout=timeout_s)

    def close(self) -> None:
        """Stop both lanes."""
        self.bulk.close()
        self.quick.close()
