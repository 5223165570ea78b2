"""A clip for the slides: the run painted frame by frame into an MP4 or a GIF.

The clip must show the run (the arm, the trails, the caption), have the frames asked for,
and play in Chromium's ``<video>`` (its duration read, a frame drawn from it).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from tools.pages import CHROMIUM, launch

import gyrodemo as gd
from gyrodemo.app.jobs import clip as clips
from gyrodemo.app.jobs.clip_scene import ClipScene, thinned
from gyrodemo.app.live.session import Session
from gyrodemo.palette import STANDARD


def test_thinning_keeps_a_mesh_whole_with_far_fewer_triangles():
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=5, radius=0.1)  # 20480 faces
    vertices, faces = thinned(np.asarray(sphere.vertices), np.asarray(sphere.faces), 2000)
    assert 200 < len(faces) <= 2000
    radii = np.linalg.norm(vertices[np.unique(faces)], axis=1)
    assert radii.max() <= 0.1 + 1e-9 and radii.min() > 0.09  # still the sphere's surface


def test_a_frame_shows_the_arm_the_trail_and_the_path():
    session = Session(gd.scenario("line-3dof-kg0"))
    scene = ClipScene(session.run_headless(0.05), (640, 360))
    pixels = np.asarray(scene.paint(session.run_headless(2.0))).reshape(-1, 3).astype(int)

    def share(rgb, tolerance=40) -> float:
        return float((np.abs(pixels - np.array(rgb)).max(axis=1) < tolerance).mean())

    assert share(STANDARD.path) > 1e-4  # the desired line
    assert share(STANDARD.trail_off, 50) > 1e-4  # the trail, far off it without steering
    assert share(STANDARD.background, 3) < 0.95  # something is drawn


def test_the_caption_names_the_scenario_what_changed_and_the_time():
    snap = Session(gd.with_changes(gd.scenario("wam7-gyro-axis"), k_pg=50.0)).latest()
    text = clips.caption(snap)
    assert text.startswith("wam7-gyro-axis · ") and "k_p^g = 50" in text and "t = 0.00 s" in text


@pytest.mark.parametrize(
    ("text", "error"),
    [("1281x720", "even"), ("4000x3000", "up to 1920x1080"), ("wide", "WIDTHxHEIGHT")],
)
def test_a_bad_size_is_refused_with_what_is_valid(text, error):
    with pytest.raises(ValueError, match=error):
        clips.parse_size(text)


@pytest.fixture(scope="module")
def short_clip(tmp_path_factory) -> Path:
    """A 2-s clip at 10 fps, 640×360, with its plots, made by the command a lecturer types."""
    out = tmp_path_factory.mktemp("clip") / "clip.mp4"
    gif = out.with_suffix(".gif")
    done = subprocess.run(
        [sys.executable, "-m", "gyrodemo", "export", "line-3dof", "--video", str(out)]
        + ["--gif", str(gif), "--seconds", "2", "--fps", "10", "--size", "640x360", "--plots"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert f"wrote {out}: 20 frames" in done.stdout and f"wrote {gif}: 20 frames" in done.stdout
    return out


def test_the_clip_has_the_frames_asked_for(short_clip):
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(short_clip))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8).reshape(360, 640, 3) for f in reader]
    assert meta["size"] == (640, 360) and meta["codec"] == "h264" and len(frames) == 20
    assert not np.array_equal(frames[2], frames[-1])  # the run moves
    with Image.open(short_clip.with_suffix(".gif")) as gif:
        assert gif.n_frames == 20 and gif.size == (640, 360)


VIDEO_JS = """() => new Promise((resolve) => {
  const v = document.createElement('video');
  v.muted = true; v.preload = 'auto'; v.src = 'clip.mp4';
  v.onerror = () => resolve({error: v.error && v.error.code});
  v.onloadeddata = () => { v.currentTime = 1.5; };
  setTimeout(() => resolve({error: 'no frame within 60 s'}), 60000);
  v.onseeked = () => { try {
    const c = document.createElement('canvas');
    c.width = v.videoWidth; c.height = v.videoHeight;
    const g = c.getContext('2d'); g.drawImage(v, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let drawn = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] < 600) drawn++;
    resolve({duration: v.duration, width: v.videoWidth, height: v.videoHeight,
             drawn: drawn / (d.length / 4)});
  } catch (e) { resolve({error: String(e)}); } };
  document.body.appendChild(v);
})"""
"""Load the clip in a ``<video>``, seek to 1.5 s, draw that frame: what the browser shows.
(Served over loopback HTTP: a frame of a ``file://`` video taints the canvas.)"""


@pytest.mark.browser
@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="needs /usr/bin/chromium")
def test_the_clip_plays_in_chromium(short_clip):
    sync_api = pytest.importorskip("playwright.sync_api")
    import functools
    import http.server
    import threading

    (short_clip.parent / "index.html").write_text("<!doctype html><html><body></body></html>")

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args) -> None:  # noqa: D102 - no request log in the test's output
            pass

    handler = functools.partial(Quiet, directory=str(short_clip.parent))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        with sync_api.sync_playwright() as p:
            browser = launch(p)
            page = browser.new_page()
            page.goto(f"http://127.0.0.1:{server.server_port}/index.html")
            seen = page.evaluate(VIDEO_JS)
            browser.close()
    finally:
        server.shutdown()
        server.server_close()
    assert seen.get("error") is None, seen
    assert seen["duration"] == pytest.approx(2.0, abs=0.15)
    assert (seen["width"], seen["height"]) == (640, 360)
    assert seen["drawn"] > 0.01  # the arm, the lines, the plots: not a blank frame
