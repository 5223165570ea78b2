"""Demo files: a tape and a view in a small, versioned JSON file, read as hostile input.

A demo is what a lecturer prepares before class and plays again: the preset scenario by
name with the settings that differ from it, the input tape (:mod:`gyrodemo.tape`) and,
optionally, the camera. Reading one checks everything before anything is built: the size,
the format and version, every type, size and range; the first problem is an
:class:`InvalidDemo` whose message names the key and says what is valid.

The layout (``version`` 1)::

    {"format": "gyrodemo-demo", "version": 1,
     "scenario": "wam7-gyro-axis", "settings": {"k_pg": 40.0},
     "robot": "wam7", "dt_s": 0.001, "steps": 8000,
     "events": [{"step": 0, "kind": "goal", "position": [...], "rotation": [[...]*3],
                 "axis": [...], "theta": 0.0, "anchor": [...], "path_params": [...]},
                {"step": 2400, "kind": "change", "changes": {"k_pg": 80.0}},
                {"step": 5000, "kind": "pause", "paused": true}],
     "view": {"position": [x, y, z], "look_at": [x, y, z]},
     "changed_from_preset": "k_p^g = 40 (preset 30)"}

``changed_from_preset`` (written only when something differs) says in words what the run
changed from its preset (:func:`gyrodemo.preset_changes.tape_changes_line`), for whoever
opens the file; reading ignores it, as ``settings`` and the events are the truth.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np

from gyrodemo.errors import InvalidScenario
from gyrodemo.params import declared
from gyrodemo.preset_changes import tape_changes_line
from gyrodemo.replay import check_tape
from gyrodemo.scenario import scenario, scenario_names, with_changes
from gyrodemo.scenario_fields import Scenario
from gyrodemo.settings_tables import SETTABLE_FIELDS
from gyrodemo.tape import ChangeEvent, Event, GoalEvent, PauseEvent, Tape

FORMAT = "gyrodemo-demo"
VERSION = 1
MAX_BYTES = 1024 * 1024
"""Largest demo file read (a 10-minute run with a drag every 50 ms is about 0.5 MB)."""
MAX_EVENTS = 20_000
MAX_DURATION_S = 600.0
"""Longest run a demo may replay (the scenario's own duration limit)."""
MAX_PATH_PARAMS = 256
MAX_NOTE_CHARS = 4000
"""Longest ``changed_from_preset`` line read."""


class InvalidDemo(ValueError):
    """A demo file that cannot be used; the message says what is wrong and what is valid."""


@dataclasses.dataclass(frozen=True)
class View:
    """Where the camera stood: its position and the point it looked at (m)."""

    position: tuple[float, float, float]
    look_at: tuple[float, float, float]


@dataclasses.dataclass(frozen=True, eq=False)
class Demo:
    """A demo: the tape to play and the view to play it from (None: the app's own)."""

    tape: Tape
    view: View | None = None


def settings_of(sc: Scenario, base: Scenario) -> dict[str, Any]:
    """The settings of ``sc`` that differ from ``base``, as JSON values."""
    out: dict[str, Any] = {}
    for name in (*SETTABLE_FIELDS, *declared()):
        value = sc.value(name)
        if value != base.value(name):
            out[name] = _plain(value)
    return out


def to_json(demo: Demo) -> str:
    """The demo as a version-1 file's text."""
    tape = demo.tape
    data: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "scenario": tape.scenario.name,
        "settings": settings_of(tape.scenario, scenario(tape.scenario.name)),
        "robot": tape.robot,
        "dt_s": tape.dt_s,
        "steps": tape.steps,
        "events": [_event_json(e) for e in tape.events],
    }
    if demo.view is not None:
        data["view"] = {"position": list(demo.view.position), "look_at": list(demo.view.look_at)}
    changed = tape_changes_line(tape)
    if changed:
        data["changed_from_preset"] = changed
    return json.dumps(data, separators=(",", ":"))


