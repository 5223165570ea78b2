"""The task-space law's compiled terms, and the two halves of a step that run them.

The terms: the task kinematics, the APE's force placement, the gyroscopic and obstacle
wrenches and the joint torques.

:func:`task_begin` and :func:`task_finish` are the law's step up to and after the plug-ins'
terms (the APE shape's force, the path's v̄, the orientation mode's torque and ω̄), which
:mod:`gyrodemo.law.compose` puts between them into one compiled step kernel per combination.
The buffers they read and write are laid out by the named indices of
:mod:`gyrodemo.law.kernels`, whose values Numba compiles in as constants: the cached code of
this module is dropped when that module changes (:mod:`gyrodemo.law.numba_cache`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit

from gyrodemo.law.kernels import (
    _CACHE,
    LAW_GOAL,
    LAW_K_OG,
    LAW_MODE,
    LAW_OBSTACLE,
    MODE_PLANAR_POSE,
    OBS_CENTER,
    OBS_K,
    OBS_K_REPEL,
    OBS_MARGIN,
    OBS_ON,
    OBS_RADIUS,
    OBS_REPEL_MARGIN,
    OUT_TAU,
    OUT_TWIST,
    OUT_W,
    ST_CLEARANCE,
    ST_K_PG,
    ST_OMEGA,
    ST_OMEGA_BAR,
    ST_P,
    ST_P_DOT,
    ST_POWER,
    ST_SIZE,
    ST_V_BAR,
    ST_W_FIELD,
    W_APE_ORIENTATION,
    W_APE_POSITION,
    W_GYRO_ORIENTATION,
    W_GYRO_POSITION,
    Arr,
    task_rows,
    wrap_angle,
)
from gyrodemo.law.numba_cache import drop_if_stale

drop_if_stale(Path(__file__).parent, ("kernels", "task_law"))  # before anything compiled runs

Kin = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(J, x, R): the frame Jacobian (6, nv), the EEF position (3,) and rotation (3, 3)."""
Vel = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(v, v_true, g): measured and true joint velocity, gravity compensation, each (nv,)."""


@njit(cache=_CACHE)
def task_kinematics(kin: Kin, vel: Vel, law: Arr, st: Arr, twists: Arr) -> int:
    """Task point p, ṗ and ω into ``st``, J q̇ and J q̇_true into ``twists`` (12); returns dim.

    ``kin`` is (J, x, R), ``vel`` is (v, v_true, g).
    """
    J, x, R = kin
    v, v_true, _ = vel
    mode = int(law[LAW_MODE])
    dim, r0, r1, r2 = task_rows(mode)
    nv = J.shape[1]
    tw = twists[0:6]
    twist_true = twists[6:12]
    for r in range(6):
        s = 0.0
        st_ = 0.0
        for c in range(nv):
            s += J[r, c] * v[c]
            st_ += J[r, c] * v_true[c]
        tw[r] = s
        twist_true[r] = st_
    rows = (r0, r1, r2)
    for i in range(3):
        st[ST_P + i] = 0.0
        st[ST_P_DOT + i] = 0.0
    for i in range(dim):
        st[ST_P + i] = x[i]
        st[ST_P_DOT + i] = tw[rows[i]]
    if mode == MODE_PLANAR_POSE:
        st[ST_P + 2] = wrap_angle(math.atan2(R[1, 0], R[0, 0]), law[LAW_GOAL + 2])
    for i in range(3):
        st[ST_OMEGA + i] = tw[3 + i]
    return dim


@njit(cache=_CACHE)
def place_task_force(law: Arr, i: int, f: float, W: Arr) -> None:
    """Put the APE force f on task axis i into W: a force, or θ's torque about z."""
    mode = int(law[LAW_MODE])
    _, r0, r1, r2 = task_rows(mode)
    if mode == MODE_PLANAR_POSE and i == 2:
        W[W_APE_ORIENTATION, 5] = f
    else:
        W[W_APE_POSITION, (r0, r1, r2)[i]] = f


