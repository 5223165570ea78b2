"""Compiled parts of the batched physics step (:meth:`gyrodemo.simulator.Simulator.advance`).

On the continuous-control path a physics step needs from Pinocchio only what one
composite-rigid-body pass, one recursive Newton-Euler pass (and, with gravity
compensation, a gravity pass) and one frame placement leave in its ``Data``: the mass
matrix M, the nonlinear effects b, the gravity g, the joint Jacobians in the world frame
and the end effector's placement. Everything else of the step is compiled, here and in
:mod:`gyrodemo.law.kernels`:

- the end effector's Jacobian from the joint Jacobians (:func:`frame_jacobian`, what
  ``pinocchio.getFrameJacobian`` computes in ``LOCAL_WORLD_ALIGNED``);
- the implicit solve of the step (:func:`gyrodemo.law.kernels.implicit_step`);
- the packed log row of one sample (:func:`log_row`);
- the simulator's work arena (:func:`work_views`), so the step takes one array for all its
  plant buffers.

The arena's and the log's layouts are defined once, here, for Python and compiled code.
"""

from __future__ import annotations

import collections
from pathlib import Path

import numpy as np
from numba import njit

from gyrodemo.law import kernels
from gyrodemo.law.numba_cache import drop_if_stale

drop_if_stale(Path(__file__).parent, ("kernels", "fused"))  # before anything compiled is called

Arr = np.ndarray

WORK_ROWS = 13
"""Vectors of nv at the head of the work arena; see :func:`work_views`."""

WOODBURY_RANK = 4
"""Columns of the gyroscopic factors U, V (kernels.task_gyro_factors)."""


@njit(cache=True, inline="always")
def woodbury_scratch_size(nv: int, k: int) -> int:
    """Floats :func:`gyrodemo.law.kernels.woodbury_step` needs for rank k: r, a0, Z, S, y."""
    return 2 * nv + nv * k + k * k + k


@njit(cache=True, inline="always")
def work_size(nq: int, nv: int) -> int:
    """Length of a simulator's work arena for an arm with ``nq``, ``nv``; see work_views."""
    k = WOODBURY_RANK
    return WORK_ROWS * nv + nv * nv + 2 * nq + nv + woodbury_scratch_size(nv, k)


@njit(cache=True, inline="always")
def nq_of(work: Arr, nv: int) -> int:
    """The configuration size of the arm a work arena of this length serves."""
    return (work.shape[0] - work_size(0, nv)) // 2


def controller_size(nv: int) -> int:
    """Length of a controller's arena; see :func:`controller_views`."""
    return kernels.LAW_SIZE + kernels.out_size(nv) + 14 * nv


@njit(cache=True, inline="always")
def controller_views(arena: Arr, nv: int) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    """(law, out, J (6, nv), U (nv, 4), V (nv, 4)) in a controller's arena; views."""
    n = nv
    law = arena[: kernels.LAW_SIZE]
    o = kernels.LAW_SIZE + kernels.OUT_TAU + 2 * n  # kernels.out_size(n)
    out = arena[kernels.LAW_SIZE : o]
    J = arena[o : o + 6 * n].reshape((6, n))
    U = arena[o + 6 * n : o + 10 * n].reshape((n, 4))
    V = arena[o + 10 * n : o + 14 * n].reshape((n, 4))
    return law, out, J, U, V


WorkViews = collections.namedtuple(
    "WorkViews",
    (
        "plant",
        "tau_hold",
        "tau",
        "a",
        "v_new",
        "dq",
        "support",
        "v_before",
        "A",
        "q_before",
        "state",
        "r",
        "woodbury",
    ),
)
"""The views :func:`work_views` returns, by name (a named tuple Numba compiles)."""


@njit(cache=True, inline="always")
def work_views(work: Arr, nq: int, nv: int) -> WorkViews:
    """Views into the work arena, by name; nothing is copied.

    ``plant`` (5, nv) by ``kernels.PLANT_*`` rows, ``tau_hold``, ``tau`` (applied), ``a``,
    ``v_new`` (q̇⁺), ``dq`` (Δq), ``support`` (1 for each joint that moves the end effector,
    else 0), ``v_before`` (q̇ before the step), ``A`` (the implicit solve's matrix, (nv,
    nv)), ``q_before`` (nq), ``state`` ((q, q̇), nq + nv), ``r`` (nv, the solve's right
    side) and the scratch of ``kernels.woodbury_step`` (``woodbury``; the general step's).
    """
    n = nv
    plant = work[0 : 5 * n].reshape((5, n))
    tau_hold = work[5 * n : 6 * n]
    tau = work[6 * n : 7 * n]
    a = work[7 * n : 8 * n]
    v_new = work[8 * n : 9 * n]
    dq = work[9 * n : 10 * n]
    support = work[10 * n : 11 * n]
    v_before = work[11 * n : 12 * n]
    r = work[12 * n : 13 * n]
    o = WORK_ROWS * n
    A = work[o : o + n * n].reshape((n, n))
    o += n * n
    q_before = work[o : o + nq]
    state = work[o + nq : o + 2 * nq + n]
    o += 2 * nq + n
    woodbury = work[o : o + woodbury_scratch_size(n, WOODBURY_RANK)]
    return WorkViews(
        plant,
        tau_hold,
        tau,
        a,
        v_new,
        dq,
        support,
        v_before,
        A,
        q_before,
        state,
        r,
        woodbury,
    )


