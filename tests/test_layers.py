"""The library's layers: it never imports viser, and its errors are typed."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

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
    assert "gyrodemo.reproduce" in modules and "gyrodemo.cli" in modules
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
