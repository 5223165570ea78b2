"""The ``gyrodemo`` command: serve, run, reproduce, bench, list."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from gyrodemo import __version__
from gyrodemo.robots import ROBOT_SPECS, robot_names
from gyrodemo.scenario import scenario, scenario_names, with_changes


def _parse_sets(pairs: Sequence[str]) -> dict[str, str]:
    changes: dict[str, str] = {}
    for pair in pairs:
        if "=" not in pair:
            raise ValueError(f"--set needs KEY=VALUE, got {pair!r}")
        key, value = pair.split("=", 1)
        changes[key.strip()] = value
    return changes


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
    from gyrodemo.export import save_trajectory
    from gyrodemo.simulation import Result, SimulationDiverged, simulate

    sc = with_changes(scenario(args.scenario), **_parse_sets(args.set))
    res: Result | None
    try:
        res = simulate(sc)
        status = 0
    except SimulationDiverged as err:
        print(f"diverged: {err}", file=sys.stderr)
        res, status = err.result, 3
    if res is None:
        return status
    if args.out:
        save_trajectory(res, Path(args.out))
    if args.plot:
        from gyrodemo.figures import plot_result

        plot_result(res, Path(args.plot))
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


def _cmd_bench(args: argparse.Namespace) -> int:
    from gyrodemo.bench import run_bench

    results = run_bench(robots=args.robots or None, seconds=args.seconds)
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
    from gyrodemo.app.server import serve  # type: ignore[import-not-found]  # app/ is mapped in

    serve(
        robot=args.robot,
        scenario=args.scenario,
        host=args.host,
        port=args.port,
        classroom=args.classroom,
        passcode=args.passcode,
    )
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
        "--host",
        default=None,
        help="address to bind (default 127.0.0.1; with --classroom every interface)",
    )
    p.add_argument("--port", type=int, default=8080)
    p.add_argument(
        "--classroom",
        action="store_true",
        help="a class: students watch, presenters enter the passcode to drive the run",
    )
    p.add_argument(
        "--passcode", default=None, help="the presenter passcode (default: a random one)"
    )
    p.set_defaults(func=_cmd_serve)

    p = sub.add_parser("run", help="simulate one scenario headless")
    p.add_argument("scenario")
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

    p = sub.add_parser("reproduce", help="rerun every thesis result and write a report")
    p.add_argument("--out", default="reproduction", help="output directory")
    p.add_argument("--json", help="also write the results as JSON")
    p.add_argument("--quick", action="store_true", help="short runs (for tests)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("bench", help="time the physics step against bare Pinocchio calls")
    p.add_argument("--json", help="write the results to this file")
    p.add_argument("--robots", nargs="*", help="subset of robots")
    p.add_argument("--seconds", type=float, default=1.0, help="simulated seconds per sample")
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("list", help="list robots and scenarios")
    p.set_defaults(func=_cmd_list)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gyrodemo`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as err:
        print(f"gyrodemo: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
