"""A clip for the slides: the run as an H.264 MP4 (or a GIF), with a caption and its plots.

``gyrodemo export SOURCE --video clip.mp4`` simulates a scenario or plays a demo headless
and paints every frame (:class:`app.jobs.clip_scene.ClipScene`): the 3-D scene, optionally
the live plots beside it, and a caption with the scenario, what was changed from its preset
and the time. The frames go to the ffmpeg that imageio-ffmpeg's wheel carries (no system
ffmpeg), as raw RGB on its standard input: it ends when that pipe closes, so it never
outlives the process that feeds it. A presenter's *Clip the last 10 s* replays the live
run's tape headless in a background worker and renders its last 10 s the same way
(:func:`clip_of_tape`).
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import tempfile
import time
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

import gyrodemo as gd
from gyrodemo.palette import STANDARD

from ..live import catalog, probe
from ..live.commands import Play
from ..live.session import Session
from ..live.snapshot import Snapshot
from .clip_scene import ClipScene, font

PLOTS_SHARE = 0.36
"""The plots' share of the clip's width (with ``plots``)."""
CAPTION_PX = 22
WINDOW_S = 10.0
"""The plots show this much of the run's end."""
MAX_PIXELS = 1920 * 1080
MAX_SECONDS = 120.0


@dataclasses.dataclass(frozen=True)
class Clip:
    """A clip written: where, how many frames of how long, its size, how long it took."""

    path: Path
    frames: int
    seconds: float
    nbytes: int
    render_s: float


def parse_size(text: str) -> tuple[int, int]:
    """``"1280x720"`` as (1280, 720): even numbers (H.264's 4:2:0), at most 1920×1080.

    Raises:
        ValueError: Not WIDTHxHEIGHT, odd, or too large or small.

    """
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--size {text!r}: give WIDTHxHEIGHT, e.g. 1280x720") from None
    if width < 160 or height < 120 or width * height > MAX_PIXELS:
        raise ValueError(f"--size {text!r}: from 160x120 up to 1920x1080 pixels")
    if width % 2 or height % 2:
        raise ValueError(f"--size {text!r}: H.264 needs an even width and height")
    return width, height


def caption(snap: Snapshot) -> str:
    """The scenario, what differs from its preset, and the time."""
    changed = catalog.changed_from_preset(snap.scenario)
    return f"{snap.scenario.name} · {changed or 'as preset'} · t = {snap.t:.2f} s"


def headless_frames(
    sc: gd.Scenario, tape: gd.Tape | None, seconds: float, fps: float
) -> Iterator[Snapshot]:
    """The run's snapshots every ``1 / fps`` of simulated time for ``seconds``."""
    session = Session(sc)
    if tape is not None:
        session.intent.put(Play(tape))
    for _ in range(max(1, round(seconds * fps))):
        snap = session.run_headless(1.0 / fps)
        if session.errors or snap.status == "diverged":
            raise gd.SimulationDiverged(f"the run stopped at t = {snap.t:.2f} s")
        yield snap


