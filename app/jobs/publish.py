"""Publish a run as a folder of static files that plays in any browser, with no Python.

The run is simulated again headless into a viser server that is never bound
(:func:`app.wire.offline.offline_server`: no listening socket, no banner): a
:class:`~app.live.session.Session` plays the demo's tape (or runs the scenario from its start), a
:class:`~app.scene.Scene` draws each published frame (arm, ghost, trails, path, forces), and
viser's scene serializer records it, 30 frames a second, into a ``.viser`` file. Nothing
per-client or interactive is drawn: there are no clients.

The folder:

- ``index.html``: the entry page, the player beside the run's figure and metrics;
- ``player.html``: viser's own client build (one self-contained file), which plays
  ``recording.viser`` given ``?playbackPath=``;
- ``recording.viser``, ``plots.png``, ``LICENSE-viser`` (viser's licence, MIT) and
  ``README.txt`` (how to host it).
"""

from __future__ import annotations

import dataclasses
import html
import importlib.metadata
import math
import shutil
from pathlib import Path

import viser

import gyrodemo as gd
from gyrodemo.preset_changes import changes_line, tape_changes_line
from gyrodemo.simulation import check_fits
from gyrodemo.studies.figures import plot_result

from ..live.commands import Play
from ..live.session import PUBLISH_S, Session
from ..scene import Display, Scene
from ..wire.offline import offline_server

PLAYER = "player.html"
RECORDING = "recording.viser"
FIGURE = "plots.png"
MAX_SECONDS = 120.0
"""Longest run published (a 10-s wam7 run records about 1 MB)."""
FILES = (RECORDING, FIGURE, PLAYER, "LICENSE-viser", "index.html", "README.txt")
"""Every file a published folder holds."""


@dataclasses.dataclass(frozen=True)
class Published:
    """What :func:`publish` wrote."""

    folder: Path
    seconds: float
    """Simulated time recorded."""
    frames: int
    recording_bytes: int
    total_bytes: int


def publish(
    out: Path, tape: gd.Tape | None = None, scenario: gd.Scenario | None = None
) -> Published:
    """Write the static folder of a demo's tape, or of a scenario run from its start.

    Args:
        out: The folder to write (created; files of the same names are replaced).
        tape: The demo's tape to play (its recorded inputs at their steps).
        scenario: A scenario to run for its ``duration_s`` instead.

    Raises:
        ValueError: Neither or both given, or a run longer than :data:`MAX_SECONDS`.
        SimulationDiverged: The run blew up (nothing sensible to publish).

    """
    if (tape is None) == (scenario is None):
        raise ValueError("publish a tape or a scenario (one of them)")
    sc = tape.scenario if tape is not None else scenario
    assert sc is not None
    seconds = tape.duration_s if tape is not None else sc.duration_s
    if seconds > MAX_SECONDS:
        raise ValueError(f"a published run may last at most {MAX_SECONDS:g} s, not {seconds:g} s")
    check_fits(sc)  # the run's own checks before the recording's long work
    out.mkdir(parents=True, exist_ok=True)
    for name in FILES:  # a link in the folder is replaced, never written through
        if (out / name).is_symlink():
            (out / name).unlink()
    frames, recording = _record(sc, tape, seconds)
    (out / RECORDING).write_bytes(recording)
    result = gd.replay(tape) if tape is not None else gd.simulate(sc)
    changed = tape_changes_line(tape) if tape is not None else changes_line(sc)
    plot_result(result, out / FIGURE, changed=changed)
    client = Path(viser.__file__).parent / "client" / "build" / "index.html"
    shutil.copyfile(client, out / PLAYER)
    _copy_licence(out / "LICENSE-viser")
    (out / "index.html").write_text(_entry_page(sc, result, changed), encoding="utf-8")
    (out / "README.txt").write_text(_readme(sc, changed), encoding="utf-8")
    total = sum(f.stat().st_size for f in out.iterdir() if f.is_file())
    return Published(out, seconds, frames, len(recording), total)


