"""What the sandboxes keep of each student: one viewer's sandbox and what is drawn for it.

Also the words and colours a sandbox panel and scene share with the class's.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import viser

import gyrodemo as gd
from gyrodemo.palette import STANDARD

from ..gui.plots import Charts
from ..gui.setting_controls import declared_sliders
from ..scene.pose_deltas import SentPoses
from ..scene.trails import ChunkedTrail
from ..wire.devices import Device

SANDBOX_SLIDERS = declared_sliders(("K_p", "C_d", "k_pg", "k_og"), prefix="My ")
"""The sandbox panel's sliders, declared with the settings as the presenter's are."""
STATUS_S = 0.25
"""How often the sandbox panel's time line is refreshed."""
FORK_EVERY_S = 2.0
"""Least time between one viewer's forks: each takes a checkpoint of the class run and a
worker's set-up, so Try / Back pressed in a loop is refused, to that viewer alone."""
HIDDEN_IN_SANDBOX = ("/trail", "/arrows", "/replay", "/quiz")
"""Class nodes a sandbox's owner does not see: hidden frames of the same names hide them
and everything below (each chunk of the class trails; a question's candidate curves, which
are trails of the class run, not of the sandbox's)."""
OWN_ROOT = "/sandbox"
"""Where the sandbox's own nodes without a class namesake (its trails) hang."""
TRAIL_RGB = STANDARD.trail_on
PATH_RGB = STANDARD.path
CUP_RGB = STANDARD.cup
"""As the class scene draws them (:mod:`app.scene`)."""
LOCKED = "The presenter locked the class"
LOCKED_REFUSAL = "the presenter locked the class; it works again once they unlock it"
"""Why the gate refuses a locked student's sandbox control (after its label)."""
NOTE = {
    (False, False): "Fork the class run and change it: only you see it.",
    (False, True): f"**{LOCKED}.** Everyone watches the class run; *Try it yourself* comes"
    " back when it is unlocked.",
    (True, False): "**Your own run**: these sliders move only it; each change starts it over.",
    (True, True): f"**{LOCKED}.** You see the class run; yours is paused where it was and its"
    " controls are off until it is unlocked.",
}
"""The panel's first line by (has a sandbox, locked)."""


@dataclasses.dataclass
class Owned:
    """One viewer's sandbox and everything drawn for it."""

    sandbox: int | None
    client: viser.ClientHandle
    folder: Any
    controls: list[Any] = dataclasses.field(default_factory=list)
    inputs: list[Any] = dataclasses.field(default_factory=list)
    """The panel's sliders and buttons (disabled while the class is locked)."""
    note: Any = None
    """The panel's first line (it says when the class is locked)."""
    scenario: gd.Scenario | None = None
    shadows: list[Any] = dataclasses.field(default_factory=list)
    """The client-scoped nodes that stand in for the class's (children go with them)."""
    trails: tuple[ChunkedTrail, ChunkedTrail] | None = None
    """The sandbox's trails, arm and ghost, under :data:`OWN_ROOT`."""
    device: Device = ""
    """The device the viewer connects from: one sandbox per device, whatever its tabs."""
    path: Any = None
    path_drawn: np.ndarray | None = None
    cup: Any = None
    cup_offset: float = 0.0
    """How far along the tool axis the cup's centre sits from the end effector [m]."""
    badge: Any = None
    links: list[Any] = dataclasses.field(default_factory=list)
    ghost_links: list[Any] = dataclasses.field(default_factory=list)
    sent: SentPoses | None = None
    ghost_sent: SentPoses | None = None
    shown_t: float = math.nan
    goal: tuple[np.ndarray, np.ndarray] | None = None
    """The sandbox's goal (position, rotation) as last dragged; None: the fork's."""
    status: Any = None
    """The panel's line with the sandbox's own time and real-time factor."""
    status_at: float = 0.0
    forked_at: float = -math.inf
    """When this viewer last forked (monotonic seconds)."""
    plots: Any = None
    """The client-scoped folder of the sandbox's charts (None: none shown)."""
    charts: Charts | None = None
    rows_drawn: int = 0
    """Plot rows the sandbox had sent when its charts were last updated."""


def fork_refusal(
    same_device: list[Owned],
    *,
    locked: bool,
    scene_up: bool,
    compiling: float | None,
    wait_s: float,
) -> tuple[str, str] | None:
    """Why a viewer may not fork now, as a notice's (title, body); None: it may.

    Args:
        same_device: Every viewer of the device (one device is one student: one sandbox
            among its tabs, and one pace).
        locked: The presenter locked the class.
        scene_up: The class scene, whose arm a fork shadows, is drawn.
        compiling: How far the class run's kernels are compiled (None: done); workers
            would each compile them again meanwhile.
        wait_s: Seconds until the device's next fork is due (≤ 0: due).

    """
    if locked:
        return "Class locked", "The presenter has locked the class."
    if not scene_up:
        return "One moment", "The class scene is still loading: try again."
    if compiling is not None:
        return (
            "One moment",
            f"The fast kernels are still being prepared ({100 * compiling:.0f} %):"
            " try again in a few seconds.",
        )
    if any(o.sandbox is not None for o in same_device):
        return (
            "One experiment per device",
            "Another tab or window of this device runs one: press Back to class there first.",
        )
    if wait_s > 0.0:
        return (
            "One moment",
            f"A new experiment every {FORK_EVERY_S:g} s: try again in {wait_s:.1f} s.",
        )
    return None
