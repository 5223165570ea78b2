"""Tests of ``gyrodemo reproduce``: report structure and the direction of every claim.

One quick run (shortened durations) is shared by the module; each test reads its JSON,
its rows or its files.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from gyrodemo.studies.reproduce import (
    K_JG_SWEEP,
    K_PG_SWEEP_2DOF,
    K_PG_SWEEP_WAM4,
    plan,
    run_reproduce,
)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """Run the quick reproduction once: (output dir, returned document)."""
    out = tmp_path_factory.mktemp("reproduction")
    doc = run_reproduce(out, json_path=out / "results.json", quick=True)
    return out, doc


def _metric(doc: dict[str, Any], run_id: str, key: str) -> float:
    value = doc["scenarios"][run_id]["metrics"][key]
    return math.nan if value is None else float(value)


def test_plan_covers_every_thesis_scenario_and_twin() -> None:
    jobs = plan(quick=True)
    for name in (
        "tj-starts",
        "line-2dof",
        "line-3dof",
        "circle-3dof",
        "line-wam4",
        "line-wam4-goal2",
        "se2-3dof",
        "wam7-tj-full",
        "wam7-tj-axis",
        "wam7-gyro-full",
        "wam7-gyro-axis",
        "joint-gyro",
        "line-2dof-chatter",
        "line-2dof-filtered",
    ):
        assert name in jobs
    for name in ("line-2dof", "line-3dof", "circle-3dof", "line-wam4", "se2-3dof", "joint-gyro"):
        assert f"{name}-kg0" in jobs
    assert sum(j.startswith("tj-starts/start") for j in jobs) == 3


@pytest.mark.slow
def test_files_and_json_structure(report: tuple[Path, dict[str, Any]]) -> None:
    out, doc = report
    text = (out / "REPORT.md").read_text()
    assert "| scenario | thesis | quantity | thesis value | ours | ratio | note |" in text
    on_disk = json.loads((out / "results.json").read_text())
    assert set(on_disk["scenarios"]) == set(plan(quick=True))
    for entry in on_disk["scenarios"].values():
        assert set(entry) >= {"metrics", "thesis", "params"}
    assert on_disk["scenarios"]["se2-3dof"]["thesis"]["max_path_deviation_m"] == 0.012
    assert on_disk["wall_time_s"] > 0
    for name in ("wall time", "QUICK"):
        assert name in text
    figs = sorted((out / "figures").glob("*.png"))
    assert len(figs) >= 14
    for fig in figs:
        assert fig.stat().st_size > 10_000
        assert f"figures/{fig.name}" in text


def test_every_far_row_has_a_note(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    rows = [r for s in doc["sections"] for r in s.rows]
    assert len(rows) > 30
    for row in rows:
        assert row.thesis is not None or row.thesis_text, row.quantity
        if row.off:
            assert len(row.note) > 40, f"{row.scenario}: {row.quantity} needs a cause"


@pytest.mark.parametrize(
    "name", ["line-2dof", "line-3dof", "circle-3dof", "line-wam4", "line-wam4-goal2", "se2-3dof"]
)
def test_gyroscopic_runs_straighten_the_path(
    report: tuple[Path, dict[str, Any]], name: str
) -> None:
    _, doc = report
    key = "max_contour_error_m" if name.startswith("circle") else "max_path_deviation_m"
    assert _metric(doc, name, key) < 0.7 * _metric(doc, f"{name}-kg0", key)


def test_extra_starts_straighten_too(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    for i in (1, 2, 3):
        gyro = _metric(doc, f"line-3dof/start{i}", "max_path_deviation_m")
        assert gyro < _metric(doc, f"tj-starts/start{i}", "max_path_deviation_m")


@pytest.mark.parametrize(
    ("name", "key"),
    [
        ("wam7-gyro-full", "max_orientation_ape"),
        ("wam7-gyro-axis", "max_tilt_deg"),
        ("se2-3dof", "max_orientation_error_deg"),
    ],
)
def test_gyroscopic_runs_keep_the_orientation(
    report: tuple[Path, dict[str, Any]], name: str, key: str
) -> None:
    _, doc = report
    assert _metric(doc, name, key) < 0.5 * _metric(doc, f"{name}-kg0", key)


def test_wam7_paths_straighter_than_transpose_jacobian(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    for name in ("wam7-gyro-full", "wam7-gyro-axis"):
        dev = _metric(doc, name, "max_path_deviation_m")
        assert dev < 0.6 * _metric(doc, f"{name}-kg0", "max_path_deviation_m")


def test_kpg_sweeps_are_monotone(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    sweeps = [
        ("line-2dof", K_PG_SWEEP_2DOF),
        ("line-wam4", K_PG_SWEEP_WAM4),
        ("line-wam4-goal2", K_PG_SWEEP_WAM4),
    ]
    for name, gains in sweeps:
        devs = [_metric(doc, f"{name}/k_pg={k:g}", "max_path_deviation_m") for k in gains]
        assert all(a > b for a, b in zip(devs, devs[1:])), (name, devs)


def test_rho_matters_less_than_kpg(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    by_rho = [_metric(doc, f"line-2dof/rho={r:g}", "max_path_deviation_m") for r in (3, 100)]
    by_k = [_metric(doc, f"line-2dof/k_pg={k:g}", "max_path_deviation_m") for k in (0, 100)]
    assert abs(by_rho[0] - by_rho[1]) < abs(by_k[0] - by_k[1])


def test_theta_band_shrinks_with_kg(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    bands = [_metric(doc, f"joint-gyro/k_jg={k:g}", "theta_band_deg") for k in K_JG_SWEEP]
    assert all(a > b for a, b in zip(bands, bands[1:])), bands
    # roughly 1/k_g: band × k_g within a factor 2 across the sweep
    products = [b * k for b, k in zip(bands, K_JG_SWEEP)]
    assert max(products) < 2.0 * min(products)
    assert _metric(doc, "joint-gyro-kg0", "theta_band_deg") > 5 * bands[0]


def test_chattering_needs_noise_and_low_rate(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    noisy = _metric(doc, "line-2dof-chatter", "gyro_hf_rms_nm")
    assert noisy > 2.0 * _metric(doc, "line-2dof-filtered", "gyro_hf_rms_nm")
    assert noisy > 5.0 * _metric(doc, "line-2dof-chatter/exact-velocity", "gyro_hf_rms_nm")


def test_log_cosh_beats_quadratic_under_friction(report: tuple[Path, dict[str, Any]]) -> None:
    _, doc = report
    for arm in ("line-2dof", "line-wam4"):
        quad = _metric(doc, f"{arm}/quadratic", "final_position_error_m")
        assert _metric(doc, f"{arm}/logcosh", "final_position_error_m") < quad


def test_beyond_the_thesis_the_speed_normalised_gain_beats_the_thesis_s_circle(
    report: tuple[Path, dict[str, Any]],
) -> None:
    out, doc = report
    sn = _metric(doc, "circle-3dof-speednorm", "max_contour_error_m")
    assert sn < 0.012  # the thesis's own 1.2 cm
    assert sn < _metric(doc, "circle-3dof/k_pg=400", "max_contour_error_m")  # equal peak torque
    for name in ("line-wam4", "wam7-gyro-axis"):  # and the WAM lines near their ends
        for where in ("start_deviation_m", "end_deviation_m"):
            assert _metric(doc, f"{name}/speednorm", where) < _metric(doc, name, where)
    report_md = (out / "REPORT.md").read_text()
    beyond = report_md.index("## Beyond the thesis")
    assert report_md.index("A speed-normalised gyroscopic gain") > beyond


def test_beyond_the_thesis_a_log_cosh_orientation_ape_beats_friction(
    report: tuple[Path, dict[str, Any]],
) -> None:
    _, doc = report
    quad = "wam7-friction-orientation-quadratic"
    lc = "wam7-friction-orientation-logcosh"
    assert _metric(doc, lc, "final_orientation_error_deg") < 0.25 * _metric(
        doc, quad, "final_orientation_error_deg"
    )
    peaks = [_metric(doc, run, "peak_restoring_torque_nm") for run in (quad, lc)]
    assert peaks[0] == pytest.approx(peaks[1], rel=2e-3)


def test_beyond_the_thesis_the_wam_writes_hello_in_ten_seconds_within_a_centimetre(
    report: tuple[Path, dict[str, Any]],
) -> None:
    out, doc = report
    assert _metric(doc, "write-hello", "time_s") <= 10.0
    assert _metric(doc, "write-hello", "max_contour_error_m") <= 0.01
    assert _metric(doc, "write-hello", "rms_contour_error_m") < _metric(
        doc, "write-hello-kg0", "rms_contour_error_m"
    )
    assert _metric(doc, "write-hello", "energy_increase_j") < 1e-9
    assert (out / "figures" / "write-hello-tradeoff.png").is_file()


def test_beyond_the_thesis_the_hand_goes_round_every_sphere_and_reaches_its_goal(
    report: tuple[Path, dict[str, Any]],
) -> None:
    _, doc = report
    assert _metric(doc, "obstacle-wam7", "reach_fraction") >= 0.9
    assert _metric(doc, "obstacle-wam7", "min_clearance_m") > 0.0  # never inside a sphere
    assert _metric(doc, "obstacle-wam7", "energy_increase_j") < 1e-9
    assert _metric(doc, "obstacle-wam7", "inside_fraction_none") > 0.3  # the thesis's law


def test_the_report_takes_every_thesis_number_from_the_scenario_files() -> None:
    # a Row's thesis value is a name or a call (rows.thesis reads the scenario's [thesis]
    # or [thesis_runs] table), never a number typed into the report's code
    import ast
    from pathlib import Path

    import gyrodemo.studies.report

    typed = []
    for module in Path(gyrodemo.studies.report.__file__).parent.glob("*.py"):
        tree = ast.parse(module.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Row":
                assert not node.args, f"{module.name}:{node.lineno}: Row takes keywords only"
                for kw in node.keywords:
                    value = kw.value
                    if isinstance(value, ast.UnaryOp):
                        value = value.operand
                    if (
                        kw.arg == "thesis"
                        and isinstance(value, ast.Constant)
                        and value.value is not None
                    ):
                        typed.append(f"{module.name}:{node.lineno}")
    assert typed == []
    with pytest.raises(TypeError):
        gyrodemo.studies.report.rows.Row("s", "ref", "q", 1.0, 1.0)  # type: ignore[misc]


def test_every_paragraph_of_the_report_prose_is_used_and_none_is_missing() -> None:
    import re
    from pathlib import Path

    import gyrodemo.studies.report
    from gyrodemo.studies.report import prose

    folder = Path(gyrodemo.studies.report.__file__).parent
    code = "\n".join(p.read_text() for p in folder.glob("*.py"))
    used = set(re.findall(r'prose\.text\(\s*"([\w-]+)"', code))
    blocks = set(re.findall(r"^<!-- ([\w-]+) -->$", (folder / "prose.md").read_text(), re.M))
    assert used == blocks
    with pytest.raises(KeyError, match="c_th"):
        prose.text("joint-gyro-scale", c_ours=1.0)  # a field left out is an error, not blank
