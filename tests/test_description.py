"""The run told in words: what a screen reader says is what the plots show."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo.app.gui.description import describe, description_html
from gyrodemo.app.live import probe
from gyrodemo.app.live.session import Session


@pytest.fixture(scope="module")
def cup_run():
    session = Session(gd.scenario("wam7-gyro-axis"))
    return session.run_headless(1.0)


def test_the_words_quote_the_plots_latest_row(cup_run):
    text = describe(cup_run)
    row = cup_run.plots[-1]
    hand = re.search(r"Hand ([\d.]+) (mm|cm) from the path", text)
    ghost = re.search(r"the ghost is ([\d.]+) (mm|cm) off", text)
    assert hand and ghost, text
    for found, column in ((hand, "dev"), (ghost, "dev_ghost")):
        said = float(found.group(1)) / (1000.0 if found.group(2) == "mm" else 100.0)
        assert said == pytest.approx(row[probe.COL[column]], abs=0.0006)
    tilt = re.search(r"the cup tilts ([\d.]+)°", text)
    assert tilt and float(tilt.group(1)) == pytest.approx(abs(row[probe.COL["orient"]]), abs=0.06)
    assert "moving" in text and "% of the way to the goal" in text


def test_the_words_say_how_far_along_and_whether_it_moves(cup_run):
    share = float(re.search(r"(\d+) % of the way", describe(cup_run)).group(1))
    path = cup_run.path
    expected = 1.0 - np.linalg.norm(cup_run.goal - cup_run.main.ee) / np.linalg.norm(
        path[-1] - path[0]
    )
    assert share == pytest.approx(100.0 * expected, abs=0.6)
    still = dataclasses.replace(cup_run, forces={**cup_run.forces, "velocity": np.zeros(3)})
    assert "at rest" in describe(still)
    assert "paused" in describe(dataclasses.replace(cup_run, paused=True))
    assert (
        describe(dataclasses.replace(cup_run, status="diverged"))
        == "The run diverged: press Reset."
    )


def test_the_joint_law_is_told_by_its_angle_to_the_direction():
    snap = Session(gd.scenario("joint-gyro")).run_headless(1.0)
    text = describe(snap)
    theta = abs(snap.plots[-1][probe.JOINT_COL["theta"]])
    assert text.startswith("The arm is") and "from the direction q̄" in text
    said = float(re.search(r"velocity is ([\d.]+)°", text).group(1))
    assert said == pytest.approx(theta, abs=0.06 if theta < 10 else 0.6)


def test_the_description_is_a_polite_live_region_with_its_text_escaped():
    out = description_html("a < b & c")
    assert 'role="status"' in out and 'aria-live="polite"' in out and 'aria-atomic="true"' in out
    assert "a &lt; b &amp; c" in out
