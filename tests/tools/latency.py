"""How long a class waits: five intervals, measured in headless Chromium, median of rounds.

A measurement, not a test (shared machines are noisy). Each round starts ``gyrodemo serve
--classroom`` in a subprocess (its own GIL, as in real use), so every round pays what a
lecturer's first use pays (worker processes start on first use), and opens a presenter
(1920×1080) and a student (1280×720) in headless system Chromium:

- *open*: the student's page is asked for → its "Try it yourself" button shows;
- *present*: the presenter presses Present (on this machine: no passcode) → its Gains and
  Class controls show ("k_p^g gyro pos" and "Which trail?");
- *ask*: the presenter presses "Ask the class" → the answers show on the student;
- *which trail*: the presenter presses "Which trail?" → "Trail A" shows on the student (the
  server sends the curves right after the question, in the same callback);
- *try it*: the student presses "Try it yourself" → its own run's status line shows (the
  sandbox panel writes it only when the student's own arm has moved);

and again, once warm, *which trail* and *try it* a second time. Run it from the
repository's root:

    python -m tests.tools.latency                  # 3 rounds, warm Numba cache
    python -m tests.tools.latency --viewers 25     # with 25 websocket viewers watching
    python -m tests.tools.latency --cold --rounds 1  # an empty Numba cache (compiles)
    python -m tests.tools.latency --one-browser    # one page at a time, the other side on the wire
    python -m tests.tools.latency --gpu-compositing  # composited as a device with a GPU
    python -m tests.tools.latency --one-browser --think 3  # Present pressed 3 s after it shows

The machine's load (``/proc/loadavg``) is printed before and after each round; rerun if
it was busy.
"""

from __future__ import annotations

import argparse
import asyncio
import multiprocessing
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .loadtest import _cpu_s
from .waits import free_port
from .wire import watch

CHROMIUM = "/usr/bin/chromium"
PASSCODE = "24681357"
TIMEOUT_MS = 180_000
GPU_COMPOSITING = [
    "--ignore-gpu-blocklist",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--enable-gpu-compositing",
    "--enable-gpu-rasterization",
]
"""Chromium flags that composite a page as a device with a GPU does, the drawing itself
still in software (SwiftShader): without them, a GPU-less Chromium composites in software
and reads every WebGL frame back on the page's main thread (``GLES2::ReadPixels``, 4.2 s of
a 5.1-s Present in a trace), a cost no device with a GPU pays."""
TARGETS_S = {
    "open": 3.0,
    "present": 2.0,
    "ask": 1.0,
    "which trail": 5.0,
    "try it": 3.0,
    "which trail again": 5.0,
    "try it again": 3.0,
}
"""Issue 23's targets, on a quiet 2-core machine (the repeats: the same)."""


def _load() -> str:
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def _button(page: Any, text: str) -> Any:
    return page.locator("button:visible").filter(has_text=re.compile(f"^{re.escape(text)}$"))


def _click(locator: Any) -> None:
    """A DOM click (software WebGL keeps the page busy: pointer clicks wait for stability)."""
    locator.first.evaluate("e => e.click()", timeout=TIMEOUT_MS)


CPU: dict[str, tuple[float, float]] = {}
"""CPU seconds the server (and its workers) and the browser spent in each interval."""


def _descendants(root: int) -> list[int]:
    """Every live process below ``root`` (Linux /proc)."""
    parent: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    parent[int(entry)] = int(f.read().rsplit(")", 1)[1].split()[1])
            except OSError:
                pass
    out, todo = [], [root]
    while todo:
        pid = todo.pop()
        kids = [p for p, pp in parent.items() if pp == pid]
        out += kids
        todo += kids
    return out


def _tree_cpu_s(root: int, exclude: int = -1) -> float:
    """CPU seconds so far of ``root``'s live descendants (not ``exclude``'s subtree)."""
    skip = {exclude, *_descendants(exclude)} if exclude > 0 else set()
    total = 0.0
    for pid in _descendants(root):
        if pid not in skip:
            try:
                total += _cpu_s(pid)
            except OSError:
                pass
    return total


def _cpus(server: int) -> tuple[float, float]:
    """(the server's and its workers', the browser's) CPU seconds so far."""
    try:
        own = _cpu_s(server) + _tree_cpu_s(server)
    except OSError:
        own = float("nan")
    return own, _tree_cpu_s(os.getpid(), exclude=server)


