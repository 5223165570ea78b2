"""The path contract: every registered path meets it, whatever module it comes from.

These tests loop over the registry, so a new path is checked by them without a line here:
declared parameters, the law's v̄ against the path's own, no work by its gyroscopic force,
its drawing on its own curve, and its field bringing a point onto the curve.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from tools.marks import slow_but
from tools.settings import with_text

import gyrodemo as gd
from gyrodemo import paths
from gyrodemo.params import Param
from gyrodemo.paths.line import LinePath

KINDS = paths.path_kinds()
STEERING = tuple(k for k in KINDS if paths.path_type(k).steers)


def scenario_with(kind: str, robot: str) -> gd.Scenario:
    base = "circle-3dof" if robot == "planar3" else "wam7-gyro-axis"
    return gd.with_changes(gd.scenario(base), path=kind, k_pg=50.0)


@pytest.mark.parametrize("kind", KINDS)
def test_every_declared_parameter_has_a_valid_default_a_range_and_a_doc(kind: str) -> None:
    for param in paths.path_type(kind).params_declared:
        assert param.low < param.high, param.name
        assert param.doc, param.name
        assert param.check(param.default) == param.default
        assert paths.path_params()[param.name] is param or paths.path_params()[param.name] == param


@pytest.mark.parametrize("robot", ["planar3", "wam7"])
@pytest.mark.parametrize("kind", KINDS)
def test_the_gyroscopic_force_of_every_path_does_no_work(kind: str, robot: str) -> None:
    sc = scenario_with(kind, robot)
    arm = gd.load_robot(robot)
    ctrl = gd.Controller(arm, sc)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = arm.q_home + rng.uniform(-0.6, 0.6, arm.nv)
        v = rng.normal(0.0, 1.0, arm.nv)
        _, terms = ctrl.torque(q, v)
        gyro = terms["gyro_position"] + terms["gyro_orientation"]
        assert abs(gyro @ v) <= 1e-12 * max(1.0, np.linalg.norm(gyro) * np.linalg.norm(v))
        assert abs(ctrl.step.gyro_power) <= 1e-12 * max(1.0, np.linalg.norm(gyro))


@pytest.mark.parametrize("kind", STEERING)
def test_the_law_uses_the_same_desired_velocity_as_the_path_reports(kind: str) -> None:
    sc = scenario_with(kind, "planar3")
    arm = gd.load_robot("planar3")
    ctrl = gd.Controller(arm, sc)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = arm.q_home + rng.uniform(-0.4, 0.4, arm.nv)
        step = ctrl.compute(q, rng.normal(0.0, 0.5, arm.nv))
        dim = ctrl.dim
        assert np.allclose(step.v_bar[:dim], ctrl.path(step.p[:dim]), rtol=0, atol=1e-12)
        assert np.any(step.v_bar[:dim] != 0.0)


@pytest.mark.parametrize("kind", STEERING)
def test_every_path_lies_on_its_own_drawing(kind: str) -> None:
    for robot in ("planar3", "wam7"):
        ctrl = gd.Controller(gd.load_robot(robot), scenario_with(kind, robot))
        pts = ctrl.path.polyline()
        n = 2 if robot == "planar3" else 3
        assert len(pts) >= 2
        assert np.max(ctrl.path.deviation(pts[:, :n])) < 1e-9


@pytest.mark.parametrize("kind", slow_but(STEERING, "line"))
def test_the_field_of_every_path_brings_a_point_onto_it(kind: str) -> None:
    # follow ẋ = v̄(x) from points off the path: the distance to the curve must shrink to
    # almost nothing (the field's convergence, without any arm in the way)
    ctrl = gd.Controller(gd.load_robot("planar3"), scenario_with(kind, "planar3"))
    path = ctrl.path
    curve = path.polyline()
    travel = 0.6 * float(np.sum(np.linalg.norm(np.diff(curve[:, :2], axis=0), axis=1)))
    steps = int(travel / 2e-4)
    rng = np.random.default_rng(11)
    for _ in range(5):
        x = np.asarray(ctrl.anchor[:2]) + rng.uniform(-0.05, 0.05, 2)
        start = float(path.deviation(x[None])[0])
        worst_late = 0.0
        for k in range(steps):
            v = path(x)
            x = x + 2e-4 * v / max(float(np.linalg.norm(v)), 1.0)  # at most 0.2 mm a step
            if k > 0.8 * steps:
                worst_late = max(worst_late, float(path.deviation(x[None])[0]))
        assert worst_late < max(0.1 * start, 1e-3), (kind, start, worst_late)


def test_the_registry_refuses_a_taken_kind_and_a_clashing_parameter() -> None:
    @dataclasses.dataclass
    class Impostor(LinePath):
        kind = "line"

    with pytest.raises(ValueError, match="already registered"):
        paths.register(Impostor)  # type: ignore[arg-type]

    class Clash(LinePath):
        kind = "clash-test"
        params_declared = (Param("rho", 1.0, 0.0, 2.0, "", "a different rho"),)

    with pytest.raises(ValueError, match="rho"):
        paths.register(Clash)  # type: ignore[arg-type]
    assert "clash-test" not in paths.path_kinds()


def test_path_parameters_keep_their_flat_names_everywhere() -> None:
    sc = gd.with_changes(with_text(gd.scenario("line-2dof"), rho="30"), circle_radius=0.25)
    assert sc.value("rho") == 30.0 and sc.value("circle_radius") == 0.25
    assert sc.value("alpha") == paths.path_params()["alpha"].default
    with pytest.raises(gd.InvalidScenario, match=r"rho=-1.0 is out of range; valid range is \[0"):
        gd.with_changes(sc, rho=-1.0)
    with pytest.raises(gd.InvalidScenario, match="unknown scenario field"):
        gd.with_changes(sc, rhoo=1.0)
    with pytest.raises(gd.InvalidScenario, match="path=.*choose one of line, circle"):
        gd.with_changes(sc, path="spiral")
