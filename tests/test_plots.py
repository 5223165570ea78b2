"""Every scenario's live plots receive data: non-empty, finite, and about what its lesson shows."""

from __future__ import annotations

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app.gui.plots import charts_for, energy_title, legend_html, number_text
from gyrodemo.app.live import probe
from gyrodemo.app.live.session import Session


def _chart_columns(snap, series) -> np.ndarray:
    col = {name: i for i, name in enumerate(probe.columns(snap.scenario.law))}
    idx = [col[s.column] if isinstance(s.column, str) else s.column for s in series]
    return snap.plots[:, idx]


@pytest.mark.parametrize("name", gd.scenario_names())
def test_every_scenario_plots_finite_data_in_every_chart(name):
    session = Session(gd.scenario(name))
    snap = session.run_headless(0.6)
    assert not session.errors, session.errors[-1]
    assert len(snap.plots) >= 10
    assert snap.plots.shape[1] == probe.row_width(snap.scenario.law, snap.robot.nv)
    charts = charts_for(snap.scenario, snap.robot.nv)
    for key, (_, series) in charts.items():
        ys = _chart_columns(snap, series)
        # a series may start as nan (nothing controlled yet) but must then carry data
        assert np.isfinite(ys[-5:]).all(), f"{name}: chart {key} ends with non-finite values"
    # the first chart is what the lesson is about: it moves (a flat zero means no data)
    first = _chart_columns(snap, next(iter(charts.values()))[1])
    assert np.ptp(np.nan_to_num(first)) > 0.0, f"{name}: the first chart is flat"
    assert len(snap.main.trail) >= 2, f"{name}: no trail"


def test_the_joint_law_plots_theta_and_a_conserved_kinetic_energy():
    session = Session(gd.scenario("joint-gyro"))
    snap = session.run_headless(3.0)
    charts = charts_for(snap.scenario, snap.robot.nv)
    assert set(charts) == {"theta", "kinetic", "power", "torque", "velocity"}
    col = {name: i for i, name in enumerate(probe.JOINT_COLUMNS)}
    theta, T = snap.plots[:, col["theta"]], snap.plots[:, col["T"]]
    # q̇(t0) is 45 degrees off q̄ and turns toward it; the law does no work
    assert abs(theta[0]) > 30.0 and abs(theta[-1]) < 15.0
    assert np.ptp(T) < 1e-3 * T[0]
    assert np.max(np.abs(snap.plots[:, col["p_gyro"]])) < 1e-9
    # the gyro force is what turns it: the k_g = 0 ghost keeps drifting away from q̄
    assert np.max(np.abs(snap.plots[-20:, col["theta_ghost"]])) > 15.0


def test_task_law_scenarios_without_orientation_have_no_orientation_chart():
    snap = Session(gd.scenario("line-2dof")).run_headless(0.1)
    assert "orientation" not in charts_for(snap.scenario, snap.robot.nv)
    snap = Session(gd.scenario("wam7-gyro-axis")).run_headless(0.1)
    assert "orientation" in charts_for(snap.scenario, snap.robot.nv)


def test_the_energy_title_says_when_v_may_rise():
    assert "unless the goal moves" in energy_title(gd.scenario("line-3dof"))
    assert "may raise" in energy_title(gd.scenario("line-2dof-chatter"))


def test_the_legend_shows_latest_values_with_a_true_minus_and_the_unit():
    assert number_text(-2000.0) == "−2e+03" and number_text(0.0123) == "0.0123"
    assert number_text(float("nan")) == "–"
    # as many decimals as the chart's range resolves: no 1.6e−05 beside a 0-to-5 axis
    assert number_text(1.58e-5, peak=4.7) == "0.00" and number_text(-1e-5, peak=4.7) == "0.00"
    assert number_text(0.262, peak=10.0) == "0.3" and number_text(-0.0042, peak=0.02) == "−0.0042"
    text = legend_html(
        [("gyro", "dev", "#d62728"), ("ghost <b>", "x", "#000")], [0.5, -1.0], "cm", 13
    )
    assert "gyro <b>0.5</b>" in text and "<b>−1</b>" in text and "[cm]" in text
    assert "ghost &lt;b&gt;" in text  # labels are escaped


def test_a_torque_colour_comes_back_only_dashed_and_the_legend_draws_the_dash():
    from gyrodemo.app.gui.plots import uplot_series

    series = charts_for(gd.scenario("wam7-gyro-axis"), 7)["torque"][1]
    styles = [(s.color, s.dashed) for s in series]
    assert len(set(styles)) == 7 and [d for _, d in styles] == [False] * 4 + [True] * 3
    assert uplot_series(series[4]).get("dash") and not uplot_series(series[0]).get("dash")
    legend = legend_html(series, [0.0] * 7, "N·m", 13)
    assert legend.count("stroke-dasharray") == 3
