"""The rigid-body algorithms of a serial arm, compiled with the law: one call for n steps.

Every arm gyrodemo ships is a chain of one-axis joints (revolute or prismatic), each the
child of the one before. For such a chain one pass out and one pass back give everything
the batched physics step reads of Pinocchio's ``Data`` after ``crba`` (world convention),
``nonLinearEffects``, ``computeGeneralizedGravity`` and ``updateFramePlacement``: the mass
matrix M (with the armature), the nonlinear effects b = C(q, q̇) q̇ (+ g(q)), the gravity
torque g, the joint Jacobians as spatial velocities at the world origin (``Data.J``) and
the end effector's placement. :func:`dynamics` computes them; a step kernel's
``advance_steps`` calls it and the law in one compiled loop, so n steps cross from Python
once instead of five times a step. Pinocchio stays the model's source (:func:`chain_of`
reads its tables) and the oracle: ``tests/test_chain.py`` holds the two equal to 1e-12 on
random states of every shipped arm.

All quantities are in world coordinates at the world origin (Featherstone's notation):
a motion is (linear, angular), a force (force, moment); body i's spatial inertia is kept
as its mass m, first moment h = m c and rotational inertia about the origin I_O, which add
when bodies are lumped (the composite inertias of the backward pass).

- out, for each joint: its placement ``oMi = oMp · jMi · X(q_i)``, its axis
  S_i = (p_i × w_i, w_i) (revolute, w_i the world axis) or (w_i, 0) (prismatic), the body's
  velocity v_i = v_p + S_i q̇_i and bias acceleration a_i = a_p + v_i × S_i q̇_i from
  a_0 = −gravity (or 0 when b leaves gravity out), and its force
  f_i = I_i a_i + v_i ×* I_i v_i;
- back: f_p += f_i, b_i = S_iᵀ f_i; the composite inertia I^c_i = Σ_{j≥i} I_j,
  M_ji = S_jᵀ I^c_i S_i for j ≤ i (mirrored), and g_i = S_iᵀ I^c_i (−gravity, 0).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from numba import njit

from gyrodemo.law.layout import SIZE, offsets
from gyrodemo.law.numba_cache import drop_if_stale

drop_if_stale(Path(__file__).parent, ("chain",))

Arr = np.ndarray

JOINT = offsets(
    (
        ("prismatic", 1),  # 1.0 for a prismatic joint, 0.0 for a revolute one
        ("axis", 3),  # the unit axis in the joint's frame
        ("rotation", 9),  # jMi: the joint's frame in its parent's at q = 0, by rows
        ("translation", 3),
        ("mass", 1),
        ("lever", 3),  # the centre of mass in the joint's frame
        ("inertia", 9),  # the rotational inertia about the centre of mass, by rows
        ("armature", 1),
    )
)
"""One row of the joint table (:func:`chain_of`), by field."""

TIP = offsets(
    (
        ("joint", 1),  # the row of the joint the end-effector frame hangs from, −1: the world
        ("rotation", 9),  # the frame in that joint's frame, by rows
        ("translation", 3),
        ("gravity", 3),  # the model's gravity (linear), m/s²
    )
)
"""The end-effector frame and gravity (:func:`chain_of`), by field."""

SCRATCH = offsets(
    (
        ("rotation", 9),  # oMi, by rows
        ("position", 3),
        ("axis", 6),  # S_i in the world, (linear, angular)
        ("force", 6),  # f_i of the body alone
        ("inertia", 10),  # m, h (3), I_O (xx, xy, xz, yy, yz, zz) of the body alone
    )
)
"""One row of :func:`dynamics`' scratch per joint after a row for the world, by field."""

_P, _AX, _JR, _JT = JOINT["prismatic"], JOINT["axis"], JOINT["rotation"], JOINT["translation"]
_MASS, _LEVER, _INERTIA, _ARM = JOINT["mass"], JOINT["lever"], JOINT["inertia"], JOINT["armature"]
_TJ, _TR, _TT, _TG = TIP["joint"], TIP["rotation"], TIP["translation"], TIP["gravity"]
_SR, _SP, _SS = SCRATCH["rotation"], SCRATCH["position"], SCRATCH["axis"]
_SF, _SI = SCRATCH["force"], SCRATCH["inertia"]