class Painter:
    """Paints whole clip frames: the scene, the plots beside it (optional), the caption."""

    def __init__(self, first: Snapshot, size: tuple[int, int], plots: bool):
        self.size, self.plots = size, plots
        width = int(size[0] * (1.0 - PLOTS_SHARE)) // 2 * 2 if plots else size[0]
        self.scene = ClipScene(first, (width, size[1] - CAPTION_PX - 12))

    def frame(self, snap: Snapshot) -> Image.Image:
        """One frame of ``snap``."""
        image = Image.new("RGB", self.size, (255, 255, 255))
        top = CAPTION_PX + 12
        image.paste(self.scene.paint(snap), (0, top))
        draw = ImageDraw.Draw(image)
        draw.text((10, 6), caption(snap), fill=(20, 20, 20), font=font(CAPTION_PX - 4))
        if self.plots:
            left = self.scene.size[0]
            self._charts(draw, (left + 8, top, self.size[0] - 8, self.size[1] - 8), snap)
        return image

    def _charts(self, draw: ImageDraw.ImageDraw, box: tuple[int, int, int, int], snap) -> None:
        rows = snap.plots
        if snap.scenario.law == "joint":
            col = probe.JOINT_COL
            charts = [
                ("θ = angle(q̇, q̄) [deg]", [("gyro", col["theta"], STANDARD.plot_main, 1.0),
                                              ("ghost", col["theta_ghost"], STANDARD.ghost, 1.0)]),
                ("kinetic energy T [J]", [("T", col["T"], STANDARD.plot_kinetic, 1.0),
                                          ("T ghost", col["T_ghost"], STANDARD.ghost, 1.0)]),
            ]  # fmt: skip
        else:
            col = probe.COL
            charts = [
                ("path deviation [cm]", [("gyro", col["dev"], STANDARD.plot_main, 100.0),
                                         ("ghost", col["dev_ghost"], STANDARD.ghost, 100.0)]),
                ("energy V [J]", [("V", col["V"], STANDARD.velocity, 1.0),
                                  ("V ghost", col["V_ghost"], STANDARD.ghost, 1.0)]),
            ]  # fmt: skip
        x0, y0, x1, y1 = box
        height = (y1 - y0) / len(charts)
        for k, (title, series) in enumerate(charts):
            chart_box = (x0, int(y0 + k * height), x1, int(y0 + (k + 1) * height) - 10)
            _chart(draw, chart_box, rows, col["t"], snap.t, title, series)


def _chart(draw, box, rows: np.ndarray, t_col: int, now: float, title: str, series) -> None:
    """One line chart of the window's last :data:`WINDOW_S`: title, axes, each series."""
    x0, y0, x1, y1 = box
    draw.text((x0, y0), title, fill=(20, 20, 20), font=font(15))
    top, bottom, left = y0 + 24, y1 - 18, x0 + 44
    draw.rectangle([left, top, x1, bottom], outline=(200, 200, 200))
    if len(rows) < 2:
        return
    t = rows[:, t_col]
    shown = t >= now - WINDOW_S
    t = t[shown]
    values = [np.nan_to_num(rows[shown, column] * scale) for _, column, _, scale in series]
    lo = min(0.0, *(float(v.min()) for v in values))
    hi = max(*(float(v.max()) for v in values), lo + 1e-9)
    t0, t1 = max(0.0, now - WINDOW_S), max(now, 1e-9)

    def xy(ts: np.ndarray, vs: np.ndarray) -> list[tuple[float, float]]:
        u = left + (ts - t0) / max(t1 - t0, 1e-9) * (x1 - left)
        v = bottom - (vs - lo) / (hi - lo) * (bottom - top)
        return list(zip(u.tolist(), v.tolist()))

    for (_, _, rgb, _), v in zip(series, values):
        if len(t) >= 2:
            draw.line(xy(t, v), fill=rgb, width=2)
    draw.text((x0, top - 2), f"{hi:.3g}", fill=(90, 90, 90), font=font(12))
    draw.text((x0, bottom - 12), f"{lo:.3g}", fill=(90, 90, 90), font=font(12))
    draw.text((left, bottom + 2), f"{t0:.1f} s", fill=(90, 90, 90), font=font(12))
    draw.text((x1 - 40, bottom + 2), f"{now:.1f} s", fill=(90, 90, 90), font=font(12))
    legend_x = left + 6
    for label, _, rgb, _ in series:
        draw.line([(legend_x, top + 10), (legend_x + 16, top + 10)], fill=rgb, width=3)
        draw.text((legend_x + 20, top + 3), label, fill=(40, 40, 40), font=font(12))
        legend_x += 30 + 8 * len(label)


