"""Live uPlot charts over a rolling window: errors, energy, power of each term, torques."""

from __future__ import annotations

import numpy as np
import viser
import viser.uplot as up

from app.probe import COL
from app.snapshot import Snapshot

MAIN, GHOST = "#d62728", "#5b8def"
TORQUE_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2")

# title, [(label, column or callable, colour)]
CHARTS = {
    "deviation": ("Path deviation [cm]", [("gyro", "dev", MAIN), ("ghost", "dev_ghost", GHOST)]),
    "orientation": ("Orientation error / tilt [deg]",
                    [("gyro", "orient", MAIN), ("ghost", "orient_ghost", GHOST)]),
    "energy": ("Energy V = T + Û [J] (never rises)",
               [("V", "V", "#000000"), ("T", "T", "#ff7f0e"), ("Û", "U", "#2ca02c"),
                ("V ghost", "V_ghost", GHOST)]),
    "power": ("Power of each term [W]",
              [("APE", "p_ape", "#2ca02c"), ("damping", "p_damping", "#9467bd"),
               ("gyro (≈0)", "p_gyro", MAIN)]),
}
SCALE = {"dev": 100.0, "dev_ghost": 100.0}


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
        charts["torque"] = ("Joint torques [N·m]",
                            [(f"τ{i + 1}", len(COL) + i, TORQUE_COLORS[i % 7]) for i in range(nv)])
        self.charts = charts
        with self.tab_plots, self.server.gui.add_folder("Live plots") as folder:
            self.folder = folder
            for key, (title, series) in charts.items():
                empty = tuple(np.zeros(2) for _ in range(len(series) + 1))
                self.handles[key] = self.server.gui.add_uplot(
                    data=empty,
                    series=(up.Series(label="t [s]"),
                            *(up.Series(label=s[0], stroke=s[2], width=2) for s in series)),
                    title=title, scales={"x": up.Scale(time=False, auto=True)},
                    legend=up.Legend(show=True), aspect=2.6,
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
        for key, (_, series) in self.charts.items():
            cols = []
            for _, col, _ in series:
                idx = COL[col] if isinstance(col, str) else col
                y = rows[:, idx] * SCALE.get(col, 1.0) if isinstance(col, str) else rows[:, idx]
                cols.append(np.nan_to_num(y))
            self.handles[key].data = (t, *cols)
