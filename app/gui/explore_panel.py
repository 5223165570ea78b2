"""A presenter's "Explore gains" folder: map a metric over two settings, load a cell.

The axes (setting, from, to, steps) and the metric are checked like any sweep spec
(:func:`gyrodemo.studies.sweeps.make_spec`) before anything runs; a bad choice is a message to that
presenter. One map runs at a time for the class (a second *Map it* replaces it); every
presenter's folder shows it as it fills in. viser's plots send no clicks back, so a cell is
picked with two dropdowns and *Load these gains*.
"""

from __future__ import annotations

import dataclasses
import functools
import threading
import time
from collections.abc import Callable
from typing import Any

import viser

import gyrodemo as gd
from gyrodemo.studies.sweeps import InvalidSpec

from ..jobs.background import Background
from ..jobs.explore import DEFAULT_X, DEFAULT_Y, MAX_SIDE, METRIC, Exploration, axis, draw_map
from ..live.session import Session
from ..wire.controls import Controls
from ..wire.inbound import Gate

FIELDS = ("k_pg", "rho", "k_og", "K_p", "C_d")
"""The settings a map may go across (each a number every task-law scenario has)."""
RANGES = {"k_pg": (0.0, 200.0), "rho": (10.0, 200.0), "k_og": (0.0, 50.0), "K_p": (2.0, 50.0)}
RANGES["C_d"] = (0.5, 5.0)
"""The range a setting's axis starts with when it is chosen."""
REFRESH_S = 2.0
"""The map's picture is redrawn at most this often while it fills in."""
MAP_LABEL = "Gain map"
MAP_ORDER = -998.0
"""Just under an open question (:data:`app.classroom.quiz_panel.OPEN_ORDER`), above the rest."""


class Explorer:
    """The class's one gain map, the low-priority workers it runs on, and one that draws it."""

    def __init__(self, background: Background | None = None):
        self.background = background or Background()
        self.pool = self.background.bulk
        self.painter = self.background.quick
        """Draws the map's picture (its own lane: the bulk one is busy with cells)."""
        self.current: Exploration | None = None
        self._lock = threading.Lock()

    def start(
        self,
        base: gd.Scenario,
        x: tuple[str, tuple[float, ...]],
        y: tuple[str, tuple[float, ...]],
        metric: str,
    ) -> Exploration:
        """Start a map (cancelling the one running)."""
        with self._lock:
            if self.current is not None and not self.current.finished:
                self.current.cancel()
            self.current = Exploration(self.pool, base, x, y, metric)
            return self.current

    def close(self) -> None:
        """Cancel what runs and stop the workers."""
        if self.current is not None:
            self.current.cancel()
        self.background.close()


@dataclasses.dataclass
class ExploreControls:
    """One presenter's handles of the folder."""

    explorer: Explorer
    progress: Any
    bar: Any
    """The progress bar (percent of the map's runs done)."""
    picture: Any
    x_pick: Any
    y_pick: Any
    folder: Any = None
    """The "Gain map" folder, shown from the first map on."""
    cancel: Any = None
    """*Cancel map*: enabled while the map runs."""
    shown: tuple[int, int] = (-1, 0)
    """(id of the exploration, cells done) last drawn."""
    drawn_at: float = 0.0
    painting: Any = None
    """The picture being drawn in the painter's worker (a Future), or None."""
    show_cell: Any = None
    """Refreshes the picked cell's line (as its value comes in)."""

    def sync(self) -> None:
        """Progress and picture of the class's map (redrawn at most every REFRESH_S)."""
        job = self.explorer.current
        if job is None:
            return
        if self.folder is not None and not self.folder.visible:
            self.folder.visible = True
        key = (id(job), job.done)
        now = time.monotonic()
        if key == self.shown or (now - self.drawn_at < REFRESH_S and not job.finished):
            return
        if self.painting is not None and not self.painting.done():
            return  # the last picture is still being drawn: this state on the next sync
        self.shown, self.drawn_at = key, now
        state = "cancelled" if job.cancelled else ("done" if job.finished else "running")
        best = job.best()
        line = f"{job.done} of {job.total} runs · {state}"
        if best is not None:
            at = f"{job.x_field} = {best[0]:g}, {job.y_field} = {best[1]:g}"
            line += f" · lowest {job.metric} at {at}"
        self.progress.content = line
        self.bar.value = 100.0 * job.done / job.total
        self.bar.animated = not job.finished
        if self.cancel is not None and self.cancel.disabled != job.finished:
            self.cancel.disabled = job.finished
        self.painting = self.explorer.painter.submit(draw_map, job.picture())
        self.painting.add_done_callback(self._painted)
        if self.show_cell is not None:
            self.show_cell()
        xs, ys = [f"{v:g}" for v in job.xs], [f"{v:g}" for v in job.ys]
        if tuple(self.x_pick.options) != tuple(xs):
            self.x_pick.options, self.y_pick.options = xs, ys
            self.x_pick.label, self.y_pick.label = f"Cell {job.x_field}", f"Cell {job.y_field}"

    def _painted(self, future: Any) -> None:
        """The worker's picture arrived: show it (viser only encodes it)."""
        if future.cancelled() or future.exception() is not None:
            return
        self.picture.image = future.result()
        self.picture.visible = True


