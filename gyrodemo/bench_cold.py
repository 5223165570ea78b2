"""``cold_start_s`` of ``gyrodemo bench``: a newcomer's wait on a fresh install.

Each measure launches a new process with an empty ``GYRODEMO_KERNEL_DIR`` and
``NUMBA_CACHE_DIR`` (nothing compiled, nothing cached), as the first run after
``pip install`` does, and reports medians over ``repeats`` launches:

- ``run_s``: wall seconds of ``gyrodemo run wam7-gyro-axis --json``, start to exit;
- ``serve_first_second_s``: wall seconds from launching ``gyrodemo serve`` to the first
  status line whose simulated time is past 1 s (the session runs without viewers; the
  status line is printed every 0.1 s for this);
- ``serve_compiled_s``: from the launch to the first status line once the kernels are
  compiled (the readout no longer says "preparing"); ``None`` if not within the limit.
"""

from __future__ import annotations

import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

from gyrodemo.lifeline import dies_with_parent

SCENARIO = "wam7-gyro-axis"
LIMIT_S = 120.0
"""Longest a launch is watched."""
_T_SIM = re.compile(r"t_sim =\s*([0-9.]+) s")


def _fresh_env(root: str) -> dict[str, str]:
    kernels, cache = os.path.join(root, "kernels"), os.path.join(root, "numba")
    os.makedirs(kernels)
    os.makedirs(cache)
    return dict(os.environ, GYRODEMO_KERNEL_DIR=kernels, NUMBA_CACHE_DIR=cache)


def cold_run_s() -> float:
    """Wall seconds of one ``gyrodemo run`` on empty caches."""
    with tempfile.TemporaryDirectory() as root:
        env = _fresh_env(root)
        cmd = [sys.executable, "-m", "gyrodemo", "run", SCENARIO, "--json"]
        start = time.perf_counter()
        subprocess.run(
            cmd,
            env=env,
            check=True,
            capture_output=True,
            timeout=LIMIT_S,
            preexec_fn=dies_with_parent,
        )
        return time.perf_counter() - start


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def cold_serve_s() -> tuple[float | None, float | None]:
    """(to the first simulated second, to compiled) of one ``gyrodemo serve`` launch."""
    with tempfile.TemporaryDirectory() as root:
        env = _fresh_env(root)
        cmd = [sys.executable, "-m", "gyrodemo", "serve", "--port", str(_free_port())]
        cmd += ["--status-every", "0.1"]
        start = time.perf_counter()
        server = subprocess.Popen(
            cmd,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            preexec_fn=dies_with_parent,
        )
        first = compiled = None
        try:
            assert server.stdout is not None
            for line in server.stdout:
                now = time.perf_counter() - start
                match = _T_SIM.search(line)
                if match and first is None and float(match.group(1)) > 1.0:
                    first = now
                if match and compiled is None and "compiled" in line:
                    compiled = now
                if (first is not None and compiled is not None) or now > LIMIT_S:
                    break
        finally:
            server.terminate()
            server.wait(10)
        return first, compiled


def cold_start(repeats: int = 3) -> dict[str, Any]:
    """Medians over ``repeats`` fresh launches (see the module's docstring)."""
    runs = [cold_run_s() for _ in range(repeats)]
    serves = [cold_serve_s() for _ in range(repeats)]

    def median(values: list[float | None]) -> float | None:
        known = [v for v in values if v is not None]
        return round(statistics.median(known), 2) if len(known) == len(values) else None

    return {
        "run_s": median(list(runs)),
        "serve_first_second_s": median([s[0] for s in serves]),
        "serve_compiled_s": median([s[1] for s in serves]),
        "repeats": repeats,
    }
