"""Live uPlot charts over a rolling window: errors, energy, power of each term, torques."""

from __future__ import annotations

import math

import numpy as np
import viser
import viser.uplot as up

from .probe import COL
from .snapshot import Snapshot

MAIN, GHOST = "#d62728", "#5b8def"
TORQUE_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2")

Series = tuple[str, str | int, str]
"""(label, column name or index, colour) of one plotted line."""

# title ({unit} filled in), [series]
CHARTS: dict[str, tuple[str, list[Series]]] = {
    "deviation": (
        "Path deviation [{unit}]",
        [("gyro", "dev", MAIN), ("ghost", "dev_ghost", GHOST)],
    ),
    "orientation": (
        "Orientation error / tilt [{unit}]",
        [("gyro", "orient", MAIN), ("ghost", "orient_ghost", GHOST)],
    ),
    "energy": (
        "Energy V = T + Û [{unit}] (never rises)",
        [
            ("V", "V", "#000000"),
            ("T", "T", "#ff7f0e"),
            ("Û", "U", "#2ca02c"),
            ("V ghost", "V_ghost", GHOST),
        ],
    ),
    "power": (
        "Power of each term [{unit}]",
        [
            ("APE", "p_ape", "#2ca02c"),
            ("damping", "p_damping", "#9467bd"),
            ("gyro (≈0)", "p_gyro", MAIN),
        ],
    ),
}
UNITS: dict[str, tuple[tuple[str, float], ...]] = {
    "deviation": (("cm", 1e2), ("mm", 1e3), ("µm", 1e6)),  # data in m
    "orientation": (("deg", 1.0), ("arcmin", 60.0), ("arcsec", 3600.0)),  # data in deg
    "energy": (("J", 1.0), ("mJ", 1e3), ("µJ", 1e6)),
    "power": (("W", 1.0), ("mW", 1e3), ("µW", 1e6)),
    "torque": (("N·m", 1.0), ("mN·m", 1e3), ("µN·m", 1e6)),
}
"""Each chart's units, largest first, with the factor from the data's unit.

uPlot prints tick values with at most three decimals, so 2e-4 J reads "0": a chart
whose values fall that small switches to a smaller unit (0.2 mJ) and back when they grow.
"""


def pick_unit(units: tuple[tuple[str, float], ...], current: int, peak: float) -> int:
    """Index of the unit to show ``peak`` (the window's largest magnitude) in.

    Keeps ``current`` unless its values drop below 0.02 or a larger unit shows them as
    at least 1 (hysteresis: no flicker between two units).
    """
    if not math.isfinite(peak) or peak <= 0.0:
        return current
    ideal = next((i for i, (_, f) in enumerate(units) if peak * f >= 0.1), len(units) - 1)
    shown = peak * units[current][1]
    if ideal > current and shown < 0.02:
        return ideal
    if ideal < current and peak * units[ideal][1] >= 1.0:
        return ideal
    return current


class Plots:
    """The plot folder; :meth:`build` per robot, :meth:`update` at 10 Hz."""

    def __init__(self, server: viser.ViserServer):
        self.server = server
        self.handles: dict[str, viser.GuiUplotHandle] = {}
        self.folder: viser.GuiFolderHandle | None = None
        # a panel docked left: plots and lesson beside the 3-D view, controls on the right
        self.side = server.gui.add_panel()
        self.tab_plots = self.side.add_tab("Live plots", viser.Icon.CHART_LINE)
        self.tab_lesson = self.side.add_tab("Lesson", viser.Icon.SCHOOL)
        self.side.dock_left()
        self.side.set_width(460)
        with self.tab_lesson:
            self.lesson = server.gui.add_markdown("")

    def build(self, snap: Snapshot) -> None:
        """(Re)create the charts for the snapshot's robot (one torque series per joint)."""
        if self.folder is not None:
            self.folder.remove()
        self.handles = {}
        nv = snap.robot.nv
        charts = dict(CHARTS)
        charts["torque"] = (
            "Joint torques [{unit}]",
            [(f"τ{i + 1}", len(COL) + i, TORQUE_COLORS[i % 7]) for i in range(nv)],
        )
        self.charts = charts
        self.units = {key: 0 for key in charts}
        with self.tab_plots, self.server.gui.add_folder("Live plots") as folder:
            self.folder = folder
            for key, (title, series) in charts.items():
                empty = tuple(np.zeros(2) for _ in range(len(series) + 1))
                self.handles[key] = self.server.gui.add_uplot(
                    data=empty,
                    series=(
                        up.Series(label="t [s]"),
                        *(up.Series(label=s[0], stroke=s[2], width=2) for s in series),
                    ),
                    title=title.format(unit=UNITS[key][0][0]),
                    scales={"x": up.Scale(time=False, auto=True)},
                    legend=up.Legend(show=True),
                    aspect=2.6,
                )
        self.handles["orientation"].visible = snap.scenario.orientation != "none"

    def update(self, snap: Snapshot) -> None:
        """Send the rolling window to every chart."""
        rows = snap.plots
        if len(rows) < 2:
            return
        t = rows[:, COL["t"]].astype(np.float64)
        want = snap.scenario.orientation != "none"
        if self.handles["orientation"].visible != want:
            self.handles["orientation"].visible = want
        for key, (title, series) in self.charts.items():
            idx = [COL[col] if isinstance(col, str) else col for _, col, _ in series]
            ys = np.nan_to_num(rows[:, idx].T)
            units = UNITS[key]
            k = pick_unit(units, self.units[key], float(np.max(np.abs(ys))))
            if k != self.units[key]:
                self.units[key] = k
                self.handles[key].title = title.format(unit=units[k][0])
            self.handles[key].data = (t, *(ys * units[k][1]))