@njit(cache=True)
def frame_jacobian(Jw: Arr, x: Arr, support: Arr, J: Arr) -> None:
    """The frame Jacobian at point ``x`` in world-aligned axes, from the joint Jacobians.

    ``Jw`` (6, nv) holds each joint's motion as a spatial velocity at the world origin
    (linear rows 0-2, angular 3-5), as Pinocchio's ``Data.J``. A point at x moves with
    v + ω × x; joints off the frame's support do not move it.
    """
    for c in range(Jw.shape[1]):
        s = support[c]
        wx, wy, wz = Jw[3, c], Jw[4, c], Jw[5, c]
        J[0, c] = s * (Jw[0, c] + wy * x[2] - wz * x[1])
        J[1, c] = s * (Jw[1, c] + wz * x[0] - wx * x[2])
        J[2, c] = s * (Jw[2, c] + wx * x[1] - wy * x[0])
        J[3, c] = s * wx
        J[4, c] = s * wy
        J[5, c] = s * wz


def log_width(nq: int, nv: int, dim: int) -> int:
    """Columns of a packed run log; see :func:`log_columns`."""
    return 3 + nq + 3 * nv + 12 + 2 * dim


def log_columns(nq: int, nv: int, dim: int) -> dict[str, tuple[int, int]]:
    """Column ranges of a packed run log by name.

    t, power (gyroscopic), kinetic (T = ½ q̇ᵀ M q̇), q, v, tau, tau_gyro, x, R, p, v_bar.

    R takes 9 columns, by rows. :func:`log_row` writes this layout.
    """
    sizes = (
        ("t", 1),
        ("power", 1),
        ("kinetic", 1),
        ("q", nq),
        ("v", nv),
        ("tau", nv),
        ("tau_gyro", nv),
        ("x", 3),
        ("R", 9),
        ("p", dim),
        ("v_bar", dim),
    )
    columns, start = {}, 0
    for name, size in sizes:
        columns[name] = (start, start + size)
        start += size
    return columns


@njit(cache=True)
def log_row(
    log: Arr, k: int, t: float, state: tuple[Arr, Arr, Arr], out_parts: tuple[Arr, ...]
) -> None:
    """Row k of a packed run log (the layout of :func:`log_columns`).

    ``state``: (q, q̇, τ applied) at the sample; ``out_parts``: (τ_g, x, R, p, v̄, (power,
    kinetic energy)) of the control step; p and v̄ give as many entries as the log has task
    columns (its width tells).
    """
    q, v, tau = state
    tg, x, R, p, vb, scalars = out_parts
    nq, nv = q.shape[0], v.shape[0]
    dim = (log.shape[1] - 15 - nq - 3 * nv) // 2
    row = log[k]
    row[0] = t
    row[1] = scalars[0]
    row[2] = scalars[1]
    c = 3
    for i in range(nq):
        row[c + i] = q[i]
    c += nq
    for i in range(nv):
        row[c + i] = v[i]
        row[c + nv + i] = tau[i]
        row[c + 2 * nv + i] = tg[i]
    c += 3 * nv
    for i in range(3):
        row[c + i] = x[i]
    c += 3
    for i in range(3):
        for j in range(3):
            row[c + 3 * i + j] = R[i, j]
    c += 9
    for i in range(dim):
        row[c + i] = p[i]
        row[c + dim + i] = vb[i]


@njit(cache=True)
def kinetic_energy(M: Arr, v: Arr) -> float:
    """T = ½ q̇ᵀ M q̇ from the upper triangle of M."""
    n = v.shape[0]
    s = 0.0
    for i in range(n):
        s += 0.5 * M[i, i] * v[i] * v[i]
        for j in range(i + 1, n):
            s += M[i, j] * v[i] * v[j]
    return s
