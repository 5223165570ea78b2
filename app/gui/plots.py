"""Live uPlot charts over a rolling window: errors, energy, power of each term, torques."""

from __future__ import annotations

import html
import math
import time
from collections.abc import Sequence
from typing import Any, NamedTuple, cast

import numpy as np
import viser
import viser.uplot as up

import gyrodemo as gd
from gyrodemo.palette import STANDARD, hex_of

from ..live import probe
from ..live.snapshot import Snapshot
from ..wire.viser_compat import set_uplot_data

_LOOK = STANDARD  # the plots sit on the light panel, whatever the scene's look
MAIN, GHOST = hex_of(_LOOK.plot_main), hex_of(_LOOK.ghost)
BAND = hex_of(_LOOK.band)
"""Reference lines: a band the thesis reports (dashed)."""
TOTAL, KINETIC = hex_of(_LOOK.velocity), hex_of(_LOOK.plot_kinetic)
APE, DAMPING, GYRO = hex_of(_LOOK.ape), hex_of(_LOOK.damping), hex_of(_LOOK.gyro)
DASH = (6.0, 4.0)
"""A dashed series' pattern [CSS px]: a reference band, a torque chart's later joints."""


class Series(NamedTuple):
    """One plotted line: its label, its column (name or index), colour, and whether dashed."""

    label: str
    column: str | int
    color: str
    dashed: bool = False


ENERGY_TITLE = "Energy V = T + Û: falls unless the goal moves"
ENERGY_TITLE_SAMPLED = "Energy V = T + Û: a sampled or noisy law may raise it"

