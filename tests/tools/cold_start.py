"""How long a newcomer waits for a moving arm: ``gyrodemo serve`` on empty kernel caches.

Each round launches ``gyrodemo serve`` with a fresh ``GYRODEMO_KERNEL_DIR`` and
``NUMBA_CACHE_DIR``, connects a viewer (as a browser does, over the websocket) ``--after``
seconds later and reads what that viewer is shown: the readout's simulated time and
real-time factor. It reports, per round, the wall time from connecting until the viewer's
run is past 0.5 s of simulated time (from the connection served, and from the first try,
as a browser that retries sees it), the real-time factors shown from then on and when
each one under 0.95 came, the "preparing fast kernels" readout, and when the kernels were
compiled.

    python -m tests.tools.cold_start --rounds 3
"""

from __future__ import annotations

import argparse
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import time

from gyrodemo.app.wire.receive_loop import EARLY_CHECK_S
from gyrodemo.lifeline import dies_with_parent
from tests.tools.waits import wait_for
from tests.tools.wire import CAMERA, WireClient, decode_frame

STATUS = re.compile(r"t = <b>([0-9.]+) s</b> · (?:speed ×[0-9.]+ · )?keeping up ×([0-9.–]+)")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _statuses(c: WireClient, seen: dict[int, list[str]] | None = None) -> list[str]:
    """The readout's status lines the client was sent, in order.

    ``seen`` caches each frame's lines by index, so that polling decodes each frame once
    (decoding them all at every poll starved the machine being measured).
    """
    cache = {} if seen is None else seen
    out: list[str] = []
    for i, raw in enumerate(list(c.frames)):
        if i not in cache:
            lines = []
            for m in decode_frame(raw)[0]:
                content = m.get("content") or (m.get("updates") or {}).get("content")
                if isinstance(content, str) and "gd-status" in content:
                    lines.append(content)
            cache[i] = lines
        out += cache[i]
    return out


def one_round(after_s: float, watch_s: float, scenario: str | None) -> dict[str, object]:
    """One launch on empty caches; see the module's docstring."""
    with tempfile.TemporaryDirectory() as kernels, tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, GYRODEMO_KERNEL_DIR=kernels, NUMBA_CACHE_DIR=cache)
        port = _free_port()
        cmd = [sys.executable, "-m", "gyrodemo", "serve", "--port", str(port)]
        if scenario:
            cmd += ["--scenario", scenario]
        launched = time.perf_counter()
        server = subprocess.Popen(
            cmd,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            preexec_fn=dies_with_parent,
        )
        try:
            time.sleep(after_s)
            c = None
            while time.perf_counter() - launched < 60:  # (one that came during the start-up
                try:  # is closed by the gate: a browser reconnects, so does this)
                    c = WireClient(f"ws://127.0.0.1:{port}")
                except OSError:
                    time.sleep(0.05)
                    continue
                if not wait_for(lambda c=c: c.close_reason is not None, EARLY_CHECK_S + 1.0):
                    break  # served through the gate
            assert c is not None and c.close_reason is None, "the server never served"
            connected = time.perf_counter()
            c.send("ViewerCameraMessage", **CAMERA)
            moving_at = None
            compiled_at = None
            preparing = ""
            rtfs: list[float] = []
            dips: list[tuple[float, float, str]] = []
            seen = 0
            decoded: dict[int, list[str]] = {}
            while time.perf_counter() - connected < watch_s:
                shown = _statuses(c, decoded)
                for content in shown[seen:]:
                    match = STATUS.search(content)
                    if "preparing fast kernels" in content:
                        preparing = re.sub("<[^>]+>", "", content)
                    elif compiled_at is None and preparing:
                        compiled_at = time.perf_counter() - launched
                    if match is None:
                        continue
                    t = float(match.group(1))
                    if moving_at is None and t > 0.5 and len(shown) > 1:
                        moving_at = time.perf_counter() - connected
                    elif moving_at is not None and match.group(2) != "–":
                        rtfs.append(float(match.group(2)))
                        if rtfs[-1] < 0.95:
                            at = time.perf_counter() - launched
                            dips.append(
                                (
                                    round(at, 1),
                                    rtfs[-1],
                                    "compiling"
                                    if preparing and compiled_at is None
                                    else "compiled",
                                )
                            )
                seen = len(shown)
                time.sleep(0.05)
            c.close()
        finally:
            server.terminate()
            server.wait(10)
    return {
        "moving_s": moving_at,
        "moving_from_first_try_s": None
        if moving_at is None
        else moving_at + (connected - launched - after_s),
        "dips": dips,
        "rtf_min": min(rtfs) if rtfs else None,
        "rtf_median": statistics.median(rtfs) if rtfs else None,
        "compiled_at_s": compiled_at,
        "preparing": preparing.strip(),
    }


def main(argv: list[str] | None = None) -> int:
    """Command line: ``[--rounds N] [--after S] [--watch S] [--scenario NAME]``."""
    parser = argparse.ArgumentParser(prog="python -m tests.tools.cold_start")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--after", type=float, default=1.0, help="connect this long after launch")
    parser.add_argument("--watch", type=float, default=25.0, help="seconds to watch the viewer")
    parser.add_argument("--scenario", default=None)
    args = parser.parse_args(argv)
    rounds = []
    for i in range(args.rounds):
        r = one_round(args.after, args.watch, args.scenario)
        rounds.append(r)
        print(f"round {i + 1}: {r}", flush=True)
    moving = [r["moving_s"] for r in rounds if r["moving_s"] is not None]
    tried = [r["moving_from_first_try_s"] for r in rounds if r["moving_s"] is not None]
    if moving:
        print(f"median seconds from connecting to a moving arm (t > 0.5 s): "
              f"{statistics.median(moving):.2f}; from the first try "
              f"({args.after} s after launch): {statistics.median(tried):.2f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
