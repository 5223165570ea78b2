"""Compiled inner loops of the control law and the physics step (Numba).

The simulator calls the law thousands of times a second; written with NumPy calls it costs
~20x the Pinocchio dynamics it drives (each small-array NumPy call is a microsecond or
more, ``np.cross`` several). These kernels do the same arithmetic in compiled code. They
are the single implementation of the law: ``Controller`` (and through it the app, the
tests and the CLI) only packs parameters and unpacks results.

The task-space law is composed of one small compiled function per term
(:mod:`gyrodemo.law.task_law`: ``task_kinematics``, ``gyro_wrench``, ``joint_torques``, run by
``task_begin`` and ``task_finish``), of the APE shape's force (``gyrodemo.ape``),
the desired-velocity function of the path (``gyrodemo.paths``) and the orientation mode's
APE and ω̄ (``gyrodemo.orientations``), which :mod:`gyrodemo.law.compose` puts between the two
into one compiled (and cached) step kernel per combination in use: a control step is one
compiled call, with no Python dispatch.

Layouts, by named index:

- ``law`` (:data:`LAW_SIZE` floats): the table :data:`LAW_FIELDS` (the task mode, the
  gains, the goal, the gain schedule's parameters, the obstacle); the ``LAW_*`` offsets.
- ``out`` (:func:`out_size` floats): the table :data:`OUT_FIELDS` (the task state of
  :data:`STATE_FIELDS`, world frame; the wrench W, 4 rows of (force, torque), ``W_*``; the
  twists), then the held torque and its gyroscopic part. The step allocates nothing:
  Numba cannot cache a kernel that is specialised on a function argument and allocates.
- A path's parameter array is its own (see its module); its velocity function has the
  signature ``velocity(params, p, dim, out)`` and may keep state in ``params``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gyrodemo.law.layout import SIZE, offsets

MODE_PLANAR, MODE_PLANAR_POSE, MODE_SPATIAL = 0, 1, 2
"""Task modes: (x, y); (x, y, θ) from Jacobian rows 0, 1, 5; (x, y, z)."""

LAW_FIELDS = (
    ("MODE", 1),  # the task mode, a whole number stored as a float (MODE_*)
    ("LAM", 1),  # λ, the log-cosh APE's sharpness
    ("K_PG", 1),  # k_p^g
    ("GAMMA", 1),  # γ, the orientation APE's gain
    ("K_OG", 1),  # k_o^g
    ("K", 3),  # K: the APE stiffness per task axis
    ("GOAL", 3),  # the goal task point
    ("R_GOAL", 9),  # R̄ by rows
    ("AXIS", 3),  # ā
    ("GAIN", 4),  # the gain schedule's parameters, in declared order (gyrodemo.gains)
    ("LAM_O", 1),  # λ_o, the orientation APE shape's sharpness (gyrodemo.orientation_ape)
    ("OBSTACLE", 9),  # the obstacle, by OBSTACLE_FIELDS (see obstacle_terms)
)
"""The law's parameter buffer: (name, size) in order; the ``LAW_*`` offsets come from it."""
_LAW = offsets(LAW_FIELDS)
LAW_MODE, LAW_LAM, LAW_K_PG, LAW_GAMMA, LAW_K_OG = (
    _LAW["MODE"],
    _LAW["LAM"],
    _LAW["K_PG"],
    _LAW["GAMMA"],
    _LAW["K_OG"],
)
LAW_K, LAW_GOAL, LAW_R_GOAL, LAW_AXIS = _LAW["K"], _LAW["GOAL"], _LAW["R_GOAL"], _LAW["AXIS"]
LAW_GAIN, LAW_LAM_O, LAW_OBSTACLE = _LAW["GAIN"], _LAW["LAM_O"], _LAW["OBSTACLE"]
LAW_SIZE = _LAW[SIZE]

