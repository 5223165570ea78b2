"""Sweeps: docs/sweeps.md's spec as written, the same table on a pool and on Dask, bad specs."""

from __future__ import annotations

import csv

import pytest

from gyrodemo.cli import main
from gyrodemo.studies.sweeps import InvalidSpec, load_spec, make_spec, numeric_fields, run_spec

README_SPEC = """\
base = "line-2dof"
metrics = ["max_path_deviation_m"]
[grid]
k_pg = [0, 50, 100]
rho = [10, 100]
"""


def test_the_smallest_spec_works_as_written_and_steering_straightens_the_path(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(README_SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    with (tmp_path / "out" / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["k_pg", "rho", "max_path_deviation_m", "diverged"]
    assert [(float(r["k_pg"]), float(r["rho"])) for r in rows] == [
        (k, rho) for k in (0, 50, 100) for rho in (10, 100)
    ]
    assert all(r["diverged"] == "false" for r in rows)
    deviation = {
        (float(r["k_pg"]), float(r["rho"])): float(r["max_path_deviation_m"]) for r in rows
    }
    # the thesis's Fig 3.7: more k_p^g keeps the hand nearer the line
    assert deviation[(0, 100)] > deviation[(50, 100)] > deviation[(100, 100)]
    assert (tmp_path / "out" / "map.png").stat().st_size > 10_000
    assert "6 runs" in (tmp_path / "out" / "summary.md").read_text()
    assert "6 runs in" in capsys.readouterr().out


@pytest.mark.cluster
def test_the_local_pool_and_a_dask_local_cluster_give_the_same_table(tmp_path):
    pytest.importorskip("distributed")
    spec = tmp_path / "spec.toml"
    spec.write_text(README_SPEC)
    loaded = load_spec(spec)
    on_pool = run_spec(loaded, workers=2, progress=False)
    on_dask = run_spec(loaded, workers=2, dask="local", progress=False)
    assert on_pool == on_dask and len(on_pool) == 6


def test_a_diverging_cell_is_a_row_not_a_crash():
    spec = make_spec("line-2dof", {"K_p": [10, 1000], "dt_s": [0.01]}, ["max_path_deviation_m"])
    rows = run_spec(spec, workers=1, progress=False)
    assert [r["diverged"] for r in rows] == [False, True]
    assert rows[1]["K_p"] == 1000.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            'base = "line-2dof"\nmetrics = ["max_path_deviation_m"]\n[grid]\nkpg = [1]\n',
            "valid fields: ",
        ),
        (
            'base = "line-2dof"\nmetrics = ["max_path_deviation_m"]\n[grid]\nk_pg = [-5]\n',
            "outside its range",
        ),
        (
            'base = "line-2dof"\nmetrics = ["max_path_deviation_m"]\n[grid]\nk_pg = []\n',
            "non-empty list",
        ),
        (
            'base = "line-2dof"\nmetrics = ["max_path_deviation_m"]\n[grid]\nk_pg = ["a"]\n',
            "finite numbers",
        ),
        ('base = "line-2dof"\nmetrics = ["wobble"]\n[grid]\nk_pg = [1]\n', "valid metrics: "),
        (
            'base = "nowhere"\nmetrics = ["max_path_deviation_m"]\n[grid]\nk_pg = [1]\n',
            "not a preset",
        ),
        ('base = "line-2dof"\nmetric = ["x"]\n', "unknown key 'metric'"),
        ("base = [", "is not TOML"),
        ("x = " + "[" * 5000 + "]" * 5000 + "\n", "nests arrays or tables too deeply"),
        (
            'base = "line-2dof"\nmetrics = ["max_path_deviation_m"]\n[grid]\n'
            "duration_s = [600]\nk_pg = [" + ", ".join(["1"] * 2000) + "]\n",
            "would simulate up to 1,200,000 s (2,000 cells of 600 s)",
        ),
    ],
)
def test_a_bad_spec_is_a_one_line_error_saying_what_is_valid(tmp_path, text, message, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(text)
    with pytest.raises(InvalidSpec) as err:
        load_spec(spec)
    assert message in str(err.value) and "\n" not in str(err.value)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    assert message in capsys.readouterr().err


def test_the_grid_takes_the_scenarios_numbers_and_the_paths_parameters():
    fields = numeric_fields()
    assert {"k_pg", "K_p", "C_d", "dt_s", "rho", "circle_radius"} <= set(fields)
    assert "path" not in fields and "robot" not in fields


@pytest.mark.slow
def test_the_workspace_map_compares_each_pair_with_and_without_steering(tmp_path, capsys):
    from gyrodemo.studies import workspace_map

    base, rows = workspace_map.workspace_map("planar2", 6, seed=3, workers=2, progress=False)
    assert base.name == "line-2dof" and len(rows) == 6
    for row in rows:
        floor = workspace_map.FLOOR_M
        expected = max(row["dev_gyro_m"], floor) / max(row["dev_free_m"], floor)
        assert row["ratio"] == pytest.approx(expected)
        moved = (
            (row["goal_x"] - row["start_x"]) ** 2 + (row["goal_y"] - row["start_y"]) ** 2
        ) ** 0.5
        assert moved >= workspace_map.MIN_MOVE_M - 1e-9
    numbers = workspace_map.summary_numbers(rows)
    assert numbers["fraction_improved"] > 0.5  # steering straightens most of the planar arm's paths
    assert workspace_map.sample_pairs(base, 3, seed=3) == workspace_map.sample_pairs(
        base, 3, seed=3
    )
    out = tmp_path / "map"
    assert main(["sweep", "--workspace", "planar2", "--pairs", "4", "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {"results.csv", "map.png", "summary.md"}
    assert "median worst-deviation ratio" in (out / "summary.md").read_text()
    assert main(["sweep", "--workspace", "nosuch", "--out", str(out)]) == 2
    assert "no line-following preset for 'nosuch'" in capsys.readouterr().err


@pytest.mark.cluster
def test_a_running_dask_scheduler_takes_the_same_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = make_spec("line-2dof", {"k_pg": [0, 100]}, ["max_path_deviation_m"])
    cluster = distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
    )
    try:
        on_cluster = run_spec(spec, dask=cluster.scheduler_address, progress=False)
    finally:
        cluster.close()
    assert on_cluster == run_spec(spec, workers=1, progress=False)


def test_gd_sweep_takes_a_grid_or_random_start_goal_pairs():
    import gyrodemo as gd

    rows = gd.sweep(
        "line-2dof", {"k_pg": [0, 100]}, ["max_path_deviation_m"], workers=1, progress=False
    )
    assert [r["k_pg"] for r in rows] == [0.0, 100.0]
    pairs = gd.sweep("line-2dof", samples=3, seed=1, workers=1, progress=False)
    assert len(pairs) == 3 and all(
        len(r["q0"]) == 2 and len(r["goal_position"]) == 2 for r in pairs
    )
    with pytest.raises(InvalidSpec, match="a grid or samples"):
        gd.sweep("line-2dof")
