"""Faster interpreted twins of the hottest compiled loops, for :mod:`gyrodemo.kernel_mode`.

Interpreted, a kernel's loops spend most of their time indexing NumPy arrays element by
element (each read makes a NumPy scalar, each operation on it is a NumPy call). These twins
copy the inputs to Python lists, run the very same operations in the very same order on
Python floats (IEEE doubles, as the compiled code's), and write the results back: bit for
bit the compiled kernels' results (``tests/test_kernel_mode.py`` checks it), several times
faster than the kernels' own ``py_func``. Only the two O(n³) loops of a physics step have a
twin; the rest of the law runs as written.
"""

from __future__ import annotations

import math

import numpy as np

Arr = np.ndarray


def implicit_inverse(M: Arr, arm_implicit: Arr, arm0: Arr, L: Arr, y: Arr, Minv: Arr) -> None:
    """:func:`gyrodemo.fused.implicit_inverse` on lists: the same Cholesky, L⁻¹, L⁻ᵀ L⁻¹."""
    n = M.shape[0]
    m, extra, base = M.tolist(), arm_implicit.tolist(), arm0.tolist()
    low = L.tolist()
    r_diag = y.tolist()
    for j in range(n):
        row_j = low[j]
        s = m[j][j] + extra[j] - base[j]
        for k in range(j):
            s -= row_j[k] * row_j[k]
        d = math.sqrt(s)
        r = 1.0 / d
        row_j[j] = d
        r_diag[j] = r
        for i in range(j + 1, n):
            s = m[j][i]
            row_i = low[i]
            for k in range(j):
                s -= row_i[k] * row_j[k]
            row_i[j] = s * r
    for j in range(n):  # L⁻¹ in place, column by column
        low[j][j] = r_diag[j]
        for i in range(j + 1, n):
            s = 0.0
            row_i = low[i]
            for k in range(j, i):
                s -= row_i[k] * low[k][j]
            row_i[j] = s * r_diag[i]
    inv = Minv.tolist()
    for i in range(n):
        for j in range(i, n):
            s = 0.0
            for k in range(j, n):
                s += low[k][i] * low[k][j]
            inv[i][j] = s
            inv[j][i] = s
    L[:, :] = low
    y[:] = r_diag
    Minv[:, :] = inv


def woodbury_step(Minv: Arr, U: Arr, V: Arr, a0: Arr, dt: float, a: Arr, scratch: Arr) -> None:
    """:func:`gyrodemo.kernels.woodbury_step` on lists: the same products and elimination."""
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
