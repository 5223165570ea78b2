"""A demo for any arm: a line with the tool held, start, goal and gains derived from the arm.

What ``gyrodemo serve --urdf FILE`` runs when no scenario is given, and what the app offers
for an operator's arm (:mod:`gyrodemo.own_arm`) that no scenario names.
"""

from __future__ import annotations

import dataclasses

import pinocchio as pin

from gyrodemo import arm_goal
from gyrodemo.robots import load_robot
from gyrodemo.scenario import scenario, with_changes
from gyrodemo.scenario_fields import Scenario

DEMO_BASE = "ur5-gyro-axis"
"""The shipped demo an arm of one's own runs by default: a line with the tool held."""
DAMPING_FACTOR = 3.0
"""Scaled damping times this: the presets derived for six arms settle without overshoot."""
STEERING_FACTOR = 3.0
"""Scaled gyroscopic gains times this (the six presets took 2-10)."""


def demo_scenario(robot: str) -> Scenario:
    """A line with the tool held, for ``robot``: its start, its goal, gains scaled to it.

    The shipped :data:`DEMO_BASE` with this arm's home start, derived goal and tool axis,
    and the UR5 demo's gains scaled by the arm's mass and reach
    (:func:`gyrodemo.arm_goal.scaled_gains`).
    """
    arm = load_robot(robot)
    model, frame_id = arm.model, arm.ee_frame_id
    data = model.createData()
    pin.framesForwardKinematics(model, data, arm.q_home)
    axis = data.oMf[frame_id].rotation[:, 2]
    gains = arm_goal.scaled_gains(arm_goal.arm_size(model, arm.q_home, frame_id))
    base = scenario(DEMO_BASE)
    sc = dataclasses.replace(
        base,
        name=f"{robot}-line",
        robot=robot,
        description=f"{robot}: carry the tool held at its start direction along a line",
        title="tool held on a line",
        thesis_ref="",
        notes="Derived from the arm: gyrodemo.arm_demo.demo_scenario.",
    )
    return with_changes(
        sc,
        goal_axis=tuple(float(v) for v in axis),
        K_p=_sig(gains["K_p"]),
        gamma=_sig(gains["gamma"]),
        C_d=_sig(gains["C_d"] * DAMPING_FACTOR),
        k_pg=min(1000.0, _sig(gains["k_pg"] * STEERING_FACTOR)),
        k_og=min(1000.0, _sig(gains["k_og"] * STEERING_FACTOR)),
        duration_s=10.0,
    )


def _sig(value: float) -> float:
    """Three significant digits: the numbers a lecturer reads on the sliders."""
    return float(f"{value:.3g}")
