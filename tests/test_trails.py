"""Chunked trails and thinned plots: what keeps a viewer's wire lean draws the same."""

from __future__ import annotations

import numpy as np
import pytest

from gyrodemo.app.gui.plots import thinned
from gyrodemo.app.live.ring import Ring
from gyrodemo.app.scene.trails import CHUNK, ChunkedTrail, OffPath


class FakeHandle:
    def __init__(self, scene: FakeScene, name: str, points: np.ndarray, visible: bool):
        self.scene, self.name, self.visible, self.removed = scene, name, visible, False
        self.colors = None
        self.points = points

    def __setattr__(self, key: str, value: object) -> None:
        if key == "points":
            self.scene.segments_sent += len(value)  # type: ignore[arg-type]
        object.__setattr__(self, key, value)

    def remove(self) -> None:
        self.removed = True
        self.scene.live.pop(self.name)


class FakeScene:
    def __init__(self) -> None:
        self.live: dict[str, FakeHandle] = {}
        self.added: list[str] = []
        self.segments_sent = 0

    def add_line_segments(self, name, points, colors, **kw):  # type: ignore[no-untyped-def]
        handle = FakeHandle(self, name, points, kw.get("visible", True))
        self.live[name] = handle
        self.added.append(name)
        return handle


def as_keys(points: np.ndarray) -> set[tuple[float, ...]]:
    return {tuple(p) for p in np.round(np.asarray(points, dtype=np.float32), 5)}


def drawn_points(scene: FakeScene) -> set[tuple[float, ...]]:
    return as_keys(np.concatenate([h.points.reshape(-1, 3) for h in scene.live.values()]))


def test_a_chunked_trail_draws_the_ring_and_sends_each_point_about_once() -> None:
    scene = FakeScene()
    trail = ChunkedTrail(scene, "/trail/main", (0, 200, 0), 4.0)  # type: ignore[arg-type]
    ring = Ring(120, 4)
    rng = np.random.default_rng(1)
    for count in range(1, 1001):
        ring.push([*rng.normal(size=3), 0.0])
        trail.draw(ring.rows(), count, epoch=0)
        # everything the ring holds is drawn, and at most one chunk more of older points
        if count >= 2:
            assert as_keys(ring.rows()[:, :3]) <= drawn_points(scene)
        assert trail.chunks <= 120 // CHUNK + 2
    frozen = [n for n in scene.added if not n.endswith("/live")]
    assert len(frozen) == len(set(frozen))  # each chunk was sent once
    # the live chunk is resent while it grows: about CHUNK/2 segments a draw, not the ring
    assert scene.segments_sent / 1000 < CHUNK
    assert len(scene.live) <= 120 // CHUNK + 3


def test_clearing_the_trail_removes_every_chunk() -> None:
    scene = FakeScene()
    trail = ChunkedTrail(scene, "/trail/main", (0, 200, 0), 4.0)  # type: ignore[arg-type]
    rows = np.column_stack([np.arange(200.0), np.zeros((200, 3))])
    trail.draw(rows, 200, epoch=0)
    assert trail.chunks == 199 // CHUNK
    trail.draw(rows[:1], 1, epoch=1)
    assert trail.chunks == 0 and list(scene.live) == ["/trail/main/live"]
    trail.visible = False
    assert not scene.live["/trail/main/live"].visible


def _wide_segments(scene: FakeScene) -> set[tuple[float, ...]]:
    wide = [h for n, h in scene.live.items() if "/wide-" in n and h.visible]
    if not wide:
        return set()
    return {tuple(s) for h in wide for s in np.round(h.points.reshape(-1, 6), 5)}


def test_a_trail_off_its_path_is_drawn_wide_and_only_there() -> None:
    scene = FakeScene()
    off = OffPath(from_m=0.02, thickness=10.0)
    trail = ChunkedTrail(scene, "/trail/main", (0, 0, 0), 4.0, off_path=off)  # type: ignore[arg-type]
    ring = Ring(150, 4)
    rng = np.random.default_rng(3)
    deviations = np.where(np.arange(400) % 70 < 30, 0.05, 0.001)  # off, then back on
    deviations[200:210] = -1.0  # pen up: never off
    for count, dev in enumerate(deviations, start=1):
        ring.push([*rng.normal(size=3), dev])
        rows = ring.rows()
        trail.draw(rows, count, epoch=0)
        seg = np.concatenate([rows[:-1, :3], rows[1:, :3]], axis=1)
        expected = {tuple(s) for s in np.round(seg[off.mask(rows[:, 3])].astype(np.float32), 5)}
        # every off-path segment the ring holds is wide; nothing on the path is
        assert expected <= _wide_segments(scene)
        on_path = seg[~off.mask(rows[:, 3])]
        assert not (
            {tuple(s) for s in np.round(on_path.astype(np.float32), 5)} & _wide_segments(scene)
        )
    assert trail.wide >= 1
    trail.draw(ring.rows()[:1], 1, epoch=1)  # cleared: no wide segment is left shown
    assert _wide_segments(scene) == set() and trail.wide == 0


def test_thinned_plots_keep_the_newest_sample_and_the_window() -> None:
    rows = np.arange(300.0)[:, None]
    out = thinned(rows, 100)
    assert len(out) <= 100 and out[-1, 0] == 299.0 and out[0, 0] <= 2.0
    assert np.all(np.diff(out[:, 0]) == 3.0)
    assert len(thinned(rows[:50], 100)) == 50  # short windows are sent whole


@pytest.mark.slow
def test_a_writing_trail_is_the_ink_and_its_pen_up_moves_are_faint():
    import gyrodemo as gd
    from gyrodemo.app.live.session import Session
    from gyrodemo.app.scene.trail_look import PEN_UP_RGB, _deviation_colors

    session = Session(gd.scenario("write"))
    snap = session.run_headless(7.0)  # "hello" is written by 6.6 s
    trail = snap.main.trail
    pen_up = trail[:, 3] < 0.0
    assert pen_up.any() and (~pen_up).sum() > 2 * pen_up.sum()  # mostly ink, some moves
    path = session.sim.controller.path
    ink = trail[~pen_up, :3]
    assert np.max(path.deviation(ink)) < 0.012  # the ink lies on the strokes
    colors = _deviation_colors(trail[:, 3])
    assert (colors[pen_up] == PEN_UP_RGB).all() and not (colors[~pen_up] == PEN_UP_RGB).all(1).any()