MARKS: list[tuple[str, float, float]] = []
"""(interval, start, end) in seconds since the server was started (to slice a profile)."""


def _open_folder(page: Any, folder: str, inside: str) -> None:
    """Click ``folder`` open until its button ``inside`` shows (a busy page drops clicks)."""
    for _ in range(10):
        _click(page.get_by_text(folder, exact=True))
        try:
            _button(page, inside).first.wait_for(state="visible", timeout=15_000)
            return
        except Exception:  # noqa: BLE001 - playwright's TimeoutError: click again
            continue
    raise RuntimeError(f"the {folder!r} folder does not open")


def _timed(server: Server, key: str, start: Callable[[], None], *shown: Any) -> float:
    """Seconds from ``start()`` until every locator of ``shown`` is visible."""
    cpu0 = _cpus(server.proc.pid)
    t0 = time.monotonic()
    start()
    for locator in shown:
        locator.first.wait_for(state="visible", timeout=TIMEOUT_MS)
    t1 = time.monotonic()
    cpu1 = _cpus(server.proc.pid)
    CPU[key] = (cpu1[0] - cpu0[0], cpu1[1] - cpu0[1])
    MARKS.append((key, t0 - server.started, t1 - server.started))
    return t1 - t0


def _watchers(url: str, n: int, seconds: float) -> None:
    """``n`` viser wire viewers reading everything for ``seconds`` (a process of its own)."""

    async def all_of() -> None:
        counts: list[int] = []
        await asyncio.gather(*(watch(url, seconds, counts) for _ in range(n)))

    asyncio.run(all_of())


class Server:
    """``gyrodemo serve --classroom`` on loopback in a subprocess, until closed."""

    def __init__(self, scenario: str | None, env: dict[str, str], profile: Path | None = None):
        self.port = free_port()
        cmd = [sys.executable, "-m", "gyrodemo", "serve", "--classroom", "--host", "127.0.0.1"]
        cmd += ["--port", str(self.port), "--passcode", PASSCODE]
        if scenario:
            cmd += ["--scenario", scenario]
        if profile is not None:  # every thread and worker, idle too: a timeline
            spy = ["py-spy", "record", "--subprocesses", "--idle", "--threads", "--rate", "50"]
            cmd = [*spy, "--format", "speedscope", "--output", str(profile), "--", *cmd]
        self.started = time.monotonic()
        self.proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env
        )
        self.lines: list[str] = []
        out = self.proc.stdout
        assert out is not None
        threading.Thread(
            target=lambda: self.lines.extend(iter(out.readline, "")), daemon=True
        ).start()
        end = time.monotonic() + 120
        while not any("serving" in ln for ln in self.lines):
            if self.proc.poll() is not None or time.monotonic() > end:
                raise RuntimeError("the server did not start:\n" + "".join(self.lines))
            time.sleep(0.1)
        self.url = f"http://127.0.0.1:{self.port}"

    def close(self) -> None:
        self.proc.send_signal(signal.SIGINT)  # py-spy writes its profile on SIGINT
        try:
            self.proc.wait(30)
            return
        except subprocess.TimeoutExpired:
            pass
        self.proc.terminate()
        try:
            self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(5)


def _try_it_twice(
    server: Server,
    student: Any,
    trail_a: Any,
    press: Callable[[str], None],
    out: dict[str, float],
) -> None:
    """*try it*, then, once warm, *which trail again* and *try it again*, into ``out``.

    ``press(label)`` presses a presenter's button (on its page or over the wire).
    """
    own = student.get_by_text(re.compile(r"real-time factor"))
    out["try it"] = _timed(
        server, "try it", lambda: _click(_button(student, "Try it yourself")), own
    )
    _click(_button(student, "Back to class"))
    _button(student, "Try it yourself").first.wait_for(timeout=TIMEOUT_MS)
    time.sleep(3.5)  # past the fork and trail-question rate limits
    out["which trail again"] = _timed(
        server, "which trail again", lambda: press("Which trail?"), trail_a
    )
    press("End question")
    out["try it again"] = _timed(
        server, "try it again", lambda: _click(_button(student, "Try it yourself")), own
    )


