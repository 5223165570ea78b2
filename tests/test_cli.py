"""The gyrodemo command line."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from gyrodemo.cli import main


def test_list_shows_robots_and_scenarios(capsys) -> None:
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "wam7" in out and "wam7-gyro-axis" in out and "Fig 4.6" in out


def test_run_prints_json_metrics(capsys) -> None:
    assert main(["run", "line-2dof", "--set", "duration_s=1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["scenario"] == "line-2dof"
    assert data["metrics"]["max_path_deviation_m"] > 0


def test_run_writes_csv_npz_and_plot(tmp_path, capsys) -> None:
    csv, npz, png = tmp_path / "a.csv", tmp_path / "a.npz", tmp_path / "a.png"
    args = ["run", "wam7-gyro-axis", "--set", "duration_s=0.2"]
    assert main([*args, "--out", str(csv), "--plot", str(png)]) == 0
    assert main([*args, "--out", str(npz)]) == 0
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:2] == ["t_s", "q1_rad"] and "gyro_power_w" in header
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert table.shape == (200, len(header))
    with np.load(npz) as data:
        assert data["q"].shape == (200, 7)
    assert png.stat().st_size > 10_000


def test_bad_set_lists_valid_fields(capsys) -> None:
    assert main(["run", "line-2dof", "--set", "kpg=5"]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario field 'kpg'" in err and "k_pg" in err
    assert main(["run", "line-2dof", "--set", "k_pg=-1"]) == 2
    assert "valid range is [0, 1000]" in capsys.readouterr().err


def test_bad_output_format(tmp_path, capsys) -> None:
    out = str(tmp_path / "a.txt")
    assert main(["run", "line-2dof", "--set", "duration_s=0.1", "--out", out]) == 2
    assert "use .csv or .npz" in capsys.readouterr().err


def test_bench_json_shape(tmp_path, capsys) -> None:
    out = tmp_path / "bench.json"
    args = ["bench", "--robots", "planar2", "--seconds", "0.05", "--json", str(out)]
    assert main([*args, "--no-cold", "--no-runs"]) == 0
    data = json.loads(out.read_text())
    assert set(data["planar2"]) >= {"step_us", "floor_us", "advance_us_per_step"}
    assert data["planar2"]["step_us"] > 0 and data["planar2"]["floor_us"] > 0
    assert data["planar2"]["compiled_loop"] is True  # the serial arm's whole loop compiled
    assert data["targets"] == {"advance_vs_mujoco": 0.6, "advance_vs_cpp_floor": 1.6}
    planar2 = data["planar2"]
    if "cpp_floor_us" in planar2:  # a compiler and Eigen here: the ratio is printed
        ratio = planar2["advance_us_per_step"] / planar2["cpp_floor_us"]  # (of the medians)
        assert 0.5 * ratio < planar2["advance_vs_cpp_floor"] < 2.0 * ratio
    else:
        assert planar2["cpp_floor_error"]  # and says why not
    assert "cold_start_s" not in data and "simulate_runs_per_s" not in data


def test_a_bench_ratio_pairs_each_sample_with_the_reference_taken_beside_it() -> None:
    from gyrodemo.bench import paired_ratio

    # the machine slowed 3x between a repeat's sample and its reference, then stayed slow:
    # four pairs of five still read 2; the ratio of the medians (2 / 3) would not
    times, references = [2.0, 2.0, 2.0, 6.0, 6.0], [1.0, 1.0, 3.0, 3.0, 3.0]
    assert paired_ratio(times, references) == 2.0
    with pytest.raises(ValueError, match="5 samples against 4"):
        paired_ratio(times, references[:4])


@pytest.mark.slow
@pytest.mark.live
def test_bench_cold_start_times_fresh_launches_to_a_moving_arm() -> None:
    from gyrodemo.bench_cold import cold_start

    cold = cold_start(repeats=1)
    assert cold["run_s"] > 0.5  # a whole eight-second run, imports included
    assert cold["serve_first_second_s"] is not None and cold["serve_first_second_s"] > 1.0
    assert cold["serve_compiled_s"] is not None
    assert cold["serve_compiled_s"] > cold["serve_first_second_s"]  # moving before compiled


def test_serve_max_clients_defaults_to_the_admissions_default_and_is_checked():
    from gyrodemo.app.wire.admission import DEFAULT_MAX_CLIENTS
    from gyrodemo.cli.parser import build_parser
    from gyrodemo.cli.serve import max_clients

    assert build_parser().parse_args(["serve"]).max_clients == DEFAULT_MAX_CLIENTS
    assert max_clients("30") == 30
    for bad in ("0", "2001", "lots"):
        with pytest.raises(argparse.ArgumentTypeError):
            max_clients(bad)


def test_serve_max_sandboxes_defaults_to_the_pools_default_and_is_checked():
    from gyrodemo.app.sandbox.pool import DEFAULT_MAX_SANDBOXES
    from gyrodemo.cli.parser import build_parser
    from gyrodemo.cli.serve import max_sandboxes

    assert build_parser().parse_args(["serve"]).max_sandboxes == DEFAULT_MAX_SANDBOXES
    assert max_sandboxes("12") == 12
    for bad in ("-1", "201", "many"):
        with pytest.raises(argparse.ArgumentTypeError):
            max_sandboxes(bad)


def test_run_replays_a_demo_file_with_held_settings(tmp_path, capsys) -> None:
    import json

    from test_replay import drive

    import gyrodemo as gd
    from gyrodemo import demo_file

    sc = gd.scenario("line-2dof")
    tape, _ = drive(sc, gd.load_robot(sc.robot))
    path = tmp_path / "demo.json"
    demo_file.save(demo_file.Demo(tape), str(path))
    assert main(["run", "--demo", str(path), "--json"]) == 0
    exact = json.loads(capsys.readouterr().out)["metrics"]
    assert exact["duration_s"] == pytest.approx(tape.steps * tape.dt_s, abs=0.01)
    assert main(["run", "--demo", str(path), "--set", "k_pg=0", "--json"]) == 0
    free = json.loads(capsys.readouterr().out)["metrics"]
    assert free["max_path_deviation_m"] > exact["max_path_deviation_m"]
    path.write_text('{"format": "gyrodemo-demo", "version": 9}')
    assert main(["run", "--demo", str(path)]) == 2
    assert "version 9 is not supported" in capsys.readouterr().err
    assert main(["run"]) == 2
    assert "give a scenario, --urdf FILE or --demo" in capsys.readouterr().err
