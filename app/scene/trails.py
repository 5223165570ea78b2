"""A trail drawn in chunks, so a viewer receives each point about once.

viser resends a line-segments node whole whenever its points change, and a trail of 600
points resent at 10 Hz was a sixth of every viewer's wire. Here a trail is a row of
frozen chunks of :data:`CHUNK` segments (each sent once, when it fills) and one live chunk
(the newest segments, resent while it grows). A chunk whose points have all left the
trail's ring is removed.

Where the trail is off the path (:class:`OffPath`), each chunk has a second, wider node of
just those segments over it: a student who cannot tell its colours apart sees the width.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import viser

CHUNK = 40
"""Segments per frozen chunk (the live chunk is resent with at most this many)."""

Colors = Callable[[np.ndarray], np.ndarray]
"""Per-point deviations (n,) to per-point RGB colours (n, 3) uint8."""


@dataclasses.dataclass(frozen=True)
class OffPath:
    """Where a trail counts as off its path, and how wide it is drawn there.

    Attributes:
        from_m: A segment whose two points are both at least this far off is off the path.
        thickness: Its width in screen pixels.

    """

    from_m: float
    thickness: float

    def mask(self, deviations: np.ndarray) -> np.ndarray:
        """Which segments between consecutive points are off the path (n − 1,) bool."""
        off = deviations >= self.from_m  # a pen-up row's negative deviation is never off
        return off[:-1] & off[1:]


_SRGB_TO_LINEAR = np.array(
    [
        round(255.0 * (c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4))
        for c in np.arange(256) / 255.0
    ],
    dtype=np.uint8,
)


def vertex_colors(rgb: np.ndarray) -> np.ndarray:
    """Colours (…, 3) uint8 in sRGB, as a line's per-vertex colours must be sent to show as them.

    The browser takes a node's one colour as sRGB but per-vertex colours as linear light,
    and encodes its output as sRGB: the trail's teal (30, 105, 105) sent as is showed as a
    pale (95, 180, 180) in Chromium. Sent through sRGB's decoding it shows as chosen, so
    the palette's colour-blind checks hold on the screen, not only in the table.
    """
    return _SRGB_TO_LINEAR[np.asarray(rgb, dtype=np.uint8)]


def segments(points: np.ndarray) -> np.ndarray:
    """Consecutive points as (n − 1, 2, 3) float32 segments (one degenerate if n < 2)."""
    if len(points) < 2:
        return np.zeros((1, 2, 3), dtype=np.float32)
    return np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)


class ChunkedTrail:
    """One trail as frozen chunks plus a live chunk, under the scene node ``name``.

    Args:
        scene: The server's scene (every client sees the same trail).
        name: The trail's node path, e.g. ``/trail/main``.
        color: One RGB colour, used when ``colors`` is None.
        thickness: Line width in screen pixels.
        colors: Colours each point by its deviation (the arm's trail), or None.
        off_path: Draws the segments off the path wider (the arm's trail), or None.

    """

    def __init__(
        self,
        scene: viser.SceneApi,
        name: str,
        color: tuple[int, int, int],
        thickness: float,
        colors: Colors | None = None,
        off_path: OffPath | None = None,
    ):
        self._scene, self._name = scene, name
        self._color, self._thickness, self._colors = color, thickness, colors
        self._off_path = off_path
        self._frozen: dict[int, viser.LineSegmentsHandle] = {}
        self._frozen_off: dict[int, viser.LineSegmentsHandle] = {}
        self._wide_frozen = self._wide_live = 0
        self._live_off_shown = False
        self._epoch = -1
        self._drawn = (-1, -1)
        self._visible = True
        self._live = self._add(f"{name}/live", np.zeros((0, 4)))
        self._live_off = self._add_off(f"{name}/wide-live", np.zeros((0, 4)), always=True)

    @property
    def visible(self) -> bool:
        """Whether the trail is shown."""
        return self._visible

    @visible.setter
    def visible(self, on: bool) -> None:
        self._visible = on
        for handle in (self._live, *self._frozen.values(), *self._frozen_off.values()):
            if handle.visible != on:
                handle.visible = on
        if self._live_off is not None:
            self._show_live_off(self._live_off_shown)

    @property
    def wide(self) -> int:
        """How many segments are drawn wide as off the path (for tests)."""
        return self._wide_frozen + self._wide_live

    @property
    def chunks(self) -> int:
        """How many frozen chunks are drawn (for tests)."""
        return len(self._frozen)

    def draw(self, rows: np.ndarray, count: int, epoch: int) -> None:
        """Show the trail's ring ``rows`` (n, 4: x, y, z, deviation).

        Args:
            rows: The points the ring holds now, oldest first.
            count: Points pushed since the trail was last cleared (the ring keeps the
                newest ``len(rows)`` of them).
            epoch: Changes whenever the trail is cleared.

        """
        if (count, epoch) == self._drawn:
            return
        self._drawn = (count, epoch)
        if epoch != self._epoch:
            self._epoch = epoch
            for handle in (*self._frozen.values(), *self._frozen_off.values()):
                handle.remove()
            self._frozen.clear()
            self._frozen_off.clear()
            self._wide_frozen = 0
        start = count - len(rows)  # the absolute index of rows[0]
        newest_full = (count - 1) // CHUNK if count else 0  # chunks below it are complete
        for c in [c for c in self._frozen if (c + 1) * CHUNK < start]:
            self._frozen.pop(c).remove()  # every point of it has left the ring
            if c in self._frozen_off:
                handle = self._frozen_off.pop(c)
                self._wide_frozen -= len(handle.points)
                handle.remove()
        for c in range(max(0, start // CHUNK), newest_full):
            if c not in self._frozen:
                lo, hi = max(c * CHUNK, start), (c + 1) * CHUNK + 1
                chunk = rows[lo - start : hi - start]
                self._frozen[c] = self._add(f"{self._name}/{c}", chunk)
                off = self._add_off(f"{self._name}/wide-{c}", chunk)
                if off is not None:
                    self._frozen_off[c] = off
                    self._wide_frozen += len(off.points)
        live = rows[max(newest_full * CHUNK, start) - start :]
        self._live.points = segments(live[:, :3])
        if self._colors is not None:
            self._live.colors = self._segment_colors(live)
        if self._live_off is not None:
            self._draw_live_off(live)

    def _draw_live_off(self, live: np.ndarray) -> None:
        assert self._off_path is not None and self._live_off is not None
        off = self._off_path.mask(live[:, 3]) if len(live) >= 2 else np.zeros(0, bool)
        self._wide_live = int(off.sum())
        if self._wide_live:
            self._live_off.points = segments(live[:, :3])[off]
            if self._colors is not None:
                self._live_off.colors = self._segment_colors(live)[off]
        self._show_live_off(self._wide_live > 0)

    def _show_live_off(self, on: bool) -> None:
        assert self._live_off is not None
        self._live_off_shown = on
        if self._live_off.visible != (on and self._visible):
            self._live_off.visible = on and self._visible

    def _add_off(
        self, name: str, rows: np.ndarray, always: bool = False
    ) -> viser.LineSegmentsHandle | None:
        """The wide node of ``rows``' off-path segments (None: none, or no off-path width)."""
        if self._off_path is None:
            return None
        off = self._off_path.mask(rows[:, 3]) if len(rows) >= 2 else np.zeros(0, bool)
        if not off.any() and not always:
            return None
        segs = segments(rows[:, :3])[off] if off.any() else segments(rows[:1, :3])
        colored = self._colors is not None
        return self._scene.add_line_segments(
            name,
            segs,
            (self._segment_colors(rows)[off] if off.any() else self._segment_colors(rows[:0]))
            if colored
            else self._color,
            thickness=self._off_path.thickness,
            thickness_units="screen",
            visible=self._visible and bool(off.any()),
        )

    def _segment_colors(self, rows: np.ndarray) -> np.ndarray:
        assert self._colors is not None
        c = self._colors(rows[:, 3]) if len(rows) >= 2 else np.zeros((2, 3), np.uint8)
        return vertex_colors(np.stack([c[:-1], c[1:]], axis=1))

    def _add(self, name: str, rows: np.ndarray) -> viser.LineSegmentsHandle:
        # per-vertex colours from the start, even for the empty live chunk: the browser's
        # line keeps the colour mode it was made with (a uniform one later given per-vertex
        # colours drew the live chunk pale)
        colored = self._colors is not None
        return self._scene.add_line_segments(
            name,
            segments(rows[:, :3]),
            self._segment_colors(rows) if colored else self._color,
            thickness=self._thickness,
            thickness_units="screen",
            visible=self._visible,
        )
