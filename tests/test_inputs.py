"""Bad input to the library and the command line: one clear error each, never a traceback.

Every error names the field or option, says what is valid, and quotes at most about 40
characters of the bad value.
"""

from __future__ import annotations

import dataclasses
import importlib
import socket
from pathlib import Path

import numpy as np
import pytest
from tools.settings import with_text

import gyrodemo as gd
from gyrodemo.cli import main
from gyrodemo.cli.serve import check_bind
from gyrodemo.law import diagnostics

simulation = importlib.import_module("gyrodemo.simulation")

# ---------------------------------------------------------------------------- --set values

BAD_SETS = [
    ("duration_s=none", "duration_s"),
    ("duration_s=", "duration_s"),
    ("K_p=abc", "K_p"),
    ("K_p=none", "K_p"),
    ("C_d=1,,2", "C_d"),
    ("C_d=,", "C_d"),
    ("C_d=1,2,3", "C_d"),
    ("orientation=5", "orientation"),
    ("k_pg=nan", "k_pg"),
    ("k_pg=1e400", "k_pg"),
    ("k_pg=1,2", "k_pg"),
    ("k_pg=none", "k_pg"),
    ("encoder_bits=none", "encoder_bits"),
    ("encoder_bits=1.5", "encoder_bits"),
    ("seed=none", "seed"),
    ("seed=-1", "seed"),
    ("goal_theta=none", "goal_theta"),
    ("goal_theta=1,2", "goal_theta"),
    ("goal_tolerance_m=none", "goal_tolerance_m"),
    ("goal_rotation=1,2,3", "goal_rotation"),
    ("goal_axis=1", "goal_axis"),
    ("goal_position=1", "goal_position"),
    ("circle_center=1", "circle_center"),
    ("circle_stretch=none", "circle_stretch"),
    ("q0=1,2,3", "q0"),
    ("gravity_compensation=maybe", "gravity_compensation"),
]


@pytest.mark.parametrize(("change", "field"), BAD_SETS)
def test_bad_set_value_is_one_line_exit_2(
    change: str, field: str, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = "circle-3dof" if field == "circle_center" else "line-2dof"
    assert main(["run", scenario, "--set", "duration_s=0.01", "--set", change]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gyrodemo: error: ") and err.count("\n") == 1, err
    assert field in err


def test_set_value_quotes_at_most_40_characters(capsys: pytest.CaptureFixture[str]) -> None:
    junk = "x" * 10_000
    for change in (f"K_p={junk}", f"orientation={junk}", f"{junk}=1", junk):
        assert main(["run", "line-2dof", "--set", change]) == 2
        err = capsys.readouterr().err
        assert "x" * 41 not in err and err.count("\n") == 1, err[:200]


def test_set_rotation_takes_nine_numbers_by_rows() -> None:
    sc = with_text(gd.scenario("wam7-gyro-full"), goal_rotation="0,-1,0, 1,0,0, 0,0,1")
    assert sc.goal_rotation == ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))


def test_set_none_restores_a_vector_default() -> None:
    sc = with_text(gd.scenario("line-2dof"), q0="none", goal_position="none")
    assert sc.q0 == () and sc.goal_position == ()


def test_singular_goal_rotation_is_refused() -> None:
    sc = with_text(gd.scenario("wam7-gyro-full"), goal_rotation="0,0,0,0,0,0,0,0,0")
    with pytest.raises(ValueError, match="singular"):
        gd.Controller(gd.load_robot("wam7"), sc)


# ---------------------------------------------------------------------------- library values

NOT_NUMBERS = [None, True, "5", [1.0, 2.0], {"a": 1}, (), object()]


def value_id(value: object) -> str:
    """A test id that is the same in every process (a bare object's repr holds its address)."""
    return "object()" if type(value) is object else repr(value)


@pytest.mark.parametrize("value", NOT_NUMBERS, ids=value_id)
@pytest.mark.parametrize("field", ["k_pg", "duration_s", "dt_s", "goal_theta"])
def test_non_number_for_a_scalar_is_a_value_error(field: str, value: object) -> None:
    sc = gd.scenario("line-2dof")
    if isinstance(value, str):  # with_changes parses strings: "5" is a number there
        with pytest.raises(ValueError, match=field):
            gd.validate(dataclasses.replace(sc, **{field: value}))
        return
    with pytest.raises(ValueError, match=rf"{field} must be a number in \["):
        gd.with_changes(sc, **{field: value})
    with pytest.raises(ValueError, match=field):
        gd.validate(dataclasses.replace(sc, **{field: value}))


@pytest.mark.parametrize("value", [None, True, "abc", {}, (), ("a", 1.0), [None]], ids=repr)
def test_non_number_for_a_gain_is_a_value_error(value: object) -> None:
    with pytest.raises(ValueError, match="K_p"):
        gd.with_changes(gd.scenario("line-2dof"), K_p=value)


