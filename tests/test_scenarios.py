"""Scenario presets and validation."""

from __future__ import annotations

import dataclasses

import pytest
from tools.settings import with_text

import gyrodemo as gd

THESIS_IDS = [
    "tj-starts",
    "line-2dof",
    "line-3dof",
    "circle-3dof",
    "line-wam4",
    "se2-3dof",
    "wam7-tj-full",
    "wam7-tj-axis",
    "wam7-gyro-full",
    "wam7-gyro-axis",
    "joint-gyro",
]


def test_every_thesis_id_is_a_preset_with_a_reference() -> None:
    names = gd.scenario_names()
    for sid in THESIS_IDS:
        assert sid in names
        sc = gd.scenario(sid)
        assert sc.thesis_ref and sc.description and sc.notes


def test_every_gyroscopic_scenario_has_a_kg0_twin() -> None:
    names = set(gd.scenario_names())
    for name in names:
        sc = gd.scenario(name)
        if sc.k_pg > 0 or sc.k_og > 0 or sc.k_jg > 0:
            if name.endswith(("-chatter", "-filtered")):
                continue
            if name.endswith("-speednorm"):  # a schedule of a zero gain is zero: its base's twin
                base = name.removesuffix("-speednorm")
                zero = gd.with_changes(sc, k_pg=0.0, k_og=0.0, k_jg=0.0)
                assert gd.simulate(zero).metrics == gd.simulate(gd.scenario(f"{base}-kg0")).metrics
                continue
            twin = gd.scenario(f"{name}-kg0")
            assert twin.k_pg == twin.k_og == twin.k_jg == twin.k_obs == 0.0
            assert dataclasses.replace(
                twin,
                name=name,
                k_pg=sc.k_pg,
                k_og=sc.k_og,
                k_jg=sc.k_jg,
                k_obs=sc.k_obs,  # the obstacle's steering is gyroscopic too
                description=sc.description,
                notes=sc.notes,
                twin_of="",
            ) == dataclasses.replace(sc, twin_of="")


def test_scenario_is_frozen_and_replaceable() -> None:
    sc = gd.scenario("line-2dof")
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.k_pg = 1.0  # type: ignore[misc]
    assert dataclasses.replace(sc, k_pg=0.0).k_pg == 0.0


def test_thesis_values_are_parameters_as_printed() -> None:
    sc = gd.scenario("wam7-gyro-full")
    assert sc.K_p == 10.0 and sc.gamma == 1.0 and sc.k_pg == 30.0 and sc.k_og == 10.0
    assert sc.C_d == (2.5, 2.5, 0.5, 0.5, 0.1, 0.1, 0.1)
    sc = gd.scenario("line-wam4")
    assert sc.ape == "logcosh" and sc.lam == 40.0 and sc.C_d == (0.3, 4.0, 2.0, 4.0)


def test_unknown_scenario_lists_names() -> None:
    with pytest.raises(ValueError, match="valid scenarios: .*line-2dof"):
        gd.scenario("nope")


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"k_pg": "5000"}, r"k_pg=5000.0 is out of range; valid range is \[0, 1000\]"),
        ({"k_pg": "nan"}, "k_pg=nan is out of range"),
        ({"C_d": "-1"}, r"C_d=-1.0 is out of range; valid range is \[0, 50\]"),
        ({"ape": "cubic"}, "choose one of quadratic, logcosh"),
        ({"kpg": "1"}, "unknown scenario field 'kpg'; valid fields: .*k_pg"),
        ({"k_pg": "abc"}, "not a number"),
        ({"dt_s": "1"}, "dt_s=1.0 is out of range"),
    ],
)
def test_bad_changes_name_the_valid_range(changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        with_text(gd.scenario("line-2dof"), **changes)


def test_with_changes_parses_strings() -> None:
    sc = with_text(gd.scenario("line-3dof"), k_pg="50", C_d="1,2,3", ape="logcosh")
    assert sc.k_pg == 50.0 and sc.C_d == (1.0, 2.0, 3.0) and sc.ape == "logcosh"


def test_wrong_gain_length_is_a_clear_error() -> None:
    sc = with_text(gd.scenario("line-3dof"), C_d="1,2")
    with pytest.raises(ValueError, match="C_d needs 1 or 3 entries"):
        gd.Controller(gd.load_robot("planar3"), sc)


def test_bad_scenario_file_names_the_file(tmp_path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text('robot = "planar2"\nkp = 3\n')
    with pytest.raises(ValueError, match="broken.toml: unknown keys"):
        gd.load_scenario_file(path)


def test_every_setting_is_declared_with_its_section_and_every_number_with_its_range() -> None:

    from gyrodemo.settings_tables import FIELD_KINDS, PARAM_RANGES, UNITS

    for f in dataclasses.fields(gd.Scenario):
        assert f.metadata.get("section") in {
            "run",
            "start",
            "goal",
            "law",
            "orientation",
            "path",
            "plant",
            "thesis",
            "plugins",
            "about",
        }, f.name
    for name, kind in FIELD_KINDS.items():
        if kind in ("number", "gain") or (kind == "whole" and name != "seed"):
            assert name in PARAM_RANGES and name in UNITS, name


def test_each_section_view_holds_exactly_its_section_s_settings() -> None:
    from gyrodemo.sections import SECTION_CLASSES
    from gyrodemo.settings_tables import SECTIONS

    fields = {f.name for f in dataclasses.fields(gd.Scenario)}
    sc = gd.with_changes(gd.scenario("line-2dof-chatter"), k_pg=12.0)
    for section, cls in SECTION_CLASSES.items():
        declared = {name for name, s in SECTIONS.items() if s == section and name in fields}
        assert {f.name for f in dataclasses.fields(cls)} == declared, section
        view = getattr(sc, f"{section}_settings")
        assert all(getattr(view, n) == getattr(sc, n) for n in declared)
    assert sc.law_settings.k_pg == 12.0 and sc.plant_settings.encoder_bits == sc.encoder_bits