OBSTACLE_FIELDS = (
    ("ON", 1),  # 1 on, 0 off
    ("CENTER", 3),
    ("RADIUS", 1),
    ("K", 1),  # k_obs, the steering gain
    ("MARGIN", 1),  # the steering margin
    ("K_REPEL", 1),
    ("REPEL_MARGIN", 1),
)
"""The obstacle's part of the law's buffer (at ``LAW_OBSTACLE``)."""
_OBS = offsets(OBSTACLE_FIELDS)
OBS_ON, OBS_CENTER, OBS_RADIUS, OBS_K = _OBS["ON"], _OBS["CENTER"], _OBS["RADIUS"], _OBS["K"]
OBS_MARGIN, OBS_K_REPEL, OBS_REPEL_MARGIN = _OBS["MARGIN"], _OBS["K_REPEL"], _OBS["REPEL_MARGIN"]

STATE_FIELDS = (
    ("P", 3),  # the task point p (world frame)
    ("P_DOT", 3),  # ṗ
    ("V_BAR", 3),  # v̄
    ("OMEGA", 3),  # ω
    ("OMEGA_BAR", 3),  # ω̄
    ("POWER", 1),  # the gyroscopic power with the true velocity
    ("K_PG", 1),  # the position gyroscopic gain the step used (after its schedule)
    ("TARGET", 3),  # the APE's goal the step pulled toward: the law's goal or a waypoint
    ("W_FIELD", 3),  # the weighted field ṗ is turned toward: k_p^g v̄ + k_obs s(d) n
    ("CLEARANCE", 1),  # the task point's clearance from the obstacle (m; +inf without one)
)
"""The task state at the head of ``out``: (name, size); the ``ST_*`` offsets come from it."""
_ST = offsets(STATE_FIELDS)
ST_P, ST_P_DOT, ST_V_BAR, ST_OMEGA = _ST["P"], _ST["P_DOT"], _ST["V_BAR"], _ST["OMEGA"]
ST_OMEGA_BAR, ST_POWER, ST_K_PG = _ST["OMEGA_BAR"], _ST["POWER"], _ST["K_PG"]
ST_TARGET, ST_W_FIELD, ST_CLEARANCE = _ST["TARGET"], _ST["W_FIELD"], _ST["CLEARANCE"]
ST_SIZE = _ST[SIZE]
W_APE_POSITION, W_APE_ORIENTATION, W_GYRO_POSITION, W_GYRO_ORIENTATION = 0, 1, 2, 3
"""Rows of the wrench W, each (force, torque) in the world frame."""

OUT_FIELDS = (
    ("STATE", ST_SIZE),  # the task state (STATE_FIELDS)
    ("W", 4 * 6),  # the wrench W: 4 rows (W_*) of (force, torque)
    ("TWIST", 2 * 6),  # the twist J q̇, then the true twist J q̇_true: scratch of the step
)
"""The step's ``out`` buffer up to the torques, which follow (2 nv: see :func:`out_size`)."""
_OUT = offsets(OUT_FIELDS)
OUT_W, OUT_TWIST, OUT_TAU = _OUT["W"], _OUT["TWIST"], _OUT[SIZE]


def out_size(nv: int) -> int:
    """Length of the ``out`` buffer for an arm with ``nv`` joints."""
    return OUT_TAU + 2 * nv


_CACHE = True

Arr = np.ndarray


@njit(cache=_CACHE)
def wrap_angle(theta: float, ref: float) -> float:
    """θ moved by whole turns to within π of ``ref``."""
    return ref + ((theta - ref + math.pi) % (2.0 * math.pi)) - math.pi


@njit(cache=_CACHE)
def task_rows(mode: int) -> tuple[int, int, int, int]:
    """(dim, row of axis 0, 1, 2): which Jacobian rows the task point's axes are."""
    if mode == MODE_PLANAR_POSE:
        return 3, 0, 1, 5
    if mode == MODE_PLANAR:
        return 2, 0, 1, 2
    return 3, 0, 1, 2


