"""The run told in words, for a screen reader: where the hand is, how the ghost does.

A browser that turns *Describe the run* on in its View folder gets a polite live region
(``role="status"``) under the status line, rewritten at most every
:data:`DESCRIBE_EVERY_S` and only when the words change, from the same snapshot row the
plots draw: "Hand 3.1 cm from the path, 40 % of the way to the goal, moving; the ghost is
9.8 cm off; the cup tilts 2°."
"""

from __future__ import annotations

import html
import math

import numpy as np

import gyrodemo as gd

from ..live import probe
from ..live.snapshot import Snapshot

DESCRIBE_EVERY_S = 2.0
"""Least time between two descriptions a browser is sent (a screen reader reads each)."""
MOVING_M_S = 0.01
"""The hand counts as moving above this speed [m/s]."""


def _angle(degrees: float) -> str:
    return f"{abs(degrees):.1f}°" if abs(degrees) < 10.0 else f"{abs(degrees):.0f}°"


def _length(metres: float) -> str:
    return f"{1000.0 * metres:.0f} mm" if abs(metres) < 0.01 else f"{100.0 * metres:.1f} cm"


def describe(snap: Snapshot) -> str:
    """The run at ``snap`` in one or two sentences (plain text)."""
    if snap.status == "diverged":
        return "The run diverged: press Reset."
    row = snap.plots[-1] if len(snap.plots) else None
    speed = float(np.linalg.norm(snap.forces["velocity"])) if "velocity" in snap.forces else 0.0
    state = "paused" if snap.paused else ("moving" if speed > MOVING_M_S else "at rest")
    if snap.scenario.law == "joint":
        if row is None:
            return f"The arm is {state}."
        col = probe.JOINT_COL
        theta, ghost = float(row[col["theta"]]), float(row[col["theta_ghost"]])
        return (
            f"The arm is {state}; its joint velocity is {_angle(theta)} from the direction "
            f"q̄, the ghost's {_angle(ghost)}."
        )
    parts = []
    dev = float(row[probe.COL["dev"]]) if row is not None else math.nan
    hand = "Hand" if math.isnan(dev) else f"Hand {_length(dev)} from the path"
    to_goal = float(np.linalg.norm(snap.goal - snap.main.ee))
    if snap.scenario.path == "line" and len(snap.path) >= 2:
        length = float(np.linalg.norm(snap.path[-1] - snap.path[0]))
        share = 1.0 - to_goal / length if length > 1e-6 else 1.0
        hand += f", {100.0 * min(max(share, 0.0), 1.0):.0f} % of the way to the goal"
    else:
        hand += f", {_length(to_goal)} from the goal"
    parts.append(f"{hand}, {state}")
    ghost = float(row[probe.COL["dev_ghost"]]) if row is not None else math.nan
    if math.isfinite(ghost):
        parts.append(f"the ghost is {_length(ghost)} off")
    orient = float(row[probe.COL["orient"]]) if row is not None else math.nan
    if math.isfinite(orient):
        kind = gd.orientation_mode(snap.scenario.orientation).goal_kind
        said = {
            "axis": f"the cup tilts {_angle(orient)}",
            "angle": f"the hand's angle is {_angle(orient)} off the goal's",
        }
        parts.append(said.get(kind, f"the hand is turned {_angle(orient)} from the goal"))
    return "; ".join(parts) + "."


def description_html(text: str) -> str:
    """``text`` in a polite live region a screen reader reads when it changes."""
    style = "font-size:14px;margin:0 0 6px 0;padding:0 0.6em"
    return (
        f'<div class="gd-readout gd-description" role="status" aria-live="polite" '
        f'aria-atomic="true" style="{style}">{html.escape(text)}</div>'
    )