# title, [series]: the task-space law (Ch. 3); each chart's unit is in its legend
CHARTS: dict[str, tuple[str, list[Series]]] = {
    "deviation": (
        "Path deviation",
        [Series("gyro", "dev", MAIN), Series("ghost", "dev_ghost", GHOST)],
    ),
    "orientation": (
        "Orientation error / tilt",
        [Series("gyro", "orient", MAIN), Series("ghost", "orient_ghost", GHOST)],
    ),
    "energy": (
        ENERGY_TITLE,
        [
            Series("V", "V", TOTAL),
            Series("T", "T", KINETIC),
            Series("Û", "U", APE),
            Series("V ghost", "V_ghost", GHOST),
        ],
    ),
    "power": (
        "Power of each term",
        [
            Series("APE", "p_ape", APE),
            Series("damping", "p_damping", DAMPING),
            Series("gyro (≈0)", "p_gyro", GYRO),
        ],
    ),
}
# the joint-space law (Appendix A): no goal and no path, a direction q̄ in joint space
JOINT_CHARTS: dict[str, tuple[str, list[Series]]] = {
    "theta": (
        "θ = angle(q̇, q̄): settles in a band ∝ 1/k_g",
        [
            Series("gyro", "theta", MAIN),
            Series("ghost", "theta_ghost", GHOST),
            Series("thesis band", "band_lo", BAND, dashed=True),
            Series("", "band_hi", BAND, dashed=True),
        ],
    ),
    "kinetic": (
        "Kinetic energy T: the law does no work",
        [Series("T", "T", KINETIC), Series("T ghost", "T_ghost", GHOST)],
    ),
    "power": ("Power of the gyro term (≈0)", [Series("gyro", "p_gyro", GYRO)]),
}
UNITS: dict[str, tuple[tuple[str, float], ...]] = {
    "deviation": (("cm", 1e2), ("mm", 1e3), ("µm", 1e6)),  # data in m
    "orientation": (("deg", 1.0), ("arcmin", 60.0), ("arcsec", 3600.0)),  # data in deg
    "energy": (("J", 1.0), ("mJ", 1e3), ("µJ", 1e6)),
    "power": (("W", 1.0), ("mW", 1e3), ("µW", 1e6)),
    "torque": (("N·m", 1.0), ("mN·m", 1e3), ("µN·m", 1e6)),
    "theta": (("deg", 1.0),),  # on a fixed range: see Y_SCALES
    "kinetic": (("J", 1.0), ("mJ", 1e3), ("µJ", 1e6)),
    "velocity": (("rad/s", 1.0), ("mrad/s", 1e3)),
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


THETA_RANGE_DEG = 15.0
Y_SCALES: dict[str, dict[str, Any]] = {
    # the arm's band (about ±1°) and the thesis's (±4°) must show: the free ghost swings by
    # ±100°, which autoscaling would make the whole chart of
    "theta": {"auto": False, "range": (-THETA_RANGE_DEG, THETA_RANGE_DEG)},
    # from zero: a 0.1 % drift of an autoscaled T would look like a law that does work
    "kinetic": {"range": {"min": {"pad": 0.1, "soft": 0, "mode": 1}, "max": {"pad": 0.1}}},
}
"""y scales that are not autoscaled to the data (uPlot scale options)."""


def uplot_series(s: Series) -> up.Series:
    """A series as uPlot draws it: its colour, 2 px, dashed when it is."""
    if s.dashed:
        return up.Series(label=s.label, stroke=s.color, width=2, dash=DASH)
    return up.Series(label=s.label, stroke=s.color, width=2)


def charts_for(sc: gd.Scenario, nv: int) -> dict[str, tuple[str, list[Series]]]:
    """The charts of a scenario's law, with one torque (and, joint law, velocity) per joint.

    Args:
        sc: The scenario run.
        nv: The arm's joint count.

    """
    joint = sc.law == "joint"
    charts = dict(JOINT_CHARTS if joint else CHARTS)
    first = len(probe.columns(sc.law))  # the per-joint columns follow the named
    charts["torque"] = (
        "Joint torques",
        [
            Series(f"τ{i + 1}", first + i, hex_of(rgb), dashed)
            for i, (rgb, dashed) in enumerate(_LOOK.torque_styles(nv))
        ],
    )
    if joint:
        charts["velocity"] = (
            "Joint velocities q̇",
            [
                Series(f"q̇{i + 1}", first + nv + i, hex_of(rgb), dashed)
                for i, (rgb, dashed) in enumerate(_LOOK.torque_styles(nv))
            ],
        )
    if joint and "theta_min_deg" not in sc.thesis:  # no band to show
        title, series = charts["theta"]
        charts["theta"] = (title, [s for s in series if not str(s[1]).startswith("band")])
    if not joint and gd.orientation_mode(sc.orientation).goal_kind == "none":
        del charts["orientation"]
    return charts


def energy_title(sc: gd.Scenario) -> str:
    """The energy chart's title: say when V may rise (the thesis's Remark 5)."""
    sampled = (
        sc.control_rate_hz > 0
        or sc.velocity_noise > 0
        or sc.encoder_bits > 0
        or sc.control_delay_s > 0
        or sc.digital_damping
    )
    return ENERGY_TITLE_SAMPLED if sampled else ENERGY_TITLE


def number_text(value: float, peak: float = math.nan) -> str:
    """A value as the legend prints it, with a true minus sign.

    Given the chart's largest magnitude ``peak``, as many decimals as the chart resolves
    (peak 7.5: "0.26"; peak 0.02: "0.0042"), so values never turn into "1.6e−05" beside an
    axis that reads 0 to 5; without a peak, three significant digits.
    """
    if not math.isfinite(value):
        return "–"
    if math.isfinite(peak) and peak > 0.0:
        decimals = min(6, max(0, 2 - math.floor(math.log10(peak))))
        text = f"{value:.{decimals}f}"
        if float(text) == 0.0:
            text = text.lstrip("-")  # no "−0.00"
    else:
        text = f"{value:.3g}"
    return text.replace("-", "−")


def swatch(color: str, dashed: bool = False) -> str:
    """A short line in a series' colour and style, for a legend (dashed as the chart's)."""
    dash = ' stroke-dasharray="5 3"' if dashed else ""
    return (
        '<svg width="20" height="8" aria-hidden="true" style="vertical-align:middle">'
        f'<line x1="0" y1="4" x2="20" y2="4" stroke="{color}" stroke-width="3"{dash}/></svg>'
    )


def legend_html(
    series: Sequence[tuple[Any, ...]],
    latest: list[float],
    unit: str,
    font_px: int,
    peak: float = math.nan,
) -> str:
    """The legend under a chart: each series' colour, label and latest value, and the unit.

    uPlot's own legend shows values only under the cursor ("--" otherwise), its formatters
    are JavaScript, and a changed series label or title rebuilds the chart in the browser;
    so the legend is a separate HTML element and the titles never change.
    """
    items = " &nbsp; ".join(
        f"{swatch(s.color, s.dashed)} {html.escape(s.label)} <b>{number_text(v, peak)}</b>"
        for s, v in zip((Series(*s) for s in series), latest)
        if s.label  # a second line of a band shares the first one's entry
    )
    style = f"font-size:{font_px}px;line-height:1.3;margin:-4px 0 8px 8px"
    return (
        f'<div class="gd-legend" style="{style}">'
        f'{items} &nbsp; <span style="color:#666">[{html.escape(unit)}]</span></div>'
    )


AXIS_FONT_PX = 13


def axes_for(font_px: int) -> tuple[up.Axis, up.Axis]:
    """The x and y axes with tick labels of ``font_px``; the y axis wide enough for "−2,000"."""
    font = f"{font_px}px sans-serif"
    return up.Axis(font=font), up.Axis(font=font, size=round(5 * font_px))


LEGEND_EVERY_S = 0.5
"""The latest values under each chart are refreshed this often."""

PLOT_POINTS = 100
"""Samples each chart draws of its window (at most; the window holds up to 300 rows, 10 s
at 30 a second). The charts are resent whole at 5 Hz (viser's uPlot has no append), so
this, the rate and float32 are what keep the plots' share of a viewer's wire small."""


def thinned(rows: np.ndarray, points: int = PLOT_POINTS) -> np.ndarray:
    """At most about ``points`` rows, evenly spaced, always ending with the newest."""
    step = max(1, -(-len(rows) // points))
    return rows[(len(rows) - 1) % step :: step]


class Charts:
    """One run's live charts and their legends, added to the GUI container in context.

    Used for the class run (server-scoped, every viewer) and for a student's sandbox
    (client-scoped: ``gui`` is that client's, nested in the class's plot tab).

    Args:
        gui: The GUI the charts are added to (``server.gui`` or ``client.gui``).
        sc: The run's scenario (its law decides the charts, :func:`charts_for`).
        nv: The arm's joint count.

    """

    def __init__(self, gui: viser.GuiApi, sc: gd.Scenario, nv: int):
        self.law = sc.law
        self.charts = charts_for(sc, nv)
        self.units = {key: 0 for key in self.charts}
        self.handles: dict[str, viser.GuiUplotHandle] = {}
        self.legends: dict[str, viser.GuiHtmlHandle] = {}
        self._legends_at = 0.0
        self._drawn = False
        """The charts show a window of rows (not the blank they start with)."""
        for key, (title, series) in self.charts.items():
            if key == "energy":
                title = energy_title(sc)
            empty = tuple(np.zeros(2) for _ in range(len(series) + 1))
            self.handles[key] = gui.add_uplot(
                data=empty,
                series=(
                    up.Series(label="t [s]"),
                    *(uplot_series(s) for s in series),
                ),
                title=title,
                scales={
                    "x": up.Scale(time=False, auto=True),
                    **({"y": cast(up.Scale, Y_SCALES[key])} if key in Y_SCALES else {}),
                },
                axes=axes_for(AXIS_FONT_PX),  # no legend: see legend_html
                legend=up.Legend(show=False),
                aspect=3.0,
                padding=(12, 24, 0, 0),  # room above the top tick label
            )
            self.legends[key] = gui.add_html(
                legend_html(series, [math.nan] * len(series), UNITS[key][0][0], AXIS_FONT_PX)
            )

    def update(self, rows: np.ndarray) -> None:
        """Send the rolling window ``rows`` (plot rows, :mod:`app.live.probe`) to every chart.

        Fewer than two rows (a run just reset) blank the charts: the last run's curves
        must not stand beside a run that starts again (e.g. a question frozen at its start).
        uPlot needs two points per series, so the blank is two zeros, as at the start.
        """
        if len(rows) < 2:
            if self._drawn:
                self._drawn = False
                for key, (_, series) in self.charts.items():
                    blank = tuple(np.zeros(2) for _ in range(len(series) + 1))
                    set_uplot_data(self.handles[key], blank)
                    unit = UNITS[key][self.units[key]][0]
                    nothing = [math.nan] * len(series)
                    self.legends[key].content = legend_html(series, nothing, unit, AXIS_FONT_PX)
            return
        self._drawn = True
        col = {name: i for i, name in enumerate(probe.columns(self.law))}
        drawn = thinned(rows)
        t = drawn[:, col["t"]].astype(np.float32)
        now = time.monotonic()
        refresh = now - self._legends_at >= LEGEND_EVERY_S
        if refresh:
            self._legends_at = now
        for key, (_, series) in self.charts.items():
            idx = [col[s.column] if isinstance(s.column, str) else s.column for s in series]
            ys = np.nan_to_num(drawn[:, idx].T)
            units = UNITS[key]
            peak = float(np.max(np.abs(ys)))
            if key == "theta":
                peak = min(peak, THETA_RANGE_DEG)  # the legend's decimals, for the range shown
            k = pick_unit(units, self.units[key], peak)
            changed = k != self.units[key]
            self.units[key] = k
            set_uplot_data(self.handles[key], (t, *(ys * units[k][1])))
            if refresh or changed:
                latest = [float(v) * units[k][1] for v in rows[-1, idx]]
                content = legend_html(series, latest, units[k][0], AXIS_FONT_PX, peak * units[k][1])
                if self.legends[key].content != content:
                    self.legends[key].content = content


class Plots:
    """The plot panel (live plots, lesson); :meth:`build` per run, :meth:`update` at 5 Hz."""

    def __init__(self, server: viser.ViserServer):
        self.server = server
        self.charts: Charts | None = None
        self.folder: viser.GuiFolderHandle | None = None
        # plots and lesson beside the 3-D view, both visible at once: the lesson asks to
        # compare curves while reading. Side by side: a left column, plots above the
        # lesson; app.views re-docks both per client for narrow screens.
        self.side = server.gui.add_panel()
        self.tab_plots = self.side.add_tab("Live plots", viser.Icon.CHART_LINE)
        with self.tab_plots:
            self.key = server.gui.add_html("", order=-10.0)
            """What the scene's colours and widths mean, above the charts (the readout fills
            it: :func:`app.scene.trail_look.key_html`)."""
        self.lesson_panel = server.gui.add_panel()
        self.tab_lesson = self.lesson_panel.add_tab("Lesson", viser.Icon.SCHOOL)
        self.side.dock_left()
        self.side.set_width(460)
        self.lesson_panel.dock_below(self.side)
        with self.tab_lesson:
            self.lesson = server.gui.add_html("")
            """The lesson (:func:`gyrodemo.app.lessons.lesson.html`): text, equations, steps."""

    @property
    def handles(self) -> dict[str, viser.GuiUplotHandle]:
        """The class run's charts by key (empty before the first build)."""
        return {} if self.charts is None else self.charts.handles

    def build(self, snap: Snapshot) -> None:
        """(Re)create the charts for the snapshot's robot and law."""
        if self.folder is not None:
            self.folder.remove()
        with self.tab_plots, self.server.gui.add_folder("Live plots", order=0.0) as folder:
            self.folder = folder
            self.charts = Charts(self.server.gui, snap.scenario, snap.robot.nv)

    def update(self, snap: Snapshot) -> None:
        """Send the rolling window to every chart; the latest values to the legends."""
        if self.charts is not None:
            self.charts.update(snap.plots)
