"""Nothing is left running after the server ends, whatever signal ends it.

Each test starts a real ``gyrodemo serve --classroom`` in a subprocess, makes it start every
kind of worker process (a student's arrival starts the sandbox workers; a presenter's gain
map starts the background pool, and with it multiprocessing's resource tracker), signals
it, and asserts that no process it started is alive 5 s after it is gone.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tools.waits import free_port, wait_for
from tools.wire import WireClient

STUDENT = "127.0.0.2"
"""Another device (a loopback address that is not this machine's own browser)."""


def children_of(pid: int) -> set[int]:
    """Every live descendant of ``pid`` (from /proc; zombies count as gone)."""
    parents: dict[int, int] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if fields[0] != "Z":
            parents[int(entry.name)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def alive(pids: set[int]) -> set[int]:
    """Those of ``pids`` still running (not gone, not a zombie)."""
    left = set()
    for pid in pids:
        try:
            stat = Path(f"/proc/{pid}/stat").read_text()
        except OSError:
            continue
        if stat[stat.rindex(")") + 2] != "Z":
            left.add(pid)
    return left


def answers(port: int) -> bool:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=1.0).close()
    except OSError:
        return False
    return True


def name_of(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:120]
    except OSError:
        return "?"


def as_a_background_job() -> None:
    """In the child: SIGINT and SIGHUP ignored, as ``nohup gyrodemo serve &`` starts it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)


@pytest.fixture
def server():
    port = free_port()
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    command = [sys.executable, "-m", "gyrodemo", "serve", "--classroom"]
    process = subprocess.Popen(
        [*command, "--host", "127.0.0.1", "--port", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=as_a_background_job,  # a signal sent on purpose must still end it
    )
    try:
        yield process, port
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
        for pid in alive(children_of(process.pid)):
            os.kill(pid, signal.SIGKILL)


def start_every_worker(process: subprocess.Popen, port: int) -> set[int]:
    """A student and a presenter's small gain map: the server's descendants, once all run."""
    url = f"ws://127.0.0.1:{port}"
    assert wait_for(lambda: answers(port), 120)
    student = WireClient(url, source=STUDENT)
    presenter = WireClient(url)  # this machine's browser: presents with one press
    try:
        assert wait_for(lambda: presenter.uuid_of("Present") is not None, 120)
        presenter.set_gui(presenter.uuid_of("Present"), True)
        assert wait_for(lambda: presenter.uuid_of("Map it") is not None, 60)

        def planned() -> bool:  # the plan line follows the steps once the panel is wired
            presenter.set_gui(presenter.uuid_of("x steps"), 2)
            presenter.set_gui(presenter.uuid_of("y steps"), 2)
            return "2 × 2 = 4 runs" in str(presenter.messages())

        assert wait_for(planned, 60, dt=0.5)
        presenter.set_gui(presenter.uuid_of("Map it"), True)
        names = lambda: [name_of(p) for p in children_of(process.pid)]  # noqa: E731
        # two sandbox workers, the map's workers (one per core), the resource tracker
        assert wait_for(lambda: sum("resource_tracker" in n for n in names()) >= 1, 120)
        assert wait_for(lambda: len(children_of(process.pid)) >= 4, 120), "\n".join(names())
        return children_of(process.pid)
    finally:
        student.close()
        presenter.close()


@pytest.mark.slow
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
@pytest.mark.live
def test_an_ending_signal_stops_every_worker_and_exits_by_that_signal(server, signum):
    process, port = server
    workers = start_every_worker(process, port)
    process.send_signal(signum)
    assert process.wait(timeout=20) == -signum  # the conventional status: ended by it
    assert wait_for(lambda: not alive(workers), 5), [name_of(p) for p in alive(workers)]


@pytest.mark.slow
@pytest.mark.live
def test_a_killed_server_s_workers_notice_and_exit_by_themselves(server):
    process, port = server
    workers = start_every_worker(process, port)
    process.kill()  # SIGKILL: no handler runs, no cleanup
    assert process.wait(timeout=10) == -signal.SIGKILL
    t0 = time.monotonic()
    assert wait_for(lambda: not alive(workers), 5), [name_of(p) for p in alive(workers)]
    assert time.monotonic() - t0 < 5.0


SWEEP_SPEC = """base = "wam7-gyro-axis"
metrics = ["max_path_deviation_m"]
[grid]
k_pg = [0, 20, 40, 60, 80, 100, 120, 140, 160, 180]
rho = [10, 20, 40, 80, 160]
"""
"""50 five-second runs: minutes of work, so the sweep is signalled mid-way."""


def start_sweep(tmp_path: Path, *where: str) -> tuple[subprocess.Popen, set[int]]:
    """``gyrodemo sweep`` on a local pool (or ``where``) with its workers running."""
    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP_SPEC)
    process = subprocess.Popen(
        [sys.executable, "-m", "gyrodemo", "sweep", str(spec), "--out", str(tmp_path / "out")]
        + ["--workers", "2", *where],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    need = 2 if not where else 3  # the pool's two workers; a cluster's nannies and workers
    assert wait_for(lambda: len(children_of(process.pid)) >= need, 120)
    return process, children_of(process.pid)


@pytest.mark.slow
@pytest.mark.parametrize(
    "where",
    [
        pytest.param((), id="local-pool"),
        pytest.param(("--dask", "local"), id="dask-local", marks=pytest.mark.cluster),
    ],
)
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGKILL])
def test_a_sweep_s_workers_end_with_it(tmp_path, where, signum):
    process, workers = start_sweep(tmp_path, *where)
    try:
        process.send_signal(signum)
        assert process.wait(timeout=20) == -signum
        assert wait_for(lambda: not alive(workers), 5), [name_of(p) for p in alive(workers)]
    finally:
        for pid in alive(workers):
            os.kill(pid, signal.SIGKILL)


def test_a_program_bench_starts_dies_even_when_bench_is_killed():
    parent = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import subprocess, sys, time\n"
            "from gyrodemo.lifeline import dies_with_parent\n"
            "child = subprocess.Popen(['sleep', '60'], preexec_fn=dies_with_parent)\n"
            "print(child.pid, flush=True)\n"
            "time.sleep(60)\n",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert parent.stdout is not None
    child = int(parent.stdout.readline())
    parent.kill()  # SIGKILL: no cleanup of its own runs
    parent.wait(10)
    assert wait_for(lambda: not alive({child}), 5)