def publish_zip(tape: gd.Tape) -> tuple[str, bytes]:
    """:func:`publish` a tape into a temporary folder; (a file name, the folder zipped).

    Top-level, so the app runs it in a background worker.
    """
    import io
    import tempfile
    import zipfile

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / f"{tape.scenario.name}-page"
        publish(folder, tape=tape)
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
            for path in sorted(folder.iterdir()):
                archive.write(path, f"{folder.name}/{path.name}")
        return f"{folder.name}.zip", buffer.getvalue()


def _record(sc: gd.Scenario, tape: gd.Tape | None, seconds: float) -> tuple[int, bytes]:
    """Simulate and draw the run into an unbound server; (frames, the .viser bytes)."""
    server = offline_server()
    try:
        session = Session(sc)
        if tape is not None:
            session.intent.put(Play(tape))
        scene = Scene(server, on_goal=lambda goal, rotation: None)
        snap = session.run_headless(PUBLISH_S)
        scene.build(snap)
        serializer = server.get_scene_serializer()
        frames = 0
        for _ in range(max(1, math.ceil(seconds / PUBLISH_S))):
            scene.draw(snap, Display())
            serializer.insert_sleep(PUBLISH_S)
            frames += 1
            snap = session.run_headless(PUBLISH_S)
            if session.errors or snap.status == "diverged":
                raise gd.SimulationDiverged(f"the run stopped at t = {snap.t:.2f} s")
        return frames, serializer.serialize()
    finally:
        server.stop()


def _copy_licence(target: Path) -> None:
    dist = importlib.metadata.distribution("viser")
    for file in dist.files or ():
        if file.name.upper().startswith("LICENSE"):
            shutil.copyfile(Path(str(dist.locate_file(file))), target)
            return
    target.write_text(
        "viser is distributed under the MIT licence: https://github.com/nerfstudio-project/viser\n"
    )


def _entry_page(sc: gd.Scenario, result: gd.Result, changed: str) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{v:.4g}</td></tr>"
        for k, v in result.metrics.items()
        if isinstance(v, float) and math.isfinite(v)
    )
    title = html.escape(sc.description or sc.name)
    head = title + (f" — changed from the preset: {html.escape(changed)}" if changed else "")
    note = (
        f'<p class="changed">⚠️ <b>Changed from the preset:</b> {html.escape(changed)}</p>\n'
        if changed
        else ""
    )
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{head} (gyrodemo)</title>
<style>
body {{ margin: 0; font-family: sans-serif; display: flex; flex-wrap: wrap; height: 100vh; }}
#player {{ flex: 3 1 640px; border: 0; min-height: 60vh; }}
#side {{ flex: 1 1 360px; overflow: auto; padding: 12px; box-sizing: border-box; }}
#side img {{ width: 100%; }}
td {{ padding: 1px 8px 1px 0; font-size: 13px; }}
.changed {{ background: #fff3cd; padding: 6px 8px; border-radius: 4px; }}
</style></head>
<body>
<iframe id="player" src="{PLAYER}?playbackPath={RECORDING}" title="the run, in 3-D"></iframe>
<div id="side">
<h2>{title}</h2>
{note}<p>Scenario <code>{html.escape(sc.name)}</code> on <code>{html.escape(sc.robot)}</code>,
recorded with gyrodemo. Play, pause and scrub with the bar under the 3-D view; drag to turn
it.</p>
<img src="{FIGURE}" alt="the run's path and errors over time">
<table>{rows}</table>
</div>
</body></html>
"""


def _readme(sc: gd.Scenario, changed: str) -> str:
    return (
        f"gyrodemo recording of {sc.name} ({sc.robot}).\n\n"
        + (f"Changed from the preset: {changed}\n\n" if changed else "")
        + "Host this folder as static files, e.g. `python -m http.server` in it and open\n"
        "http://localhost:8000/ (any static web host works; opening index.html from disk\n"
        "does not, as browsers block its fetch of recording.viser from file:// pages).\n\n"
        "player.html is viser's client build (MIT licence, LICENSE-viser).\n"
    )
