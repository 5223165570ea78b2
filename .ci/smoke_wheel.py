"""Smoke test of an installed wheel, run from a directory outside the repository.

    cd "$(mktemp -d)" && /path/to/wheel-venv/bin/python /path/to/repo/.ci/smoke_wheel.py REPO

Checks what a user of a release relies on: ``import gyrodemo`` resolves to site-packages,
``gyrodemo list`` shows every scenario the repository has, ``gyrodemo run line-2dof --json``
succeeds, every preset robot loads, and ``gyrodemo serve`` answers an HTTP request.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import sysconfig
import threading
import time
import urllib.request
from pathlib import Path

BIN = Path(sys.executable).parent


def check(ok: bool, what: str) -> None:
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        sys.exit(1)


def run(*args: str) -> str:
    out = subprocess.run(args, capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        print(out.stdout, out.stderr, sep="\n", file=sys.stderr)
    check(
        out.returncode == 0,
        " ".join(Path(args[0]).name if i == 0 else a for i, a in enumerate(args)),
    )
    return out.stdout


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(repo: Path) -> int:
    import gyrodemo as gd

    site = Path(sysconfig.get_paths()["purelib"]).resolve()
    where = Path(gd.__file__).resolve()
    check(where.is_relative_to(site), f"import gyrodemo -> {where}")
    check(not where.is_relative_to(repo.resolve()), "gyrodemo is not imported from the repository")
    check(not Path.cwd().resolve().is_relative_to(repo.resolve()), f"cwd {Path.cwd()} is outside")

    version = run(str(BIN / "gyrodemo"), "--version").strip()
    check(version == f"gyrodemo {gd.__version__}", version)

    listed = run(str(BIN / "gyrodemo"), "list")
    expected = sorted(p.stem for p in (repo / "assets" / "scenarios").glob("*.toml"))
    shown = [name for name in expected if f"  {name} " in listed]
    check(shown == expected, f"gyrodemo list shows all {len(expected)} scenarios")
    check(gd.scenario_names() == expected, "gd.scenario_names() lists the same")

    doc = json.loads(run(str(BIN / "gyrodemo"), "run", "line-2dof", "--json"))
    metrics = doc["metrics"]
    check(doc["scenario"] == "line-2dof", "run line-2dof --json names its scenario")
    check(metrics["final_position_error_m"] < 0.05, f"it reaches the goal: {metrics}")
    check(metrics["max_gyro_power_w"] < 1e-6, "the gyroscopic force does no work")

    for name in gd.robot_names():
        robot = gd.load_robot(name)
        check(robot.model.nq > 0, f"gd.load_robot({name!r}): nq = {robot.model.nq}")

    port = free_port()
    server = subprocess.Popen(
        [str(BIN / "gyrodemo"), "serve", "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    lines: list[str] = []
    stdout = server.stdout
    assert stdout is not None
    threading.Thread(target=lambda: lines.extend(iter(stdout.readline, "")), daemon=True).start()
    try:
        body, deadline = "", time.monotonic() + 120.0
        while time.monotonic() < deadline and server.poll() is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=5) as resp:
                    body = resp.read().decode("utf-8", "replace")
                    break
            except OSError:
                time.sleep(0.5)
        check("<html" in body.lower(), f"gyrodemo serve answers HTTP on port {port}")
        # the HTTP server is up before the session: wait for the line saying what it serves
        while time.monotonic() < deadline and not any("serving" in ln for ln in lines):
            time.sleep(0.2)
        check(
            any("serving wam7-gyro-axis" in ln for ln in lines),
            "serve started on its built-in default",
        )
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))
