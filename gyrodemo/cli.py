"""The ``gyrodemo`` command: serve, run, reproduce, bench, list."""

from __future__ import annotations

import argparse
import errno
import ipaddress
import json
import math
import os
import socket
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gyrodemo import __version__, lifeline
from gyrodemo.messages import quote
from gyrodemo.robots import ROBOT_SPECS, robot_names
from gyrodemo.scenario import scenario, scenario_names, with_changes
from gyrodemo.settings_text import parse_assignments

BENCH_MAX_SECONDS = 60.0
"""Longest ``bench --seconds``: each sample stores every state it replays."""


def port_number(text: str) -> int:
    """``--port``: a TCP port, 1 to 65535 (an argparse type).

    Raises:
        argparse.ArgumentTypeError: Not a whole number, or outside 1..65535.

    """
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number from 1 to 65535, got {quote(text)}"
        ) from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"must be from 1 to 65535, got {quote(port)}")
    return port


def max_sandboxes(text: str) -> int:
    """``serve --max-sandboxes``: a whole number from 0 to 200."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (0 to 200)") from None
    if not 0 <= value <= 200:
        raise argparse.ArgumentTypeError(f"{value} is outside 0 to 200")
    return value


def max_clients(text: str) -> int:
    """``serve --max-clients``: a whole number from 1 to 2000."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number (1 to 2000)") from None
    if not 1 <= value <= 2000:
        raise argparse.ArgumentTypeError(f"{value} is outside 1 to 2000")
    return value


def bench_seconds(text: str) -> float:
    """``bench --seconds``: a finite time above 0 and at most :data:`BENCH_MAX_SECONDS`.

    Raises:
        argparse.ArgumentTypeError: Not a number, not finite or out of range.

    """
    try:
        seconds = float(text)
    except ValueError:
        seconds = math.nan
    if not 0.0 < seconds <= BENCH_MAX_SECONDS:
        raise argparse.ArgumentTypeError(
            f"must be a number of seconds above 0 and at most {BENCH_MAX_SECONDS:g},"
            f" got {quote(text)}"
        )
    return seconds


def check_bind(host: str, port: int) -> None:
    """Check that ``serve`` can listen on ``host``:``port``, before anything starts.

    Args:
        host: An IPv4 or IPv6 address of this machine, ``0.0.0.0`` (every interface) or a
            host name that resolves to one.
        port: TCP port (1..65535, see :func:`port_number`).

    Raises:
        ValueError: ``port`` is not 1..65535; ``host`` is empty, not a valid address, or a
            name that does not resolve.
        OSError: No interface of this machine has that address, the port needs privileges,
            or it is in use; each with its own message.

    """
    if not 1 <= port <= 65535:
        raise ValueError(f"--port must be from 1 to 65535, got {quote(port)}")
    shown = quote(host)
    if not host.strip():
        raise ValueError(
            "--host is empty; give an address such as 127.0.0.1 (this machine only)"
            " or 0.0.0.0 (every interface)"
        )
    try:
        family = socket.AF_INET6 if ipaddress.ip_address(host).version == 6 else socket.AF_INET
        address: tuple[str, int] = (host, port)
    except ValueError:
        if all(part.isdigit() for part in host.split(".")):
            raise ValueError(
                f"--host {shown} is not a valid IPv4 address; give four numbers from 0 to 255"
                " (e.g. 127.0.0.1)"
            ) from None
        try:
            infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
        except (socket.gaierror, UnicodeError):
            raise ValueError(
                f"--host {shown} is neither an IP address nor a host name this machine can"
                " resolve; give an address such as 127.0.0.1 or 0.0.0.0"
            ) from None
        family, address = infos[0][0], (str(infos[0][4][0]), port)
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(address)
        except OSError as err:
            if err.errno == errno.EADDRINUSE:
                raise OSError(f"port {port} on {shown} is in use; pass --port N") from None
            if err.errno == errno.EACCES:
                raise OSError(
                    f"port {port} needs administrator rights on this machine;"
                    " pass a port from 1024 to 65535 (e.g. --port 8080)"
                ) from None
            if err.errno == errno.EADDRNOTAVAIL:
                raise OSError(
                    f"--host {shown}: no network interface of this machine has that address;"
                    " use 127.0.0.1 (this machine only) or 0.0.0.0 (every interface)"
                ) from None
            raise OSError(f"cannot listen on {shown} port {port}: {err.strerror}") from None


