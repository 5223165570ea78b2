"""The scripts in examples/ run as written and show what their docstrings say."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name: str, *args: str, cwd: Path) -> str:
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def centimetres(out: str, label: str) -> float:
    match = re.search(rf"^{re.escape(label)}\D*?([\d.]+) cm", out, re.MULTILINE)
    assert match is not None, out
    return float(match.group(1))


@pytest.mark.slow
def test_the_thesis_figure_script_draws_both_runs_and_steering_keeps_closer(tmp_path):
    out = run("thesis_figure.py", "fig.png", cwd=tmp_path)
    assert (tmp_path / "fig.png").stat().st_size > 10_000
    assert centimetres(out, "with gyroscopic forces") < centimetres(out, "k^g = 0") / 2


@pytest.mark.slow
def test_the_gain_sweep_script_prints_every_cell_and_steering_straightens(tmp_path):
    out = run("gain_sweep.py", cwd=tmp_path)
    rows = re.findall(r"^\s*([\d.]+)\s+([\d.]+)\s+([\d.]+) cm", out, re.MULTILINE)
    cells = {(float(k), float(rho)): float(cm) for k, rho, cm in rows}
    assert set(cells) == {(k, rho) for k in (0, 25, 50, 100) for rho in (10, 100)}
    assert cells[(100, 100)] < cells[(0, 100)]


@pytest.mark.slow
def test_the_custom_path_script_steers_along_its_own_arc(tmp_path):
    out = run("custom_path.py", cwd=tmp_path)
    assert centimetres(out, "steered") < centimetres(out, "k_p^g = 0") / 2


@pytest.mark.slow
def test_the_custom_robot_script_loads_a_urdf_arm_and_steers_it(tmp_path):
    out = run("custom_robot.py", cwd=tmp_path)
    assert "loaded 6 joints, end effector tool0" in out
    assert centimetres(out, "steered") < centimetres(out, "k^g = 0")
