"""Explore gains: a map of one metric over two settings, run in the background.

The presenter picks two numeric settings with their ranges (by default k_p^g × ρ) and a
metric; each cell is :func:`gyrodemo.studies.sweeps.run_cell` of the class's scenario as it is, in
the app's low-priority :class:`~app.jobs.background.BackgroundPool`, so the live run keeps real
time. The map fills in as cells finish; *Cancel* drops the cells not yet started. The
finished map is a figure (PNG) and a table (CSV), and any cell's settings can be loaded
into the live run.
"""

from __future__ import annotations

import dataclasses
import io
import math
import threading
from collections.abc import Sequence
from concurrent.futures import Future
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import gyrodemo as gd
from gyrodemo.studies.sweeps import make_spec, run_cell

from .background import BackgroundPool

MAX_SIDE = 20
"""Most values per setting (a 20 × 20 map: 400 runs)."""
DEFAULT_X = ("k_pg", 0.0, 200.0, 8)
DEFAULT_Y = ("rho", 10.0, 200.0, 6)
"""(field, low, high, count) of the default axes."""
METRIC = "max_path_deviation_m"


def axis(low: float, high: float, count: int) -> tuple[float, ...]:
    """``count`` values evenly from ``low`` to ``high``, rounded to 4 significant digits."""
    values = np.linspace(low, high, count) if count > 1 else np.array([low])
    return tuple(float(f"{v:.4g}") for v in values)


@dataclasses.dataclass(frozen=True, eq=False)
class MapPicture:
    """The data of a map's figure."""

    values: np.ndarray
    diverged: np.ndarray
    xs: tuple[float, ...]
    ys: tuple[float, ...]
    labels: tuple[str, str, str]
    """(x field, y field, metric)."""
    title: str


def draw_map(picture: MapPicture) -> np.ndarray:
    """The map as an RGB array: top-level, so it also runs in a worker process.

    Drawing takes ~0.15 s of Python; the panel has a worker do it, off the server's
    interpreter, so the class's drawing never waits for it.
    """
    canvas = FigureCanvasAgg(_figure(picture))
    canvas.draw()
    return np.ascontiguousarray(np.asarray(canvas.buffer_rgba())[:, :, :3])


def _figure(p: MapPicture) -> Figure:
    """The heat map (matplotlib's object API: no pyplot state, safe from any thread)."""
    fig = Figure(figsize=(5.6, 4.2), dpi=80)
    ax = fig.subplots()
    image = ax.imshow(p.values, origin="lower", aspect="auto", cmap="viridis")
    ax.set_xticks(range(len(p.xs)), [f"{v:g}" for v in p.xs], rotation=45)
    ax.set_yticks(range(len(p.ys)), [f"{v:g}" for v in p.ys])
    ax.set_xlabel(p.labels[0])
    ax.set_ylabel(p.labels[1])
    fig.colorbar(image, ax=ax, label=p.labels[2])
    for i, j in zip(*np.nonzero(p.diverged)):
        ax.text(j, i, "×", ha="center", va="center", color="red")
    ax.set_title(p.title, fontsize=10)
    fig.tight_layout()
    return fig


class Exploration:
    """One map being computed (or done, or cancelled)."""

    def __init__(
        self,
        pool: BackgroundPool,
        base: gd.Scenario,
        x: tuple[str, Sequence[float]],
        y: tuple[str, Sequence[float]],
        metric: str,
    ):
        spec = make_spec(base, {x[0]: list(x[1]), y[0]: list(y[1])}, [metric])
        self.base, self.metric = base, metric
        self.x_field, self.y_field = x[0], y[0]
        self.xs, self.ys = spec.grid[x[0]], spec.grid[y[0]]
        self.values = np.full((len(self.ys), len(self.xs)), np.nan)
        self.diverged = np.zeros((len(self.ys), len(self.xs)), dtype=bool)
        self.done = 0
        self.cancelled = False
        self._lock = threading.Lock()
        self._futures: list[Future[Any]] = []
        for i, yv in enumerate(self.ys):
            for j, xv in enumerate(self.xs):
                future = pool.submit(run_cell, base, {x[0]: xv, y[0]: yv}, (metric,))
                future.add_done_callback(self._finished(i, j))
                self._futures.append(future)

    @property
    def total(self) -> int:
        """Cells in the map."""
        return self.values.size

    @property
    def finished(self) -> bool:
        """Every cell done, or the rest cancelled."""
        return all(f.done() for f in self._futures)

    def cancel(self) -> int:
        """Drop the cells not yet started; how many were dropped."""
        self.cancelled = True
        return sum(1 for f in self._futures if f.cancel())

    def best(self) -> tuple[float, float] | None:
        """The (x, y) settings of the lowest value so far (None before any)."""
        if not np.isfinite(self.values).any():
            return None
        i, j = np.unravel_index(np.nanargmin(self.values), self.values.shape)
        return self.xs[j], self.ys[i]

    def picture(self) -> MapPicture:
        """What the figure shows, as plain data (to draw here or in another process)."""
        with self._lock:
            values, diverged = self.values.copy(), self.diverged.copy()
        state = "cancelled" if self.cancelled and self.done < self.total else ""
        return MapPicture(
            values,
            diverged,
            self.xs,
            self.ys,
            (self.x_field, self.y_field, self.metric),
            f"{self.base.name} {state}".strip(),
        )

    def image(self) -> np.ndarray:
        """The map as an RGB image array."""
        return draw_map(self.picture())

    def png(self) -> bytes:
        """The map as a PNG (a heat map; × where a run diverged)."""
        buffer = io.BytesIO()
        FigureCanvasAgg(_figure(self.picture())).print_png(buffer)
        return buffer.getvalue()

    def csv(self) -> bytes:
        """The map as a table: x, y, the metric, diverged (empty: not run)."""
        lines = [f"{self.x_field},{self.y_field},{self.metric},diverged"]
        for i, yv in enumerate(self.ys):
            for j, xv in enumerate(self.xs):
                value = self.values[i, j]
                shown = "" if math.isnan(value) else f"{value:.9g}"
                lines.append(f"{xv:g},{yv:g},{shown},{str(bool(self.diverged[i, j])).lower()}")
        return ("\n".join(lines) + "\n").encode()

    def _finished(self, i: int, j: int) -> Any:
        def record(future: Future[Any]) -> None:
            if future.cancelled():
                return
            try:
                row = future.result()
            except Exception:  # noqa: BLE001 - a failed cell is a blank, not a crash
                row = {self.metric: math.nan, "diverged": True}
            with self._lock:
                self.diverged[i, j] = bool(row["diverged"])
                self.values[i, j] = math.nan if self.diverged[i, j] else row[self.metric]
                self.done += 1

        return record