def test_none_gain_used_to_pass_and_diverge() -> None:
    sc = gd.scenario("line-2dof")
    with pytest.raises(ValueError, match=r"K_p must be a number in \[0, 2000\] or a non-empty"):
        gd.with_changes(sc, K_p=None)
    with pytest.raises(ValueError, match="K_p"):
        gd.simulate(dataclasses.replace(sc, K_p=None))


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"encoder_bits": 1.5}, "encoder_bits must be a whole number"),
        ({"encoder_bits": None}, "encoder_bits must be a whole number"),
        ({"seed": -1}, "seed=-1 is out of range"),
        ({"gravity_compensation": 1}, "gravity_compensation must be True or False"),
        ({"robot": None}, "robot must be a string"),
        ({"q0": None}, "q0 must be a tuple of finite numbers"),
        ({"goal_axis": 5.0}, "goal_axis must be None or a tuple"),
        ({"goal_rotation": ((1, 0, 0),)}, "goal_rotation must be None or a 3x3"),
        ({"circle_stretch": ()}, "circle_stretch must have 2 entries"),
        ({"orientation": None}, "orientation=None is not valid; choose one of"),
    ],
)
def test_wrong_type_names_the_field(changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        gd.with_changes(gd.scenario("line-2dof"), **changes)


def test_arrays_and_whole_floats_are_converted() -> None:
    sc = gd.with_changes(
        gd.scenario("line-2dof"), q0=np.array([0.1, 0.2]), K_p=np.float32(3.0), encoder_bits=16.0
    )
    assert sc.q0 == (0.1, 0.2) and sc.encoder_bits == 16 and isinstance(sc.encoder_bits, int)


def test_huge_numbers_are_out_of_range_not_an_overflow() -> None:
    sc = gd.scenario("line-2dof")
    with pytest.raises(ValueError, match="k_pg=1000000.* is out of range"):
        gd.with_changes(sc, k_pg=10**400)
    with pytest.raises(ValueError, match="encoder_bits=1000000.* is out of range"):
        gd.with_changes(sc, encoder_bits=10**400)


def test_scenario_file_values_are_checked_by_type(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text('robot = "planar2"\nencoder_bits = 16.0\n')
    assert gd.load_scenario_file(path).encoder_bits == 16
    for bad, message in [
        ("thesis = 5", "thesis must be a mapping"),
        ("K_p = [1, 'a']", "K_p must be a number"),
        ("seed = 1.5", "seed must be a whole number"),
        ("duration_s = [1.0]", "duration_s must be a number"),
    ]:
        path.write_text(f'robot = "planar2"\n{bad}\n')
        with pytest.raises(ValueError, match=f"mine.toml: {message}"):
            gd.load_scenario_file(path)


def test_every_preset_still_validates() -> None:
    for name in gd.scenario_names():
        assert gd.validate(gd.scenario(name)).name == name


# ---------------------------------------------------------------------------- run memory


def test_run_whose_logs_do_not_fit_is_refused_before_a_step(monkeypatch) -> None:
    def no_step(self: gd.Simulator) -> None:
        raise AssertionError("simulate stepped a run it should have refused")

    monkeypatch.setattr(gd.Simulator, "step", no_step)
    sc = gd.with_changes(gd.scenario("wam7-gyro-axis"), duration_s=600, dt_s=1e-5)
    with pytest.raises(ValueError) as err:
        gd.simulate(sc)
    text = str(err.value)
    assert "GiB memory budget" in text
    assert "at dt_s=1e-05 the longest duration that fits is duration_s=" in text


def test_longest_duration_named_is_one_that_fits(monkeypatch) -> None:
    monkeypatch.setattr(simulation, "LOG_BUDGET_BYTES", 1_000_000)
    sc = gd.with_changes(gd.scenario("wam7-gyro-axis"), duration_s=5.0)
    with pytest.raises(ValueError, match="longest duration that fits is duration_s=") as err:
        gd.simulate(sc)
    longest = float(str(err.value).split("duration_s=")[-1].split(" ")[0])
    assert 1.0 < longest < 5.0
    res = gd.simulate(dataclasses.replace(sc, duration_s=longest))
    assert res.t.size > 0.99 * longest / sc.dt_s
    with pytest.raises(ValueError, match="memory budget"):
        gd.simulate(dataclasses.replace(sc, duration_s=longest * 1.01 + 0.002))


def test_budget_is_at_most_2_gib_and_a_quarter_of_memory() -> None:
    budget = simulation.memory_budget_bytes()
    assert 0 < budget <= 2 * 1024**3
    physical = simulation.os.sysconf("SC_PAGE_SIZE") * simulation.os.sysconf("SC_PHYS_PAGES")
    assert budget <= physical // 4


def test_duration_shorter_than_one_step_is_refused() -> None:
    sc = gd.with_changes(gd.scenario("line-2dof"), duration_s=0.001, dt_s=0.01)
    with pytest.raises(ValueError, match="shorter than one step of dt_s=0.01"):
        gd.simulate(sc)


def test_tiny_control_rate_does_not_divide_by_zero() -> None:
    sc = gd.with_changes(gd.scenario("line-2dof"), control_rate_hz=5e-324, duration_s=0.05)
    res = gd.simulate(sc)
    assert res.t.size == 1  # one control step at the start, held for the whole run


# ---------------------------------------------------------------------------- Controller


@pytest.fixture(scope="module")
def planar() -> tuple[gd.Robot, gd.Controller]:
    robot = gd.load_robot("planar2")
    return robot, gd.Controller(robot, gd.scenario("line-2dof"))


@pytest.mark.parametrize(
    ("q", "v", "message"),
    [
        (None, (0.1, 0.2), r"q must have shape \(2,\)"),
        ((0.1, 0.2), (np.nan, 0.0), "v must be finite"),
        ((0.1, 0.2), (np.inf, 0.0), "v must be finite"),
        ((np.nan, 0.2), (0.0, 0.0), "q must be finite"),
        ((0.1, 0.2), (0.0,), r"v must have shape \(2,\), got \(1,\)"),
        ((0.1, 0.2, 0.3), (0.0, 0.0), r"q must have shape \(2,\), got \(3,\)"),
        ((0.1, 0.2), "ab", "q and v must be arrays of 2 and 2 finite numbers"),
        ((0.1, 0.2), {"v": 1}, "q and v must be arrays"),
    ],
)
def test_torque_rejects_bad_state(
    planar: tuple[gd.Robot, gd.Controller], q: object, v: object, message: str
) -> None:
    _, ctrl = planar
    with pytest.raises(ValueError, match=message):
        ctrl.torque(q, v)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=message):
        diagnostics.task_forces(ctrl, q, v)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=message):
        ctrl.held_torque(q, v)  # type: ignore[arg-type]


