"""The gyroscopic path-following controller (thesis Table 4.1, signs made right).

    τ = N(q) − ∂Û_p/∂q − ∂Û_o/∂q − C_d q̇ + J_pᵀ F_p^g + J_oᵀ F_o^g

with the potential (APE) forces pulling the end-effector pose to the goal, joint damping,
and gyroscopic forces F^g = k^g ẋ × (v̄ × ẋ) = k^g (v̄ ‖ẋ‖² − ẋ (ẋ·v̄)) that turn the
velocity toward the desired field v̄ while doing no work (q̇ᵀ Jᵀ F^g = ẋᵀ F^g = 0).

The task-space parts are summed into one world-frame wrench W and mapped once by Jᵀ, in
one compiled call (the step kernel of its path and orientation mode, ``gyrodemo.law.compose``), so a
control step costs one Jacobian, one gravity call and that kernel. Its outputs are read
through :class:`ControlStep`. How the settings become the law's numbers is
``gyrodemo.law.control_gains``; the goal and the path, ``gyrodemo.law.control_goal``.
"""

from __future__ import annotations

from collections.abc import Collection

import numpy as np
import pinocchio as pin

from gyrodemo import orientations, params
from gyrodemo.law import compose, fused, kernels
from gyrodemo.law.control_gains import LawGains
from gyrodemo.law.control_goal import GoalPlacement
from gyrodemo.law.control_step import ControlStep, TaskState
from gyrodemo.messages import quote
from gyrodemo.paths.base import Floats
from gyrodemo.robots import Robot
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

LAW_ONLY_SETTINGS = frozenset(
    (
        *("K_p", "lam", "gamma", "C_d", "k_pg", "k_og", "k_jg", "ape", "q_bar"),
        *("gravity_compensation", "k_pg_mode", "orientation_ape", "lam_o"),
        *("obstacle", "k_obs", "obstacle_margin", "k_repel", "repel_margin"),
    )
)
"""Settings that only change numbers in the law, not the path: a change of one of them
leaves the path (and a polyline's active segment) as it is. So do the parameters of the
plug-ins in the law's section (a gain schedule's); see :func:`only_law`."""


def only_law(names: Collection[str]) -> bool:
    """True when every setting in ``names`` changes only the law's numbers."""
    return all(
        n in LAW_ONLY_SETTINGS or (n in params.declared() and params.declared_section(n) == "law")
        for n in names
    )