_REVOLUTE = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0)}
_REVOLUTE["JointModelRZ"] = (0.0, 0.0, 1.0)
_PRISMATIC = {"JointModelPX": (1.0, 0.0, 0.0), "JointModelPY": (0.0, 1.0, 0.0)}
_PRISMATIC["JointModelPZ"] = (0.0, 0.0, 1.0)


def _joint_axis(joint: pin.JointModel) -> tuple[bool, np.ndarray] | None:
    """(prismatic, unit axis) of a one-axis joint, None for any other kind."""
    kind = joint.shortname()
    if kind in _REVOLUTE:
        return False, np.array(_REVOLUTE[kind])
    if kind in _PRISMATIC:
        return True, np.array(_PRISMATIC[kind])
    if kind in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        axis = np.asarray(joint.extract().axis, dtype=float)
        if abs(float(np.linalg.norm(axis)) - 1.0) > 1e-12:
            return None  # Pinocchio moves by |axis| q along it: not a one-axis joint's motion
        return kind.startswith("JointModelP"), axis
    return None


def chain_of(model: pin.Model, frame_id: int) -> tuple[Arr, Arr] | None:
    """The joint table and the tip of a serial arm, or None when the arm is not one.

    Args:
        model: The arm's Pinocchio model.
        frame_id: The end-effector frame.

    Returns:
        ``(joints, tip)``: ``joints`` (nv, ``JOINT[SIZE]``) one row per joint in order,
        ``tip`` (``TIP[SIZE]``); None unless every joint has one axis (revolute or
        prismatic, one coordinate, a unit axis) and is the child of the joint before it.

    """
    n = model.nv
    if model.nq != n or model.njoints != n + 1:
        return None
    joints = np.zeros((n, JOINT[SIZE]))
    for i in range(1, model.njoints):
        kind = _joint_axis(model.joints[i])
        if kind is None or model.parents[i] != i - 1 or model.joints[i].idx_v != i - 1:
            return None
        row = joints[i - 1]
        row[_P] = 1.0 if kind[0] else 0.0
        row[_AX : _AX + 3] = kind[1]
        placement = model.jointPlacements[i]
        row[_JR : _JR + 9] = placement.rotation.ravel()
        row[_JT : _JT + 3] = placement.translation
        inertia = model.inertias[i]
        row[_MASS] = inertia.mass
        row[_LEVER : _LEVER + 3] = inertia.lever
        row[_INERTIA : _INERTIA + 9] = np.asarray(inertia.inertia).ravel()
        row[_ARM] = model.armature[i - 1]
    frame = model.frames[frame_id]
    tip = np.zeros(TIP[SIZE])
    tip[_TJ] = frame.parentJoint - 1
    tip[_TR : _TR + 9] = frame.placement.rotation.ravel()
    tip[_TT : _TT + 3] = frame.placement.translation
    tip[_TG : _TG + 3] = model.gravity.linear
    return joints, tip


def scratch_of(joints: Arr) -> Arr:
    """The scratch :func:`dynamics` needs for this joint table: a row for the world first."""
    scratch = np.zeros((joints.shape[0] + 1, SCRATCH[SIZE]))
    scratch[0, _SR : _SR + 9] = np.eye(3).ravel()  # the world: identity at the origin
    return scratch


@njit(cache=True, inline="always")
def _cross(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, inline="always")
def _inertia_times(c, v0, v1, v2, w0, w1, w2):
    """I (v, ω) for a spatial inertia c = (m, h, I_O's upper triangle).

    That is (m v + ω × h, h × v + I_O ω).
    """
    mass, h0, h1, h2 = c[0], c[1], c[2], c[3]
    x0, x1, x2 = _cross(w0, w1, w2, h0, h1, h2)
    y0, y1, y2 = _cross(h0, h1, h2, v0, v1, v2)
    return (
        mass * v0 + x0,
        mass * v1 + x1,
        mass * v2 + x2,
        y0 + c[4] * w0 + c[5] * w1 + c[6] * w2,
        y1 + c[5] * w0 + c[7] * w1 + c[8] * w2,
        y2 + c[6] * w0 + c[8] * w1 + c[9] * w2,
    )