@njit(cache=_CACHE)
def joint_law(
    v: np.ndarray,
    v_true: np.ndarray,
    q_bar: np.ndarray,
    k: float,
    g: np.ndarray,
    tau_gyro: np.ndarray,
    tau: np.ndarray,
) -> float:
    """Appendix A: τ = k (q̄ ‖q̇‖² − q̇ (q̇·q̄)) + N(q); returns the true-velocity power."""
    n = v.shape[0]
    s2 = 0.0
    dot = 0.0
    for i in range(n):
        s2 += v[i] * v[i]
        dot += v[i] * q_bar[i]
    power = 0.0
    for i in range(n):
        tau_gyro[i] = k * (q_bar[i] * s2 - v[i] * dot)
        tau[i] = tau_gyro[i] + g[i]
        power += v_true[i] * tau_gyro[i]
    return power


@njit(cache=_CACHE)
def task_gyro_factors(J: Arr, law: Arr, out: Arr, U: Arr, V: Arr) -> None:
    """U, V (nv × 4) with τ_g = U Vᵀ q̇ = Σ (g hᵀ − h gᵀ) q̇, g = Jᵀ w, h = Jᵀ ẋ.

    w is the weighted field of the step (k_p^g v̄ plus the obstacle's steering), and the
    orientation pair is k_o^g (Jᵀ ω̄, Jᵀ ω).

    Reads the task state (and the scheduled gain) the last step left in ``out``.
    """
    nv = J.shape[1]
    dim, r0, r1, r2 = task_rows(int(law[LAW_MODE]))
    k_og = law[LAW_K_OG]
    st = out
    for c in range(nv):
        g = J[r0, c] * st[ST_W_FIELD] + J[r1, c] * st[ST_W_FIELD + 1]
        h = J[r0, c] * st[ST_P_DOT] + J[r1, c] * st[ST_P_DOT + 1]
        if dim == 3:
            g += J[r2, c] * st[ST_W_FIELD + 2]
            h += J[r2, c] * st[ST_P_DOT + 2]
        go = 0.0
        ho = 0.0
        for i in range(3):
            go += J[3 + i, c] * st[ST_OMEGA_BAR + i]
            ho += J[3 + i, c] * st[ST_OMEGA + i]
        U[c, 0] = g
        U[c, 1] = -h
        U[c, 2] = k_og * go
        U[c, 3] = -k_og * ho
        V[c, 0] = h
        V[c, 1] = g
        V[c, 2] = ho
        V[c, 3] = go


@njit(cache=_CACHE)
def joint_gyro_factors(
    v: np.ndarray, q_bar: np.ndarray, k: float, U: np.ndarray, V: np.ndarray
) -> None:
    """U, V for the joint-space law: τ_g = k (q̄ q̇ᵀ − q̇ q̄ᵀ) q̇ (columns 2, 3 zero)."""
    for c in range(v.shape[0]):
        U[c, 0] = k * q_bar[c]
        U[c, 1] = -k * v[c]
        V[c, 0] = v[c]
        V[c, 1] = q_bar[c]
        U[c, 2] = 0.0
        U[c, 3] = 0.0
        V[c, 2] = 0.0
        V[c, 3] = 0.0


