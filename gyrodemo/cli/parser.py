"""The argument parser of the ``gyrodemo`` command: every subcommand and its options."""

from __future__ import annotations

import argparse

from gyrodemo import __version__
from gyrodemo.cli.batch import (
    BENCH_MAX_SECONDS,
    OWN_ARM,
    bench_seconds,
    cmd_bench,
    cmd_reproduce,
    cmd_sweep,
)
from gyrodemo.cli.lesson_check import cmd_check_lesson
from gyrodemo.cli.own_files import add_arm_options
from gyrodemo.cli.runs import cmd_export, cmd_list, cmd_run
from gyrodemo.cli.serve import cmd_serve, max_clients, max_sandboxes, port_number
from gyrodemo.robots import robot_names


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
    p.add_argument(
        "--scenario",
        default=None,
        help="a preset's name (see `gyrodemo list`) or your own scenario file, FILE.toml",
    )
    add_arm_options(p)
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
    p.set_defaults(func=cmd_serve)

    p = sub.add_parser("run", help="simulate one scenario (or replay a demo) headless")
    p.add_argument("scenario", nargs="?", help="a preset's name (see gyrodemo list) or a FILE.toml")
    add_arm_options(p)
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
    p.set_defaults(func=cmd_run)

    p = sub.add_parser(
        "export",
        help="publish a demo file or a scenario as a static web page that plays the run,"
        " or as a video clip for slides",
    )
    p.add_argument(
        "source", nargs="?", help="a demo file, a preset scenario's name, or a FILE.toml"
    )
    add_arm_options(p)
    p.add_argument("--out", help="the folder to write the page to (new, or a page's)")
    p.add_argument("--video", metavar="CLIP.mp4", help="write the run as an H.264 MP4")
    p.add_argument("--gif", metavar="CLIP.gif", help="write the run as an animated GIF")
    p.add_argument("--size", default="1280x720", help="the clip's WIDTHxHEIGHT (default 1280x720)")
    p.add_argument("--fps", type=float, default=30.0, help="the clip's frames a second (30)")
    p.add_argument(
        "--seconds", type=float, default=10.0, help="how much of the run the clip shows (10)"
    )
    p.add_argument("--plots", action="store_true", help="draw the live plots beside the scene")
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
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("sweep", help="run a scenario over a grid of settings (SPEC.toml)")
    p.add_argument(
        "spec", nargs="?", help="the sweep spec: base, metrics and [grid] (see docs/sweeps.md)"
    )
    p.add_argument(
        "--workspace",
        metavar="ROBOT",
        nargs="?",
        const=OWN_ARM,
        help="map start/goal pairs with and without k^g instead (with --urdf: of that arm)",
    )
    p.add_argument("--pairs", type=int, default=100, help="start/goal pairs (--workspace)")
    p.add_argument("--seed", type=int, default=0, help="the pairs' random seed (--workspace)")
    p.add_argument("--out", required=True, help="the folder for results.csv, map.png, summary.md")
    p.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: cores)"
    )
    p.add_argument("--dask", choices=["local"], help="run on Dask: a LocalCluster on this machine")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on a running Dask cluster")
    add_arm_options(p)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("reproduce", help="rerun every thesis result and write a report")
    p.add_argument("--out", default="reproduction", help="output directory")
    p.add_argument("--json", help="also write the results as JSON")
    p.add_argument("--quick", action="store_true", help="short runs (for tests)")
    p.set_defaults(func=cmd_reproduce)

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
    p.add_argument(
        "--no-runs",
        action="store_true",
        help="leave out simulate_runs_per_s and gain_map_20x20_s (whole runs, about a minute)",
    )
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser(
        "check-lesson", help="run a lesson file's claims and questions headless; say which hold"
    )
    p.add_argument("lesson", help="the lesson, NAME.lesson.toml, beside its scenario NAME.toml")
    p.add_argument("--scenario", help="the scenario file (default: the one beside the lesson)")
    p.set_defaults(func=cmd_check_lesson)

    p = sub.add_parser("list", help="list robots and scenarios")
    p.set_defaults(func=cmd_list)
    return parser
