"""The gyroscopic path-following controller (thesis Table 4.1, signs made right).

    τ = N(q) − ∂Û_p/∂q − ∂Û_o/∂q − C_d q̇ + J_pᵀ F_p^g + J_oᵀ F_o^g

with the potential (APE) forces pulling the end-effector pose to the goal, joint damping,
and gyroscopic forces F^g = k^g ẋ × (v̄ × ẋ) = k^g (v̄ ‖ẋ‖² − ẋ (ẋ·v̄)) that turn the
velocity toward the desired field v̄ while doing no work (q̇ᵀ Jᵀ F^g = ẋᵀ F^g = 0).

The task-space parts are summed into one world-frame wrench W and mapped once by Jᵀ, so
a control step costs one Jacobian, one gravity call and a few dozen float operations.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from gyrodemo.fields import CircleField, LineField, circle_through
from gyrodemo.robots import Robot
from gyrodemo.rotations import desired_angular_velocity, orientation_error
from gyrodemo.scenario import Scenario, validate

TERM_NAMES = (
    "gravity",
    "ape_position",
    "ape_orientation",
    "damping",
    "gyro_position",
    "gyro_orientation",
)
"""Keys of the ``terms`` dict returned by :meth:`Controller.torque` (plus ``gyro_joint``)."""

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def per_axis(value: float | Sequence[float], n: int, name: str) -> np.ndarray:
    """Broadcast a scalar gain, or check a per-axis tuple has ``n`` entries."""
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(n, float(arr[0]))
    if arr.size != n:
        raise ValueError(f"{name} needs 1 or {n} entries, got {arr.size}")
    return arr.copy()


class TaskState(NamedTuple):
    """Task-space state at the last control step (world frame)."""

    x: np.ndarray
    """End-effector position (3,)."""
    R: np.ndarray
    """End-effector rotation (3, 3)."""
    p: list[float]
    """Task point: (x, y), (x, y, z) or (x, y, θ)."""
    p_dot: list[float]
    """Task velocity."""
    v_bar: list[float]
    """Desired task velocity."""
    omega: list[float]
    """Angular velocity (world frame)."""
    omega_bar: list[float]
    """Desired angular velocity."""


class Controller:
    """Torque law for one robot and one scenario; the goal can move online.

    Args:
        robot: The arm.
        scenario: Law, gains and goal (validated here).

    Example:
        >>> ctrl = Controller(load_robot("planar2"), scenario("line-2dof"))
        >>> tau, terms = ctrl.torque(q, v)
    """

    def __init__(self, robot: Robot, scenario: Scenario):
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        self.frame_id = robot.ee_frame_id
        self.nv = self.model.nv
        self._gravity_on = robot.has_gravity
        self.scenario = validate(scenario)
        q0 = np.asarray(scenario.q0, dtype=float) if scenario.q0 else robot.q_home.copy()
        if q0.shape != (self.model.nq,):
            raise ValueError(f"q0 must have {self.model.nq} entries for {robot.name}, got {q0.size}")
        self.q0 = q0
        pose0 = robot.ee_placement(q0)
        self._apply_gains(scenario)
        goal = np.asarray(scenario.goal_position, dtype=float)
        if goal.size == 0:
            goal = robot.default_goal.copy()
        R_goal = (
            np.asarray(scenario.goal_rotation, dtype=float)
            if scenario.goal_rotation is not None
            else pose0.rotation.copy()
        )
        axis = scenario.goal_axis if scenario.goal_axis is not None else (0.0, 0.0, 1.0)
        self.set_goal(goal, R_goal, axis, anchor_q=q0, theta=scenario.goal_theta)
        self.last: TaskState | None = None

    # ------------------------------------------------------------------ set-up
    def _apply_gains(self, sc: Scenario) -> None:
        robot, nv = self.robot, self.nv
        self.planar_pose = robot.planar and sc.orientation == "planar"
        if sc.orientation == "planar" and not robot.planar:
            raise ValueError("orientation='planar' needs a planar arm (planar2, planar3)")
        if robot.planar and sc.orientation in ("full", "axis"):
            raise ValueError("planar arms take orientation 'none' or 'planar'")
        self.dim = 3 if (self.planar_pose or not robot.planar) else 2
        self.K = per_axis(sc.K_p, self.dim, "K_p").tolist()
        self.C_d = per_axis(sc.C_d, nv, "C_d")
        self.logcosh = sc.ape == "logcosh"
        self.lam = float(sc.lam)
        self.gamma = float(sc.gamma)
        self.k_pg = float(sc.k_pg)
        self.k_og = float(sc.k_og) if sc.orientation in ("full", "axis") else 0.0
        self.orientation = sc.orientation
        self.joint_law = sc.law == "joint"
        self.k_jg = float(sc.k_jg)
        self.q_bar = per_axis(sc.q_bar or (1.0,) * nv, nv, "q_bar").tolist()
        self.gravity_compensation = sc.gravity_compensation and self._gravity_on

    def set_gains(self, scenario: Scenario) -> None:
        """Take every gain and field shape from ``scenario``; keep the goal and anchor."""
        old = self.scenario
        self.scenario = validate(scenario)
        self._apply_gains(scenario)
        if (scenario.orientation == "planar") != (old.orientation == "planar"):
            self.set_goal(self.goal_position, self.R_goal, self.goal_axis, anchor_p=None)
        else:
            self._build_field(self._anchor)

    def task_point(self, x: Sequence[float], R: np.ndarray | Sequence[Sequence[float]]) -> list[float]:
        """Task coordinates of a pose: (x, y), (x, y, z) or (x, y, θ)."""
        if self.planar_pose:
            return [float(x[0]), float(x[1]), self._theta(R)]
        return [float(c) for c in x[: self.dim]]

    def _theta(self, R) -> float:
        theta = math.atan2(R[1][0], R[0][0])
        # unwrap near the goal so that θ̄ − θ is the short way round
        ref = getattr(self, "goal_theta", 0.0)
        return ref + (theta - ref + math.pi) % (2.0 * math.pi) - math.pi

    def set_goal(
        self,
        position: Sequence[float],
        rotation: np.ndarray | None = None,
        axis: Sequence[float] | None = None,
        *,
        anchor_q: np.ndarray | None = None,
        anchor_p: Sequence[float] | None = None,
        theta: float | None = None,
    ) -> None:
        """Move the goal and re-anchor the desired path at the current end effector.

        Args:
            position: Goal position (2 entries for planar arms, else 3).
            rotation: Goal rotation matrix (full orientation mode); None keeps the old one.
            axis: Goal direction of the EEF z axis (one-axis mode); None keeps the old one.
            anchor_q: Configuration whose EEF position starts the new line.
            anchor_p: Task point that starts the new line (overrides ``anchor_q``);
                with neither, the line starts at the last controlled EEF position.
            theta: Goal θ for the planar pose task; None keeps the old one.

        Raises:
            ValueError: Wrong sizes or non-finite numbers (the old goal is kept).
        """
        pos = np.asarray(position, dtype=float).ravel()
        want = 2 if self.robot.planar else 3
        if pos.size != want or not np.all(np.isfinite(pos)):
            raise ValueError(f"goal position must be {want} finite numbers, got {position!r}")
        R_new = getattr(self, "R_goal", np.eye(3)) if rotation is None else np.asarray(rotation, float)
        if R_new.shape != (3, 3) or not np.all(np.isfinite(R_new)):
            raise ValueError("goal rotation must be a finite 3x3 matrix")
        u, _, vt = np.linalg.svd(R_new)
        R_new = u @ vt  # project to SO(3) so drift or rounding never breaks the APE
        if np.linalg.det(R_new) < 0:
            raise ValueError("goal rotation must be a rotation (det = +1)")
        ax = getattr(self, "goal_axis", np.array([0.0, 0.0, 1.0])) if axis is None else axis
        ax = np.asarray(ax, dtype=float)
        n = float(np.linalg.norm(ax))
        if ax.shape != (3,) or not math.isfinite(n) or n < 1e-9:
            raise ValueError("goal axis must be a non-zero finite 3-vector")
        if theta is not None and not math.isfinite(float(theta)):
            raise ValueError("goal theta must be finite")
        self.goal_position = pos
        self.R_goal = R_new
        self.R_goal_rows = R_new.tolist()
        self.goal_axis = ax / n
        self.goal_axis_list = self.goal_axis.tolist()
        if theta is not None:
            self.goal_theta = float(theta)
        self.goal_task = pos.tolist() + ([self.goal_theta] if self.planar_pose else [])
        if anchor_p is None:
            if anchor_q is not None:
                pose = self.robot.ee_placement(anchor_q)
                anchor_p = self.task_point(pose.translation, pose.rotation)
            elif getattr(self, "last", None) is not None:
                anchor_p = self.task_point(self.last.x, self.last.R)
            else:
                pose = self.robot.ee_placement(self.q0)
                anchor_p = self.task_point(pose.translation, pose.rotation)
        self._anchor = [float(a) for a in anchor_p]
        self._build_field(self._anchor)

    def _build_field(self, anchor: list[float]) -> None:
        sc = self.scenario
        self._anchor = anchor
        if sc.path == "circle":
            if sc.circle_center is not None:
                center = list(sc.circle_center)
                if len(center) < len(anchor):
                    center += list(anchor[len(center):])
            else:
                center = circle_through(anchor, self.goal_task, sc.circle_radius, sc.beta)
            self.field: LineField | CircleField | None = CircleField(
                center[: self.dim], sc.circle_radius, sc.alpha, sc.beta,
                sc.circle_stretch, sc.circle_angle_rad,
            )
        elif sc.path == "line":
            self.field = LineField(anchor, self.goal_task, sc.rho)
        else:
            self.field = None

    @property
    def anchor(self) -> list[float]:
        """Start point of the current desired path (task coordinates)."""
        return list(self._anchor)

    # ------------------------------------------------------------------ the law
    def _wrenches(self, q: np.ndarray, v: np.ndarray):
        """Kinematics plus the four task-space wrench parts, on floats.

        Returns (J, ape_p, ape_o, gyro_p, gyro_o), each wrench a 6-list (force, torque)
        in the LOCAL_WORLD_ALIGNED frame.
        """
        J = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, _LWA)
        oMf = self.data.oMf[self.frame_id]
        x = oMf.translation
        R = oMf.rotation
        Rl = R.tolist()
        tw = (J @ v).tolist()
        xl = x.tolist()
        ape_p = [0.0] * 6
        ape_o = [0.0] * 6
        gyro_p = [0.0] * 6
        gyro_o = [0.0] * 6
        omega = tw[3:6]
        omega_bar = [0.0, 0.0, 0.0]
        if self.planar_pose:
            p = [xl[0], xl[1], self._theta(Rl)]
            pd = [tw[0], tw[1], tw[5]]
            rows = (0, 1, 5)
        else:
            p = xl[: self.dim]
            pd = tw[: self.dim]
            rows = (0, 1, 2)[: self.dim]
        # potential (APE) force: −∂Û_p/∂x = K (x̄ − x)  or  K tanh(λ (x̄ − x))
        K, goal = self.K, self.goal_task
        if self.logcosh:
            lam = self.lam
            f = [k * math.tanh(lam * (g - c)) for k, g, c in zip(K, goal, p)]
        else:
            f = [k * (g - c) for k, g, c in zip(K, goal, p)]
        if self.planar_pose:
            ape_p[0], ape_p[1], ape_o[5] = f
        else:
            for i, fi in zip(rows, f):
                ape_p[i] = fi
        # gyroscopic force: k (v̄ ‖ẋ‖² − ẋ (ẋ·v̄)) = k ẋ × (v̄ × ẋ), zero power
        field = self.field
        vb = field(p) if field is not None else [0.0] * len(p)
        if self.k_pg != 0.0 and field is not None:
            s2 = sum(c * c for c in pd)
            dot = sum(c * b for c, b in zip(pd, vb))
            k = self.k_pg
            for i, b, c in zip(rows, vb, pd):
                gyro_p[i] = k * (b * s2 - c * dot)
        # orientation APE and gyroscopic torque
        if self.orientation == "full":
            e = orientation_error(Rl, self.R_goal_rows)
            g = self.gamma
            ape_o[3], ape_o[4], ape_o[5] = g * e[0], g * e[1], g * e[2]
            omega_bar = desired_angular_velocity(Rl, self.R_goal_rows)
        elif self.orientation == "axis":
            a = (Rl[0][2], Rl[1][2], Rl[2][2])
            ab = self.goal_axis_list
            e = [a[1] * ab[2] - a[2] * ab[1], a[2] * ab[0] - a[0] * ab[2], a[0] * ab[1] - a[1] * ab[0]]
            g = self.gamma
            ape_o[3], ape_o[4], ape_o[5] = g * e[0], g * e[1], g * e[2]
            omega_bar = e
        if self.k_og != 0.0:
            s2 = omega[0] ** 2 + omega[1] ** 2 + omega[2] ** 2
            dot = omega[0] * omega_bar[0] + omega[1] * omega_bar[1] + omega[2] * omega_bar[2]
            k = self.k_og
            for i in range(3):
                gyro_o[3 + i] = k * (omega_bar[i] * s2 - omega[i] * dot)
        self.last = TaskState(x.copy(), R.copy(), p, pd, vb, omega, omega_bar)
        self._J, self._gyro_p, self._gyro_o = J, gyro_p, gyro_o
        return J, ape_p, ape_o, gyro_p, gyro_o

    def gyro_matrix(self, v: np.ndarray) -> np.ndarray | None:
        """Skew-symmetric A with τ_g = A q̇ at the last control step (None if no gyro term).

        τ_g = Jᵀ k (v̄ ẋᵀ − ẋ v̄ᵀ) ẋ = k (g hᵀ − h gᵀ) q̇ with g = Jᵀ v̄, h = Jᵀ ẋ (and the
        same for ω with k_o^g). The simulator uses A to treat the gyroscopic force
        implicitly: being skew, A can never add energy, at any gain.
        """
        if self.joint_law:
            if self.k_jg == 0.0:
                return None
            g = np.array(self.q_bar)
            h = np.asarray(v, dtype=float)
            return self.k_jg * (np.outer(g, h) - np.outer(h, g))
        last = self.last
        if last is None or (self.k_pg == 0.0 and self.k_og == 0.0):
            return None
        rows = (0, 1, 5) if self.planar_pose else (0, 1, 2)[: self.dim]
        Y = np.zeros((6, 4))
        for r, b, c in zip(rows, last.v_bar, last.p_dot):
            Y[r, 0] = b
            Y[r, 1] = c
        Y[3:6, 2] = last.omega_bar
        Y[3:6, 3] = last.omega
        GH = self._J.T @ Y
        kp, ko = self.k_pg if self.field is not None else 0.0, self.k_og
        g, h, go, ho = GH[:, 0], GH[:, 1], GH[:, 2], GH[:, 3]
        return kp * (np.outer(g, h) - np.outer(h, g)) + ko * (np.outer(go, ho) - np.outer(ho, go))

    def _gravity(self, q: np.ndarray) -> np.ndarray | None:
        if not self.gravity_compensation:
            return None
        return pin.computeGeneralizedGravity(self.model, self.data, q)

    def _joint_gyro(self, v: np.ndarray) -> np.ndarray:
        # Appendix A: τ = k_g (q̄ q̇ᵀ − q̇ q̄ᵀ) q̇ = k_g (q̄ ‖q̇‖² − q̇ (q̇·q̄))
        vl = v.tolist()
        s2 = sum(c * c for c in vl)
        dot = sum(c * b for c, b in zip(vl, self.q_bar))
        k = self.k_jg
        return np.array([k * (b * s2 - c * dot) for b, c in zip(self.q_bar, vl)])

    def held_torque(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Every term except joint damping, summed: what a control step holds.

        The simulator adds damping itself, implicitly, so that stiff light joints stay
        stable at any damping; :meth:`torque` adds it explicitly.
        """
        if self.joint_law:
            pin.framesForwardKinematics(self.model, self.data, q)
            tau = self._joint_gyro(v)
            g = self._gravity(q)
            return tau if g is None else tau + g
        J, ape_p, ape_o, gyro_p, gyro_o = self._wrenches(q, v)
        w = [a + b + c + d for a, b, c, d in zip(ape_p, ape_o, gyro_p, gyro_o)]
        tau = J.T @ np.array(w)
        g = self._gravity(q)
        return tau if g is None else tau + g

    def torque(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Full control torque and each of its terms.

        Args:
            q: Joint configuration (nq,).
            v: Joint velocity (nv,).

        Returns:
            (tau, terms): tau (nv,) is the sum of ``terms``, a dict with keys
            gravity, ape_position, ape_orientation, damping, gyro_position,
            gyro_orientation and gyro_joint (Appendix A law), each (nv,).
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        zero = np.zeros(self.nv)
        g = self._gravity(q)
        terms = {name: zero.copy() for name in TERM_NAMES}
        terms["gyro_joint"] = zero.copy()
        terms["gravity"] = zero.copy() if g is None else g.copy()
        terms["damping"] = -self.C_d * v
        if self.joint_law:
            terms["gyro_joint"] = self._joint_gyro(v)
        else:
            J, ape_p, ape_o, gyro_p, gyro_o = self._wrenches(q, v)
            Jt = J.T
            terms["ape_position"] = Jt @ np.array(ape_p)
            terms["ape_orientation"] = Jt @ np.array(ape_o)
            terms["gyro_position"] = Jt @ np.array(gyro_p)
            terms["gyro_orientation"] = Jt @ np.array(gyro_o)
        tau = sum(terms.values(), zero.copy())
        return tau, terms

    def task_forces(self, q: np.ndarray, v: np.ndarray) -> dict[str, np.ndarray]:
        """World-frame 3-vectors at the end effector, for drawing arrows.

        Keys: velocity (ẋ), v_bar (desired velocity), ape (APE force), gyro (gyroscopic
        force) and damping (the EEF force whose Jᵀ-image best matches −C_d q̇, least squares).
        Planar arms get z = 0; the θ part of the planar pose task is left out.
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        out: dict[str, np.ndarray] = {}
        J, ape_p, _, gyro_p, _ = self._wrenches(q, v)
        last = self.last
        pad = [0.0] * (3 - min(3, len(last.p_dot)))
        out["velocity"] = (J[:3] @ v).copy()
        vb = list(last.v_bar[:3]) if self.dim != 3 or not self.planar_pose else list(last.v_bar[:2])
        out["v_bar"] = np.array((vb + pad + [0.0])[:3])
        out["ape"] = np.array(ape_p[:3])
        out["gyro"] = np.array(gyro_p[:3])
        Jp = J[:3]
        out["damping"] = np.linalg.lstsq(Jp.T, -self.C_d * v, rcond=None)[0]
        return out

    # ------------------------------------------------------------------ potentials
    def ape_potentials(self, x: np.ndarray, R: np.ndarray) -> tuple[float, float]:
        """(Û_p, Û_o) of an end-effector pose: the artificial potential energies (J)."""
        p = self.task_point(x, R)
        e = [g - c for g, c in zip(self.goal_task, p)]
        if self.logcosh:
            terms = [k / self.lam * _log_cosh(self.lam * ei) for k, ei in zip(self.K, e)]
        else:
            terms = [0.5 * k * ei * ei for k, ei in zip(self.K, e)]
        if self.planar_pose:
            return float(terms[0] + terms[1]), float(terms[2])
        u_p = float(sum(terms))
        if self.orientation == "full":
            # Û_o = ½ tr(K_o (I − R̄ᵀR)), K_o = γ I
            u_o = 0.5 * self.gamma * (3.0 - float(np.trace(self.R_goal.T @ R)))
        elif self.orientation == "axis":
            # Û_o = γ (1 − āᵀa): the potential whose force is γ J_oᵀ (a × ā), eq. 4.12
            u_o = self.gamma * (1.0 - float(self.goal_axis @ R[:, 2]))
        else:
            u_o = 0.0
        return u_p, u_o

    def potential(self, q: np.ndarray) -> float:
        """Û(q) = Û_p + Û_o at a configuration (J)."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        oMf = self.data.oMf[self.frame_id]
        return sum(self.ape_potentials(oMf.translation, oMf.rotation))


def _log_cosh(z: float) -> float:
    a = abs(z)
    return a + math.log1p(math.exp(-2.0 * a)) - math.log(2.0)
