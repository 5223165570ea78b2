"""Demo files: a saved tape plays back the same run; a bad file is refused with a reason."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_replay import drive

import gyrodemo as gd
from gyrodemo import demo_file
from gyrodemo.demo_file import Demo, InvalidDemo, View


@pytest.fixture(scope="module")
def saved():
    sc = gd.with_changes(gd.scenario("wam7-gyro-axis"), k_pg=40.0)
    robot = gd.load_robot(sc.robot)
    tape, _ = drive(sc, robot)
    text = demo_file.to_json(Demo(tape, View((1.0, -1.0, 0.8), (0.0, 0.0, 0.3))))
    return robot, tape, text


def test_a_saved_demo_replays_the_same_run(saved, tmp_path):
    robot, tape, text = saved
    path = tmp_path / "demo.json"
    path.write_text(text)
    demo = demo_file.load(str(path))
    assert demo.tape.scenario == tape.scenario and demo.tape.steps == tape.steps
    assert demo.view == View((1.0, -1.0, 0.8), (0.0, 0.0, 0.3))
    a, b = gd.replay(tape, robot=robot), gd.replay(demo.tape, robot=robot)
    np.testing.assert_array_equal(a.q, b.q)  # JSON keeps every bit of a float
    assert len(text) < 20_000  # a few events: a small file


def broken(text: str, **edits) -> str:
    data = json.loads(text)
    for key, value in edits.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    return json.dumps(data)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda t: t[: len(t) // 2], "does not parse"),
        (lambda t: broken(t, version=2), "version 2 is not supported"),
        (lambda t: broken(t, format="other"), '"format" must be'),
        (lambda t: " " * (demo_file.MAX_BYTES + 1), "at most 1024 kB"),
        (lambda t: broken(t, steps="many"), "steps must be a whole number"),
        (lambda t: broken(t, steps=10**9), "at most 600 s"),
        (lambda t: broken(t, scenario="../../etc/passwd"), "scenario must be a preset"),
        (lambda t: broken(t, settings={"k_pg": "lots"}), "settings:"),
        (lambda t: broken(t, settings={"no_such": 1}), "unknown scenario field"),
        (lambda t: broken(t, robot="panda"), "robot must be the scenario's"),
        (lambda t: broken(t, dt_s=0.5), "dt_s must be the scenario's"),
        (lambda t: broken(t, events=None), "missing key 'events'"),
        (lambda t: broken(t, extra=1), "unknown key 'extra'"),
        (lambda t: broken(t, events=[{"step": 0, "kind": "jump"}]), "kind must be one of"),
        (lambda t: broken(t, events=[{"step": -1, "kind": "pause", "paused": True}]), "step must"),
        (
            lambda t: broken(t, events=[{"step": 5, "kind": "change", "changes": {"K_p": -3}}]),
            "events[0].changes",
        ),
        (
            lambda t: broken(
                t,
                events=[
                    json.loads(t)["events"][0] | {"rotation": [[2, 0, 0], [0, 1, 0], [0, 0, 1]]}
                ],
            ),
            "rotation must be a rotation",
        ),
        (
            lambda t: broken(t, events=[json.loads(t)["events"][0] | {"position": [0, "x", 0]}]),
            "position must be a finite number",
        ),
        (lambda t: broken(t, view={"position": [1e9, 0, 0], "look_at": [0, 0, 0]}), "within 100 m"),
        (
            lambda t: broken(t, events=json.loads(t)["events"][::-1]),
            "comes before",
        ),
        (lambda t: broken(t, steps=0), "steps must be a whole number from 1"),
        (lambda t: broken(t, steps=10**400), "steps must be a whole number from 1"),
        (lambda t: "[" * 100_000 + "]" * 100_000, "does not parse"),
        # well-formed, but not for this arm: refused before anything plays
        (
            lambda t: broken(
                t,
                events=[
                    (e := json.loads(t)["events"][0]) | {"path_params": [*e["path_params"], 0.0]}
                ],
            ),
            "events[0] does not fit wam7",
        ),
        (
            lambda t: broken(t, events=[json.loads(t)["events"][0] | {"position": [0.1, 0.2]}]),
            "events[0] does not fit wam7",
        ),
        (
            lambda t: broken(t, events=[json.loads(t)["events"][0] | {"position": [1e6, 0, 0]}]),
            "over 10 m away",
        ),
        (
            lambda t: broken(t, events=[json.loads(t)["events"][0] | {"axis": [0, 0, 0]}]),
            "events[0] does not fit wam7",
        ),
    ],
)
def test_a_bad_demo_file_is_refused_with_a_reason(saved, make, message):
    _, _, text = saved
    with pytest.raises(InvalidDemo) as err:
        demo_file.from_json(make(text))
    assert message in str(err.value)
