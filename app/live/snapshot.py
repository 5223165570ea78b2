"""What the session publishes for drawing: one immutable picture of the run."""

from __future__ import annotations

import dataclasses

import numpy as np

import gyrodemo as gd

from .kinematics import Reach


@dataclasses.dataclass(frozen=True)
class ArmView:
    """One arm at one instant."""

    joint_wxyz: np.ndarray
    """World orientation of each geometry-carrying joint, (n, 4) wxyz."""
    joint_position: np.ndarray
    """World position of each geometry-carrying joint, (n, 3) [m]."""
    ee: np.ndarray
    """End-effector position (3,) [m]."""
    R: np.ndarray
    """End-effector rotation (3, 3)."""
    trail: np.ndarray
    """Past EEF positions and their path deviation, (N, 4): x, y, z [m], deviation [m]
    (negative: a writing path's pen was up there)."""
    trail_version: int = 0
    """Changes whenever the trail does (nothing to redraw while it stays)."""
    trail_count: int = 0
    """Points pushed since the trail was last cleared (the ring keeps the newest)."""
    trail_epoch: int = 0
    """Changes whenever the trail is cleared."""


@dataclasses.dataclass(frozen=True)
class Snapshot:
    """Everything the scene, panel and plots draw, taken between two physics steps."""

    serial: int
    """Increases with every snapshot."""
    version: int
    """Increases when the robot or scenario is switched: the scene must be rebuilt."""
    robot: gd.Robot
    scenario: gd.Scenario
    t: float
    """Simulated time [s]."""
    rtf: float
    """Real-time factor over the last second: simulated time / the time asked for, slow motion
    counted (1.0: the computation keeps up; nan while paused)."""
    paused: bool
    status: str
    """'running' or 'diverged'."""
    main: ArmView
    ghost: ArmView
    path: np.ndarray
    """Desired path in the world, (n, 3)."""
    goal: np.ndarray
    """Goal position in the world (3,)."""
    goal_rotation: np.ndarray
    """Goal frame (3, 3): the full goal rotation, or a frame whose z is the goal axis."""
    reachable: bool
    reach: Reach
    """Where the goal may be: drags are clamped onto it."""
    forces: dict[str, np.ndarray]
    """World 3-vectors at the EEF: velocity, v_bar, ape, gyro, damping."""
    field: np.ndarray | None
    """v̄ arrows (N, 2, 3), or None when not requested."""
    plots: np.ndarray
    """Plot history rows (see app.probe.PLOT_COLUMNS, then one torque per joint)."""
    playback: float = float("nan")
    """Simulated seconds per wall-clock second achieved (nan while paused)."""
    replay_in_s: float | None = None
    """Seconds until the loop replays the run (None: the motion is not over)."""
    playing_demo: bool = False
    """The run plays a demo's tape (a drag or a setting takes over)."""
    scrubbed_t: float | None = None
    """The past moment shown while scrubbing (None: the run's present)."""
    history_end: float = 0.0
    """The latest time one can go back to (s)."""
    compiling: float | None = None
    """How far the background compile of the kernels has come, 0..1 (None: compiled; the
    run meanwhile goes on interpreted, as fast as real time allows)."""
    history_text: str = ""
    """What the history holds and its cap (:meth:`app.live.history.History.describe`)."""