def one_round(
    browser: Any,
    scenario: str | None,
    env: dict[str, str],
    viewers: int,
    shots: Path | None,
    profile: Path | None = None,
) -> dict[str, float]:
    """Start a server, measure every interval once, stop it."""
    server = Server(scenario, env, profile)
    watchers = None
    try:
        if viewers:
            ws = server.url.replace("http", "ws")
            watchers = multiprocessing.get_context("spawn").Process(
                target=_watchers, args=(ws, viewers, 3600.0), daemon=True
            )
            watchers.start()
            time.sleep(5.0)  # they connect and take the scene
        presenter = browser.new_context(viewport={"width": 1920, "height": 1080}).new_page()
        student = browser.new_context(viewport={"width": 1280, "height": 720}).new_page()
        for page in (presenter, student):
            page.set_default_timeout(TIMEOUT_MS)
        out: dict[str, float] = {}
        presenter.goto(server.url, wait_until="commit")
        presenter.get_by_text("Presenter", exact=True).first.wait_for(timeout=TIMEOUT_MS)
        out["open"] = _timed(
            server,
            "open",
            lambda: student.goto(server.url, wait_until="commit"),
            _button(student, "Try it yourself"),
        )
        _open_folder(presenter, "Presenter", "Present")
        # this browser is on the server's machine: Present needs no passcode
        # (app/classroom/login.py)
        out["present"] = _timed(
            server,
            "present",
            lambda: _click(_button(presenter, "Present")),
            presenter.get_by_text("k_p^g gyro pos", exact=True),
            _button(presenter, "Which trail?"),
        )
        time.sleep(1.0)
        out["ask"] = _timed(
            server,
            "ask",
            lambda: _click(_button(presenter, "Ask the class")),
            student.locator("button:visible").filter(has_text=re.compile(r"^1\. ")),
        )
        _click(_button(presenter, "End question"))
        time.sleep(1.0)
        trail_a = _button(student, "1. Trail A")
        out["which trail"] = _timed(
            server, "which trail", lambda: _click(_button(presenter, "Which trail?")), trail_a
        )
        if shots is not None:
            time.sleep(2.0)
            student.screenshot(path=str(shots / "trails-student-1280x720.png"), timeout=TIMEOUT_MS)
        canvas = student.evaluate(
            "() => Math.max(...Array.from(document.querySelectorAll('canvas'))"
            ".map(c => c.clientWidth)) + 'x' + document.querySelector('canvas').clientHeight"
        )
        print(f"  student canvas {canvas}", flush=True)
        _click(_button(presenter, "End question"))
        _try_it_twice(
            server, student, trail_a, lambda label: _click(_button(presenter, label)), out
        )
        presenter.context.close()
        student.context.close()
        return out
    finally:
        if watchers is not None:
            watchers.kill()
            watchers.join(5)
        server.close()


def one_round_one_browser(
    browser: Any, scenario: str | None, env: dict[str, str], think_s: float = 0.0
) -> dict[str, float]:
    """Every interval once with one browser at a time: the waiting side's page in Chromium,
    the other side a viser wire client (a class's devices each draw on their own CPU; here
    two software-WebGL pages would share the server's two cores).

    ``think_s``: the presenter's pause between its Present button showing and pressing it
    (0: at once, while the page is still loading its scene)."""
    from .latency_wire import _press
    from .waits import wait_for
    from .wire import WireClient

    server = Server(scenario, env)
    ws = server.url.replace("http", "ws")
    wire_presenter = wire_student = None
    try:
        out: dict[str, float] = {}
        wire_student = WireClient(ws, source="127.0.0.7")
        assert wait_for(lambda: wire_student.uuid_of("Try it yourself") is not None, 60.0)
        context = browser.new_context(viewport={"width": 1920, "height": 1080})
        presenter = context.new_page()
        presenter.set_default_timeout(TIMEOUT_MS)
        presenter.goto(server.url, wait_until="commit")
        _open_folder(presenter, "Presenter", "Present")
        time.sleep(think_s)
        out["present"] = _timed(
            server,
            "present",
            lambda: _click(_button(presenter, "Present")),
            presenter.get_by_text("k_p^g gyro pos", exact=True),
            _button(presenter, "Which trail?"),
        )
        context.close()  # the class stays presented (the server keeps the mode)
        wire_student.close()
        wire_presenter = WireClient(ws)
        assert wait_for(lambda: wire_presenter.uuid_of("Present") is not None, 60.0)
        _press(wire_presenter, "Present")
        assert wait_for(lambda: wire_presenter.uuid_of("Ask the class") is not None, 60.0)
        context = browser.new_context(viewport={"width": 1280, "height": 720})
        student = context.new_page()
        student.set_default_timeout(TIMEOUT_MS)
        out["open"] = _timed(
            server,
            "open",
            lambda: student.goto(server.url, wait_until="commit"),
            _button(student, "Try it yourself"),
        )
        time.sleep(1.0)
        out["ask"] = _timed(
            server,
            "ask",
            lambda: _press(wire_presenter, "Ask the class"),
            student.locator("button:visible").filter(has_text=re.compile(r"^1\. ")),
        )
        _press(wire_presenter, "End question")
        time.sleep(1.0)
        trail_a = _button(student, "1. Trail A")
        out["which trail"] = _timed(
            server, "which trail", lambda: _press(wire_presenter, "Which trail?"), trail_a
        )
        _press(wire_presenter, "End question")
        _try_it_twice(server, student, trail_a, lambda label: _press(wire_presenter, label), out)
        context.close()
        return out
    finally:
        for c in (wire_presenter, wire_student):
            if c is not None:
                c.close()
        server.close()


