"""``gyrodemo sweep``, ``bench`` and ``reproduce``: the commands that run many simulations.

A sweep runs a grid of settings (or a workspace map), ``bench`` times the physics step and
``reproduce`` reruns every thesis result.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
from pathlib import Path
from typing import Any

from gyrodemo import arm_demo, own_arm
from gyrodemo.cli.own_files import arm_from, on_arm
from gyrodemo.messages import quote

OWN_ARM = "(the --urdf arm)"
"""``--workspace`` given without a robot: with ``--urdf``, map that arm."""

BENCH_MAX_SECONDS = 60.0
"""Longest ``bench --seconds``: each sample stores every state it replays."""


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


def cmd_sweep(args: argparse.Namespace) -> int:
    """``gyrodemo sweep``: run a SPEC.toml grid (or a ``--workspace`` map); write the results.

    Returns:
        The exit status, 0.

    Raises:
        ValueError: Conflicting or missing options (a SPEC or ``--workspace``, ``--dask`` or
            ``--scheduler``).

    """
    import time

    from gyrodemo.studies.sweep_report import write_all
    from gyrodemo.studies.sweeps import load_spec, run_spec

    out = Path(args.out)
    if args.scheduler is not None and args.dask is not None:
        raise ValueError("give --dask local or --scheduler tcp://HOST:PORT, not both")
    dask = args.scheduler if args.scheduler is not None else args.dask
    if args.scheduler is not None and not args.scheduler.startswith("tcp://"):
        raise ValueError(f"--scheduler must be tcp://HOST:PORT, not {args.scheduler!r}")
    if args.workspace is not None:
        from gyrodemo.studies import workspace_map

        if args.spec is not None:
            raise ValueError("give a SPEC or --workspace ROBOT, not both")
        own = None
        if args.urdf is not None:
            if args.workspace != OWN_ARM:
                raise ValueError("with --urdf, give --workspace alone: it maps that arm")
            if dask:
                raise ValueError(
                    "a map of your own arm runs on the local pool: Dask's workers would not "
                    "have its URDF (leave out --dask / --scheduler)"
                )
            own = arm_demo.demo_scenario(arm_from(args) or "")
        elif args.workspace == OWN_ARM:
            raise ValueError("give --workspace ROBOT, or --urdf FILE --workspace")
        start = time.perf_counter()
        base, pairs = workspace_map.workspace_map(
            args.workspace, args.pairs, seed=args.seed, workers=args.workers, dask=dask, base=own
        )
        seconds = time.perf_counter() - start
        mapped = f"--workspace {args.workspace}"
        if own is not None:
            flags = [f"--urdf {args.urdf}"] + [f"--ee-frame {args.ee_frame}"] * bool(args.ee_frame)
            flags += [f"--package-dir {d}" for d in args.package_dir or ()]
            flags += [f"--lock-joint {j}" for j in args.lock_joint or ()]
            flags += [f"--home {args.home}"] * bool(args.home)
            mapped = " ".join([*flags, "--workspace"])
        command = f"gyrodemo sweep {mapped} --pairs {args.pairs} --seed {args.seed}"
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
    arm = arm_from(args)
    if arm is not None:
        spec = dataclasses.replace(spec, base=on_arm(spec.base, arm))
    if dask and spec.base.robot in own_arm.registered():
        raise ValueError(
            "a sweep of your own arm runs on the local pool: Dask's workers would not have "
            "its URDF (leave out --dask / --scheduler)"
        )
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


def cmd_bench(args: argparse.Namespace) -> int:
    """``gyrodemo bench``: time the physics step and print (and ``--json`` write) the results."""
    from gyrodemo.bench import TARGETS, meets_targets, run_bench

    robots = run_bench(robots=args.robots or None, seconds=args.seconds)
    results: dict[str, Any] = dict(robots)
    results["targets"] = dict(TARGETS)
    results["meets_targets"] = meets_targets(robots)
    if not args.no_runs:
        from gyrodemo.bench_runs import bench_runs

        results.update(bench_runs())
    if not args.no_cold:
        from gyrodemo.bench_cold import cold_start

        results["cold_start_s"] = cold_start()
    text = json.dumps(results, indent=2)
    if args.json:
        Path(args.json).write_text(text + "\n")
    print(text)
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    """``gyrodemo reproduce``: rerun every thesis result and write the report."""
    from gyrodemo.studies.reproduce import run_reproduce

    run_reproduce(
        out_dir=Path(args.out), json_path=Path(args.json) if args.json else None, quick=args.quick
    )
    return 0
