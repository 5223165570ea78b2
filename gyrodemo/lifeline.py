"""Worker processes that never outlive the program that started them.

Two halves:

- :func:`ended_by_signals` turns SIGTERM and SIGHUP (a service manager's stop, a closed
  terminal) into the same orderly exit as Ctrl-C: the ``finally`` blocks run, so the
  program stops its pools; then the process ends by the signal it got, so whoever started
  it sees the conventional status (``-15`` from :mod:`subprocess`, ``143`` in a shell).
  SIGINT counts even when the program was started with it ignored (as a shell does for a
  background job: ``gyrodemo serve &`` then ``kill -INT``), and the unwinding has a
  deadline: whatever still waits after :data:`UNWIND_DEADLINE_S`, the process ends by the
  signal all the same (its workers follow by their lifeline).
- :func:`lifeline` and :func:`hold_on`: an out-of-memory kill or SIGKILL runs no
  ``finally``. Each worker is handed the read end of a pipe whose only write end stays in
  the parent; when the parent dies, however it dies, the kernel closes that end, the
  worker's read reaches end-of-file and the worker exits at once. (A
  ``ProcessPoolExecutor``'s workers would not notice otherwise: each holds both ends of its
  call queue, so they wait on it for good, re-parented to PID 1. Linux's parent-death
  signal fires when the *thread* that started the child ends, which a pool started from a
  callback thread does.)
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from multiprocessing.connection import Connection

PR_SET_PDEATHSIG = 1
"""prctl(2)'s option: the signal a child gets when its parent dies."""

ENDING_SIGNALS = (signal.SIGTERM, signal.SIGHUP, signal.SIGINT)
"""Signals that end a program in order (SIGINT as KeyboardInterrupt, as Python does)."""

UNWIND_DEADLINE_S = 10.0
"""Seconds an ending signal leaves the ``finally`` blocks before the process ends anyway."""

SIG_DFL = 0
"""The C library's ``SIG_DFL``: a signal's default action."""

_lock = threading.Lock()
_ends: tuple[Connection, Connection] | None = None


class Ended(BaseException):
    """Raised in the main thread by an ending signal (a BaseException, like Ctrl-C's)."""

    def __init__(self, signum: int):
        super().__init__(f"ended by {signal.Signals(signum).name}")
        self.signum = signum


@contextlib.contextmanager
def ended_by_signals(deadline_s: float = UNWIND_DEADLINE_S) -> Iterator[None]:
    """Run the body; SIGTERM, SIGHUP and SIGINT end it through its ``finally`` blocks.

    After the body has unwound, the process ends by the signal it got (its default action
    restored), so its exit status is the conventional one. If the unwinding is not done
    ``deadline_s`` after the signal (a worker that will not stop, a wait without a
    timeout), the process ends by that signal then. Call from the main thread.
    """

    def end(signum: int, _frame: object) -> None:
        _end_by_deadline(signum, deadline_s)
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Ended(signum)

    previous = {s: signal.signal(s, end) for s in ENDING_SIGNALS}
    got: int | None = None
    try:
        yield
    except Ended as ended:
        got = ended.signum
    except KeyboardInterrupt:
        got = signal.SIGINT
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if got is not None:
        die_by(got)


_deadline_started = threading.Event()


def _end_by_deadline(signum: int, deadline_s: float) -> None:
    """Start (once per process) the clock after which ``signum`` ends the process."""
    if _deadline_started.is_set():
        return
    _deadline_started.set()

    def expire() -> None:
        time.sleep(deadline_s)
        # not the main thread, so not signal.signal: the C library's own call
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.signal(signum, SIG_DFL)
            os.kill(os.getpid(), signum)
        finally:
            os._exit(128 + signum)

    threading.Thread(target=expire, name="unwind-deadline", daemon=True).start()


def die_by(signum: int) -> None:
    """End this process by ``signum`` with its default action (the conventional status)."""
    signal.signal(signum, signal.SIG_DFL)
    os.kill(os.getpid(), signum)
    os._exit(128 + signum)  # pragma: no cover - only if the signal was blocked


def lifeline() -> Connection:
    """The read end to hand to a worker process (see :func:`hold_on`); call in the parent.

    One pipe for the whole process: its write end is never written, never handed to a
    child, and closes only when this process ends.
    """
    global _ends
    with _lock:
        if _ends is None:
            _ends = multiprocessing.Pipe(duplex=False)
        return _ends[0]


def end_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: queued work cancelled, running work ended with its worker.

    ``shutdown`` alone lets each running call finish (a map's cell, a sweep's run: seconds),
    and the ``with`` statement's waits for every queued one too.
    """
    found = getattr(pool, "_processes", None) or {}
    processes = list(found.values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(timeout=5.0)


def hold_on(line: Connection) -> None:
    """In a worker: exit the moment the parent that gave ``line`` is gone.

    Starts a daemon thread that waits on ``line``; it wakes only at end-of-file, when the
    parent's end closed, and ends the worker with status 1 without running its cleanup
    (there is no one left to report to).
    """
    if _ends is not None:  # a forked worker got the write end too: its copy must go
        _ends[1].close()

    def wait() -> None:
        try:
            while True:
                line.recv_bytes()  # nothing is ever sent: returns only by raising
        except (EOFError, OSError):
            os._exit(1)

    threading.Thread(target=wait, name="lifeline", daemon=True).start()


def dies_with_parent() -> None:
    """In a child, before ``exec``: the kernel ends it (SIGTERM) when its parent dies.

    For ``subprocess.Popen(preexec_fn=dies_with_parent)`` of a program that holds no
    lifeline of ours (``gyrodemo serve`` started by ``bench``): even a SIGKILL of the parent
    leaves nothing running. Linux only; elsewhere it does nothing.
    """
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except (OSError, AttributeError):
        pass
