"""The template of a combination's control step: gyrodemo.law.compose writes one module from it.

As written it is one combination (the line path, no orientation, quadratic APEs, the
constant gain), a module that ruff formats and lints like any other. For each combination
in use, :mod:`gyrodemo.law.compose` copies it with the block between ``# parts:`` markers
replaced by that combination's imports, and for a path that moves its goal
(:mod:`gyrodemo.paths.strokes`) the block between ``# goal:`` markers replaced by the
path's ``attractor`` call; Numba caches the copy beside it. This file itself is never
imported by the product.

The step's functions are compiled without Numba's reference counting (``_nrt=False``, the
option Numba's own allocation-free helpers use): in a loop of steps, the atomic increment
and decrement of every array view taken or passed cost more than the arithmetic (planar3:
0.47 µs of a 0.5 µs step's bookkeeping, 1.1 µs of a 2.3 µs step, measured by variants of
its generated module). That is safe because every array here belongs to the caller for
the whole call (the arenas, Pinocchio's outputs), nothing here allocates (Numba refuses to
compile an allocation without the runtime), the view makers it inlines
(``fused.controller_views``, ``fused.work_views``) become part of it, and no function it
calls returns an array (whose reference it would then never give back):
``tests/test_step_refcounts.py`` checks that, and that the arenas are freed with their
simulator.
"""

import math

from numba import njit

from gyrodemo.law import chain, fused, kernels, task_law

# isort: off
# parts: begin (gyrodemo.law.compose writes the combination's own imports here)
from gyrodemo.ape.quadratic import force
from gyrodemo.gains.constant import gain
from gyrodemo.orientations.none import orientation
from gyrodemo.ape.quadratic import force as orientation_force
from gyrodemo.paths.line import velocity
# parts: end
# isort: on


@njit(cache=True, _nrt=False)  # type: ignore[call-overload]  # (see the module docs)
def task_step(J, x, R, v, v_true, g, law, params, out):
    """One control step: the law's torque for this state, into ``out`` (compose.StepKernel)."""
    kin, vel = (J, x, R), (v, v_true, g)
    dim = task_law.task_begin(kin, vel, law, out)
    W = out[kernels.OUT_W : kernels.OUT_TWIST].reshape((4, 6))
    velocity(params, out[kernels.ST_P : kernels.ST_P + 3], dim, out[kernels.ST_V_BAR :])
    target = out[kernels.ST_TARGET : kernels.ST_TARGET + 3]
    # goal: begin (gyrodemo.law.compose writes a moving goal's attractor call here)
    for i in range(3):
        target[i] = law[kernels.LAW_GOAL + i]
    # goal: end
    for i in range(dim):
        e = target[i] - out[kernels.ST_P + i]
        task_law.place_task_force(law, i, force(e, law[kernels.LAW_K + i], law[kernels.LAW_LAM]), W)
    gamma = law[kernels.LAW_GAMMA]
    s2 = orientation(
        gamma,
        law[kernels.LAW_R_GOAL : kernels.LAW_R_GOAL + 9],
        law[kernels.LAW_AXIS : kernels.LAW_AXIS + 3],
        R,
        out[kernels.ST_OMEGA_BAR : kernels.ST_OMEGA_BAR + 3],
        W[kernels.W_APE_ORIENTATION, 3:6],
    )
    if s2 > 0.0 and gamma > 0.0:  # the orientation APE's shape: U'(s) / (γ s) on its torque
        s = math.sqrt(s2)
        scale = orientation_force(s, gamma, law[kernels.LAW_LAM_O]) / (gamma * s)
        for i in range(3, 6):
            W[kernels.W_APE_ORIENTATION, i] *= scale
    p_dot = out[kernels.ST_P_DOT : kernels.ST_P_DOT + 3]
    k_pg = gain(law[kernels.LAW_K_PG], p_dot, dim, law[kernels.LAW_GAIN : kernels.LAW_GAIN + 4])
    task_law.task_finish(kin, vel, law, out, dim, k_pg)


