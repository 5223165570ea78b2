"""Writing: the strokes path's field, its waypoint switching, the work it does, the headline."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import gyrodemo as gd
from gyrodemo import font
from gyrodemo.law import diagnostics
from gyrodemo.paths._strokes_field import advance, attractor
from gyrodemo.paths.strokes import MAX_ARC_DEG, StrokesPath, _split, plane_axes


def word(text: str = "hello", planar: bool = True, goal=(0.35, 0.35), anchor=None) -> StrokesPath:
    values = {"text": text, "x_height": 0.05, "stroke_rho": 300.0, "waypoint_radius": 0.01}
    anchor = goal if anchor is None else anchor
    return StrokesPath.build(values, anchor, goal, planar=planar)


def test_the_word_ends_at_the_goal_and_lies_in_its_plane() -> None:
    flat = word("hello", planar=True, anchor=(0.1, 0.2))
    assert np.allclose(flat.segments[-1][3], [0.35, 0.35])
    assert not flat.segments[0][1]  # the approach from the anchor is a pen-up move
    assert np.allclose(flat.segments[0][2], [0.1, 0.2])
    goal = np.array([-0.1, 0.36, -0.35])
    wall = word("hello", planar=False, goal=tuple(goal), anchor=tuple(goal))
    _, _, normal = plane_axes(goal, planar=False)
    points = wall.polyline()
    assert np.allclose((points - goal) @ normal, 0.0, atol=1e-12)  # one vertical plane
    assert abs(normal[2]) < 1e-12 and normal @ goal > 0.0  # read from beyond, facing the base
    assert np.ptp(points[:, 2]) == pytest.approx(0.10, abs=1e-9)  # ascenders: 10 cm
    for kind, _, start, end, center, sweep in wall.segments:
        if kind == "arc":
            assert abs(math.degrees(sweep)) <= MAX_ARC_DEG + 1e-9
            assert np.linalg.norm(start - center) == pytest.approx(np.linalg.norm(end - center))


@pytest.mark.parametrize("planar", [True, False])
def test_the_field_runs_along_each_segment_and_turns_back_toward_it(planar: bool) -> None:
    goal = (0.35, 0.35) if planar else (-0.1, 0.36, -0.35)
    path = word("hello", planar=planar, goal=goal)
    rng = np.random.default_rng(2)
    for index, (kind, *_) in enumerate(path.segments):
        params = path.params.copy()
        params[2] = index  # make it the active segment
        point = path._sample(index, 5)[2]  # mid-segment, on it
        v = _field(params, point)
        assert np.linalg.norm(v) == pytest.approx(1.0, abs=1e-9)
        tangent = path._sample(index, 401)
        along = tangent[201] - tangent[199]
        assert v @ along / np.linalg.norm(along) == pytest.approx(1.0, abs=1e-4), kind
        offset = rng.normal(size=len(point))
        offset *= 0.004 / np.linalg.norm(offset)
        before = path.segment_deviation(point + offset, index)[0]
        after = path.segment_deviation(
            point + offset + 1e-5 * _field(params, point + offset), index
        )[0]
        assert after < before  # off the segment, the field leads back to it


def _field(params: np.ndarray, point: np.ndarray) -> np.ndarray:
    from gyrodemo.paths._strokes_field import velocity

    p, out = np.zeros(3), np.zeros(3)
    p[: len(point)] = point
    velocity(params.copy(), p, len(point), out)
    return out[: len(point)]


def test_the_goal_steps_on_when_reached_or_passed_and_never_back() -> None:
    path = word("l", planar=True, anchor=(0.2, 0.2))  # approach, then one stroke down
    params = path.params.copy()
    (_, _, a0, top, _, _), (_, _, _, bottom, _, _) = path.segments
    p = np.zeros(3)
    target = np.zeros(3)
    p[:2] = a0
    assert advance(params, p, 2) == 0
    attractor(params, np.zeros(3), 2, target)
    assert np.allclose(target[:2], top)  # the APE pulls to the stem's top first
    # the approach ends in a reversal onto the stroke: no early switch, only at the top
    p[:2] = top + 0.002 * (a0 - top) / np.linalg.norm(a0 - top)
    assert advance(params, p, 2) == 0
    p[:2] = top + 0.001 * (top - a0) / np.linalg.norm(top - a0)  # just past it
    assert advance(params, p, 2) == 1
    attractor(params, np.zeros(3), 2, target)
    assert np.allclose(target[:2], bottom)
    p[:2] = a0  # back where it started: the path does not go back
    assert advance(params, p, 2) == 1


def test_the_gyroscopic_force_of_writing_does_no_work_and_the_ape_is_its_potential() -> None:
    robot = gd.load_robot("wam7", ee_frame="pen")  # write's end point: the pen's tip
    ctrl = gd.Controller(robot, gd.scenario("write"))
    rng = np.random.default_rng(5)
    model, data = robot.model, robot.model.createData()
    for _ in range(20):
        q = pin.randomConfiguration(model, -np.pi * np.ones(7), np.pi * np.ones(7))
        v = rng.normal(size=7)
        _, terms = ctrl.torque(q, v)
        gyro = terms["gyro_position"]
        assert np.linalg.norm(gyro) > 1e-6
        assert abs(v @ gyro) <= 1e-12 * np.linalg.norm(gyro) * np.linalg.norm(v)

        def potential(qq: np.ndarray) -> float:
            pin.framesForwardKinematics(model, data, qq)
            pose = data.oMf[ctrl.frame_id]
            return diagnostics.ape_potentials(ctrl, pose.translation, pose.rotation)[0]

        grad = np.array(
            [
                (
                    potential(pin.integrate(model, q, 1e-6 * e))
                    - potential(pin.integrate(model, q, -1e-6 * e))
                )
                / 2e-6
                for e in np.eye(7)
            ]
        )
        assert np.allclose(terms["ape_position"], -grad, atol=1e-6, rtol=1e-5)


def test_between_waypoints_the_energy_only_falls_and_each_switch_is_booked() -> None:
    res = gd.simulate(gd.scenario("write"))
    robot = gd.load_robot("wam7", ee_frame=res.scenario.ee_frame)
    ctrl = gd.Controller(robot, res.scenario)
    active = ctrl.path.active_series(res.p)
    switched = np.nonzero(np.diff(active))[0] + 1
    assert len(switched) == len(ctrl.path.segments) - 1  # every waypoint, in order
    assert np.all(np.diff(active) >= 0)
    steps = np.diff(res.energy_j)
    between = np.ones(len(steps), dtype=bool)
    between[switched - 1] = False
    assert np.max(steps[between]) < 1e-9  # damping takes, the gyroscopic force is free
    assert np.all(np.abs(res.gyro_power_w) < 1e-9)
    assert res.metrics["switch_work_j"] > 0.0  # the switches give the energy to write with
    assert res.metrics["energy_increase_j"] < 1e-9


@pytest.mark.slow
def test_hello_in_under_ten_seconds_within_a_centimetre_and_better_than_without_gyro() -> None:
    write, twin = gd.simulate(gd.scenario("write")), gd.simulate(gd.scenario("write-kg0"))
    m, m0 = write.metrics, twin.metrics
    assert m["time_s"] <= 10.0
    assert m["max_contour_error_m"] <= 0.01
    assert m["ink_coverage"] > 0.9 and m0["ink_coverage"] < 0.5
    assert m["rms_contour_error_m"] < 0.5 * m0["rms_contour_error_m"]


def test_the_planar_arm_writes_too() -> None:
    m = gd.simulate(gd.scenario("write-planar")).metrics
    assert m["waypoints_reached"] == 1.0 and m["ink_coverage"] > 0.8
    assert m["max_contour_error_m"] < 0.025


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("Hello", "cannot take"),
        ("", "1 to 12 characters"),
        ("   ", "not only spaces"),
        ("a" * 13, "got 13 characters"),
        ("x" * 10**6, "got 1000000 characters"),
        (5, "must be 1 to 12 characters"),
        (b"hello", "must be 1 to 12 characters"),
    ],
)
def test_a_text_the_font_cannot_write_is_refused_naming_what_is_valid(text, message) -> None:
    with pytest.raises(gd.InvalidScenario, match=message) as err:
        gd.with_changes(gd.scenario("write"), text=text)
    assert "text" in str(err.value) and len(str(err.value)) < 300


def test_text_is_set_from_the_command_line_and_changes_the_word() -> None:
    from gyrodemo.settings_text import parse_value

    sc = gd.with_changes(gd.scenario("write"), text=parse_value("text", "gyro"))
    assert sc.value("text") == "gyro"
    path = gd.Controller(gd.load_robot("wam7", ee_frame=sc.ee_frame), sc).path
    assert isinstance(path, StrokesPath)
    inked = sum(1 for _, ink, *_ in path.segments if ink)
    expected = sum(len(_split(s)) for c in "gyro" for s in font.GLYPHS[c].segments if s.ink)
    assert inked == expected
