"""What one evaluation of the control law produced: the public per-step result.

:class:`ControlStep` names the views into the buffers the compiled law writes (no copy,
overwritten by the next step); :class:`TaskState` is a copy of the task-space part.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from gyrodemo.law import kernels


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


@dataclasses.dataclass(frozen=True)
class ControlStep:
    """What one evaluation of the law produced: named views of the controller's buffers.

    The arrays are live: the next evaluation overwrites them (copy what you keep). Task
    vectors are (x, y), (x, y, z) or (x, y, θ), padded with zeros to 3 entries.
    """

    x: np.ndarray
    """End-effector position, world frame (3,)."""
    R: np.ndarray
    """End-effector rotation (3, 3)."""
    tau: np.ndarray
    """The held torque: every term but joint damping (nv,). Without the gravity
    compensation g(q) after unlogged batched steps, where it cancels against the plant's
    gravity and is not computed (``Simulator.tau_hold`` adds it back)."""
    tau_gyro: np.ndarray
    """Its gyroscopic part (nv,), which does no work."""
    p: np.ndarray
    """Task point (3,)."""
    p_dot: np.ndarray
    """Task velocity (3,)."""
    v_bar: np.ndarray
    """Desired task velocity v̄(p) (3,)."""
    omega: np.ndarray
    """End-effector angular velocity, world frame (3,)."""
    omega_bar: np.ndarray
    """Desired angular velocity ω̄ (3,)."""
    wrench: np.ndarray
    """(4, 6): APE position, APE orientation, gyro position, gyro orientation, each
    (force, torque) in the world frame."""
    gyro_power_view: np.ndarray = dataclasses.field(repr=False)
    """:attr:`gyro_power` as a live view (1,), for readers that poll it every step."""
    _state: np.ndarray = dataclasses.field(repr=False)

    @property
    def gyro_power(self) -> float:
        """Power of the gyroscopic torque with the true velocity (W): zero up to rounding."""
        return float(self._state[kernels.ST_POWER])

    @classmethod
    def over(cls, out: np.ndarray, nv: int, x: np.ndarray, R: np.ndarray) -> ControlStep:
        """Views into a task-law ``out`` buffer of length ``kernels.out_size(nv)``.

        ``x`` and ``R`` are the live views of the end-effector placement the law reads.
        """
        st = out[: kernels.ST_SIZE]

        def three(at: int) -> np.ndarray:
            return st[at : at + 3]

        return cls(
            x=x,
            R=R,
            tau=out[kernels.OUT_TAU : kernels.OUT_TAU + nv],
            tau_gyro=out[kernels.OUT_TAU + nv : kernels.OUT_TAU + 2 * nv],
            p=three(kernels.ST_P),
            p_dot=three(kernels.ST_P_DOT),
            v_bar=three(kernels.ST_V_BAR),
            omega=three(kernels.ST_OMEGA),
            omega_bar=three(kernels.ST_OMEGA_BAR),
            wrench=out[kernels.OUT_W : kernels.OUT_TWIST].reshape(4, 6),
            gyro_power_view=st[kernels.ST_POWER : kernels.ST_POWER + 1],
            _state=st,
        )