@njit(cache=_CACHE)
def gyro_scalars(u: Arr, u_bar: Arr, n: int) -> tuple[float, float]:
    """(‖u‖², u·ū) over the first n entries: the force k (ū ‖u‖² − u (u·ū)) is built of them.

    That force is k u × (ū × u) (in 3-D), so it is orthogonal to u and does no work.
    """
    s2 = 0.0
    dot = 0.0
    for i in range(n):
        s2 += u[i] * u[i]
        dot += u[i] * u_bar[i]
    return s2, dot


@njit(cache=_CACHE)
def obstacle_terms(law: Arr, st: Arr, dim: int, W: Arr) -> None:
    """The obstacle's two forces on the task point, within its margins (Ch. 5, ref. [68]).

    With d the clearance from the sphere (circle, for a planar arm) and n the outward
    normal: a steering part k_obs s(d) n added to the gyroscopic field (so its force
    k_obs s(d) (n ‖ṗ‖² − ṗ (ṗ·n)) turns ṗ away from the obstacle and does no work),
    s(d) = (1 − d/m)² for d < m; and a repelling force k_r (m_r − d) n for d < m_r, the
    gradient of the potential ½ k_r (m_r − d)² (so it keeps the energy non-increasing).
    """
    st[ST_CLEARANCE] = math.inf
    if law[LAW_OBSTACLE + OBS_ON] == 0.0:
        return
    planar_pose = int(law[LAW_MODE]) == MODE_PLANAR_POSE
    n_pos = 2 if (planar_pose or dim == 2) else 3
    o = LAW_OBSTACLE
    dist2 = 0.0
    for i in range(n_pos):
        dist2 += (st[ST_P + i] - law[o + OBS_CENTER + i]) ** 2
    dist = math.sqrt(dist2)
    d = dist - law[o + OBS_RADIUS]
    st[ST_CLEARANCE] = d
    if dist < 1e-12:
        return
    margin, repel_margin = law[o + OBS_MARGIN], law[o + OBS_REPEL_MARGIN]
    steer = law[o + OBS_K] * (1.0 - d / margin) ** 2 if 0.0 < margin and d < margin else 0.0
    repel = law[o + OBS_K_REPEL] * (repel_margin - d) if d < repel_margin else 0.0
    _, r0, r1, r2 = task_rows(int(law[LAW_MODE]))
    rows = (r0, r1, r2)
    for i in range(n_pos):
        normal = (st[ST_P + i] - law[o + OBS_CENTER + i]) / dist
        st[ST_W_FIELD + i] += steer * normal
        W[W_APE_POSITION, rows[i]] += repel * normal


@njit(cache=_CACHE)
def gyro_wrench(law: Arr, st: Arr, dim: int, W: Arr, k_pg: float) -> None:
    """The gyroscopic forces on the task point (toward the weighted field) and the rotation.

    The weighted field is k_pg v̄ plus the obstacle's steering (:func:`obstacle_terms`).
    """
    mode = int(law[LAW_MODE])
    _, r0, r1, r2 = task_rows(mode)
    st[ST_K_PG] = k_pg
    for i in range(3):
        st[ST_W_FIELD + i] = k_pg * st[ST_V_BAR + i]
    obstacle_terms(law, st, dim, W)
    wf = st[ST_W_FIELD : ST_W_FIELD + 3]
    if wf[0] != 0.0 or wf[1] != 0.0 or wf[2] != 0.0:
        pd = st[ST_P_DOT : ST_P_DOT + 3]
        s2, dot = gyro_scalars(pd, wf, dim)
        rows = (r0, r1, r2)
        for i in range(dim):
            W[W_GYRO_POSITION, rows[i]] = wf[i] * s2 - pd[i] * dot
    k_og = law[LAW_K_OG]
    if k_og != 0.0:
        om, omb = st[ST_OMEGA : ST_OMEGA + 3], st[ST_OMEGA_BAR : ST_OMEGA_BAR + 3]
        s2, dot = gyro_scalars(om, omb, 3)
        for i in range(3):
            W[W_GYRO_ORIENTATION, 3 + i] = k_og * (omb[i] * s2 - om[i] * dot)