class Controller(LawGains, GoalPlacement):
    """Torque law for one robot and one scenario; the goal can move online.

    The law's settings are unpacked by :class:`~gyrodemo.law.control_gains.LawGains`, the goal
    and the desired path kept by :class:`~gyrodemo.law.control_goal.GoalPlacement`.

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
        self.aux_data = self.model.createData()
        """A second Pinocchio Data, for queries that must not disturb the law's (diagnostics)."""
        self.frame_id = robot.ee_frame_id
        # live views of the end-effector placement in ``data``: compute reads them without
        # building Python SE3 objects (which cost microseconds a call)
        self._oMf = self.data.oMf[self.frame_id]
        self._x = self._oMf.translation
        self._R = self._oMf.rotation
        self.nv = self.model.nv
        self._gravity_on = robot.has_gravity
        self.scenario = validate(scenario)
        q0 = np.asarray(scenario.q0, dtype=float) if scenario.q0 else robot.q_home.copy()
        if q0.shape != (self.model.nq,):
            raise ValueError(
                f"q0 must have {self.model.nq} entries for {robot.name}, got {q0.size}"
            )
        self.q0 = q0
        pose0 = robot.ee_placement(q0)
        n = self.nv
        self._arena = np.zeros(fused.controller_size(n))
        """law, out, J, U, V in one array, as the batched step reads them."""
        views = fused.controller_views(self._arena, n)
        self._law, self._out, self._J_batched, self._U, self._V = views
        self._J = self._J_batched
        self.step = ControlStep.over(self._out, self.nv, self._x, self._R)
        """The last evaluation of the law (live views; see :class:`ControlStep`)."""
        self._zeros = np.zeros(n)
        self.zeros = self._zeros
        """A zero torque (nv,), never written: g for a law without gravity compensation."""
        self._data_g = self.data.g
        """A view of the gravity torque in ``data`` (each attribute read builds a new one)."""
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
        self._fresh = False
        self._place(goal, R_goal, axis, float(scenario.goal_theta), anchor_q=q0)

    # ------------------------------------------------------------------ set-up
    def set_gains(self, scenario: Scenario, changed: Collection[str] | None = None) -> None:
        """Take every gain and field shape from ``scenario``; keep the goal and anchor.

        Args:
            scenario: The new settings.
            changed: The flat names that differ from the current scenario, already checked
                (``gd.with_changes`` checks them): then ``scenario`` is not validated
                again, and the path is rebuilt only if a path setting changed. None:
                validate everything and rebuild.

        """
        old = self.scenario
        self.scenario = validate(scenario) if changed is None else scenario
        self._apply_gains(scenario)
        angle_before = orientations.orientation_mode(old.orientation).angle_in_task
        if self.mode.angle_in_task != angle_before:
            goal = self.goal
            self._place(goal.position, goal.rotation, goal.axis, goal.theta)
        elif changed is None or not only_law(changed):
            self._build_field()

    # ------------------------------------------------------------------ the law
    def compute(
        self, q: np.ndarray, v: np.ndarray, v_true: np.ndarray | None = None
    ) -> ControlStep:
        """Evaluate the law at (q, v): kinematics, then every term but damping, compiled.

        The simulator's fast path: the inputs are not checked (use :meth:`held_torque` or
        :meth:`torque` for checked evaluations). ``v_true`` (default ``v``) is the real
        velocity, used only for the gyroscopic power. Updates :attr:`last`.

        Returns:
            :attr:`step`, whose arrays now hold this evaluation.

        """
        v_true = v if v_true is None else v_true
        g = self._gravity_or_zeros(q)
        step = self.step
        if self.joint_law:
            self._out[kernels.ST_POWER] = kernels.joint_law(
                v, v_true, self._q_bar, self.k_jg, g, step.tau_gyro, step.tau
            )
            return step
        J = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id, _LWA)
        self._J = J  # self._x, self._R are live views of data.oMf[frame_id], now updated
        self.kernel_module.task_step(
            J, self._x, self._R, v, v_true, g, self._law, self.path.params, self._out
        )
        self._fresh = True
        return step

    @property
    def jacobian(self) -> np.ndarray:
        """The world-aligned frame Jacobian (6, nv) of the last task-law evaluation."""
        return self._J

    @property
    def gyro_power(self) -> float:
        """Gyroscopic power of the last evaluation with the true velocity (W)."""
        return self.step.gyro_power

    @property
    def last(self) -> TaskState | None:
        """Task-space state of the last control step (None before the first)."""
        if not self._fresh:
            return None
        step, dim = self.step, self.dim
        return TaskState(
            self._x.copy(),
            self._R.copy(),
            step.p[:dim].tolist(),
            step.p_dot[:dim].tolist(),
            step.v_bar[:dim].tolist(),
            step.omega.tolist(),
            step.omega_bar.tolist(),
        )

    @last.setter
    def last(self, value: None) -> None:
        self._fresh = value is not None

    def gyro_factors(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """(U, V) with τ_g = U Vᵀ q̇ at the last control step (None if no gyro term).

        τ_g = Jᵀ k (v̄ ẋᵀ − ẋ v̄ᵀ) ẋ = k (g hᵀ − h gᵀ) q̇ with g = Jᵀ v̄, h = Jᵀ ẋ (and the
        same for ω, ω̄ with k_o^g), so A = U Vᵀ is skew-symmetric and of rank ≤ 4. The
        simulator uses it to treat the gyroscopic force implicitly: a skew A can never add
        energy, at any gain. The arrays are internal buffers, overwritten next call.
        """
        if self.joint_law:
            if self.k_jg == 0.0:
                return None
            kernels.joint_gyro_factors(
                np.asarray(v, float), self._q_bar, self.k_jg, self._U, self._V
            )
            return self._U, self._V
        kp = self._law[kernels.LAW_K_PG]
        if not self._fresh or (kp == 0.0 and self.k_og == 0.0):
            return None
        kernels.task_gyro_factors(self._J, self._law, self._out, self._U, self._V)
        return self._U, self._V

    def batched_operands(
        self,
    ) -> tuple[compose.AdvanceKernel, np.ndarray, np.ndarray, np.ndarray, bool]:
        """What the batched physics step reads and writes of the law.

        (the compiled step, the controller's arena, the path's parameters, g, whether g
        must be computed into :attr:`data` first): the step evaluates the law itself from
        what Pinocchio left in :attr:`data` (see
        :meth:`gyrodemo.simulator.Simulator.advance`). The arrays are the controller's
        own; after the steps call :meth:`took_batched_steps`.
        """
        g = self._data_g if self.gravity_compensation else self._zeros
        kernel = self.kernel_module.advance_step
        return kernel, self._arena, self.path.params, g, self.gravity_compensation

    def took_batched_steps(self) -> None:
        """The batched step evaluated the law: :attr:`step`, :attr:`jacobian` are its."""
        self._J = self._J_batched
        self._fresh = True

    def evaluation(self) -> tuple[np.ndarray, bool, np.ndarray, np.ndarray]:
        """A copy of the last evaluation: (law arena, evaluated since reset, x, R)."""
        if self._J is not self._J_batched:  # the general step's Jacobian is Pinocchio's
            self._J_batched[:] = self._J  # own array: the arena keeps a copy of it
        return self._arena.copy(), self._fresh, self._x.copy(), self._R.copy()

    def restore_evaluation(
        self, arena: np.ndarray, fresh: bool, x: np.ndarray, R: np.ndarray
    ) -> None:
        """Put back what :meth:`evaluation` returned (the sampled-data steps reuse it)."""
        self._arena[:] = arena
        self._J = self._J_batched
        self._fresh = bool(fresh)
        self._x[:], self._R[:] = x, R

    def _gravity_or_zeros(self, q: np.ndarray) -> np.ndarray:
        g = self._gravity(q)
        return self._zeros if g is None else g

    def _gravity(self, q: np.ndarray) -> np.ndarray | None:
        if not self.gravity_compensation:
            return None
        return pin.computeGeneralizedGravity(self.model, self.data, q)

    def checked_state(self, q: Floats, v: Floats) -> tuple[np.ndarray, np.ndarray]:
        """``(q, v)`` as float arrays, after checking their shapes and that they are finite.

        One compiled pass over both arrays (``kernels.all_finite``, a fraction of a
        microsecond): the public evaluations of the law call it, the simulator's own step
        does not (its state is checked after every step).

        Args:
            q: Joint configuration (nq,).
            v: Joint velocity (nv,).

        Returns:
            The two float arrays.

        Raises:
            ValueError: Not numbers, the wrong shape, or a NaN or infinite entry; the
                message names the argument and the shape it needs.

        """
        nq, nv = self.model.nq, self.nv
        try:
            q_arr = np.asarray(q, dtype=float)
            v_arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(
                f"q and v must be arrays of {nq} and {nv} finite numbers,"
                f" got q={quote(q)}, v={quote(v)}"
            ) from None
        if q_arr.shape != (nq,):
            raise ValueError(f"q must have shape ({nq},), got {q_arr.shape}")
        if v_arr.shape != (nv,):
            raise ValueError(f"v must have shape ({nv},), got {v_arr.shape}")
        if not kernels.all_finite(q_arr, v_arr):
            bad, arr = ("q", q_arr) if not np.isfinite(q_arr).all() else ("v", v_arr)
            raise ValueError(f"{bad} must be finite (no NaN or inf), got {quote(arr)}")
        return q_arr, v_arr

    def held_torque(
        self, q: np.ndarray, v: np.ndarray, v_true: np.ndarray | None = None
    ) -> np.ndarray:
        """Every term except joint damping, summed: what a control step holds.

        The simulator adds damping itself, implicitly, so that stiff light joints stay
        stable at any damping; :meth:`torque` adds it explicitly. ``v_true`` (default
        ``v``) is the real velocity, used only to report the gyroscopic power.

        Raises:
            ValueError: ``q``, ``v`` or ``v_true`` has the wrong shape or is not finite.

        """
        q, v = self.checked_state(q, v)
        if v_true is not None:
            v_true = self.checked_state(q, v_true)[1]
        return self.compute(q, v, v_true).tau.copy()

    def torque(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Full control torque and each of its terms.

        Like every evaluation of the law, this updates :attr:`last` (and the cached
        Jacobian) to the state given: call it from the thread that steps the simulation.

        Args:
            q: Joint configuration (nq,).
            v: Joint velocity (nv,).

        Returns:
            (tau, terms): tau (nv,) is the sum of ``terms``, a dict with keys
            gravity, ape_position, ape_orientation, damping, gyro_position,
            gyro_orientation and gyro_joint (Appendix A law), each (nv,).

        Raises:
            ValueError: ``q`` or ``v`` has the wrong shape or is not finite.

        """
        q, v = self.checked_state(q, v)
        step = self.compute(q, v)
        g = self._gravity(q)
        terms = {name: np.zeros(self.nv) for name in TERM_NAMES}
        terms["gyro_joint"] = np.zeros(self.nv)
        if g is not None:
            terms["gravity"] = g.copy()
        terms["damping"] = -self.C_d * v
        if self.joint_law:
            terms["gyro_joint"] = step.tau_gyro.copy()
        else:
            Jt = self._J.T
            for name, row in zip(
                ("ape_position", "ape_orientation", "gyro_position", "gyro_orientation"),
                step.wrench,
            ):
                terms[name] = Jt @ row
        tau = sum(terms.values(), np.zeros(self.nv))
        return tau, terms