def main(argv: list[str] | None = None) -> int:
    """Command line: ``[--rounds N] [--viewers N] [--cold] [--scenario NAME] [--shots DIR]``."""
    parser = argparse.ArgumentParser(prog="python -m tests.tools.latency")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--viewers", type=int, default=0, help="websocket viewers watching")
    parser.add_argument("--cold", action="store_true", help="an empty Numba cache each round")
    parser.add_argument("--scenario")
    parser.add_argument("--shots", type=Path, help="save the student's trail question here")
    parser.add_argument(
        "--one-browser",
        action="store_true",
        help="one Chromium page at a time (the waiting side's); the other side on the wire",
    )
    parser.add_argument(
        "--gpu-compositing",
        action="store_true",
        help="composite as a device with a GPU does (no WebGL read-back; drawing in software)",
    )
    parser.add_argument(
        "--think",
        type=float,
        default=0.0,
        help="with --one-browser: seconds between Present showing and pressing it",
    )
    parser.add_argument(
        "--profile",
        type=Path,
        help="py-spy the server into PROFILE-N.json (speedscope), intervals in PROFILE-N.marks",
    )
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    if args.shots is not None:
        args.shots.mkdir(parents=True, exist_ok=True)
    rounds: list[dict[str, float]] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=CHROMIUM,
            args=[
                "--no-sandbox",
                "--disable-background-networking",
                *(GPU_COMPOSITING if args.gpu_compositing else ["--disable-gpu"]),
            ],
        )
        try:
            for i in range(args.rounds):
                env = dict(os.environ)
                cache = tempfile.TemporaryDirectory() if args.cold else None
                if cache is not None:
                    env["NUMBA_CACHE_DIR"] = cache.name
                print(f"round {i + 1}: load before {_load()}", flush=True)
                profile = None
                if args.profile is not None:
                    profile = args.profile.with_name(f"{args.profile.name}-{i + 1}.json")
                MARKS.clear()
                try:
                    if args.one_browser:
                        result = one_round_one_browser(browser, args.scenario, env, args.think)
                    else:
                        result = one_round(
                            browser, args.scenario, env, args.viewers, args.shots, profile
                        )
                finally:
                    if cache is not None:
                        cache.cleanup()
                    if profile is not None:
                        marks = "".join(f"{k}\t{a:.3f}\t{b:.3f}\n" for k, a, b in MARKS)
                        profile.with_suffix(".marks").write_text(marks)
                print(
                    f"round {i + 1}: load after {_load()}  "
                    + "  ".join(
                        f"{k} {v:.2f} s (CPU-s server {CPU[k][0]:.1f}, browser {CPU[k][1]:.1f})"
                        for k, v in result.items()
                    ),
                    flush=True,
                )
                rounds.append(result)
        finally:
            browser.close()
    over = 0
    print(f"median of {len(rounds)} (s), viewers = {args.viewers}, cold = {args.cold}:")
    for key, target in TARGETS_S.items():
        values = [r[key] for r in rounds]
        median = statistics.median(values)
        over += median > target
        flag = "" if median <= target else "  OVER"
        each = ", ".join(f"{v:.2f}" for v in values)
        print(f"  {key:18s} {median:6.2f}  (target {target:g}; {each}){flag}")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
