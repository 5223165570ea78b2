"""What an installed package relies on: its data found through the package, not the repo."""

from __future__ import annotations

import importlib.metadata
import importlib.resources
import subprocess
import sys
from pathlib import Path

import pytest
import viser
from tools.waits import free_port, wait_for

import gyrodemo as gd
from gyrodemo.app.lessons import lesson as lessons
from gyrodemo.app.wire import receive_loop, viser_compat
from gyrodemo.resources import robots_dir, scenarios_dir

REPO = Path(__file__).resolve().parents[1]

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def test_data_is_found_through_the_package_not_a_repo_path():
    root = importlib.resources.files("gyrodemo.assets")
    names = sorted(p.name.removesuffix(".toml") for p in (root / "scenarios").iterdir())
    assert gd.scenario_names() == [n for n in names if not n.startswith("__")]
    assert (root / "robots" / "wam7.urdf").is_file()
    assert scenarios_dir() == Path(str(root)) / "scenarios"
    assert robots_dir() == Path(str(root)) / "robots"


def test_every_shipped_file_of_the_repo_is_declared_as_package_data():
    """A file added to assets/, app/ or gyrodemo/ must ship, or the wheel breaks as in issue 7."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    mapped = config["package-dir"]

    def folder_of(package: str) -> Path:
        for name, folder in mapped.items():
            if package == name or package.startswith(name + "."):
                return REPO / folder / Path(*package[len(name) :].split(".")[1:])
        return REPO / Path(*package.split("."))

    declared = [
        (folder_of(package), patterns) for package, patterns in config["package-data"].items()
    ]

    def shipped(path: Path) -> bool:
        return any(
            path.is_relative_to(folder) and path.relative_to(folder).match(pattern)
            for folder, patterns in declared
            for pattern in patterns
        )

    for folder in [*mapped.values(), "gyrodemo"]:
        for path in (REPO / folder).rglob("*"):
            if path.is_dir() or path.suffix in (".py", ".pyc") or "__pycache__" in path.parts:
                continue
            assert shipped(path), f"{path.relative_to(REPO)} is not package data"


def test_every_scenario_has_a_lesson_read_from_the_package():
    default = lessons.text("no-such-scenario")
    assert default.startswith("#")
    for name in gd.scenario_names():
        assert lessons.text(name).strip()
    assert lessons.text("wam7-gyro-axis") != default


@pytest.mark.parametrize("name", ["../../pyproject", "/etc/passwd", "line-2dof/../line-2dof"])
def test_a_scenario_name_is_never_turned_into_a_path(name):
    with pytest.raises(ValueError, match="unknown scenario"):
        gd.scenario(name)


def test_the_version_is_the_installed_distributions():
    assert gd.__version__ == importlib.metadata.version("gyrodemo")
    out = subprocess.run(
        [sys.executable, "-m", "gyrodemo", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == f"gyrodemo {gd.__version__}"


@pytest.mark.slow
def test_the_library_never_imports_viser():
    code = (
        "import sys, gyrodemo as gd, gyrodemo.studies.report, gyrodemo.cli\n"
        "gd.simulate(gd.with_changes(gd.scenario('line-2dof'), duration_s=0.05))\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'viser' or "
        "m.startswith('gyrodemo.app')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_viser_internals_the_app_uses_are_there():
    """Fails loudly when viser changes: move the pin only together with viser_compat."""
    assert viser_compat.missing_internals() == []
    viser_compat.check()
    deps = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["dependencies"]
    (pin,) = [d for d in deps if d.startswith("viser")]
    assert pin == f"viser=={viser_compat.SUPPORTED_VERSION}"  # exactly the release checked
    assert viser_compat.viser.__version__ == viser_compat.SUPPORTED_VERSION


def test_a_different_viser_is_refused_with_a_message(monkeypatch):
    monkeypatch.setattr(viser_compat.viser, "__version__", "1.2.0")
    with pytest.raises(viser_compat.ViserMismatch, match=r"needs viser 1\.1\.1, found 1\.2\.0"):
        viser_compat.check()
    monkeypatch.setattr(viser_compat, "INTERNALS", (("viser.ViserServer", "_no_such"),))
    assert viser_compat.missing_internals() == ["viser.ViserServer._no_such"]


@pytest.mark.live
def test_a_running_server_has_the_internals_the_app_uses():
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        assert viser_compat.missing_internals(server) == []
    finally:
        server.stop()


def test_every_library_package_is_listed_for_the_wheel() -> None:
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]

    root = Path(__file__).parents[1]
    listed = set(
        tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    )
    found = {
        ".".join(init.parent.relative_to(root).parts)
        for init in (root / "gyrodemo").rglob("__init__.py")
        if "__pycache__" not in init.parts
    }
    assert found <= listed, found - listed


@pytest.mark.live
def test_a_connection_that_came_before_the_gate_is_closed_not_served_ungated():
    import math

    from tools.wire import CAMERA, WireClient

    from gyrodemo.app.wire.inbound import Gate

    nan_camera = {**CAMERA, "position": [math.nan, 0.0, 0.0]}  # a gate refuses it
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        early = WireClient(f"ws://127.0.0.1:{server.get_port()}")
        assert wait_for(lambda: len(server._websock_server._live_connections) == 1)
        gate = Gate(on_refused=lambda *args: None)
        receive_loop.install_gate(server, gate)
        # served through the gate (its receive loop waited for it), or closed: never ungated
        refused = gate.stats.refused
        if early.close_reason is None:
            early.send("ViewerCameraMessage", **nan_camera)
        assert wait_for(
            lambda: (
                early.close_reason == "the server is starting: reconnect"
                or gate.stats.refused > refused
            )
        )
        late = WireClient(f"ws://127.0.0.1:{server.get_port()}")  # through the gate
        assert wait_for(lambda: late.received > 0)
        refused = gate.stats.refused
        late.send("ViewerCameraMessage", **nan_camera)
        assert wait_for(lambda: gate.stats.refused > refused)
        assert late.close_reason is None
        late.close()
    finally:
        server.stop()
