"""The lecturer's own arm and scenario file: loaded, checked, offered first, run everywhere."""

from __future__ import annotations

import json
import multiprocessing
import textwrap
from pathlib import Path

import numpy as np
import pytest

import gyrodemo as gd
from gyrodemo import arm_demo, own_arm
from gyrodemo.cli import main
from gyrodemo.errors import InvalidScenario
from gyrodemo.resources import example_robot_data_dir
from gyrodemo.scenario import forget_scenario, own_scenario_names, register_scenario

ERD = example_robot_data_dir()
SO100 = ERD / "robots" / "so_arm_description" / "urdf" / "so100.urdf"
HOME = [0.0, 1.6, -1.6, -0.342, 1.571]


@pytest.fixture
def clean():
    """Whatever a test registers is withdrawn after it (other tests see the shipped set)."""
    arms, scenarios = set(own_arm.registered()), set(own_scenario_names())
    yield
    for name in set(own_arm.registered()) - arms:
        own_arm.forget(name)
    for name in set(own_scenario_names()) - scenarios:
        forget_scenario(name)


def lab_file(folder: Path, body: str = "", name: str = "our-arm.toml") -> Path:
    """A lecturer's scenario file outside the repository, its URDF named relative to it."""
    relative = Path("..") / Path(*SO100.parts[-4:])  # ../robots/so_arm_description/urdf/...
    (folder / "lab").mkdir(exist_ok=True)
    if not (folder / "robots").exists():
        (folder / "robots").symlink_to(ERD / "robots")
    path = folder / "lab" / name
    path.write_text(
        textwrap.dedent(f"""\
        extends = "so100-gyro-axis"
        title = "our SO-100 on a line"
        robot = {{ urdf = "{relative.as_posix()}", ee_frame = "gripper", \
lock_joints = ["gripper"], home = {HOME}, package_dirs = ["{ERD.parent.as_posix()}"] }}
        """)
        + body
    )
    return path


def test_a_scenario_file_extends_a_shipped_one_on_its_own_arm(tmp_path, clean) -> None:
    sc = gd.load_scenario_file(lab_file(tmp_path, "k_pg = 25.0\n"))
    assert sc.name == "our-arm" and sc.title == "our SO-100 on a line"
    assert sc.robot == "so100-own"  # a shipped arm has the file's name
    assert sc.k_pg == 25.0 and sc.K_p == gd.scenario("so100-gyro-axis").K_p  # the rest inherited
    robot = gd.load_robot(sc.robot)
    assert robot.nq == 5 and np.allclose(robot.q_home, HOME)
    assert all(g.meshPath for g in robot.visual_model.geometryObjects)  # meshes resolved


def test_a_registered_scenario_is_a_preset_by_name_listed_after_the_shipped(
    tmp_path, clean
) -> None:
    sc = register_scenario(gd.load_scenario_file(lab_file(tmp_path)))
    assert gd.scenario("our-arm") == sc
    assert gd.scenario_names()[-1] == "our-arm"
    with pytest.raises(InvalidScenario, match="as a shipped one"):
        register_scenario(gd.load_scenario_file(lab_file(tmp_path, name="line-2dof.toml")))


def test_the_app_lists_the_operator_s_scenario_first_under_its_own_title(tmp_path, clean) -> None:
    from gyrodemo.app.live import catalog

    register_scenario(gd.load_scenario_file(lab_file(tmp_path)))
    title, name = catalog.menu()[0]
    assert name == "our-arm"
    assert title == "Yours · so100-own · our SO-100 on a line (our-arm)"
    assert catalog.menu()[1][1] == catalog.default_scenario()


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('robot = { urdf = "arm.urdf", colour = "red" }\n', "takes urdf, ee_frame"),
        ('robot = { urdf = "missing.urdf" }\n', "URDF file not found"),
        ('robot = { urdf = "x.urdf", home = "up" }\n', "robot.home must be a list"),
        ("K_p = [\n", "not TOML"),
        ('title = "no robot"\n', "no robot: give robot ="),
        ('extends = "nope"\n', "extends unknown scenario 'nope'; shipped scenarios: "),
    ],
)
def test_a_bad_scenario_file_is_one_error_naming_the_key(tmp_path, clean, body, message) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(body)
    with pytest.raises(InvalidScenario, match=message):
        gd.load_scenario_file(path)


