"""A change from the preset is said wherever the run is shown: library line, demo, page, figure."""

from __future__ import annotations

import json

import pytest

import gyrodemo as gd
from gyrodemo import demo_file
from gyrodemo.preset_changes import SLIDER_LABELS, changes_line, tape_changes_line
from gyrodemo.studies import figures
from gyrodemo.tape import ChangeEvent, Tape


def cup() -> gd.Scenario:
    return gd.scenario("wam7-gyro-axis")


def test_the_line_names_each_change_with_the_slider_s_symbol_and_the_preset_value():
    sc = cup()
    assert changes_line(sc) == ""  # nothing differs: no line
    assert changes_line(gd.with_changes(sc, k_og=0.0)) == f"k_o^g = 0 (preset {sc.k_og:g})"
    assert SLIDER_LABELS["k_og"].startswith("k_o^g ")  # the symbol the slider shows
    line = changes_line(gd.with_changes(sc, k_og=0.0, rho=20.0, coulomb=0.05))
    assert line == f"k_o^g = 0 (preset {sc.k_og:g}) · friction = 0.05 N m (preset 0 N m)" + (
        " · rho field = 20 (preset 100)"
    )
    assert changes_line(gd.with_changes(sc, k_og=sc.k_og)) == ""  # set back: gone
    # a twin differs from its own preset in nothing
    assert changes_line(gd.scenario("wam7-gyro-axis-kg0")) == ""


def test_a_tape_s_line_has_its_start_and_what_changed_while_it_ran():
    sc = gd.with_changes(cup(), k_og=0.0)
    tape = Tape(sc, "wam7", sc.dt_s, (ChangeEvent(1700, {"k_pg": 60.0}),), 3000)
    assert tape_changes_line(tape) == (
        f"k_o^g = 0 (preset {cup().k_og:g}); during the run: k_p^g = 60 from t = 1.70 s"
    )
    assert tape_changes_line(Tape(cup(), "wam7", sc.dt_s, (), 3000)) == ""


def test_a_saved_demo_says_what_it_changed_and_reads_back():
    sc = gd.with_changes(cup(), k_og=0.0)
    text = demo_file.to_json(demo_file.Demo(Tape(sc, "wam7", sc.dt_s, (), 100)))
    assert json.loads(text)["changed_from_preset"] == f"k_o^g = 0 (preset {cup().k_og:g})"
    assert demo_file.from_json(text).tape.scenario == sc
    plain = demo_file.to_json(demo_file.Demo(Tape(cup(), "wam7", sc.dt_s, (), 100)))
    assert "changed_from_preset" not in json.loads(plain)
    bad = json.loads(text) | {"changed_from_preset": 5}
    try:
        demo_file.from_json(json.dumps(bad))
    except demo_file.InvalidDemo as err:
        assert "changed_from_preset" in str(err)
    else:
        raise AssertionError("a non-text note was read")


def test_the_figure_s_title_says_what_changed(tmp_path, monkeypatch):
    titles: list[str] = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: titles.append(fig._suptitle.get_text()))
    sc = gd.with_changes(gd.scenario("line-2dof"), duration_s=0.5)
    res = gd.simulate(gd.with_changes(sc, k_pg=0.0))
    figures.plot_result(res, tmp_path / "f.png")
    figures.plot_result(gd.simulate(gd.scenario("line-2dof")), tmp_path / "g.png")
    assert "\nchanged from the preset: duration = 0.5 s (preset 8 s)" in titles[0]
    assert "k_p^g = 0 (preset 100)" in titles[0] and "changed" not in titles[1]


@pytest.mark.slow
def test_a_published_page_says_what_changed_in_its_title_and_beside_the_player(tmp_path):
    from gyrodemo.app.jobs.publish import publish

    base = gd.with_changes(gd.scenario("line-2dof"), duration_s=0.5)
    publish(tmp_path / "changed", scenario=gd.with_changes(base, k_pg=0.0))
    page = (tmp_path / "changed" / "index.html").read_text()
    title = page.split("<title>")[1].split("</title>")[0]
    assert "changed from the preset: " in title and "k_p^g = 0 (preset" in title
    assert "Changed from the preset:</b>" in page
    assert "k_p^g = 0" in (tmp_path / "changed" / "README.txt").read_text()
    publish(tmp_path / "plain", scenario=gd.scenario("tj-starts"))
    assert "hanged from the preset" not in (tmp_path / "plain" / "index.html").read_text()
