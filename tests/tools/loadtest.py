"""Load test: N websocket viewers watch one served session; report the real-time factor.

Starts ``gyrodemo serve`` in a subprocess (its own GIL, as in real use), opens N viser
wire clients (:mod:`tools.wire`: each reads every message the server sends, as a browser
tab does, without rendering) and reads the server's status lines. Run it from the
repository's root:

    python -m tests.tools.loadtest --clients 25 --seconds 35
    python -m tests.tools.loadtest --sandboxes 24 --seconds 40   # each viewer forks its own run
"""

from __future__ import annotations

import argparse
import asyncio
import os
import re
import socket
import subprocess
import sys
import threading
import time

from .wire import WireClient, watch

STATUS = re.compile(r"real-time factor = ([0-9.na]+)\s+clients = (\d+)")
SANDBOXES = re.compile(r"sandboxes = (\d+)\s+sandbox real-time factor min = ([0-9.]+|\s*–\s*)")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cpu_s(pid: int) -> float:
    """User + system CPU seconds of process ``pid`` so far (Linux /proc)."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _children_cpu_s(pid: int) -> float:
    """CPU seconds so far of the live child processes of ``pid`` (the sandbox workers)."""
    total = 0.0
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return 0.0
    for task in tasks:
        try:
            with open(f"/proc/{pid}/task/{task}/children") as f:
                children = [int(c) for c in f.read().split()]
        except OSError:
            continue
        for child in children:
            try:
                total += _cpu_s(child)
            except OSError:
                pass
    return total


async def _watchers(
    url: str, n: int, seconds: float, counts: list[int], press: str | None = None
) -> None:
    await asyncio.gather(*(watch(url, seconds, counts, press) for _ in range(n)))


def run(
    clients: int,
    seconds: float,
    scenario: str | None = None,
    classroom: bool = False,
    sandboxes: int = 0,
    explore: bool = False,
) -> dict[str, float]:
    """Serve, watch with ``clients`` viewers for ``seconds``; return the measurements.

    ``classroom``: ``serve --classroom`` on loopback, so the clients are viewers (no panel
    of their own); else every client presents, with its own panel and gizmo.
    ``sandboxes``: that many viewers (a classroom of them) each fork their own run; the
    class and the sandboxes' real-time factors come from the status lines once all run.
    ``explore``: one more client, a presenter, starts a 20 × 20 gain map ("Explore gains")
    while the others watch; the result adds how many of its runs finished meanwhile.
    """
    if sandboxes:
        classroom, clients = True, sandboxes
    port = _free_port()
    cmd = [sys.executable, "-m", "gyrodemo", "serve", "--port", str(port)]
    if scenario:
        cmd += ["--scenario", scenario]
    if classroom:
        cmd += ["--classroom", "--host", "127.0.0.1"]
    if sandboxes:
        cmd += ["--max-sandboxes", str(sandboxes)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    stdout = proc.stdout
    assert stdout is not None  # Popen(stdout=PIPE)
    reader = threading.Thread(target=lambda: lines.extend(iter(stdout.readline, "")), daemon=True)
    reader.start()
    try:
        end = time.monotonic() + 60
        while not any("serving" in ln for ln in lines) and time.monotonic() < end:
            time.sleep(0.1)
        counts: list[int] = []
        mapper = _start_map(port) if explore else None
        t0, cpu0 = time.monotonic(), _cpu_s(proc.pid)
        press = "Try it yourself" if sandboxes else None
        asyncio.run(_watchers(f"ws://127.0.0.1:{port}", clients, seconds, counts, press))
        runs_done = _map_progress(mapper) if mapper is not None else -1
        if mapper is not None:
            mapper.close()
        wall, cpu = time.monotonic() - t0, _cpu_s(proc.pid) - cpu0
        workers_cpu = _children_cpu_s(proc.pid)  # sandbox workers start with the first fork
    finally:
        proc.terminate()
        proc.wait(10)
    samples = [(float(m.group(1)), int(m.group(2))) for ln in lines if (m := STATUS.search(ln))]
    loaded = [r for r, c in samples if c == clients + (1 if explore else 0)]
    boxed = [
        (float(m.group(1)), float(m.group(2)))
        for ln in lines
        if (m := SANDBOXES.search(ln)) and m.group(2).strip() not in ("", "–")
    ]
    if sandboxes:
        sandbox_rtfs = [r for count, r in boxed if count == sandboxes]
        class_rtfs = [
            float(m.group(1))
            for ln in lines
            if (m := STATUS.search(ln))
            and (b := SANDBOXES.search(ln))
            and int(b.group(1)) == sandboxes
        ]
        return {
            "sandboxes": sandboxes,
            "class_rtf_min": min(class_rtfs) if class_rtfs else float("nan"),
            "sandbox_rtf_min": min(sandbox_rtfs) if sandbox_rtfs else float("nan"),
            "samples": len(sandbox_rtfs),
            "mbytes_per_client_per_s": sum(counts) / max(1, len(counts)) / wall / 1e6,
            "server_cpu_percent": 100.0 * cpu / wall,
            "workers_cpu_percent": 100.0 * workers_cpu / wall,
        }
    extra = {"map_runs_done": runs_done} if explore else {}
    return {
        **extra,
        "clients": clients,
        "rtf_min": min(loaded) if loaded else float("nan"),
        "rtf_mean": sum(loaded) / len(loaded) if loaded else float("nan"),
        "rtf_samples": len(loaded),
        "mbytes_per_client_per_s": sum(counts) / max(1, len(counts)) / wall / 1e6,
        "server_cpu_percent": 100.0 * cpu / wall,
    }


def _start_map(port: int) -> WireClient:
    """A presenter that starts a 20 x 20 gain map (it stays connected)."""
    c = WireClient(f"ws://127.0.0.1:{port}")
    end = time.monotonic() + 60
    while c.uuid_of("Map it") is None and time.monotonic() < end:
        time.sleep(0.1)
    time.sleep(1.0)  # the folder's callbacks are wired
    c.set_gui(c.uuid_of("x steps"), 20)
    c.set_gui(c.uuid_of("y steps"), 20)
    c.set_gui(c.uuid_of("Map it"), True)
    return c


def _map_progress(c: WireClient) -> int:
    """Runs of the map done, from the last progress line the presenter was sent."""
    done = [int(m.group(1)) for m in re.finditer(r"(\d+) of 400 runs", str(c.messages()))]
    return max(done, default=0)


def main(argv: list[str] | None = None) -> int:
    """Command line: ``--clients N --seconds S [--scenario NAME]``."""
    parser = argparse.ArgumentParser(prog="python -m tests.tools.loadtest")
    parser.add_argument("--clients", type=int, default=25)
    parser.add_argument("--seconds", type=float, default=35.0)
    parser.add_argument("--scenario")
    parser.add_argument("--classroom", action="store_true", help="clients are viewers")
    parser.add_argument(
        "--sandboxes", type=int, default=0, help="N viewers, each forking its own run"
    )
    parser.add_argument(
        "--explore", action="store_true", help="a presenter runs a 20x20 gain map meanwhile"
    )
    args = parser.parse_args(argv)
    result = run(
        args.clients, args.seconds, args.scenario, args.classroom, args.sandboxes, args.explore
    )
    print(
        " ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in result.items())
    )
    key = "sandbox_rtf_min" if args.sandboxes else "rtf_min"
    return 0 if result[key] >= 0.95 else 1


if __name__ == "__main__":
    sys.exit(main())
