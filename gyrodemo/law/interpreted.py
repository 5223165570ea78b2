"""Faster interpreted twins of the hottest compiled loops, for :mod:`gyrodemo.law.kernel_mode`.

Interpreted, a kernel's loops spend most of their time indexing NumPy arrays element by
element (each read makes a NumPy scalar, each operation on it is a NumPy call). These twins
copy the inputs to Python lists, run the very same operations in the very same order on
Python floats (IEEE doubles, as the compiled code's), and write the results back: bit for
bit the compiled kernels' results (``tests/test_kernel_mode.py`` checks it), several times
faster than the kernels' own ``py_func``. Only the loops over the joints have a twin (the
factorisation, the solves, the Jacobian products); the rest of the law runs as written.
:data:`TWINS` names them by module and function.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from gyrodemo.law import kernels

Arr = np.ndarray


def woodbury_step(Minv: Arr, U: Arr, V: Arr, a0: Arr, dt: float, a: Arr, scratch: Arr) -> None:
    """:func:`gyrodemo.law.kernels.woodbury_step` on lists: the same products and elimination."""
    n, k = U.shape
    minv, u, v, rhs = Minv.tolist(), U.tolist(), V.tolist(), a0.tolist()
    Z = [[0.0] * k for _ in range(n)]
    for i in range(n):
        row = minv[i]
        for c in range(k):
            s = 0.0
            for j in range(n):
                s += row[j] * u[j][c]
            Z[i][c] = s
    S = [[0.0] * k for _ in range(k)]
    y = [0.0] * k
    for r in range(k):
        s = 0.0
        for j in range(n):
            s += v[j][r] * rhs[j]
        y[r] = s
        for c in range(k):
            s = 0.0
            for j in range(n):
                s += v[j][r] * Z[j][c]
            S[r][c] = (1.0 if r == c else 0.0) - dt * s
    for col in range(k):  # Gaussian elimination with partial pivoting
        piv = col
        for r in range(col + 1, k):
            if abs(S[r][col]) > abs(S[piv][col]):
                piv = r
        if piv != col:
            S[col], S[piv] = S[piv], S[col]
            y[col], y[piv] = y[piv], y[col]
        d = S[col][col]
        if abs(d) < 1e-300:
            continue
        for r in range(col + 1, k):
            f = S[r][col] / d
            for c in range(col, k):
                S[r][c] -= f * S[col][c]
            y[r] -= f * y[col]
    for r in range(k - 1, -1, -1):
        acc = y[r]
        for c in range(r + 1, k):
            acc -= S[r][c] * y[c]
        y[r] = acc / S[r][r] if abs(S[r][r]) > 1e-300 else 0.0
    out = [0.0] * n
    for i in range(n):
        s = rhs[i]
        for c in range(k):
            s += dt * Z[i][c] * y[c]
        out[i] = s
    a[:n] = out
    scratch[: n * k] = np.asarray(Z).ravel()
    scratch[n * k : n * k + k * k] = np.asarray(S).ravel()
    scratch[n * k + k * k : n * k + k * k + k] = y


def frame_jacobian(Jw: Arr, x: Arr, support: Arr, J: Arr) -> None:
    """:func:`gyrodemo.law.fused.frame_jacobian` on lists."""
    jw, (x0, x1, x2), sup = Jw.tolist(), x.tolist(), support.tolist()
    out = [[0.0] * len(sup) for _ in range(6)]
    for c, s in enumerate(sup):
        wx, wy, wz = jw[3][c], jw[4][c], jw[5][c]
        out[0][c] = s * (jw[0][c] + wy * x2 - wz * x1)
        out[1][c] = s * (jw[1][c] + wz * x0 - wx * x2)
        out[2][c] = s * (jw[2][c] + wx * x1 - wy * x0)
        out[3][c] = s * wx
        out[4][c] = s * wy
        out[5][c] = s * wz
    J[:, :] = out


def task_kinematics(
    kin: tuple[Arr, Arr, Arr], vel: tuple[Arr, Arr, Arr], law: Arr, st: Arr, twists: Arr
) -> int:
    """:func:`gyrodemo.law.task_law.task_kinematics` with its twist products on lists."""
    J, x, R = kin
    v, v_true, _ = vel
    mode = int(law[kernels.LAW_MODE])
    dim, r0, r1, r2 = kernels.task_rows(mode)
    jl, vl, vt = J.tolist(), v.tolist(), v_true.tolist()
    tw = [0.0] * 6
    true = [0.0] * 6
    for r in range(6):
        row = jl[r]
        s = 0.0
        st_ = 0.0
        for c in range(len(vl)):
            s += row[c] * vl[c]
            st_ += row[c] * vt[c]
        tw[r] = s
        true[r] = st_
    twists[0:6] = tw
    twists[6:12] = true
    rows = (r0, r1, r2)
    for i in range(3):
        st[kernels.ST_P + i] = 0.0
        st[kernels.ST_P_DOT + i] = 0.0
    for i in range(dim):
        st[kernels.ST_P + i] = x[i]
        st[kernels.ST_P_DOT + i] = tw[rows[i]]
    if mode == kernels.MODE_PLANAR_POSE:
        theta = math.atan2(R[1, 0], R[0, 0])
        st[kernels.ST_P + 2] = kernels.wrap_angle(theta, law[kernels.LAW_GOAL + 2])
    for i in range(3):
        st[kernels.ST_OMEGA + i] = tw[3 + i]
    return dim


def joint_torques(J: Arr, g: Arr, W: Arr, tau: Arr, tau_g: Arr) -> None:
    """:func:`gyrodemo.law.task_law.joint_torques` on lists."""
    jl, w = J.tolist(), W.tolist()
    ape = [a + b for a, b in zip(w[kernels.W_APE_POSITION], w[kernels.W_APE_ORIENTATION])]
    gyro = [a + b for a, b in zip(w[kernels.W_GYRO_POSITION], w[kernels.W_GYRO_ORIENTATION])]
    nv = J.shape[1]
    total, gyros = g[:nv].tolist(), [0.0] * nv
    for c in range(nv):
        s = total[c]
        sg = 0.0
        for r in range(6):
            s += jl[r][c] * ape[r]
            sg += jl[r][c] * gyro[r]
        total[c] = s + sg
        gyros[c] = sg
    tau[:nv] = total
    tau_g[:nv] = gyros


def task_gyro_factors(J: Arr, law: Arr, out: Arr, U: Arr, V: Arr) -> None:
    """:func:`gyrodemo.law.kernels.task_gyro_factors` on lists."""
    nv = J.shape[1]
    dim, r0, r1, r2 = kernels.task_rows(int(law[kernels.LAW_MODE]))
    k_og = float(law[kernels.LAW_K_OG])
    jl = J.tolist()
    w = out[kernels.ST_W_FIELD : kernels.ST_W_FIELD + 3].tolist()
    p_dot = out[kernels.ST_P_DOT : kernels.ST_P_DOT + 3].tolist()
    omega_bar = out[kernels.ST_OMEGA_BAR : kernels.ST_OMEGA_BAR + 3].tolist()
    omega = out[kernels.ST_OMEGA : kernels.ST_OMEGA + 3].tolist()
    u, v = [[0.0] * 4 for _ in range(nv)], [[0.0] * 4 for _ in range(nv)]
    for c in range(nv):
        g = jl[r0][c] * w[0] + jl[r1][c] * w[1]
        h = jl[r0][c] * p_dot[0] + jl[r1][c] * p_dot[1]
        if dim == 3:
            g += jl[r2][c] * w[2]
            h += jl[r2][c] * p_dot[2]
        go = 0.0
        ho = 0.0
        for i in range(3):
            go += jl[3 + i][c] * omega_bar[i]
            ho += jl[3 + i][c] * omega[i]
        u[c] = [g, -h, k_og * go, -k_og * ho]
        v[c] = [h, g, ho, go]
    U[:, :4] = u
    V[:, :4] = v


def implicit_solve(
    M: Arr, arm_extra: Arr, gyro: tuple[Arr, Arr], dt: float, r: Arr, A: Arr, a: Arr
) -> None:
    """:func:`gyrodemo.law.kernels.implicit_solve` on lists: the same sums and elimination."""
    U, V = gyro
    n, k = U.shape
    m, u, vv, rhs = M.tolist(), U.tolist(), V.tolist(), r.tolist()
    extra = arm_extra.tolist()
    mat = [[0.0] * n for _ in range(n)]
    for i in range(n):
        row, ui = mat[i], u[i]
        for j in range(n):
            s = 0.0
            vj = vv[j]
            for c in range(k):
                s += ui[c] * vj[c]
            row[j] = (m[i][j] if i <= j else m[j][i]) - dt * s
        row[i] += extra[i]
    for p in range(n):
        inverse = 1.0 / mat[p][p]
        row_p = mat[p]
        for i in range(p + 1, n):
            row = mat[i]
            f = row[p] * inverse
            row[p] = f
            for j in range(p + 1, n):
                row[j] -= f * row_p[j]
    x = [0.0] * n
    for i in range(n):
        s = rhs[i]
        row = mat[i]
        for j in range(i):
            s -= row[j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        row = mat[i]
        for j in range(i + 1, n):
            s -= row[j] * x[j]
        x[i] = s / row[i]
    A[:, :] = mat
    a[:] = x


def implicit_step(
    dyn: tuple[Arr, Arr, Arr],
    state: tuple[Arr, Arr, Arr],
    gyro: tuple[Arr, Arr, Arr, Arr, Arr],
    outs: tuple[Arr, Arr, Arr, Arr],
    dt: float,
    r: Arr,
) -> float:
    """:func:`gyrodemo.law.kernels.implicit_step` with its torque and solve on lists."""
    M, b, A = dyn
    tau_hold, v, plant = state
    J, law, out, U, V = gyro
    tau, a, v_new, dq = outs
    n = v.shape[0]
    held, vl, bl = tau_hold.tolist(), v.tolist(), b.tolist()
    damping = plant[kernels.PLANT_DAMPING].tolist()
    arm_implicit = plant[kernels.PLANT_ARMATURE_IMPLICIT].tolist()
    arm0 = plant[kernels.PLANT_ARMATURE].tolist()
    applied = [held[i] - damping[i] * vl[i] for i in range(n)]
    tau[:n] = applied
    r[:n] = [applied[i] - bl[i] for i in range(n)]
    a[:n] = [arm_implicit[i] - arm0[i] for i in range(n)]
    kernels.task_gyro_factors(J, law, out, U, V)
    kernels.implicit_solve(M, a, (U, V), dt, r, A, a)
    speed: float = kernels.euler_update(v, a, dt, v_new, dq)
    return speed


TWINS: dict[str, dict[str, Callable[..., object]]] = {
    "gyrodemo.law.fused": {"frame_jacobian": frame_jacobian},
    "gyrodemo.law.kernels": {
        "woodbury_step": woodbury_step,
        "task_gyro_factors": task_gyro_factors,
        "implicit_solve": implicit_solve,
        "implicit_step": implicit_step,
    },
    "gyrodemo.law.task_law": {"task_kinematics": task_kinematics, "joint_torques": joint_torques},
}
"""Module -> function name -> its twin."""