def test_simulator_step_does_not_pay_for_the_input_check(monkeypatch) -> None:
    def refuse(*_: object) -> None:
        raise AssertionError("Simulator.step called Controller.checked_state")

    robot = gd.load_robot("wam7")
    sim = gd.Simulator(robot, gd.scenario("wam7-gyro-axis"))
    monkeypatch.setattr(gd.Controller, "checked_state", refuse)
    for _ in range(10):
        sim.step()


# ---------------------------------------------------------------------------- serve, outputs


@pytest.mark.parametrize("port", ["99999", "0", "-1", "65536", "abc", "1e3"])
def test_serve_refuses_a_bad_port(port: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["serve", "--port", port])
    assert exit_.value.code == 2
    assert "argument --port: must be" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("host", "message"),
    [
        ("256.1.1.1", "is not a valid IPv4 address"),
        ("1.2.3", "is not a valid IPv4 address"),
        ("", "--host is empty"),
        ("no-such-host.invalid", "nor a host name this machine can resolve"),
        ("192.0.2.1", "no network interface of this machine has that address"),
    ],
)
def test_serve_refuses_a_bad_host(
    host: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["serve", "--host", host, "--port", "8080"]) == 2
    err = capsys.readouterr().err
    assert message in err and "in use" not in err, err


def test_check_bind_says_in_use_only_when_it_is() -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(OSError, match=f"port {port} on '127.0.0.1' is in use"):
            check_bind("127.0.0.1", port)
    check_bind("127.0.0.1", port)  # free again
    with pytest.raises(ValueError, match="--port must be from 1 to 65535, got 99999"):
        check_bind("127.0.0.1", 99999)  # as a library call, not only through argparse


@pytest.mark.parametrize("option", ["--out", "--plot"])
def test_output_into_a_missing_folder_fails_before_the_run(
    option: str, tmp_path: Path, monkeypatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def no_run(*_: object, **__: object) -> None:
        raise AssertionError("the run started")

    monkeypatch.setattr(simulation, "simulate", no_run)
    target = tmp_path / "missing" / ("x.csv" if option == "--out" else "x.png")
    assert main(["run", "line-2dof", option, str(target)]) == 2
    assert "does not exist; create it first" in capsys.readouterr().err
    assert not target.parent.exists()
    wrong = tmp_path / "x.txt"
    assert main(["run", "line-2dof", option, str(wrong)]) == 2
    assert "unknown file type '.txt'" in capsys.readouterr().err


def test_plot_of_a_run_with_no_samples_is_skipped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "x.png"
    args = ["run", "line-2dof", "--set", "v0=1e300,0", "--plot", str(png)]
    assert main(args) == 3  # diverged at its first step
    assert "no samples to write" in capsys.readouterr().err and not png.exists()


@pytest.mark.parametrize("seconds", ["inf", "nan", "0", "-1", "1e9", "abc"])
def test_bench_refuses_bad_seconds(seconds: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["bench", "--robots", "planar2", "--seconds", seconds])
    assert exit_.value.code == 2
    assert "argument --seconds: must be a number of seconds" in capsys.readouterr().err