@njit(cache=_CACHE)
def woodbury_step(
    Minv: np.ndarray,
    U: np.ndarray,
    V: np.ndarray,
    a0: np.ndarray,
    dt: float,
    a: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Solve (M' − Δt U Vᵀ) a = M' a0 given Minv = M'⁻¹ and a0 = M'⁻¹ r.

    Woodbury: a = a0 + Δt Z y with Z = M'⁻¹ U and (I − Δt Vᵀ Z) y = Vᵀ a0. ``scratch``
    holds Z, S and y: at least nv k + k² + k floats (``fused.woodbury_scratch_size``).
    """
    n, k = U.shape
    Z = scratch[: n * k].reshape((n, k))
    for i in range(n):
        for c in range(k):
            s = 0.0
            for j in range(n):
                s += Minv[i, j] * U[j, c]
            Z[i, c] = s
    S = scratch[n * k : n * k + k * k].reshape((k, k))
    y = scratch[n * k + k * k : n * k + k * k + k]
    for r in range(k):
        s = 0.0
        for j in range(n):
            s += V[j, r] * a0[j]
        y[r] = s
        for c in range(k):
            s = 0.0
            for j in range(n):
                s += V[j, r] * Z[j, c]
            S[r, c] = (1.0 if r == c else 0.0) - dt * s
    # Gaussian elimination with partial pivoting on the small k × k system
    for col in range(k):
        piv = col
        for r in range(col + 1, k):
            if abs(S[r, col]) > abs(S[piv, col]):
                piv = r
        if piv != col:
            for c in range(k):
                S[col, c], S[piv, c] = S[piv, c], S[col, c]
            y[col], y[piv] = y[piv], y[col]
        d = S[col, col]
        if abs(d) < 1e-300:
            continue
        for r in range(col + 1, k):
            f = S[r, col] / d
            for c in range(col, k):
                S[r, c] -= f * S[col, c]
            y[r] -= f * y[col]
    for r in range(k - 1, -1, -1):
        acc = y[r]
        for c in range(r + 1, k):
            acc -= S[r, c] * y[c]
        y[r] = acc / S[r, r] if abs(S[r, r]) > 1e-300 else 0.0
    for i in range(n):
        s = a0[i]
        for c in range(k):
            s += dt * Z[i, c] * y[c]
        a[i] = s


PLANT_DAMPING, PLANT_COULOMB, PLANT_LIMIT, PLANT_ARMATURE_IMPLICIT, PLANT_ARMATURE = range(5)
"""Rows of the ``plant`` array (5, nv) of :func:`plant_torque`."""


@njit(cache=_CACHE)
def plant_torque(
    tau_hold: np.ndarray,
    v: np.ndarray,
    plant: np.ndarray,
    eps: float,
    dt: float,
    tau: np.ndarray,
    arm: np.ndarray,
) -> None:
    """Applied torque and the armature that makes damping and friction implicit.

    tau = clip(τ_hold − D q̇ − c tanh(q̇/ε)); arm = arm0 + Δt (D + c/ε sech²(q̇/ε)), or arm0
    on a saturated joint (its torque no longer depends on q̇). ``plant`` holds, by rows
    (``PLANT_*``): D, c, the torque limit, arm0 + Δt D, and arm0.
    """
    damping, coulomb, limit = plant[PLANT_DAMPING], plant[PLANT_COULOMB], plant[PLANT_LIMIT]
    arm_implicit, arm0 = plant[PLANT_ARMATURE_IMPLICIT], plant[PLANT_ARMATURE]
    for i in range(v.shape[0]):
        th = math.tanh(v[i] / eps)
        t = tau_hold[i] - damping[i] * v[i] - coulomb[i] * th
        a = arm_implicit[i] + dt * coulomb[i] / eps * (1.0 - th * th)
        if t > limit[i]:
            t = limit[i]
            a = arm0[i]
        elif t < -limit[i]:
            t = -limit[i]
            a = arm0[i]
        tau[i] = t
        arm[i] = a


@njit(cache=_CACHE)
def euler_update(
    v: np.ndarray, a: np.ndarray, dt: float, v_new: np.ndarray, dq: np.ndarray
) -> float:
    """v⁺ = v + Δt a, dq = Δt v⁺; returns max |v⁺| (NaN if non-finite)."""
    speed = 0.0
    for i in range(v.shape[0]):
        vi = v[i] + dt * a[i]
        v_new[i] = vi
        dq[i] = dt * vi
        if vi != vi:
            return math.nan
        speed = max(speed, abs(vi))
    return speed


@njit(cache=_CACHE)
def implicit_solve(
    M: np.ndarray,
    arm_extra: np.ndarray,
    gyro: tuple[np.ndarray, np.ndarray],
    dt: float,
    r: np.ndarray,
    A: np.ndarray,
    a: np.ndarray,
) -> None:
    """Solve (M' − Δt U Vᵀ) a = r, M' = M + diag(arm_extra), by LU without pivoting.

    ``M`` is the mass matrix (only its upper triangle is read, as Pinocchio's ``crba``
    leaves it); ``arm_extra`` the implicit armature beyond the model's (Δt D); ``gyro`` the
    factors (U, V) of the gyroscopic torque τ_g = U Vᵀ q̇, which is skew (it does no
    work). The matrix's symmetric part is M', positive definite, so elimination without
    pivoting is stable; it is factorised in ``A`` (n × n, overwritten). This is what the
    Woodbury solve on M'⁻¹ gives (:func:`woodbury_step`), in about half the operations.
    """
    U, V = gyro
    n, k = U.shape
    for i in range(n):
        for j in range(n):
            s = 0.0
            for c in range(k):
                s += U[i, c] * V[j, c]
            A[i, j] = (M[i, j] if i <= j else M[j, i]) - dt * s
        A[i, i] += arm_extra[i]
    for p in range(n):  # Doolittle, in place: L below the diagonal (unit), U on and above
        inverse = 1.0 / A[p, p]
        for i in range(p + 1, n):
            f = A[i, p] * inverse
            A[i, p] = f
            for j in range(p + 1, n):
                A[i, j] -= f * A[p, j]
    for i in range(n):
        s = r[i]
        for j in range(i):
            s -= A[i, j] * a[j]
        a[i] = s
    for i in range(n - 1, -1, -1):
        s = a[i]
        for j in range(i + 1, n):
            s -= A[i, j] * a[j]
        a[i] = s / A[i, i]


Dyn = tuple[np.ndarray, np.ndarray, np.ndarray]
"""(M (nv, nv), b (nv,), A (nv, nv)): the mass matrix as ``crba`` leaves it (its upper
triangle), the nonlinear effects C(q, q̇) q̇ + g(q), and room for the factorisation."""
GyroOperands = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""(J, law, out, U, V): what :func:`task_gyro_factors` reads and fills."""


@njit(cache=_CACHE)
def implicit_step(
    dyn: Dyn,
    state: tuple[np.ndarray, np.ndarray, np.ndarray],
    gyro: GyroOperands,
    outs: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    dt: float,
    r: np.ndarray,
) -> float:
    """One physics step from M and b, in one compiled call.

    The plant's torque τ = τ_hold − D q̇ (no Coulomb friction, no saturation: the only case
    this path serves), the gyroscopic factors U, V of the last control step, the implicit
    solve (M' − Δt U Vᵀ) a = τ − b (:func:`implicit_solve`; M' carries the implicit
    damping Δt D), and the semi-implicit Euler update. Returns max |q̇⁺| (NaN if not
    finite), as :func:`euler_update`.

    Args:
        dyn: (M, b, A), see :data:`Dyn`.
        state: (τ_hold, q̇, the plant array of ``PLANT_*`` rows).
        gyro: (J, law, out, U, V) of the controller.
        outs: (τ applied, a, q̇⁺, Δq), written.
        dt: The physics step (s).
        r: nv floats of scratch (τ − b).

    """
    M, b, A = dyn
    tau_hold, v, plant = state
    J, law, out, U, V = gyro
    tau, a, v_new, dq = outs
    n = v.shape[0]
    damping, arm_implicit, arm0 = (
        plant[PLANT_DAMPING],
        plant[PLANT_ARMATURE_IMPLICIT],
        plant[PLANT_ARMATURE],
    )
    for i in range(n):
        tau[i] = tau_hold[i] - damping[i] * v[i]  # plant_torque without friction or limit
        r[i] = tau[i] - b[i]
        a[i] = arm_implicit[i] - arm0[i]  # (a is free until the solve writes it)
    task_gyro_factors(J, law, out, U, V)
    implicit_solve(M, a, (U, V), dt, r, A, a)
    return euler_update(v, a, dt, v_new, dq)


@njit(cache=_CACHE)
def all_finite(a: np.ndarray, b: np.ndarray) -> bool:
    """True when every entry of both 1-D arrays is finite (no NaN, no inf).

    A compiled loop: ``np.isfinite(a).all()`` costs about a microsecond per array, this
    about a fifth of that for both, so the public evaluations of the law can afford it.
    """
    for x in a:
        if not math.isfinite(x):
            return False
    for x in b:
        if not math.isfinite(x):
            return False
    return True
