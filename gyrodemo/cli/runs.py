"""``gyrodemo list``, ``run`` and ``export``: one scenario or demo file at a time.

Each output path is checked before the run (:func:`check_output_path`,
:func:`check_export_folder`), so a typo costs no simulation.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gyrodemo.cli.own_files import chosen_scenario
from gyrodemo.messages import quote
from gyrodemo.robots import ROBOT_SPECS, robot_names
from gyrodemo.scenario import scenario, scenario_names, with_changes
from gyrodemo.settings_text import parse_assignments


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


def cmd_list(_: argparse.Namespace) -> int:
    """``gyrodemo list``: print the robots and the preset scenarios."""
    print("robots:")
    for name in robot_names():
        print(f"  {name:10s} {ROBOT_SPECS[name].description}")
    print("scenarios:")
    for name in scenario_names():
        sc = scenario(name)
        ref = f" [{sc.thesis_ref}]" if sc.thesis_ref else ""
        print(f"  {name:22s} {sc.robot:8s} {sc.description}{ref}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """``gyrodemo run``: simulate a scenario (or replay a demo) headless; print its metrics.

    Returns:
        The exit status: 0, or 3 when the run diverged.

    Raises:
        ValueError: Neither or both of a scenario and ``--demo``, a bad ``--set`` or a bad
            output path.

    """
    from gyrodemo.export import TRAJECTORY_FORMATS, save_trajectory
    from gyrodemo.simulation import Result, SimulationDiverged, simulate

    changes = parse_assignments(args.set)
    if (args.scenario is None and args.urdf is None) == (args.demo is None):
        raise ValueError("give a scenario, --urdf FILE or --demo FILE (one of them)")
    tape = None
    if args.demo is not None:
        from gyrodemo.demo_file import load

        if args.urdf is not None:
            raise ValueError("--urdf applies to a scenario; a demo replays on its own arm")
        tape = load(args.demo).tape
        sc = with_changes(tape.scenario, **changes)
    else:
        chosen = chosen_scenario(args.scenario, args)
        assert chosen is not None  # a scenario or --urdf was given
        sc = with_changes(chosen, **changes)
    out = check_output_path("--out", args.out, TRAJECTORY_FORMATS) if args.out else None
    plot = None
    if args.plot:
        from gyrodemo.studies.figures import figure_formats

        plot = check_output_path("--plot", args.plot, figure_formats())
    res: Result | None
    from gyrodemo.law import kernel_prep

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
        from gyrodemo.studies.figures import plot_result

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


def _export_clip(path: Path, scenario: Any, tape: Any, args: argparse.Namespace) -> None:
    """``export --video`` / ``--gif``: the run painted frame by frame into ``path``."""
    from gyrodemo.app.jobs import clip as clips  # type: ignore[import-not-found]  # app/ mapped

    size = clips.parse_size(args.size)
    seconds = clips.clip_seconds(args.seconds)
    if not (0.0 < args.fps <= 60.0):
        raise ValueError(f"--fps {args.fps:g}: give 1 to 60 frames a second")
    if path.suffix.lower() != (".gif" if path == Path(args.gif or "") else ".mp4"):
        raise ValueError(f"{quote(str(path))}: --video writes an .mp4, --gif a .gif")
    fps = min(args.fps, 15.0) if path.suffix.lower() == ".gif" else args.fps
    snapshots = clips.headless_frames(scenario, tape, seconds, fps)
    made = clips.render(snapshots, path, size=size, fps=fps, plots=args.plots)
    print(
        f"wrote {made.path}: {made.frames} frames ({made.seconds:g} s at {fps:g} fps,"
        f" {size[0]}x{size[1]}), {made.nbytes / 1e6:.2f} MB in {made.render_s:.1f} s"
    )


def cmd_export(args: argparse.Namespace) -> int:
    """``gyrodemo export``: publish a demo file or a scenario as a static web page.

    Raises:
        ValueError: The source is neither a demo file nor a preset, ``--set`` with a demo,
            or a bad ``--out`` folder.

    """
    from gyrodemo.app.jobs.publish import FILES, publish  # type: ignore[import-not-found]  # app/ mapped

    source = args.source
    changes = parse_assignments(args.set)
    clips = [Path(p) for p in (args.video, args.gif) if p]
    if args.out is None and not clips:
        raise ValueError("give --out FOLDER (a web page), --video CLIP.mp4 or --gif CLIP.gif")
    out = check_export_folder(args.out, FILES, args.force) if args.out is not None else None
    if source is None and args.urdf is None:
        raise ValueError("give a demo file, a scenario (a name or a FILE.toml) or --urdf FILE")
    tape = None
    if source is None or source in scenario_names() or source.endswith(".toml"):
        chosen = chosen_scenario(source, args)
        assert chosen is not None
        scenario = with_changes(chosen, **changes)
    elif Path(source).is_file():
        from gyrodemo.demo_file import load

        if changes:
            raise ValueError("--set applies to a scenario; a demo publishes as it was recorded")
        tape = load(source).tape
        scenario = tape.scenario
    else:
        raise ValueError(
            f"{quote(source)} is neither a demo file nor a preset scenario"
            f" ({', '.join(scenario_names())})"
        )
    for clip in clips:
        _export_clip(clip, scenario, tape, args)
    if out is None:
        return 0
    result = publish(out, scenario=scenario) if tape is None else publish(out, tape=tape)
    mb = result.recording_bytes / 1e6, result.total_bytes / 1e6
    print(
        f"wrote {result.folder}: {result.frames} frames of {result.seconds:g} s,"
        f" recording {mb[0]:.2f} MB, folder {mb[1]:.2f} MB. Host it as static files,"
        f" e.g. `python -m http.server -d {result.folder}`."
    )
    return 0