def from_json(raw: str | bytes) -> Demo:
    """Read a demo file's text, checking all of it.

    Raises:
        InvalidDemo: Too large, not JSON, another format or version, a missing or unknown
            key, a wrong type, size or range; the message names it.

    """
    if len(raw) > MAX_BYTES:
        raise InvalidDemo(f"a demo file may be at most {MAX_BYTES // 1024} kB, not {len(raw):,} B")
    try:
        data = json.loads(raw)
    except (ValueError, UnicodeDecodeError, RecursionError) as err:
        raise InvalidDemo(f"not a demo file: the JSON does not parse ({err})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InvalidDemo(f'not a demo file: "format" must be "{FORMAT}"')
    if data.get("version") != VERSION:
        raise InvalidDemo(
            f"demo version {data.get('version')!r} is not supported; this gyrodemo reads"
            f" version {VERSION}"
        )
    keys = {"format", "version", "scenario", "settings", "robot", "dt_s", "steps", "events"}
    optional = {"view", "changed_from_preset"}
    unknown = sorted(set(data) - keys - optional)
    if unknown:
        raise InvalidDemo(
            f"unknown key {unknown[0]!r}; valid keys: {', '.join(sorted(keys | optional))}"
        )
    note = data.get("changed_from_preset", "")
    if not isinstance(note, str) or len(note) > MAX_NOTE_CHARS:
        raise InvalidDemo(
            f"changed_from_preset must be a text of at most {MAX_NOTE_CHARS} characters"
        )
    missing = sorted(keys - set(data))
    if missing:
        raise InvalidDemo(f"missing key {missing[0]!r}")
    name = data["scenario"]
    if not isinstance(name, str) or name not in scenario_names():
        raise InvalidDemo(f"scenario must be a preset's name: {', '.join(scenario_names())}")
    settings = _mapping(data["settings"], "settings")
    try:
        sc = with_changes(scenario(name), **settings)
    except InvalidScenario as err:
        raise InvalidDemo(f"settings: {err}") from None
    robot = data["robot"]
    if robot != sc.robot:
        raise InvalidDemo(f"robot must be the scenario's, {sc.robot!r}, not {robot!r}")
    dt_s = _number(data["dt_s"], "dt_s")
    if not math.isclose(dt_s, sc.dt_s, rel_tol=1e-12):
        raise InvalidDemo(f"dt_s must be the scenario's physics step, {sc.dt_s:g}")
    steps = data["steps"]
    if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= 10**9:
        raise InvalidDemo("steps must be a whole number from 1 to 10^9")
    if steps * dt_s > MAX_DURATION_S:
        raise InvalidDemo(
            f"a demo may last at most {MAX_DURATION_S:g} s; this one lasts {steps * dt_s:g} s"
        )
    raw_events = data["events"]
    if not isinstance(raw_events, list) or len(raw_events) > MAX_EVENTS:
        raise InvalidDemo(f"events must be a list of at most {MAX_EVENTS:,} events")
    events: list[Event] = []
    current = sc
    for i, raw_event in enumerate(raw_events):
        event = _event(raw_event, f"events[{i}]")
        if events and event.step < events[-1].step:
            raise InvalidDemo(
                f"events[{i}]: step {event.step} comes before the step of events[{i - 1}]"
            )
        if event.step > steps:
            raise InvalidDemo(f"events[{i}]: step {event.step} is past the demo's {steps} steps")
        if isinstance(event, ChangeEvent):
            try:
                current = with_changes(current, **event.changes)
            except InvalidScenario as err:
                raise InvalidDemo(f"events[{i}].changes: {err}") from None
        events.append(event)
    view = _view(data["view"]) if "view" in data else None
    tape = Tape(sc, robot, dt_s, tuple(events), steps)
    try:
        check_tape(tape)  # well-formed is not enough: every event must fit the arm
    except ValueError as err:
        raise InvalidDemo(str(err)) from None
    return Demo(tape, view)


# ---------------------------------------------------------------------- inside
def _plain(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _event_json(event: Event) -> dict[str, Any]:
    if isinstance(event, GoalEvent):
        return {
            "step": event.step,
            "kind": "goal",
            "position": event.position.tolist(),
            "rotation": event.rotation.tolist(),
            "axis": event.axis.tolist(),
            "theta": event.theta,
            "anchor": event.anchor.tolist(),
            "path_params": event.path_params.tolist(),
        }
    if isinstance(event, ChangeEvent):
        return {"step": event.step, "kind": "change", "changes": _plain(dict(event.changes))}
    return {"step": event.step, "kind": "pause", "paused": event.paused}


def _mapping(value: object, where: str) -> dict[str, Any]:
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise InvalidDemo(f"{where} must be a table of setting names to values")
    return value


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InvalidDemo(f"{where} must be a finite number")
    return float(value)


def _numbers(value: object, where: str, sizes: tuple[int, ...]) -> np.ndarray:
    if not isinstance(value, list) or len(value) not in sizes:
        sizes_text = " or ".join(str(n) for n in sizes)
        raise InvalidDemo(f"{where} must be a list of {sizes_text} numbers")
    return np.array([_number(v, where) for v in value], dtype=float)


def _event(raw: object, where: str) -> Event:
    if not isinstance(raw, dict):
        raise InvalidDemo(f"{where} must be a table with step and kind")
    step = raw.get("step")
    if isinstance(step, bool) or not isinstance(step, int) or step < 0:
        raise InvalidDemo(f"{where}.step must be a whole number >= 0")
    kind = raw.get("kind")
    fields = {
        "goal": {"step", "kind", "position", "rotation", "axis", "theta", "anchor", "path_params"},
        "change": {"step", "kind", "changes"},
        "pause": {"step", "kind", "paused"},
    }
    if kind not in fields:
        raise InvalidDemo(f"{where}.kind must be one of: goal, change, pause")
    if set(raw) != fields[kind]:
        odd = sorted(set(raw) ^ fields[kind])[0]
        raise InvalidDemo(
            f"{where}: a {kind} event has exactly {', '.join(sorted(fields[kind]))} (not {odd!r})"
        )
    if kind == "change":
        return ChangeEvent(step, _mapping(raw["changes"], f"{where}.changes"))
    if kind == "pause":
        if not isinstance(raw["paused"], bool):
            raise InvalidDemo(f"{where}.paused must be true or false")
        return PauseEvent(step, raw["paused"])
    rotation = raw["rotation"]
    if not isinstance(rotation, list) or len(rotation) != 3:
        raise InvalidDemo(f"{where}.rotation must be 3 rows of 3 numbers")
    R = np.array([_numbers(row, f"{where}.rotation", (3,)) for row in rotation])
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise InvalidDemo(f"{where}.rotation must be a rotation matrix")
    params = raw["path_params"]
    if not isinstance(params, list) or len(params) > MAX_PATH_PARAMS:
        raise InvalidDemo(
            f"{where}.path_params must be a list of at most {MAX_PATH_PARAMS} numbers"
        )
    return GoalEvent(
        step,
        _numbers(raw["position"], f"{where}.position", (2, 3)),
        R,
        _numbers(raw["axis"], f"{where}.axis", (3,)),
        _number(raw["theta"], f"{where}.theta"),
        _numbers(raw["anchor"], f"{where}.anchor", (2, 3, 4)),
        np.array([_number(v, f"{where}.path_params") for v in params], dtype=float),
    )


def _view(raw: object) -> View:
    if not isinstance(raw, dict) or set(raw) != {"position", "look_at"}:
        raise InvalidDemo("view must be a table with position and look_at")
    position = _numbers(raw["position"], "view.position", (3,))
    look_at = _numbers(raw["look_at"], "view.look_at", (3,))
    if np.max(np.abs(np.concatenate([position, look_at]))) > 100.0:
        raise InvalidDemo("view: positions must lie within 100 m of the origin")
    p, a = [float(v) for v in position], [float(v) for v in look_at]
    return View((p[0], p[1], p[2]), (a[0], a[1], a[2]))


def save(demo: Demo, path: str) -> None:
    """Write a demo file."""
    with open(path, "w", encoding="utf-8") as f:
        f.write(to_json(demo))


def load(path: str) -> Demo:
    """Read and check a demo file (at most :data:`MAX_BYTES` are read).

    Raises:
        InvalidDemo: See :func:`from_json`; also a file that cannot be read.

    """
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_BYTES + 1)
    except OSError as err:
        raise InvalidDemo(f"cannot read the demo file {path}: {err.strerror}") from None
    return from_json(raw)