def add_explore_folder(
    gui: Any, session: Session, gate: Gate, owner: int | None, explorer: Explorer
) -> tuple[Any, ExploreControls]:
    """Add the folder to the panel being built; its controls are registered for ``owner``."""
    add = Controls(gui, gate, owner)
    boxes: dict[str, tuple[Any, Any, Any, Any]] = {}

    def show_plan(*_: Any) -> None:
        (fx, lx, hx, nx), (fy, ly, hy, ny) = boxes.values()
        runs = int(nx.value) * int(ny.value)
        plan.content = (
            f"Map it: {int(nx.value)} × {int(ny.value)} = {runs} runs, {fx.value}"
            f" {lx.value:g}–{hx.value:g} × {fy.value} {ly.value:g}–{hy.value:g}"
        )

    def range_for(key: str) -> Callable[[Any, Any], None]:
        def update(*_: Any) -> None:  # a new setting starts from its usual range
            field_box, low_box, high_box, _count = boxes[key]
            low_box.value, high_box.value = RANGES[str(field_box.value)]
            show_plan()

        return update

    def show_cell(*_: Any) -> None:
        job = explorer.current
        if job is None or "–" in (x_pick.value, y_pick.value):
            return
        try:
            i, j = job.ys.index(float(y_pick.value)), job.xs.index(float(x_pick.value))
        except ValueError:  # the picks of another map, not yet replaced
            return
        value = job.values[i, j]
        if job.diverged[i, j]:
            shown = "diverged"
        elif value != value:
            shown = "not run yet"
        else:
            shown = f"{job.metric} = {value:.4g}"
        cell.content = f"{job.x_field} = {x_pick.value}, {job.y_field} = {y_pick.value}: {shown}"

    def map_it(client: viser.ClientHandle) -> None:
        try:
            axes = []
            for field_box, low_box, high_box, count_box in boxes.values():
                count = int(count_box.value)
                axes.append(
                    (str(field_box.value), axis(float(low_box.value), float(high_box.value), count))
                )
            if axes[0][0] == axes[1][0]:
                raise InvalidSpec("the two settings must differ")
            explorer.start(session.scenario, axes[0], axes[1], str(metric.value))
        except InvalidSpec as err:
            client.add_notification("Not mapped", str(err), color="red")
            return
        progress.content = "starting…"

    def cancel_map(client: viser.ClientHandle) -> None:
        if explorer.current is not None:
            dropped = explorer.current.cancel()
            client.add_notification("Map cancelled", f"{dropped} runs dropped.", color="blue")

    def load_cell(client: viser.ClientHandle) -> None:
        job = explorer.current
        if job is None or x_pick.value == "–":
            return
        changes = {job.x_field: float(x_pick.value), job.y_field: float(y_pick.value)}
        try:
            session.propose(**changes)
        except ValueError as err:
            client.add_notification("Not loaded", str(err), color="red")

    def download(kind: str, client: viser.ClientHandle) -> None:
        job = explorer.current
        if job is None:
            return
        content = job.png() if kind == "png" else job.csv()
        client.send_file_download(f"{job.base.name}-map.{kind}", content, save_immediately=True)

    with gui.add_folder("Explore gains", expand_by_default=False) as folder:
        for key, (field, low, high, count) in (("x", DEFAULT_X), ("y", DEFAULT_Y)):
            boxes[key] = (
                add.dropdown(f"{key} setting", FIELDS, field, range_for(key)),
                add.number(f"{key} from", low, -1e6, 1e6, show_plan, step=0.1),
                add.number(f"{key} to", high, -1e6, 1e6, show_plan, step=0.1),
                add.number(f"{key} steps", count, 1, MAX_SIDE, show_plan, step=1),
            )
        metric = add.text("Metric", METRIC, 64, show_plan)
        plan = gui.add_markdown("")  # what Map it will run, as the axes are set
        add.button("Map it", map_it, hint="Run the grid in the background (the class keeps going)")
        gui.add_markdown(f"The map shows in **{MAP_LABEL}**, at the top, once it starts.")
    # the map itself near the top, under an open question: once it runs, it is what the
    # presenter is doing (at 1280x720 this folder's end is well below the fold)
    shown_at_once = explorer.current is not None
    with gui.add_folder(
        MAP_LABEL, order=MAP_ORDER, expand_by_default=True, visible=shown_at_once
    ) as map_folder:
        progress = gui.add_markdown("No map yet.")
        bar = gui.add_progress_bar(0.0)
        cancel = add.button("Cancel map", cancel_map)
        picture = gui.add_image(_blank(), label="Map", visible=False)
        x_pick = add.dropdown("Cell x", ["–"], "–", show_cell)
        y_pick = add.dropdown("Cell y", ["–"], "–", show_cell)
        cell = gui.add_markdown("")  # the picked cell's value
        add.button("Load these gains", load_cell, hint="Set the live run to the picked cell")
        add.button("Map as PNG", functools.partial(download, "png"))
        add.button("Map as CSV", functools.partial(download, "csv"))
    controls = ExploreControls(explorer, progress, bar, picture, x_pick, y_pick, map_folder, cancel)
    controls.show_cell = show_cell
    show_plan()
    return folder, controls


def _blank() -> Any:
    import numpy as np

    return np.full((8, 8, 3), 255, dtype=np.uint8)