@njit(cache=_CACHE)
def joint_torques(J: Arr, g: Arr, W: Arr, tau: Arr, tau_g: Arr) -> None:
    """Tau = g + Jᵀ Σ W rows, tau_g = Jᵀ (the gyroscopic rows)."""
    for c in range(J.shape[1]):
        s = g[c]
        sg = 0.0
        for r in range(6):
            s += J[r, c] * (W[W_APE_POSITION, r] + W[W_APE_ORIENTATION, r])
            sg += J[r, c] * (W[W_GYRO_POSITION, r] + W[W_GYRO_ORIENTATION, r])
        tau[c] = s + sg
        tau_g[c] = sg


@njit(cache=_CACHE)
def task_begin(kin: Kin, vel: Vel, law: Arr, out: Arr) -> int:
    """The first half of a task-law step: clear W, v̄ and ω̄, compute the kinematics; dim.

    The step kernel (:mod:`gyrodemo.law.compose`) then puts the APE shape's force on each task
    axis (:func:`place_task_force`), has the path write v̄(p) into
    ``out[ST_V_BAR:ST_V_BAR + 3]`` and the orientation mode its torque into W and ω̄ into
    ``out[ST_OMEGA_BAR:ST_OMEGA_BAR + 3]``, and calls :func:`task_finish`. Together they are
    Table 4.1's law (signs
    corrected): tau = g + Jᵀ (W_ape_p + W_ape_o + W_gyro_p + W_gyro_o) and
    tau_g = Jᵀ (W_gyro_p + W_gyro_o), with APE force K (x̄ − x) or K tanh(λ (x̄ − x)),
    orientation APE γ e_o (full) or γ a × ā (axis), gyroscopic forces
    k (v̄ ‖ẋ‖² − ẋ (ẋ·v̄)) and k_o (ω̄ ‖ω‖² − ω (ω·ω̄)).

    Args:
        kin: (J (6, nv) world-aligned frame Jacobian, x (3), R (3, 3)).
        vel: (v measured, v_true, g gravity compensation), each (nv,).
        law: Gains, modes and goal (``LAW_*``).
        out: Task state, wrench, twists and torques (``ST_*``, ``OUT_*``).

    """
    st = out[0:ST_SIZE]
    W = out[OUT_W:OUT_TWIST].reshape((4, 6))
    for i in range(4):
        for j in range(6):
            W[i, j] = 0.0
    dim = task_kinematics(kin, vel, law, st, out[OUT_TWIST:OUT_TAU])
    for i in range(3):
        st[ST_V_BAR + i] = 0.0
        st[ST_OMEGA_BAR + i] = 0.0
    return dim


@njit(cache=_CACHE)
def task_finish(kin: Kin, vel: Vel, law: Arr, out: Arr, dim: int, k_pg: float) -> None:
    """The second half of a task-law step, once v̄ and ω̄ are in ``out``: gyro, torques.

    ``k_pg`` is the position gyroscopic gain for this step, as its schedule gives it.
    """
    J = kin[0]
    nv = J.shape[1]
    st = out[0:ST_SIZE]
    W = out[OUT_W:OUT_TWIST].reshape((4, 6))
    gyro_wrench(law, st, dim, W, k_pg)
    # gyroscopic power with the true velocity (zero unless noise breaks it)
    power = 0.0
    for j in range(6):
        power += out[OUT_TWIST + 6 + j] * (W[W_GYRO_POSITION, j] + W[W_GYRO_ORIENTATION, j])
    st[ST_POWER] = power
    joint_torques(J, vel[2], W, out[OUT_TAU : OUT_TAU + nv], out[OUT_TAU + nv : OUT_TAU + 2 * nv])
