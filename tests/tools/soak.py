"""Soak check: N viewers watch a served session for a long time; the server's RSS is sampled.

Not part of the test suite (it runs for half an hour). From the repository's root:

    python -m tests.tools.soak --clients 5 --minutes 30 --every 30 --csv soak.csv

Starts ``gyrodemo serve`` in a subprocess, connects N wire clients that read every message,
and every ``--every`` seconds records the server's resident memory (``/proc/PID/status``).
Prints one line per sample and, at the end, the growth per minute after the first minute
(a least-squares slope), which tells a leak from warm-up.
"""

from __future__ import annotations

import argparse
import asyncio
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from .wire import watch


def rss_mb(pid: int) -> float:
    """Resident memory of process ``pid`` [MB]."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for {pid}")


def slope_per_min(samples: list[tuple[float, float]]) -> float:
    """Least-squares growth [MB/min] of (seconds, MB) samples."""
    n = len(samples)
    if n < 2:
        return float("nan")
    mt = sum(t for t, _ in samples) / n
    mr = sum(r for _, r in samples) / n
    num = sum((t - mt) * (r - mr) for t, r in samples)
    den = sum((t - mt) ** 2 for t, _ in samples)
    return 60.0 * num / den if den > 0 else float("nan")


def main(argv: list[str] | None = None) -> int:
    """Command line: ``--clients N --minutes M --every S [--csv FILE] [--scenario NAME]``."""
    parser = argparse.ArgumentParser(prog="python -m tests.tools.soak")
    parser.add_argument("--clients", type=int, default=5)
    parser.add_argument("--minutes", type=float, default=30.0)
    parser.add_argument("--every", type=float, default=30.0)
    parser.add_argument("--csv")
    parser.add_argument("--scenario")
    args = parser.parse_args(argv)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cmd = [sys.executable, "-m", "gyrodemo", "serve", "--port", str(port)]
    if args.scenario:
        cmd += ["--scenario", args.scenario]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out: list[str] = []
    stdout = server.stdout
    assert stdout is not None  # Popen(stdout=PIPE)
    threading.Thread(target=lambda: out.extend(iter(stdout.readline, "")), daemon=True).start()
    seconds = 60.0 * args.minutes
    try:
        end = time.monotonic() + 60
        while not any("open http" in ln for ln in out) and time.monotonic() < end:
            time.sleep(0.1)
        counts: list[int] = []
        url = f"ws://127.0.0.1:{port}"

        async def watchers() -> None:
            await asyncio.gather(*(watch(url, seconds, counts) for _ in range(args.clients)))

        viewers = threading.Thread(target=lambda: asyncio.run(watchers()), daemon=True)
        viewers.start()
        samples: list[tuple[float, float]] = []
        t0 = time.monotonic()
        while viewers.is_alive():
            t = time.monotonic() - t0
            samples.append((t, rss_mb(server.pid)))
            print(f"t = {t:7.1f} s  rss = {samples[-1][1]:7.1f} MB", flush=True)
            viewers.join(args.every)
        samples.append((time.monotonic() - t0, rss_mb(server.pid)))
    finally:
        server.terminate()
        server.wait(15)
    if args.csv:
        Path(args.csv).write_text(
            "t_s,rss_mb\n" + "".join(f"{t:.1f},{r:.2f}\n" for t, r in samples)
        )
    late = [(t, r) for t, r in samples if t >= 60.0]
    print(
        f"clients={args.clients} minutes={args.minutes:g} rss_first={samples[0][1]:.1f} MB "
        f"rss_last={samples[-1][1]:.1f} MB growth_after_1min={slope_per_min(late):+.3f} MB/min "
        f"status_lines={sum('real-time factor' in ln for ln in out)}"
    )
    errors = [ln for ln in out if "Traceback" in ln or "error" in ln.lower()]
    for line in errors[:5]:
        print("server:", line.rstrip())
    return 0


if __name__ == "__main__":
    sys.exit(main())
