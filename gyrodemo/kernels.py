"""Compiled inner loops of the control law and the physics step (Numba).

The simulator calls the law thousands of times a second; written with NumPy calls it costs
~20x the Pinocchio dynamics it drives (each small-array NumPy call is a microsecond or
more, ``np.cross`` several). These kernels do the same arithmetic in one compiled call each.
They are the single implementation of the law: ``Controller`` (and through it the app,
the tests and the CLI) only packs parameters and unpacks results.

Task modes: MODE_PLANAR (x, y), MODE_PLANAR_POSE (x, y, θ) using Jacobian rows 0, 1, 5,
MODE_SPATIAL (x, y, z). Orientation modes: ORI_NONE, ORI_FULL (R̄), ORI_AXIS (ā).
Field kinds: FIELD_NONE, FIELD_LINE, FIELD_CIRCLE.

The state buffer ``st`` (length ST_SIZE) returns, in the world frame: p[0:3], p_dot[3:6],
v_bar[6:9], ω[9:12], ω̄[12:15], gyro power with the true velocity [15].
The wrench buffer ``W`` (4, 6) returns the four task-space parts as (force, torque) rows:
APE position, APE orientation, gyro position, gyro orientation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

MODE_PLANAR, MODE_PLANAR_POSE, MODE_SPATIAL = 0, 1, 2
ORI_NONE, ORI_FULL, ORI_AXIS = 0, 1, 2
FIELD_NONE, FIELD_LINE, FIELD_CIRCLE = 0, 1, 2
ST_SIZE = 16
#: Line field parameters: [length, rho, goal(3), unit(3)].
#: Circle field parameters: [radius, alpha, beta, sx, sy, cos a, sin a, centre(3)].
FIELD_PARAM_SIZE = 10

_CACHE = True


@njit(cache=_CACHE)
def field_eval(kind: int, fp: np.ndarray, p: np.ndarray, dim: int, out: np.ndarray) -> None:
    """Desired velocity v̄(p) into out[:dim] (see gyrodemo.fields for the formulas)."""
    for i in range(dim):
        out[i] = 0.0
    if kind == FIELD_LINE:
        length, rho = fp[0], fp[1]
        if length < 1e-9:
            return
        along = 0.0
        for i in range(dim):
            along += (p[i] - fp[2 + i]) / length * fp[5 + i]
        perp2 = 0.0
        for i in range(dim):
            z = (p[i] - fp[2 + i]) / length - along * fp[5 + i]
            out[i] = z
            perp2 += z * z
        scale = 1.0 / math.sqrt(1.0 + rho * rho * perp2)
        for i in range(dim):
            out[i] = (-fp[5 + i] - rho * out[i]) * scale
    elif kind == FIELD_CIRCLE:
        radius, alpha, beta, sx, sy, ca, sa = fp[0], fp[1], fp[2], fp[3], fp[4], fp[5], fp[6]
        dx, dy = p[0] - fp[7], p[1] - fp[8]
        e1 = (ca * dx + sa * dy) / sx
        e2 = (-sa * dx + ca * dy) / sy
        norm = math.sqrt(e1 * e1 + e2 * e2)
        v1 = 0.0
        v2 = 0.0
        if norm > 1e-12:
            pull = alpha * (1.0 - radius / norm)
            v1 = (-beta * e2 - pull * e1) * sx
            v2 = (beta * e1 - pull * e2) * sy
        out[0] = ca * v1 - sa * v2
        out[1] = sa * v1 + ca * v2
        if dim == 3:
            out[2] = -alpha * (p[2] - fp[9])


@njit(cache=_CACHE)
def wrap_angle(theta: float, ref: float) -> float:
    """θ moved by whole turns to within π of ``ref``."""
    return ref + ((theta - ref + math.pi) % (2.0 * math.pi)) - math.pi


@njit(cache=_CACHE)
def task_law(
    J: np.ndarray,
    x: np.ndarray,
    R: np.ndarray,
    v: np.ndarray,
    v_true: np.ndarray,
    g: np.ndarray,
    mode: int,
    K: np.ndarray,
    goal: np.ndarray,
    logcosh: bool,
    lam: float,
    k_pg: float,
    ori: int,
    gamma: float,
    k_og: float,
    R_goal: np.ndarray,
    axis: np.ndarray,
    field_kind: int,
    fp: np.ndarray,
    W: np.ndarray,
    st: np.ndarray,
    tau: np.ndarray,
    tau_g: np.ndarray,
) -> None:
    """One control step of the task-space law (Table 4.1, signs corrected).

    tau = g + Jᵀ (W_ape_p + W_ape_o + W_gyro_p + W_gyro_o), tau_g = Jᵀ (W_gyro_p + W_gyro_o), with
    APE force K (x̄ − x) or K tanh(λ (x̄ − x)); orientation APE γ e_o (full) or
    γ a × ā (axis); gyroscopic forces k (v̄ ‖ẋ‖² − ẋ (ẋ·v̄)) and k_o (ω̄ ‖ω‖² − ω (ω·ω̄)).
    """
    nv = J.shape[1]
    tw = np.zeros(6)
    twt = np.zeros(6)
    for r in range(6):
        s = 0.0
        st_ = 0.0
        for c in range(nv):
            s += J[r, c] * v[c]
            st_ += J[r, c] * v_true[c]
        tw[r] = s
        twt[r] = st_
    for i in range(4):
        for j in range(6):
            W[i, j] = 0.0
    rows = np.empty(3, dtype=np.int64)
    if mode == MODE_PLANAR_POSE:
        dim = 3
        rows[0], rows[1], rows[2] = 0, 1, 5
    elif mode == MODE_PLANAR:
        dim = 2
        rows[0], rows[1], rows[2] = 0, 1, 2
    else:
        dim = 3
        rows[0], rows[1], rows[2] = 0, 1, 2
    p = st[0:3]
    pd = st[3:6]
    vb = st[6:9]
    for i in range(3):
        p[i] = 0.0
        pd[i] = 0.0
    for i in range(dim):
        p[i] = x[i]
        pd[i] = tw[rows[i]]
    if mode == MODE_PLANAR_POSE:
        p[2] = wrap_angle(math.atan2(R[1, 0], R[0, 0]), goal[2])
    # APE: −∂Û_p/∂x
    for i in range(dim):
        e = goal[i] - p[i]
        f = K[i] * math.tanh(lam * e) if logcosh else K[i] * e
        if mode == MODE_PLANAR_POSE and i == 2:
            W[1, 5] = f
        else:
            W[0, rows[i]] = f
    # gyroscopic force on the task point
    field_eval(field_kind, fp, p, dim, vb)
    if k_pg != 0.0 and field_kind != FIELD_NONE:
        s2 = 0.0
        dot = 0.0
        for i in range(dim):
            s2 += pd[i] * pd[i]
            dot += pd[i] * vb[i]
        for i in range(dim):
            W[2, rows[i]] = k_pg * (vb[i] * s2 - pd[i] * dot)
    om = st[9:12]
    omb = st[12:15]
    for i in range(3):
        om[i] = tw[3 + i]
        omb[i] = 0.0
    if ori == ORI_FULL:
        # e_o = ½ Σ_i R[:, i] × R̄[:, i];  ω̄ = vee(skew(R̄ Rᵀ))
        ex = 0.0
        ey = 0.0
        ez = 0.0
        for i in range(3):
            a0, a1, a2 = R[0, i], R[1, i], R[2, i]
            b0, b1, b2 = R_goal[0, i], R_goal[1, i], R_goal[2, i]
            ex += a1 * b2 - a2 * b1
            ey += a2 * b0 - a0 * b2
            ez += a0 * b1 - a1 * b0
        W[1, 3] = 0.5 * gamma * ex
        W[1, 4] = 0.5 * gamma * ey
        W[1, 5] = 0.5 * gamma * ez
        d = np.zeros((3, 3))
        for i in range(3):
            for j in range(3):
                d[i, j] = R_goal[i, 0] * R[j, 0] + R_goal[i, 1] * R[j, 1] + R_goal[i, 2] * R[j, 2]
        omb[0] = 0.5 * (d[2, 1] - d[1, 2])
        omb[1] = 0.5 * (d[0, 2] - d[2, 0])
        omb[2] = 0.5 * (d[1, 0] - d[0, 1])
    elif ori == ORI_AXIS:
        a0, a1, a2 = R[0, 2], R[1, 2], R[2, 2]
        b0, b1, b2 = axis[0], axis[1], axis[2]
        omb[0] = a1 * b2 - a2 * b1
        omb[1] = a2 * b0 - a0 * b2
        omb[2] = a0 * b1 - a1 * b0
        for i in range(3):
            W[1, 3 + i] = gamma * omb[i]
    if k_og != 0.0 and ori != ORI_NONE:
        s2 = om[0] * om[0] + om[1] * om[1] + om[2] * om[2]
        dot = om[0] * omb[0] + om[1] * omb[1] + om[2] * omb[2]
        for i in range(3):
            W[3, 3 + i] = k_og * (omb[i] * s2 - om[i] * dot)
    # gyroscopic power with the true velocity (zero unless noise breaks it)
    power = 0.0
    for j in range(6):
        power += twt[j] * (W[2, j] + W[3, j])
    st[15] = power
    for c in range(nv):
        s = g[c]
        sg = 0.0
        for r in range(6):
            s += J[r, c] * (W[0, r] + W[1, r])
            sg += J[r, c] * (W[2, r] + W[3, r])
        tau[c] = s + sg
        tau_g[c] = sg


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
def task_gyro_factors(
    J: np.ndarray, st: np.ndarray, mode: int, k_pg: float, k_og: float, U: np.ndarray, V: np.ndarray
) -> None:
    """U, V (nv × 4) with τ_g = U Vᵀ q̇ = Σ k (g hᵀ − h gᵀ) q̇, g = Jᵀ v̄, h = Jᵀ ẋ."""
    nv = J.shape[1]
    if mode == MODE_PLANAR_POSE:
        r0, r1, r2, dim = 0, 1, 5, 3
    elif mode == MODE_PLANAR:
        r0, r1, r2, dim = 0, 1, 2, 2
    else:
        r0, r1, r2, dim = 0, 1, 2, 3
    for c in range(nv):
        g = J[r0, c] * st[6] + J[r1, c] * st[7]
        h = J[r0, c] * st[3] + J[r1, c] * st[4]
        if dim == 3:
            g += J[r2, c] * st[8]
            h += J[r2, c] * st[5]
        go = J[3, c] * st[12] + J[4, c] * st[13] + J[5, c] * st[14]
        ho = J[3, c] * st[9] + J[4, c] * st[10] + J[5, c] * st[11]
        U[c, 0] = k_pg * g
        U[c, 1] = -k_pg * h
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
    Minv: np.ndarray, U: np.ndarray, V: np.ndarray, a0: np.ndarray, dt: float, a: np.ndarray
) -> None:
    """Solve (M' − Δt U Vᵀ) a = M' a0 given Minv = M'⁻¹ and a0 = M'⁻¹ r.

    Woodbury: a = a0 + Δt Z y with Z = M'⁻¹ U and (I − Δt Vᵀ Z) y = Vᵀ a0.
    """
    n, k = U.shape
    Z = np.zeros((n, k))
    for i in range(n):
        for c in range(k):
            s = 0.0
            for j in range(n):
                s += Minv[i, j] * U[j, c]
            Z[i, c] = s
    S = np.zeros((k, k))
    y = np.zeros(k)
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


@njit(cache=_CACHE)
def plant_torque(
    tau_hold: np.ndarray,
    damping: np.ndarray,
    v: np.ndarray,
    coulomb: np.ndarray,
    eps: float,
    limit: np.ndarray,
    arm_implicit: np.ndarray,
    arm0: np.ndarray,
    dt: float,
    tau: np.ndarray,
    arm: np.ndarray,
) -> None:
    """Applied torque and the armature that makes damping and friction implicit.

    tau = clip(τ_hold − D q̇ − c tanh(q̇/ε)); arm = arm0 + Δt (D + c/ε sech²(q̇/ε)), or arm0
    on a saturated joint (its torque no longer depends on q̇).
    """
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
