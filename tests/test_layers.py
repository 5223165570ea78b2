"""The library's layers: it never imports viser, and its errors are typed."""

from __future__ import annotations

import ast
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import gyrodemo as gd


def _library_modules() -> list[str]:
    """Every module of the library proper."""
    names = ["gyrodemo"]
    for info in pkgutil.walk_packages(gd.__path__, "gyrodemo."):
        # (the app is viser's; __main__ runs the CLI when imported)
        if not info.name.startswith(("gyrodemo.app", "gyrodemo.assets", "gyrodemo.__main__")):
            names.append(info.name)
    return names


def test_no_library_module_imports_viser():
    modules = _library_modules()
    assert "gyrodemo.studies.reproduce" in modules and "gyrodemo.cli" in modules
    code = (
        "import importlib, sys\n"
        f"for name in {modules!r}:\n"
        "    importlib.import_module(name)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'viser'))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_a_bad_scenario_value_is_an_invalid_scenario_that_names_what_is_valid():
    with pytest.raises(
        gd.InvalidScenario, match=r"k_pg=-1 is out of range; valid range is \[0, 1000\]"
    ):
        gd.with_changes(gd.scenario("line-2dof"), k_pg=-1)
    with pytest.raises(gd.InvalidScenario, match="valid scenarios: circle-3dof"):
        gd.scenario("no-such-scenario")
    # callers that caught ValueError before there were typed errors still do
    assert issubclass(gd.InvalidScenario, ValueError)
    assert issubclass(gd.InvalidScenario, gd.GyrodemoError)


def test_a_diverging_run_raises_a_gyrodemo_error_with_the_run_so_far():
    sc = gd.with_changes(gd.scenario("line-2dof"), K_p=2000.0, C_d=0.0, dt_s=0.01, duration_s=5.0)
    with pytest.raises(gd.SimulationDiverged) as caught:
        gd.simulate(sc)
    err = caught.value
    assert isinstance(err, gd.GyrodemoError) and isinstance(err, RuntimeError)
    assert err.result is not None and len(err.result.t) > 0 and err.time_s > 0.0
    from gyrodemo.simulation import SimulationDiverged  # the old address still works

    assert SimulationDiverged is gd.SimulationDiverged


APP = Path(__file__).resolve().parents[1] / "app"


def _app_parts_imported(source: Path, package: str) -> set[str]:
    """The parts of the app a module imports: a subpackage's name, or "flat" for a module at
    app/'s top level. ``package``: the module's package, dotted under the app."""
    tree = ast.parse(source.read_text(encoding="utf-8"))
    names: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
            if node.module:
                names.append(".".join([*base, node.module]))
            else:
                names += [".".join([*base, alias.name]) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("gyrodemo.app"):
            names.append("app" + node.module[len("gyrodemo.app") :])
        elif isinstance(node, ast.Import):
            names += ["app" + a.name[12:] for a in node.names if a.name.startswith("gyrodemo.app")]
    parts = set()
    for name in names:
        first = name.split(".")[1] if "." in name else ""
        if not first:
            continue
        parts.add(first if (APP / first / "__init__.py").exists() else "flat")
    return parts


def _declared(init: Path) -> set[str]:
    doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))) or ""
    line = next((ln for ln in doc.splitlines() if ln.startswith("App imports:")), None)
    assert line is not None, f"{init}: its docstring says no 'App imports:' line"
    listed = {p.strip() for p in line.split(":", 1)[1].split(",")}
    return set() if listed == {"none"} else listed


@pytest.mark.parametrize("package", sorted(p.parent.name for p in APP.glob("*/__init__.py")))
def test_each_app_package_imports_only_the_parts_its_docstring_declares(package):
    allowed = _declared(APP / package / "__init__.py") | {package}
    for module in sorted((APP / package).glob("*.py")):
        imported = _app_parts_imported(module, f"app.{package}")
        assert imported <= allowed, f"{module.name} imports {sorted(imported - allowed)}"


def test_the_import_check_sees_relative_and_absolute_imports(tmp_path):
    module = tmp_path / "m.py"
    module.write_text(
        "from .inbound import Gate\nfrom ..session import Session\n"
        "from gyrodemo.app.wire import devices\nfrom .. import probe\n"
    )
    assert _app_parts_imported(module, "app.wire") == {"wire", "flat"}


def _declared_graph() -> dict[str, set[str]]:
    return {init.parent.name: _declared(init) for init in sorted(APP.glob("*/__init__.py"))}


def test_the_declared_directions_have_no_cycle_and_nothing_imports_the_top():
    graph = _declared_graph()
    assert {"wire", "live", "lessons", "scene", "jobs", "classroom", "gui", "sandbox"} <= set(graph)
    for package, allowed in graph.items():
        # "flat" would be the top (server, clients), which puts the packages together
        assert allowed <= set(graph), f"{package} declares {sorted(allowed - set(graph))}"
    order: list[str] = []
    while len(order) < len(graph):  # peel off a package whose imports are all placed
        ready = [p for p in graph if p not in order and graph[p] <= set(order)]
        assert ready, f"a cycle among {sorted(set(graph) - set(order))}"
        order += sorted(ready)
    assert order.index("wire") < order.index("scene") < order.index("gui")


def test_the_only_modules_at_the_apps_top_are_the_two_that_put_it_together():
    assert sorted(p.name for p in APP.glob("*.py")) == ["__init__.py", "clients.py", "server.py"]


def _imports_viser(module: Path) -> bool:
    tree = ast.parse(module.read_text(encoding="utf-8"))
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    return any(m.split(".")[0] == "viser" for m in imported)


@pytest.mark.parametrize("package", ["live", "lessons"])
def test_the_live_run_and_the_lessons_never_import_viser(package):
    for module in sorted((APP / package).glob("*.py")):
        assert not _imports_viser(module), module.name


@pytest.mark.parametrize("module", ["framing.py", "arm_surface.py"])
def test_the_camera_framing_is_pure_numpy_and_never_imports_viser(module):
    assert not _imports_viser(APP / "scene" / module)
