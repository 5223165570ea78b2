"""The live plots' window as files: a CSV table and a PNG figure of the same charts.

The rows are the session's plot window (:mod:`app.live.probe`: up to 10 s at 30 a second);
the figure draws each chart the panel shows (:func:`app.gui.plots.charts_for`) in the data's
own units (m, deg, J, W, N·m).
"""

from __future__ import annotations

import io

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import gyrodemo as gd

from ..live import probe
from .plots import UNITS, charts_for

DATA_UNITS = {"deviation": "m", "orientation": "deg", "energy": "J", "power": "W"}


def column_names(sc: gd.Scenario, nv: int) -> list[str]:
    """The CSV header: the named columns, then τ1..τn [N·m] and q̇1..q̇n [rad/s]."""
    return [
        *probe.columns(sc.law),
        *(f"tau{i + 1}" for i in range(nv)),
        *(f"qd{i + 1}" for i in range(nv)),
    ]


def plots_csv(rows: np.ndarray, sc: gd.Scenario, nv: int) -> bytes:
    """The plot window as CSV (one row per sample, a header line first)."""
    out = io.StringIO()
    out.write(",".join(column_names(sc, nv)) + "\n")
    np.savetxt(out, rows, delimiter=",", fmt="%.9g")
    return out.getvalue().encode()


def plots_png(rows: np.ndarray, sc: gd.Scenario, nv: int) -> bytes:
    """The charts of the plot window, one panel each, as a PNG.

    Raises:
        ValueError: Fewer than two rows (nothing to draw yet).

    """
    if len(rows) < 2:
        raise ValueError("the plots have no data yet: let the run go a moment first")
    charts = charts_for(sc, nv)
    col = {name: i for i, name in enumerate(probe.columns(sc.law))}
    t = rows[:, col["t"]]
    fig = Figure(figsize=(8, 2.2 * len(charts)))  # no pyplot: safe from any thread
    axes = fig.subplots(len(charts), 1, sharex=True)
    for ax, (key, (title, series)) in zip(np.atleast_1d(axes), charts.items()):
        unit = DATA_UNITS.get(key, UNITS[key][0][0])
        for label, column, color, dashed in series:
            index = col[column] if isinstance(column, str) else column
            style = "--" if dashed else "-"
            ax.plot(t, rows[:, index], style, color=color, label=label or None, lw=1.5)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    fig.suptitle(f"{sc.name}: {sc.description}", fontsize=9)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.set_dpi(110)
    FigureCanvasAgg(fig).print_png(buffer)
    return buffer.getvalue()