@njit(cache=True, _nrt=False)  # type: ignore[call-overload]  # (see the module docs)
def advance_step(M, b, g, Jw, x, R, controller, params, work, log, k, t, dt, vmax):
    """One physics step of ``Simulator.advance``; returns max |q̇⁺| (compose.AdvanceKernel)."""
    n = M.shape[0]
    views = fused.controller_views(controller, n), fused.work_views(work, fused.nq_of(work, n), n)
    return physics_step(M, b, g, Jw, x, R, views, params, log, k, t, dt, vmax)


@njit(cache=True, inline="always", _nrt=False)  # type: ignore[call-overload]
def physics_step(M, b, g, Jw, x, R, views, params, log, k, t, dt, vmax):
    """:func:`advance_step` on the arenas' views, taken once.

    The views are ``fused.controller_views`` and ``fused.work_views``: a loop of steps
    makes them before its first step.
    """
    (law, out, J, U, V), w = views
    n = M.shape[0]
    plant, tau_hold, tau, a, v_new, dq = w.plant, w.tau_hold, w.tau, w.a, w.v_new, w.dq
    support, v_before, q_before, state = w.support, w.v_before, w.q_before, w.state
    nq = q_before.shape[0]
    q, v = state[:nq], state[nq:]
    fused.frame_jacobian(Jw, x, support, J)
    task_step(J, x, R, v, v, g, law, params, out)
    for i in range(n):
        tau_hold[i] = out[kernels.OUT_TAU + i]
    gyro = (J, law, out, U, V)
    outs = (tau, a, v_new, dq)
    speed = kernels.implicit_step((M, b, w.A), (tau_hold, v, plant), gyro, outs, dt, w.r)
    if not speed <= vmax:
        return speed  # nothing committed: the state stays the last good one
    if k >= 0:
        o = kernels.OUT_TAU + n
        scalars = w.woodbury[:2]  # (the general step's scratch: free here)
        scalars[0] = out[kernels.ST_POWER]
        scalars[1] = fused.kinetic_energy(M, v)  # M has the model's own armature
        sample = (
            out[o : o + n],
            x,
            R,
            out[kernels.ST_P : kernels.ST_P + 3],
            out[kernels.ST_V_BAR : kernels.ST_V_BAR + 3],
            scalars,
        )
        fused.log_row(log, k, t, (q, v, tau), sample)
    for i in range(nq):
        q_before[i] = q[i]
        if nq == n:
            q[i] += dq[i]  # pinocchio.integrate for one-coordinate joints; others: the caller
    for i in range(n):
        v_before[i] = v[i]
        v[i] = v_new[i]
    return speed


@njit(cache=True, _nrt=False)  # type: ignore[call-overload]  # (see the module docs)
def advance_steps(
    n, arm, b_with_gravity, g_out, M, b, g, Jw, x, R, controller, params, work, log, k, t, dt, vmax
):
    """Take n physics steps of a serial arm in one call; returns (steps, max |q̇⁺|, t).

    Each step: :func:`gyrodemo.law.chain.dynamics` (``arm`` = (joints, tip, scratch)) writes
    M, b (with gravity or not), g (into ``g_out``, when not empty), the joint Jacobians and
    the end effector's x, R, then :func:`advance_step` (compose.StepsKernel). A step whose
    max |q̇⁺| exceeds vmax (or is NaN) is not committed, and the loop stops there; t is
    then that step's start, else the time after the last step.
    """
    joints, tip, scratch = arm
    nv = M.shape[0]
    views = (
        fused.controller_views(controller, nv),
        fused.work_views(work, fused.nq_of(work, nv), nv),
    )
    state = views[1].state
    q, v = state[: state.shape[0] - nv], state[state.shape[0] - nv :]
    outs = (M, b, g_out, Jw, x, R)
    speed = 0.0
    for i in range(n):
        chain.dynamics(joints, tip, q, v, b_with_gravity, outs, scratch)
        speed = physics_step(M, b, g, Jw, x, R, views, params, log, k, t, dt, vmax)
        if not speed <= vmax:
            return i, speed, t
        t += dt
        if k >= 0:
            k += 1
    return n, speed, t
