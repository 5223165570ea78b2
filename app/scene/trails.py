"""A trail drawn in chunks, so a viewer receives each point about once.

viser resends a line-segments node whole whenever its points change, and a trail of 600
points resent at 10 Hz was a sixth of every viewer's wire. Here a trail is a row of
frozen chunks of :data:`CHUNK` segments (each sent once, when it fills) and one live chunk
(the newest segments, resent while it grows). A chunk whose points have all left the
trail's ring is removed.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser

CHUNK = 40
"""Segments per frozen chunk (the live chunk is resent with at most this many)."""

Colors = Callable[[np.ndarray], np.ndarray]
"""Per-point deviations (n,) to per-point RGB colours (n, 3) uint8."""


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

    """

    def __init__(
        self,
        scene: viser.SceneApi,
        name: str,
        color: tuple[int, int, int],
        thickness: float,
        colors: Colors | None = None,
    ):
        self._scene, self._name = scene, name
        self._color, self._thickness, self._colors = color, thickness, colors
        self._frozen: dict[int, viser.LineSegmentsHandle] = {}
        self._epoch = -1
        self._drawn = (-1, -1)
        self._visible = True
        self._live = self._add(f"{name}/live", np.zeros((0, 4)))

    @property
    def visible(self) -> bool:
        """Whether the trail is shown."""
        return self._visible

    @visible.setter
    def visible(self, on: bool) -> None:
        self._visible = on
        for handle in (self._live, *self._frozen.values()):
            if handle.visible != on:
                handle.visible = on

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
            for handle in self._frozen.values():
                handle.remove()
            self._frozen.clear()
        start = count - len(rows)  # the absolute index of rows[0]
        newest_full = (count - 1) // CHUNK if count else 0  # chunks below it are complete
        for c in [c for c in self._frozen if (c + 1) * CHUNK < start]:
            self._frozen.pop(c).remove()  # every point of it has left the ring
        for c in range(max(0, start // CHUNK), newest_full):
            if c not in self._frozen:
                lo, hi = max(c * CHUNK, start), (c + 1) * CHUNK + 1
                self._frozen[c] = self._add(f"{self._name}/{c}", rows[lo - start : hi - start])
        live = rows[max(newest_full * CHUNK, start) - start :]
        self._live.points = segments(live[:, :3])
        if self._colors is not None:
            self._live.colors = self._segment_colors(live)

    def _segment_colors(self, rows: np.ndarray) -> np.ndarray:
        assert self._colors is not None
        c = self._colors(rows[:, 3]) if len(rows) >= 2 else np.zeros((2, 3), np.uint8)
        return np.stack([c[:-1], c[1:]], axis=1)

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
