"""A snapshot published: what the session shows of its run, built on the session thread.

:class:`Publishing` is the part of :class:`~.session.Session` that pushes a plot row when
one is due, reads the law's last step (through :mod:`.probe`, never evaluating the law
again) and swaps in a new immutable :class:`~.snapshot.Snapshot` under the lock
:meth:`~.session.Session.latest` reads it with.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

import gyrodemo as gd
from gyrodemo.law import diagnostics

from . import probe
from .arms import REPLAY_AFTER_S, LiveArm
from .history import History
from .intent import Levels
from .kinematics import Reach
from .playback import TapePlayer
from .ring import Ring
from .snapshot import Snapshot

PLOT_LEN = 300


class Publishing:
    """The publishing part of :class:`~.session.Session` (what it reads of it: below)."""

    version: int
    status: str
    rtf: float
    playback: float
    reach: Reach
    history: History
    _robot: gd.Robot
    _scenario: gd.Scenario
    _main: LiveArm
    _ghost: LiveArm
    _plots: Ring
    _plots_due: bool
    _serial: int
    _settled_s: float
    _player: TapePlayer | None
    _snapshot: Snapshot | None
    _snap_lock: threading.Lock
    _history_text: Callable[[], str]

    if TYPE_CHECKING:  # (the session's own, and its scrubbing's)

        @property
        def compiling(self) -> float | None:
            """How far the background compile has come (see the session's)."""

        @property
        def scrubbed_t(self) -> float | None:
            """The past time shown while scrubbing (see :class:`~.scrubbing.Scrubbing`)."""

    def _publish(self, levels: Levels) -> None:
        main, ghost = self._main, self._ghost
        ctrl = main.sim.controller
        controlled = ctrl.last is not None or ctrl.joint_law  # the law has run (or needs none)
        if self._plots_due and controlled:
            row = probe.plot_row(main.sim, ghost.sim)
            self._plots.push(row)
            self.history.plot_row(np.asarray(row))
            self._plots_due = False
        view = main.view()
        forces = diagnostics.step_forces(ctrl, main.sim.v, main.sim.q) if controlled else {}
        theta = ctrl.task_point(view.ee, view.R)[-1] if ctrl.planar_pose else 0.0
        goal = probe.to_world(ctrl.goal_position, self._robot.planar)[0]
        self._serial += 1
        snap = Snapshot(
            serial=self._serial,
            version=self.version,
            robot=self._robot,
            scenario=self._scenario,
            t=main.sim.t,
            rtf=self.rtf,
            playback=self.playback,
            paused=levels.paused or self.status != "running",
            status=self.status,
            main=view,
            ghost=ghost.view(),
            path=probe.path_points(ctrl),
            goal=goal,
            goal_rotation=goal_frame(ctrl),
            reachable=ctrl.joint_law
            or bool(np.linalg.norm(goal - self.reach.centre) <= 0.98 * self.reach.outer),
            reach=self.reach,
            forces=forces,
            field=probe.field_arrows(ctrl, view.ee, theta) if levels.want_field else None,
            plots=self._plots.rows(),
            replay_in_s=(
                max(0.0, REPLAY_AFTER_S - self._settled_s) if self._settled_s > 0 else None
            ),
            playing_demo=self._player is not None,
            scrubbed_t=self.scrubbed_t,
            history_end=self.history.span[1] if self.history.moments else 0.0,
            history_text=self._history_text(),
            compiling=self.compiling,
        )
        with self._snap_lock:
            self._snapshot = snap


def goal_frame(ctrl: gd.Controller) -> np.ndarray:
    """The goal gizmo's frame: the goal rotation, or a frame on the axis or the angle."""
    return ctrl.mode.frame(ctrl.orientation_goal)