def _encode_mp4(frames: Iterable[Image.Image], path: Path, size, fps: float) -> int:
    import imageio_ffmpeg

    command = [
        imageio_ffmpeg.get_ffmpeg_exe(),
        *("-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24"),
        *("-s", f"{size[0]}x{size[1]}", "-r", f"{fps:g}", "-i", "-", "-an"),
        *("-c:v", "libx264", "-preset", "veryfast", "-crf", "26", "-pix_fmt", "yuv420p"),
        *("-movflags", "+faststart", str(path)),
    ]
    count = 0
    with subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE) as ffmpeg:
        assert ffmpeg.stdin is not None and ffmpeg.stderr is not None
        try:
            for image in frames:
                ffmpeg.stdin.write(image.tobytes())
                count += 1
        finally:
            ffmpeg.stdin.close()  # ffmpeg ends with its input, whatever happened here
        error = ffmpeg.stderr.read().decode(errors="replace")
    if ffmpeg.returncode != 0:
        raise RuntimeError(f"ffmpeg could not write {path}: {error.strip()[:300]}")
    return count


def _encode_gif(frames: Iterable[Image.Image], path: Path, fps: float) -> int:
    images = [image.convert("P", palette=Image.Palette.ADAPTIVE, colors=128) for image in frames]
    images[0].save(
        path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
    )
    return len(images)


def render(
    snapshots: Iterable[Snapshot],
    path: Path,
    size: tuple[int, int] = (1280, 720),
    fps: float = 30.0,
    plots: bool = False,
) -> Clip:
    """Paint ``snapshots`` into ``path``: an MP4 (H.264), or a GIF if it ends in ``.gif``."""
    start = time.perf_counter()
    iterator = iter(snapshots)
    first = next(iterator)
    painter = Painter(first, size, plots)
    last = [first]

    def frames() -> Iterator[Image.Image]:
        yield painter.frame(first)
        for snap in iterator:
            last[0] = snap
            yield painter.frame(snap)

    path = Path(path)
    gif = path.suffix.lower() == ".gif"
    count = _encode_gif(frames(), path, fps) if gif else _encode_mp4(frames(), path, size, fps)
    return Clip(path, count, count / fps, path.stat().st_size, time.perf_counter() - start)


LIVE_CLIP_S = 10.0
"""What *Clip the last 10 s* shows of the live run."""
LIVE_CLIP_FPS = 30.0


def tape_frames(tape: gd.Tape, seconds: float, fps: float) -> Iterator[Snapshot]:
    """The last ``seconds`` of ``tape``'s run, replayed headless: a snapshot every 1 / fps.

    The tape holds the run's inputs (goal drags, changes, pauses) and the run is
    deterministic, so its replay is the run the class saw.
    """
    session = Session(tape.scenario)
    session.intent.put(Play(tape))
    start = max(0.0, tape.duration_s - seconds)
    if start > 0.0:
        session.run_headless(start)
    for _ in range(max(1, round(min(seconds, tape.duration_s) * fps))):
        snap = session.run_headless(1.0 / fps)
        if session.errors or snap.status == "diverged":
            raise gd.SimulationDiverged(f"the run stopped at t = {snap.t:.2f} s")
        yield snap


def clip_of_tape(tape: gd.Tape, plots: bool = False) -> tuple[str, bytes]:
    """*Clip the last 10 s*: (a file name, the MP4's bytes) of ``tape``'s run's end.

    Top-level, so the app runs it in a background worker (seconds of painting must not hold
    the server's interpreter).
    """
    frames = tape_frames(tape, LIVE_CLIP_S, LIVE_CLIP_FPS)
    with tempfile.TemporaryDirectory() as tmp:
        clip = render(frames, Path(tmp) / "clip.mp4", fps=LIVE_CLIP_FPS, plots=plots)
        return f"{tape.scenario.name}-clip.mp4", clip.path.read_bytes()


def clip_seconds(seconds: float) -> float:
    """``--seconds`` checked: a positive length up to :data:`MAX_SECONDS`.

    Raises:
        ValueError: Not in (0, MAX_SECONDS].

    """
    if not (math.isfinite(seconds) and 0.0 < seconds <= MAX_SECONDS):
        raise ValueError(f"--seconds {seconds:g}: give a length in (0, {MAX_SECONDS:g}] s")
    return seconds