def test_a_home_outside_the_joint_limits_is_refused_naming_the_joint(clean) -> None:
    with pytest.raises(ValueError, match="joint 'shoulder_lift' lies outside its limits"):
        own_arm.register_arm(SO100, package_dirs=[ERD.parent], home=[0, 5, 0, 0, 0, 0])


def test_the_arm_s_derived_demo_steers_without_work_and_beats_its_ghost(clean) -> None:
    name = own_arm.register_arm(
        SO100, ee_frame="gripper", package_dirs=[ERD.parent], lock_joints=["gripper"], home=HOME
    )
    sc = arm_demo.demo_scenario(name)
    steered = gd.simulate(sc).metrics
    ghost = gd.simulate(gd.with_changes(sc, k_pg=0.0, k_og=0.0)).metrics
    assert steered["max_gyro_power_w"] < 1e-9 and steered["energy_increase_j"] < 1e-9
    assert steered["final_position_error_m"] <= sc.goal_tolerance_m
    assert steered["max_path_deviation_m"] <= 0.5 * ghost["max_path_deviation_m"]


def _load_in_worker(arms: dict, name: str) -> int:
    own_arm.adopt(arms)
    return gd.load_robot(name).nq


def test_a_worker_process_takes_the_registered_arms_with_it(clean) -> None:
    name = own_arm.register_arm(SO100, package_dirs=[ERD.parent], lock_joints=["gripper"])
    context = multiprocessing.get_context("spawn")  # as the app's and the sweeps' pools
    with context.Pool(1) as pool:
        assert pool.apply(_load_in_worker, (own_arm.registered(), name)) == 5