def check_output_path(option: str, path: str, suffixes: Sequence[str]) -> Path:
    """Check an output file before the run: known suffix, an existing writable folder.

    Args:
        option: The option's name for the message (``--out``, ``--plot``).
        path: The file to write.
        suffixes: File suffixes the writer knows.

    Returns:
        The path.

    Raises:
        ValueError: Unknown suffix, a missing folder (it is not created), a folder in
            the file's place, or a folder that cannot be written.

    """
    out = Path(path)
    shown = quote(path)
    if out.suffix.lower() not in suffixes:
        raise ValueError(
            f"{option} {shown}: unknown file type {quote(out.suffix)};"
            f" use {', '.join(suffixes[:-1])} or {suffixes[-1]}"
        )
    folder = out.parent
    if not folder.is_dir():
        raise ValueError(
            f"{option} {shown}: folder {quote(str(folder))} does not exist; create it first"
        )
    if out.is_dir():
        raise ValueError(f"{option} {shown} is a folder; give a file name")
    if out.is_symlink():
        raise ValueError(f"{option} {shown} is a symbolic link; give the file itself")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{option} {shown}: folder {quote(str(folder))} is not writable")
    return out


def _cmd_list(_: argparse.Namespace) -> int:
    print("robots:")
    for name in robot_names():
        print(f"  {name:10s} {ROBOT_SPECS[name].description}")
    print("scenarios:")
    for name in scenario_names():
        sc = scenario(name)
        ref = f" [{sc.thesis_ref}]" if sc.thesis_ref else ""
        print(f"  {name:22s} {sc.robot:8s} {sc.description}{ref}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from gyrodemo.export import TRAJECTORY_FORMATS, save_trajectory
    from gyrodemo.simulation import Result, SimulationDiverged, simulate

    changes = parse_assignments(args.set)
    if (args.scenario is None) == (args.demo is None):
        raise ValueError("give a scenario or --demo FILE (one of them)")
    tape = None
    if args.demo is not None:
        from gyrodemo.demo_file import load

        tape = load(args.demo).tape
        sc = with_changes(tape.scenario, **changes)
    else:
        sc = with_changes(scenario(args.scenario), **changes)
    out = check_output_path("--out", args.out, TRAJECTORY_FORMATS) if args.out else None
    plot = None
    if args.plot:
        from gyrodemo.figures import figure_formats

        plot = check_output_path("--plot", args.plot, figure_formats())
    res: Result | None
    from gyrodemo import kernel_prep

    kernels = kernel_prep.prepared_for(sc)  # not compiled yet: interpreted, compiling aside
    try:
        if tape is not None:
            from gyrodemo.replay import replay

            res = replay(tape, changes)  # the demo's hand motion, with --set held
        else:
            res = simulate(sc)
        status = 0
    except SimulationDiverged as err:
        print(f"diverged: {err}", file=sys.stderr)
        res, status = err.result, 3
    finally:
        kernels.close()
    if res is None:
        return status
    if (out or plot) and res.t.size == 0:
        print("no samples to write: the run diverged at its first step", file=sys.stderr)
        out = plot = None
    if out:
        save_trajectory(res, out)
    if plot:
        from gyrodemo.figures import plot_result

        plot_result(res, plot)
    if args.json:
        clean = {
            k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in res.metrics.items()
        }
        print(json.dumps({"scenario": sc.name, "metrics": clean}, indent=2))
    else:
        print(f"{sc.name}: {sc.description}")
        for key, value in res.metrics.items():
            print(f"  {key:30s} {value:.6g}")
    return status


def check_export_folder(path: str, files: Sequence[str], force: bool) -> Path:
    """``export --out``: a folder to create, or one that holds only a page written before.

    Args:
        path: The folder given.
        files: The names a published folder holds.
        force: Write into a folder that holds other files too (they are left alone).

    Raises:
        ValueError: An empty name, a file in the folder's place, or a folder of other files
            without ``force``.

    """
    if not path.strip():
        raise ValueError("--out: give a folder name (an empty one is the current folder)")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {quote(path)} is a file; give a folder")
    if out.is_dir() and not force:
        others = sorted(p.name for p in out.iterdir() if p.name not in files)
        if others:
            shown = ", ".join(others[:3]) + (", ..." if len(others) > 3 else "")
            raise ValueError(
                f"--out {quote(path)} holds other files ({shown}); give a new or empty folder,"
                " or --force to write beside them"
            )
    return out


def _cmd_export(args: argparse.Namespace) -> int:
    from gyrodemo.app.jobs.publish import FILES, publish  # type: ignore[import-not-found]  # app/ mapped

    source = args.source
    changes = parse_assignments(args.set)
    out = check_export_folder(args.out, FILES, args.force)
    if source in scenario_names():
        result = publish(out, scenario=with_changes(scenario(source), **changes))
    elif Path(source).is_file():
        from gyrodemo.demo_file import load

        if changes:
            raise ValueError("--set applies to a scenario; a demo publishes as it was recorded")
        result = publish(out, tape=load(source).tape)
    else:
        raise ValueError(
            f"{quote(source)} is neither a demo file nor a preset scenario"
            f" ({', '.join(scenario_names())})"
        )
    mb = result.recording_bytes / 1e6, result.total_bytes / 1e6
    print(
        f"wrote {result.folder}: {result.frames} frames of {result.seconds:g} s,"
        f" recording {mb[0]:.2f} MB, folder {mb[1]:.2f} MB. Host it as static files,"
        f" e.g. `python -m http.server -d {result.folder}`."
    )
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    import time

    from gyrodemo.sweep_report import write_all
    from gyrodemo.sweeps import load_spec, run_spec

    out = Path(args.out)
    if args.scheduler is not None and args.dask is not None:
        raise ValueError("give --dask local or --scheduler tcp://HOST:PORT, not both")
    dask = args.scheduler if args.scheduler is not None else args.dask
    if args.scheduler is not None and not args.scheduler.startswith("tcp://"):
        raise ValueError(f"--scheduler must be tcp://HOST:PORT, not {args.scheduler!r}")
    if args.workspace is not None:
        from gyrodemo import workspace_map

        if args.spec is not None:
            raise ValueError("give a SPEC or --workspace ROBOT, not both")
        start = time.perf_counter()
        base, pairs = workspace_map.workspace_map(
            args.workspace, args.pairs, seed=args.seed, workers=args.workers, dask=dask
        )
        seconds = time.perf_counter() - start
        command = (
            f"gyrodemo sweep --workspace {args.workspace} --pairs {args.pairs} --seed {args.seed}"
        )
        written = workspace_map.write(pairs, base, out, seconds, command)
        numbers = workspace_map.summary_numbers(pairs)
        print(
            f"{len(pairs)} pairs in {seconds:.1f} s: median ratio {numbers['median_ratio']:.3f},"
            f" {100 * numbers['fraction_improved']:.0f} % improved: {', '.join(map(str, written))}"
        )
        return 0
    if args.spec is None:
        raise ValueError("give a SPEC.toml, or --workspace ROBOT --pairs N")
    spec = load_spec(args.spec)
    start = time.perf_counter()
    rows = run_spec(spec, workers=args.workers, dask=dask)
    seconds = time.perf_counter() - start
    where = f"Dask ({dask})" if dask else f"a local pool of {args.workers or os.cpu_count()}"
    written = write_all(rows, spec, out, seconds, where)
    diverged = sum(1 for row in rows if row["diverged"])
    print(
        f"{len(rows)} runs in {seconds:.1f} s ({diverged} diverged): {', '.join(map(str, written))}"
    )
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from gyrodemo.bench import run_bench

    results: dict[str, Any] = dict(run_bench(robots=args.robots or None, seconds=args.seconds))
    if not args.no_cold:
        from gyrodemo.bench_cold import cold_start

        results["cold_start_s"] = cold_start()
    text = json.dumps(results, indent=2)
    if args.json:
        Path(args.json).write_text(text + "\n")
    print(text)
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from gyrodemo.reproduce import run_reproduce

    run_reproduce(
        out_dir=Path(args.out), json_path=Path(args.json) if args.json else None, quick=args.quick
    )
    return 0


def _cmd_serve(args: argparse.Namespace) -> int:
    host = args.host if args.host is not None else ("0.0.0.0" if args.classroom else "127.0.0.1")
    check_bind(host, args.port)
    from gyrodemo.app.server import serve  # type: ignore[import-not-found]  # app/ is mapped in
    from gyrodemo.app.wire.viser_compat import ViserMismatch  # type: ignore[import-not-found]

    try:
        serve(
            robot=args.robot,
            scenario=args.scenario,
            host=host,
            port=args.port,
            classroom=args.classroom,
            passcode=args.passcode,
            max_sandboxes=args.max_sandboxes,
            max_clients=args.max_clients,
            demo=args.demo,
            local_presenter=not args.no_local_presenter,
            compile_in_background=True,
            status_every_s=args.status_every,
        )
    except ViserMismatch as err:  # a one-line error naming the viser it needs
        raise ValueError(str(err)) from None
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``gyrodemo`` command."""
    parser = argparse.ArgumentParser(
        prog="gyrodemo", description="Gyroscopic path steering of robot arms: app and tools."
    )
    parser.add_argument(
        "--version", action="version", version=f"gyrodemo {__version__}", help="print the version"
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("serve", help="start the browser app")
    p.add_argument("--robot", choices=robot_names(), default=None)
    p.add_argument("--scenario", default=None, help="preset scenario (see `gyrodemo list`)")
    p.add_argument(
        "--status-every",
        type=bench_seconds,
        default=10.0,
        metavar="SECONDS",
        help="seconds between two printed status lines (default 10)",
    )
    p.add_argument(
        "--host",
        default=None,
        help="address to bind (default 127.0.0.1; with --classroom every interface)",
    )
    p.add_argument("--port", type=port_number, default=8080, help="TCP port, 1-65535")
    p.add_argument(
        "--classroom",
        action="store_true",
        help="a class: students watch, presenters enter the passcode to drive the run",
    )
    p.add_argument(
        "--passcode",
        default=None,
        help="the presenter passcode, 4-12 digits, typed on a keypad (default: a random one)",
    )
    p.add_argument(
        "--no-local-presenter",
        action="store_true",
        help="--classroom: this machine's browser needs the passcode too (behind a reverse "
        "proxy or tunnel, where every browser connects from this machine)",
    )
    p.add_argument(
        "--max-sandboxes",
        type=max_sandboxes,
        default=40,  # app.sandbox.pool.DEFAULT_MAX_SANDBOXES (a test checks they agree)
        metavar="N",
        help="most students' own experiments at once (--classroom; default 40, 0 for none)",
    )
    p.add_argument(
        "--max-clients",
        type=max_clients,
        default=200,  # app.admission.DEFAULT_MAX_CLIENTS (a test checks they agree)
        metavar="N",
        help="most connections from other devices at once (default 200; each device at most"
        " 4; this machine is never refused)",
    )
    p.add_argument(
        "--demo",
        metavar="FILE",
        help="play a demo file, looping, until someone drags or changes a setting",
    )
    p.set_defaults(func=_cmd_serve)

    p = sub.add_parser("run", help="simulate one scenario (or replay a demo) headless")
    p.add_argument("scenario", nargs="?", help="a preset's name (see gyrodemo list)")
    p.add_argument(
        "--demo",
        metavar="FILE",
        help="replay a demo file's recorded inputs instead (--set holds for the whole replay)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="change a scenario field, e.g. --set k_pg=50 --set C_d=1,1,1",
    )
    p.add_argument("--out", help="write the trajectory to .csv or .npz")
    p.add_argument("--plot", help="write a figure (.png)")
    p.add_argument("--json", action="store_true", help="print metrics as JSON")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser(
        "export", help="publish a demo file or a scenario as a static web page that plays the run"
    )
    p.add_argument("source", help="a demo file, or a preset scenario's name")
    p.add_argument("--out", required=True, help="the folder to write (new, or a page's)")
    p.add_argument(
        "--force",
        action="store_true",
        help="write into a folder that holds other files too (they are left alone)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="change a field of the scenario (not of a demo)",
    )
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("sweep", help="run a scenario over a grid of settings (SPEC.toml)")
    p.add_argument(
        "spec", nargs="?", help="the sweep spec: base, metrics and [grid] (see docs/sweeps.md)"
    )
    p.add_argument(
        "--workspace", metavar="ROBOT", help="map start/goal pairs with and without k^g instead"
    )
    p.add_argument("--pairs", type=int, default=100, help="start/goal pairs (--workspace)")
    p.add_argument("--seed", type=int, default=0, help="the pairs' random seed (--workspace)")
    p.add_argument("--out", required=True, help="the folder for results.csv, map.png, summary.md")
    p.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: cores)"
    )
    p.add_argument("--dask", choices=["local"], help="run on Dask: a LocalCluster on this machine")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on a running Dask cluster")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("reproduce", help="rerun every thesis result and write a report")
    p.add_argument("--out", default="reproduction", help="output directory")
    p.add_argument("--json", help="also write the results as JSON")
    p.add_argument("--quick", action="store_true", help="short runs (for tests)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("bench", help="time the physics step against bare Pinocchio calls")
    p.add_argument("--json", help="write the results to this file")
    p.add_argument("--robots", nargs="*", help="subset of robots")
    p.add_argument(
        "--seconds",
        type=bench_seconds,
        default=1.0,
        help=f"simulated seconds per sample (at most {BENCH_MAX_SECONDS:g})",
    )
    p.add_argument(
        "--no-cold",
        action="store_true",
        help="leave out cold_start_s (fresh launches on empty kernel caches, about a minute)",
    )
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("list", help="list robots and scenarios")
    p.set_defaults(func=_cmd_list)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gyrodemo`` console script."""
    args = build_parser().parse_args(argv)
    try:
        # Ctrl-C, SIGTERM and SIGHUP unwind the command (its pools stop), then end the
        # process by that signal: the conventional status (130, 143, 129 in a shell)
        with lifeline.ended_by_signals():
            return int(args.func(args) or 0)
    except (ValueError, OSError) as err:
        print(f"gyrodemo: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
