"""Replay my motion with these gains: the same hand motion, the sliders' gains, side by side.

The run's tape (:mod:`gyrodemo.tape`) plays again in the class run with the settings that
the sliders now say held from the start (:meth:`app.live.session.Session._start_playing`), so the
arm, its trail and the live plots show the new gains. Beside it, for everyone:

- the recorded run's trail as a dark dashed curve labelled "as recorded";
- a folder at the top of the plot tab overlaying both runs' path deviation over the whole
  tape (each simulated headless, :func:`gyrodemo.replay`), and their worst deviation.

All of it goes when the replay stops (someone drags, changes a setting, resets).
"""

from __future__ import annotations

import html
import threading
from typing import Any

import numpy as np
import viser
import viser.uplot as up

import gyrodemo as gd
from gyrodemo.palette import STANDARD

from ..classroom.candidate_trails import dashed
from ..jobs.background import Background
from ..wire.viser_compat import set_uplot_data
from .plots import AXIS_FONT_PX, GHOST, MAIN, Series, axes_for, legend_html, uplot_series

RECORDED_RGB = STANDARD.recorded
ROOT = "/replay"
POINTS = 400


class ReplayView:
    """The recorded run drawn beside its replay with other gains.

    Args:
        server: The viser server (everyone sees the comparison).
        plots_tab: The class's plot tab, where the overlay goes (None: no overlay).
        background: Where the two runs are simulated (its quick lane).

    """

    def __init__(
        self, server: viser.ViserServer, plots_tab: Any = None, background: Background | None = None
    ):
        self.server, self.plots_tab = server, plots_tab
        self.background = background or Background()
        self._nodes: list[Any] = []
        self._folder: Any = None
        self._tape: gd.Tape | None = None
        self._lock = threading.Lock()
        self.busy = threading.Lock()
        """Held while a replay is prepared: one at a time for the whole server."""

    @property
    def tape(self) -> gd.Tape | None:
        """The tape compared (None: nothing shown)."""
        return self._tape

    def show(self, tape: gd.Tape, held: dict[str, Any]) -> str:
        """Simulate both runs headless and draw them; a one-line summary of the comparison.

        Raises:
            InvalidScenario: ``held`` is not a valid change of the tape's scenario.

        """
        # both simulated in a background worker, off the server's interpreter
        recorded = self.background.run(replay_or_partial, tape, {})
        replayed = self.background.run(replay_or_partial, tape, held)
        if recorded is None:
            raise gd.InvalidScenario("the recorded run diverges at once: nothing to compare")
        with self._lock:
            self._clear()
            trail = recorded.x[np.linspace(0, len(recorded.x) - 1, POINTS).round().astype(int)]
            node = self.server.scene.add_line_segments(
                f"{ROOT}/recorded",
                dashed(trail),
                RECORDED_RGB,
                thickness=5.0,
                thickness_units="screen",
            )
            self.server.scene.add_label(
                f"{ROOT}/recorded/label",
                "as recorded",
                position=tuple(_halfway(trail) + np.array([0.0, 0.0, 0.03])),
                anchor="bottom-center",
                font_screen_scale=1.0,
                depth_test=False,
            )
            self._nodes.append(node)
            summary = _summary(held, recorded, replayed)
            if self.plots_tab is not None:
                self._overlay(recorded, replayed, summary)
            self._tape = tape
        return summary

    def clear(self) -> None:
        """Take the comparison away."""
        with self._lock:
            self._clear()

    def sync(self, playing: gd.Tape | None, held: dict[str, Any]) -> None:
        """Clear once its replay no longer plays (taken over, reset, another tape)."""
        if self._tape is not None and (playing is not self._tape or not held):
            self.clear()

    def _overlay(self, recorded: gd.Result, replayed: gd.Result | None, summary: str) -> None:
        gui = self.server.gui
        runs = [("as recorded", recorded, GHOST), ("these gains", replayed, MAIN)]
        series = [Series(label, i, color) for i, (label, _, color) in enumerate(runs)]
        with self.plots_tab, gui.add_folder("Replay: as recorded vs these gains", order=-2.0) as f:
            self._folder = f
            gui.add_markdown(summary)
            t = recorded.t
            ys = [_on(t, r) * 100.0 for _, r, _ in runs]
            chart = gui.add_uplot(
                data=(np.zeros(2), np.zeros(2), np.zeros(2)),
                series=(
                    up.Series(label="t [s]"),
                    *(uplot_series(s) for s in series),
                ),
                title="Path deviation over the whole motion",
                scales={"x": up.Scale(time=False, auto=True)},
                axes=axes_for(AXIS_FONT_PX),
                legend=up.Legend(show=False),
                aspect=3.0,
                padding=(12, 24, 0, 0),
            )
            set_uplot_data(chart, (t, *ys))
            peaks = [float(np.nanmax(y)) if np.isfinite(y).any() else np.nan for y in ys]
            gui.add_html(legend_html(series, peaks, "cm, worst", AXIS_FONT_PX))

    def _clear(self) -> None:
        for node in self._nodes:
            node.remove()
        self._nodes = []
        if self._folder is not None:
            self._folder.remove()
            self._folder = None
        self._tape = None


def replay_or_partial(tape: gd.Tape, held: dict[str, Any]) -> gd.Result | None:
    """:func:`gyrodemo.replay`, or the run up to where it diverged (None: not even a step)."""
    try:
        return gd.replay(tape, held)
    except gd.SimulationDiverged as err:
        return err.result


def _halfway(trail: np.ndarray) -> np.ndarray:
    """The point half way along ``trail`` by arc length (not by time: it ends at rest)."""
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(trail, axis=0), axis=1))])
    return np.asarray(trail[int(np.searchsorted(s, s[-1] / 2))])


def _on(t: np.ndarray, result: gd.Result | None) -> np.ndarray:
    """A run's path deviation at times ``t`` (NaN past where it diverged)."""
    if result is None or result.deviation_m is None or len(result.t) < 2:
        return np.full(len(t), np.nan)
    out = np.interp(t, result.t, result.deviation_m)
    out[t > result.t[-1]] = np.nan
    return out


def _summary(held: dict[str, Any], recorded: gd.Result, replayed: gd.Result | None) -> str:
    changed = ", ".join(
        f"{html.escape(k)} = {v:g}" if isinstance(v, float) else f"{html.escape(k)} = {v}"
        for k, v in held.items()
    )
    worst = [
        float(np.max(r.deviation_m)) * 100.0
        if r is not None and r.deviation_m is not None
        else np.nan
        for r in (recorded, replayed)
    ]
    tail = " (diverged)" if replayed is None or replayed.diverged else ""
    return (
        f"The same hand motion with **{changed}**: worst path deviation"
        f" {worst[1]:.1f} cm{tail}, against {worst[0]:.1f} cm as recorded."
    )