def test_run_takes_a_scenario_file_and_an_arm_given_by_flags(tmp_path, clean, capsys) -> None:
    assert main(["run", str(lab_file(tmp_path)), "--set", "duration_s=2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenario"] == "our-arm"
    flags = ["--urdf", str(SO100), "--ee-frame", "gripper", "--package-dir", str(ERD.parent)]
    flags += ["--lock-joint", "gripper", "--home", ",".join(map(str, HOME))]
    assert main(["run", *flags, "--set", "duration_s=2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenario"] == "so100-own-line"
    assert main(["run", "line-2dof", "--urdf", str(SO100), "--ee-frame", "gripper"]) == 2
    assert "mesh package://example-robot-data" in capsys.readouterr().err  # no --package-dir
    assert main(["run", "line-2dof", *flags[:2], "--ee-frame", "hand", *flags[4:6]]) == 2
    assert "no frame 'hand' to steer" in capsys.readouterr().err
    assert main(["run", "line-2dof", "--home", "1,2"]) == 2
    assert "go with --urdf FILE" in capsys.readouterr().err


def test_the_worked_example_of_the_guide_runs_as_written(tmp_path, clean, capsys) -> None:
    """docs/your-own-arm.md: its our-arm.toml beside the lab's copy of the SO-100's files."""
    import re
    import shutil

    guide = (Path(__file__).resolve().parents[1] / "docs" / "your-own-arm.md").read_text()
    block = next(b for b in re.findall(r"```toml\n(.*?)```", guide, re.S) if "our-arm" in b)
    lab = tmp_path / "lab"
    shutil.copytree(SO100.parents[1], lab / "so_arm_description")
    urdf = lab / "so_arm_description" / "urdf" / "so100.urdf"  # a lab's own URDF names its
    text = urdf.read_text().replace("package://example-robot-data/robots/", "package://")
    urdf.write_text(text)  # package as the folder beside it
    (lab / "our-arm.toml").write_text(block)
    assert main(["run", str(lab / "our-arm.toml"), "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out)["metrics"]
    assert metrics["final_position_error_m"] < 0.01
    assert metrics["max_path_deviation_m"] < 0.02
    forget_scenario("our-arm")
    lesson = next(b for b in re.findall(r"```toml\n(.*?)```", guide, re.S) if "lesson" in b)
    (lab / "our-arm.lesson.toml").write_text(lesson)
    assert main(["check-lesson", str(lab / "our-arm.lesson.toml")]) == 0
    printed = capsys.readouterr().out
    assert "3 of 3 claims hold." in printed and "FAILS" not in printed


def test_check_lesson_says_which_claim_fails_and_exits_1(tmp_path, clean, capsys) -> None:
    path = lab_file(tmp_path)
    lesson = path.with_name("our-arm.lesson.toml")
    lesson.write_text(
        'title = "A promise the arm breaks"\n[[step]]\ntext = "Set k_pg to 0: nothing changes."\n'
        'changes = { k_pg = 0 }\ncheck = { metric = "max_path_deviation_m", below_before = 1.0 }\n'
    )
    assert main(["check-lesson", str(lesson)]) == 1
    printed = capsys.readouterr().out
    assert "step 1: FAILS" in printed and "0 of 1 claims hold." in printed
    lesson.write_text('title = "x"\n[[step]]\ntext = "t"\ncolour = 1\n')
    assert main(["check-lesson", str(lesson)]) == 2
    assert "our-arm.lesson.toml" in capsys.readouterr().err


def test_serve_shows_the_lesson_beside_the_scenario_file(tmp_path, clean) -> None:
    from gyrodemo.app.lessons import lesson as lessons
    from gyrodemo.app.lessons import own

    path = lab_file(tmp_path)
    path.with_name("our-arm.lesson.toml").write_text(
        'title = "Our own lesson"\n[[body]]\ntext = "Only on our arm."\n'
    )
    sc = register_scenario(gd.load_scenario_file(path))
    assert own.show_beside(path, sc.name) is not None
    try:
        assert lessons.lesson_for("our-arm").title == "Our own lesson"
        assert "Only on our arm." in lessons.html("our-arm")
        assert lessons.lesson_for("line-2dof").title != "Our own lesson"
    finally:
        lessons.forget_own("our-arm")


def test_a_sweep_spec_takes_a_scenario_file_on_its_own_arm(tmp_path, clean, capsys) -> None:
    path = lab_file(tmp_path, "duration_s = 2.0\n")
    spec = path.with_name("sweep.toml")
    spec.write_text(
        'base = "our-arm.toml"\nmetrics = ["max_path_deviation_m"]\n[grid]\nk_pg = [0.0, 20.4]\n'
    )
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "2"]) == 0  # spawned
    rows = (out / "results.csv").read_text().splitlines()
    assert len(rows) == 3 and "k_pg" in rows[0]
    deviations = [
        float(r.split(",")[rows[0].split(",").index("max_path_deviation_m")]) for r in rows[1:]
    ]
    assert deviations[1] < 0.6 * deviations[0]  # steering straightens the lab's arm


def test_a_sweep_of_one_s_own_arm_on_dask_is_refused_before_a_cluster_starts(
    tmp_path, clean, capsys
) -> None:
    path = lab_file(tmp_path)
    spec = path.with_name("sweep.toml")
    spec.write_text(
        'base = "our-arm.toml"\nmetrics = ["max_path_deviation_m"]\n[grid]\nk_pg = [0.0, 20.4]\n'
    )
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--dask", "local"]) == 2
    assert "runs on the local pool" in capsys.readouterr().err


def test_a_workspace_map_of_one_s_own_arm_says_where_steering_helps(tmp_path, clean, capsys):
    import csv

    flags = ["--urdf", str(SO100), "--ee-frame", "gripper", "--package-dir", str(ERD.parent)]
    flags += ["--lock-joint", "gripper", "--home", ",".join(map(str, HOME))]
    out = tmp_path / "map"
    command = ["sweep", *flags, "--workspace", "--pairs", "6", "--workers", "2", "--out", str(out)]
    assert main(command) == 0
    assert "6 pairs in" in capsys.readouterr().out
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 6 and not any(row["diverged"] == "True" for row in rows)
    # steering keeps the hand nearer the line on most of the arm's own start/goal pairs
    ratios = sorted(float(row["ratio"]) for row in rows)
    assert ratios[len(ratios) // 2] < 1.0
    summary = (out / "summary.md").read_text()
    assert "so100-own" in summary and "--package-dir" in summary  # the command to run it again
    # a robot named beside --urdf, a bare --workspace without it, Dask: each refused
    assert main(["sweep", *flags, "--workspace", "planar2", "--out", str(out)]) == 2
    assert "give --workspace alone" in capsys.readouterr().err
    assert main(["sweep", "--workspace", "--out", str(out)]) == 2
    assert "--urdf FILE --workspace" in capsys.readouterr().err
    assert main(["sweep", *flags, "--workspace", "--dask", "local", "--out", str(out)]) == 2
    assert "runs on the local pool" in capsys.readouterr().err
