"""How a scenario's law settings become the controller's numbers.

:class:`LawGains` is a mixin of :class:`gyrodemo.law.control.Controller`: it reads the law's
section of a scenario (gains, APE shapes, orientation mode, gain schedule, obstacle) into
the controller's attributes and its law array (the ``kernels.LAW_*`` slots), and picks the
generated step module of the combination. :func:`per_axis` broadcasts a gain to every axis.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gyrodemo import ape, gains, orientations, paths
from gyrodemo.law import compose, kernels
from gyrodemo.orientations.base import OrientationMode
from gyrodemo.robots import Robot
from gyrodemo.scenario import Scenario
from gyrodemo.sections import LawSettings


def per_axis(value: float | Sequence[float], n: int, name: str) -> np.ndarray:
    """Broadcast a scalar gain, or check a per-axis tuple has ``n`` entries."""
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(n, float(arr[0]))
    if arr.size != n:
        raise ValueError(f"{name} needs 1 or {n} entries, got {arr.size}")
    return arr.copy()


class LawGains:
    """Mixin of :class:`~gyrodemo.law.control.Controller`: the law's settings, unpacked.

    Expects of the controller its ``robot``, ``nv``, the law array ``_law`` and
    ``_gravity_on``.
    """

    robot: Robot
    nv: int
    _law: np.ndarray
    _gravity_on: bool

    # ------------------------------------------------------------------ set-up
    def _apply_gains(self, sc: Scenario) -> None:
        robot, nv = self.robot, self.nv
        mode = orientations.orientation_mode(sc.orientation)
        if robot.planar and not mode.planar_arms:
            takes = " or ".join(repr(k) for k in orientations.modes_for(planar=True))
            raise ValueError(f"planar arms take orientation {takes}")
        if not robot.planar and not mode.spatial_arms:
            raise ValueError(f"orientation={mode.kind!r} needs a planar arm (planar2, planar3)")
        self.mode: OrientationMode = mode
        """The orientation mode."""
        self.planar_pose = robot.planar and mode.angle_in_task
        self.dim = 3 if (self.planar_pose or not robot.planar) else 2
        law = sc.law_settings
        self.K = per_axis(law.K_p, self.dim, "K_p").tolist()
        self.C_d = per_axis(law.C_d, nv, "C_d")
        self.ape = ape.ape_shape(law.ape)
        """The position APE shape."""
        self.lam = float(law.lam)
        self.gamma = float(law.gamma)
        self.k_pg = float(law.k_pg)
        self.k_og = float(law.k_og) if mode.steers else 0.0
        steers = paths.path_type(sc.path).steers
        self.joint_law = law.law == "joint"
        self.k_jg = float(law.k_jg)
        self.q_bar = per_axis(law.q_bar or (1.0,) * nv, nv, "q_bar").tolist()
        self.gravity_compensation = law.gravity_compensation and self._gravity_on
        self._q_bar = np.array(self.q_bar, dtype=float)
        task_mode = (
            kernels.MODE_PLANAR_POSE
            if self.planar_pose
            else kernels.MODE_PLANAR
            if robot.planar
            else kernels.MODE_SPATIAL
        )
        law_array = self._law
        law_array[kernels.LAW_MODE] = task_mode
        law_array[kernels.LAW_LAM] = self.lam
        law_array[kernels.LAW_GAMMA] = self.gamma
        law_array[kernels.LAW_K_OG] = self.k_og
        law_array[kernels.LAW_K_PG] = self.k_pg if steers else 0.0
        law_array[kernels.LAW_K : kernels.LAW_K + 3] = 0.0
        law_array[kernels.LAW_K : kernels.LAW_K + self.dim] = self.K
        schedule = gains.gain_schedule(law.k_pg_mode)
        law_array[kernels.LAW_GAIN : kernels.LAW_GAIN + gains.MAX_PARAMS] = 0.0
        for i, param in enumerate(schedule.params_declared):
            law_array[kernels.LAW_GAIN + i] = sc.value(param.name)
        self._pack_obstacle(law, robot.planar)
        self.orientation_ape = ape.ape_shape(law.orientation_ape)
        """The orientation APE's shape (gyrodemo.orientations.shape)."""
        self.lam_o = float(law.lam_o)
        law_array[kernels.LAW_LAM_O] = self.lam_o
        parts = (
            paths.path_type(sc.path).__module__,
            type(self.mode).__module__,
            type(self.ape).__module__,
            schedule.__module__,
            type(self.orientation_ape).__module__,
        )
        self.kernel_module = compose.step_module(*parts)
        """The generated module of this law's combination: ``task_step``, ``advance_step``."""

    def _pack_obstacle(self, law: LawSettings, planar: bool) -> None:
        """The obstacle's sphere (circle, planar) and gains into the law's array."""
        at = kernels.LAW_OBSTACLE
        block = self._law[at : at + 9]
        block[:] = 0.0
        self.obstacle = None if law.obstacle is None else tuple(float(v) for v in law.obstacle)
        """(centre..., radius) of the obstacle, or None."""
        self.repel = (float(law.k_repel), float(law.repel_margin))
        """(k_repel, repel_margin) of the obstacle's repelling potential."""
        if self.obstacle is None:
            return
        want = 3 if planar else 4
        if len(self.obstacle) != want:
            kind = "(x, y, radius)" if planar else "(x, y, z, radius)"
            got = len(self.obstacle)
            raise ValueError(f"obstacle must be {kind} for this arm, got {got} numbers")
        *center, radius = self.obstacle
        if not radius > 0.0:
            raise ValueError(f"obstacle radius must be > 0 m, got {radius:g}")
        block[kernels.OBS_ON] = 1.0
        block[kernels.OBS_CENTER : kernels.OBS_CENTER + len(center)] = center
        block[kernels.OBS_RADIUS] = radius
        block[kernels.OBS_K] = law.k_obs
        block[kernels.OBS_MARGIN] = law.obstacle_margin
        block[kernels.OBS_K_REPEL] = law.k_repel
        block[kernels.OBS_REPEL_MARGIN] = law.repel_margin
