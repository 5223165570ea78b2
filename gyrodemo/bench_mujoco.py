"""The same law on MuJoCo, for ``gyrodemo bench``'s ``mujoco_same_law_us`` (optional).

MuJoCo (``pip install "gyrodemo[bench]"``) loads the robot's own URDF with its visual and
collision geometry removed, joint limits and contacts off, the damping C_d as joint
damping treated implicitly (the ``implicitfast`` integrator), gravity cancelled by
MuJoCo's gravity compensation, and a 1 ms step. Between ``mj_step1`` and ``mj_step2``
gyrodemo's compiled task law (the controller's own step kernel, the same APE, orientation
and gyroscopic terms) runs from Python on MuJoCo's Jacobian and placement of the end
effector, and its torque is applied as a generalised force.

Unlike gyrodemo's step, which treats the gyroscopic force implicitly, MuJoCo applies it
explicitly: at 1 ms the WAM's light wrist makes that diverge after a fraction of a second
(:func:`diverges_at`), so the time is taken over the first 0.6 s of the run.
"""

from __future__ import annotations

import statistics
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from gyrodemo.law import kernels
from gyrodemo.law.control import Controller
from gyrodemo.law.control_gains import per_axis
from gyrodemo.robots import Robot
from gyrodemo.scenario_fields import Scenario

TIMED_S = 0.6
"""Simulated seconds each timing covers, from the start (before the explicit force diverges)."""


def available() -> bool:
    """True when MuJoCo can be imported."""
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return True


class MujocoSameLaw:
    """A scenario's arm and law on MuJoCo, steppable.

    Args:
        robot: The arm (its ``urdf_path`` is loaded).
        scenario: Gains, goal and start, as for :class:`gyrodemo.simulator.Simulator`.

    """

    def __init__(self, robot: Robot, scenario: Scenario):
        import mujoco

        self._mj = mujoco
        self.model = _load(robot)
        model = self.model
        nv = robot.model.nv
        if model.nv != nv:
            raise ValueError(f"MuJoCo sees {model.nv} joints in {robot.urdf_path}, gyrodemo {nv}")
        model.jnt_limited[:] = 0
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        model.opt.integrator = int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)
        model.opt.timestep = float(scenario.dt_s)
        law = scenario.law_settings
        model.dof_damping[:] = per_axis(law.C_d, nv, "C_d") + per_axis(
            scenario.plant_settings.viscous, nv, "viscous"
        )
        model.dof_frictionloss[:] = 0.0
        model.dof_armature[:] = robot.model.armature
        self.data = mujoco.MjData(model)
        self.body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.ee_frame)
        if self.body < 0:
            raise ValueError(f"MuJoCo has no body {robot.ee_frame!r} (the end effector)")
        self.controller = Controller(robot, scenario)
        self._J = np.zeros((6, nv))
        self.reset()

    def reset(self) -> None:
        """Back to the scenario's start at rest."""
        self._mj.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self.controller.q0
        self._mj.mj_forward(self.model, self.data)

    def run(self, steps: int) -> float:
        """Take ``steps`` steps; returns the wall time per step (µs)."""
        mj, model, data, ctrl = self._mj, self.model, self.data, self.controller
        J = self._J
        jacp, jacr = J[:3], J[3:]
        x, R = data.xpos[self.body], data.xmat[self.body].reshape(3, 3)
        v, applied = data.qvel, data.qfrc_applied
        nv = v.shape[0]
        out = ctrl._out
        tau = out[kernels.OUT_TAU : kernels.OUT_TAU + nv]
        law, params, zeros, task_step = (
            ctrl._law,
            ctrl.path.params,
            np.zeros(nv),
            ctrl.kernel_module.task_step,
        )
        step1, step2, jac, body = mj.mj_step1, mj.mj_step2, mj.mj_jacBody, self.body
        t0 = time.perf_counter()
        for _ in range(steps):
            step1(model, data)
            jac(model, data, jacp, jacr, body)
            task_step(J, x, R, v, v, zeros, law, params, out)
            np.copyto(applied, tau)
            step2(model, data)
        return (time.perf_counter() - t0) / steps * 1e6

    def speed(self) -> float:
        """The largest joint speed now, max |q̇| (NaN if not finite)."""
        v = self.data.qvel
        return float(np.max(np.abs(v))) if np.all(np.isfinite(v)) else float("nan")


def same_law_us(robot: Robot, scenario: Scenario, repeats: int = 5) -> dict[str, Any]:
    """Median µs per step over the first :data:`TIMED_S` s, and when the run diverges."""
    import mujoco

    sim = MujocoSameLaw(robot, scenario)
    steps = max(1, int(round(TIMED_S / scenario.dt_s)))
    times = []
    warnings: list[str] = []
    previous = mujoco.get_mju_user_warning()
    # MuJoCo's own handler prints and appends to MUJOCO_LOG.TXT in the working directory
    mujoco.set_mju_user_warning(warnings.append)
    try:
        for _ in range(repeats):
            sim.reset()
            times.append(sim.run(steps))
        diverged = diverges_at(sim, scenario)
    finally:
        mujoco.set_mju_user_warning(previous)
    return {
        "mujoco_same_law_us": round(statistics.median(times), 2),
        "mujoco_timed_s": TIMED_S,
        "mujoco_diverges_at_s": diverged,
    }


def diverges_at(sim: MujocoSameLaw, scenario: Scenario, horizon_s: float = 5.0) -> float | None:
    """When the MuJoCo run's joint speed first passes 100 rad/s (s), or None within horizon_s."""
    sim.reset()
    dt = scenario.dt_s
    chunk = max(1, int(round(0.01 / dt)))
    for i in range(int(round(horizon_s / dt)) // chunk):
        sim.run(chunk)
        speed = sim.speed()
        if not speed <= 100.0:
            return round((i + 1) * chunk * dt, 3)
    return None


def _load(robot: Robot) -> Any:
    """MuJoCo's model of the robot's URDF: inertias only, fixed links kept as bodies.

    Joints gyrodemo locked (a gripper's fingers) become fixed, so both see the same arm.
    """
    import mujoco

    tree = ET.parse(robot.urdf_path)
    root = tree.getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    moving = {robot.model.names[j] for j in range(1, robot.model.njoints)}
    for joint in root.iter("joint"):
        if joint.get("type") != "fixed" and joint.get("name") not in moving:
            joint.set("type", "fixed")
    for extension in root.findall("mujoco"):
        root.remove(extension)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", fusestatic="false", discardvisual="true")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "robot.urdf"
        tree.write(path)
        spec = mujoco.MjSpec.from_file(str(path))
    for body in spec.bodies:
        body.gravcomp = 1.0  # before compiling: MuJoCo counts the compensated bodies then
    return spec.compile()