@njit(cache=True)
def dynamics(
    joints: Arr,
    tip: Arr,
    q: Arr,
    v: Arr,
    gravity_in_b: bool,
    outs: tuple[Arr, Arr, Arr, Arr, Arr, Arr],
    scratch: Arr,
) -> None:
    """M, b, g, the joint Jacobians and the tip's placement of a serial arm at (q, q̇).

    Args:
        joints: The joint table (:func:`chain_of`).
        tip: The end-effector frame and gravity (:func:`chain_of`).
        q: Joint coordinates (nv).
        v: Joint velocities (nv).
        gravity_in_b: True: b = C(q, q̇) q̇ + g(q), as ``nonLinearEffects``; False: b
            leaves gravity out (the arm without gravity).
        outs: ``(M (nv, nv), b (nv), g (nv) or an empty array for none, J (6, nv), x (3),
            R (3, 3))``, written in place; M whole (both triangles).
        scratch: :func:`scratch_of` this table.

    """
    M, b, g, Jw, x, R = outs
    n = joints.shape[0]
    gx, gy, gz = tip[_TG], tip[_TG + 1], tip[_TG + 2]
    # the parent's placement, velocity and bias acceleration, carried out along the chain
    p00, p01, p02, p10, p11, p12, p20, p21, p22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    pp0 = pp1 = pp2 = 0.0
    v0 = v1 = v2 = v3 = v4 = v5 = 0.0
    a0 = a1 = a2 = a3 = a4 = a5 = 0.0
    if gravity_in_b:  # gravity as the world's upward acceleration
        a0, a1, a2 = -gx, -gy, -gz
    for i in range(n):
        row, s = joints[i], scratch[i + 1]
        # A = P · jR, the joint's frame before its own motion; o = p + P · jp
        j00, j01, j02 = row[_JR], row[_JR + 1], row[_JR + 2]
        j10, j11, j12 = row[_JR + 3], row[_JR + 4], row[_JR + 5]
        j20, j21, j22 = row[_JR + 6], row[_JR + 7], row[_JR + 8]
        A00 = p00 * j00 + p01 * j10 + p02 * j20
        A01 = p00 * j01 + p01 * j11 + p02 * j21
        A02 = p00 * j02 + p01 * j12 + p02 * j22
        A10 = p10 * j00 + p11 * j10 + p12 * j20
        A11 = p10 * j01 + p11 * j11 + p12 * j21
        A12 = p10 * j02 + p11 * j12 + p12 * j22
        A20 = p20 * j00 + p21 * j10 + p22 * j20
        A21 = p20 * j01 + p21 * j11 + p22 * j21
        A22 = p20 * j02 + p21 * j12 + p22 * j22
        t0, t1, t2 = row[_JT], row[_JT + 1], row[_JT + 2]
        o0 = pp0 + p00 * t0 + p01 * t1 + p02 * t2
        o1 = pp1 + p10 * t0 + p11 * t1 + p12 * t2
        o2 = pp2 + p20 * t0 + p21 * t1 + p22 * t2
        e0, e1, e2 = row[_AX], row[_AX + 1], row[_AX + 2]
        w0 = A00 * e0 + A01 * e1 + A02 * e2  # the axis in the world
        w1 = A10 * e0 + A11 * e1 + A12 * e2
        w2 = A20 * e0 + A21 * e1 + A22 * e2
        qi = q[i]
        if row[_P] > 0.0:  # prismatic: slide along the axis
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = (
                A00,
                A01,
                A02,
                A10,
                A11,
                A12,
                A20,
                A21,
                A22,
            )
            o0 += w0 * qi
            o1 += w1 * qi
            o2 += w2 * qi
            s0, s1, s2, s3, s4, s5 = w0, w1, w2, 0.0, 0.0, 0.0
        else:  # revolute: oR = A · exp([e] q) (Rodrigues); S = (o × w, w)
            sn, cs = np.sin(qi), np.cos(qi)
            k = 1.0 - cs
            E00, E11, E22 = cs + k * e0 * e0, cs + k * e1 * e1, cs + k * e2 * e2
            E01, E10 = k * e0 * e1 - sn * e2, k * e0 * e1 + sn * e2
            E02, E20 = k * e0 * e2 + sn * e1, k * e0 * e2 - sn * e1
            E12, E21 = k * e1 * e2 - sn * e0, k * e1 * e2 + sn * e0
            r00 = A00 * E00 + A01 * E10 + A02 * E20
            r01 = A00 * E01 + A01 * E11 + A02 * E21
            r02 = A00 * E02 + A01 * E12 + A02 * E22
            r10 = A10 * E00 + A11 * E10 + A12 * E20
            r11 = A10 * E01 + A11 * E11 + A12 * E21
            r12 = A10 * E02 + A11 * E12 + A12 * E22
            r20 = A20 * E00 + A21 * E10 + A22 * E20
            r21 = A20 * E01 + A21 * E11 + A22 * E21
            r22 = A20 * E02 + A21 * E12 + A22 * E22
            s0, s1, s2 = _cross(o0, o1, o2, w0, w1, w2)
            s3, s4, s5 = w0, w1, w2
        s[_SR], s[_SR + 1], s[_SR + 2] = r00, r01, r02
        s[_SR + 3], s[_SR + 4], s[_SR + 5] = r10, r11, r12
        s[_SR + 6], s[_SR + 7], s[_SR + 8] = r20, r21, r22
        s[_SP], s[_SP + 1], s[_SP + 2] = o0, o1, o2
        s[_SS], s[_SS + 1], s[_SS + 2] = s0, s1, s2
        s[_SS + 3], s[_SS + 4], s[_SS + 5] = s3, s4, s5
        Jw[0, i], Jw[1, i], Jw[2, i] = s0, s1, s2
        Jw[3, i], Jw[4, i], Jw[5, i] = s3, s4, s5
        # velocity and bias acceleration: v += S q̇, a += v × (S q̇)
        qd = v[i]
        m0, m1, m2, m3, m4, m5 = s0 * qd, s1 * qd, s2 * qd, s3 * qd, s4 * qd, s5 * qd
        v0, v1, v2, v3, v4, v5 = v0 + m0, v1 + m1, v2 + m2, v3 + m3, v4 + m4, v5 + m5
        c0, c1, c2 = _cross(v3, v4, v5, m0, m1, m2)
        d0, d1, d2 = _cross(v0, v1, v2, m3, m4, m5)
        f0, f1, f2 = _cross(v3, v4, v5, m3, m4, m5)
        a0, a1, a2 = a0 + c0 + d0, a1 + c1 + d1, a2 + c2 + d2
        a3, a4, a5 = a3 + f0, a4 + f1, a5 + f2
        # the body's inertia in the world at the origin: m, h = m c, I_O = R I_c Rᵀ + m([c]ᵀ[c])
        mass = row[_MASS]
        l0, l1, l2 = row[_LEVER], row[_LEVER + 1], row[_LEVER + 2]
        c0 = o0 + r00 * l0 + r01 * l1 + r02 * l2
        c1 = o1 + r10 * l0 + r11 * l1 + r12 * l2
        c2 = o2 + r20 * l0 + r21 * l1 + r22 * l2
        Ic = row[_INERTIA : _INERTIA + 9]
        b00 = r00 * Ic[0] + r01 * Ic[3] + r02 * Ic[6]
        b01 = r00 * Ic[1] + r01 * Ic[4] + r02 * Ic[7]
        b02 = r00 * Ic[2] + r01 * Ic[5] + r02 * Ic[8]
        b10 = r10 * Ic[0] + r11 * Ic[3] + r12 * Ic[6]
        b11 = r10 * Ic[1] + r11 * Ic[4] + r12 * Ic[7]
        b12 = r10 * Ic[2] + r11 * Ic[5] + r12 * Ic[8]
        b20 = r20 * Ic[0] + r21 * Ic[3] + r22 * Ic[6]
        b21 = r20 * Ic[1] + r21 * Ic[4] + r22 * Ic[7]
        b22 = r20 * Ic[2] + r21 * Ic[5] + r22 * Ic[8]
        mc0, mc1, mc2 = mass * c0, mass * c1, mass * c2
        cc = c0 * c0 + c1 * c1 + c2 * c2
        body = s[_SI : _SI + 10]
        body[0], body[1], body[2], body[3] = mass, mc0, mc1, mc2
        body[4] = b00 * r00 + b01 * r01 + b02 * r02 + mass * cc - mc0 * c0
        body[5] = b00 * r10 + b01 * r11 + b02 * r12 - mc0 * c1
        body[6] = b00 * r20 + b01 * r21 + b02 * r22 - mc0 * c2
        body[7] = b10 * r10 + b11 * r11 + b12 * r12 + mass * cc - mc1 * c1
        body[8] = b10 * r20 + b11 * r21 + b12 * r22 - mc1 * c2
        body[9] = b20 * r20 + b21 * r21 + b22 * r22 + mass * cc - mc2 * c2
        # f = I a + v ×* (I v), v ×* (f, n) = (ω × f, ω × n + v × f)
        h0, h1, h2, h3, h4, h5 = _inertia_times(body, v0, v1, v2, v3, v4, v5)
        f0, f1, f2, f3, f4, f5 = _inertia_times(body, a0, a1, a2, a3, a4, a5)
        u0, u1, u2 = _cross(v3, v4, v5, h0, h1, h2)
        y0, y1, y2 = _cross(v3, v4, v5, h3, h4, h5)
        z0, z1, z2 = _cross(v0, v1, v2, h0, h1, h2)
        s[_SF], s[_SF + 1], s[_SF + 2] = f0 + u0, f1 + u1, f2 + u2
        s[_SF + 3], s[_SF + 4], s[_SF + 5] = f3 + y0 + z0, f4 + y1 + z1, f5 + y2 + z2
        p00, p01, p02, p10, p11, p12, p20, p21, p22 = r00, r01, r02, r10, r11, r12, r20, r21, r22
        pp0, pp1, pp2 = o0, o1, o2
    # back: the forces and the composite inertia of the bodies from i out; b, M's column, g
    F = scratch[0, _SF : _SF + 6]  # (the world's row is free for them)
    C = scratch[0, _SI : _SI + 10]
    F[:] = 0.0
    C[:] = 0.0
    for i in range(n - 1, -1, -1):
        s = scratch[i + 1]
        for r in range(6):
            F[r] += s[_SF + r]
        for r in range(10):
            C[r] += s[_SI + r]
        s0, s1, s2, s3, s4, s5 = s[_SS], s[_SS + 1], s[_SS + 2], s[_SS + 3], s[_SS + 4], s[_SS + 5]
        b[i] = s0 * F[0] + s1 * F[1] + s2 * F[2] + s3 * F[3] + s4 * F[4] + s5 * F[5]
        k0, k1, k2, k3, k4, k5 = _inertia_times(C, s0, s1, s2, s3, s4, s5)
        for j in range(i + 1):
            Sj = scratch[j + 1]
            val = Sj[_SS] * k0 + Sj[_SS + 1] * k1 + Sj[_SS + 2] * k2
            val += Sj[_SS + 3] * k3 + Sj[_SS + 4] * k4 + Sj[_SS + 5] * k5
            M[j, i] = val
            M[i, j] = val
        M[i, i] += joints[i, _ARM]
        if g.shape[0]:  # g = Sᵀ I^c (−gravity, 0) = −m S_lin · gravity + S_ang · (h × −gravity)
            t0, t1, t2 = _cross(C[1], C[2], C[3], -gx, -gy, -gz)
            g[i] = -C[0] * (s0 * gx + s1 * gy + s2 * gz) + s3 * t0 + s4 * t1 + s5 * t2
    # the tip: oMf = oMi · fMi (the world's row when the frame hangs from the world)
    t = scratch[int(tip[_TJ]) + 1]
    for r in range(3):
        x[r] = t[_SP + r]
        for c in range(3):
            x[r] += t[_SR + 3 * r + c] * tip[_TT + c]
            R[r, c] = (
                t[_SR + 3 * r] * tip[_TR + c]
                + t[_SR + 3 * r + 1] * tip[_TR + 3 + c]
                + t[_SR + 3 * r + 2] * tip[_TR + 6 + c]
            )
