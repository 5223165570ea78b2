"""The documentation tells the truth: the settings page is current, every link resolves,
and the README stays a short front door."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from gyrodemo.settings_doc import settings_markdown
from gyrodemo.settings_tables import SECTIONS

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_the_settings_page_is_what_the_declarations_write():
    committed = (ROOT / "docs" / "settings.md").read_text(encoding="utf-8")
    assert committed == settings_markdown(), (
        "docs/settings.md is stale: python -m gyrodemo.settings_doc docs/settings.md"
    )


def test_the_settings_page_lists_every_flat_name_under_its_part():
    page = settings_markdown()
    parts = re.split(r"^## ", page, flags=re.MULTILINE)
    for name, section in SECTIONS.items():
        if name == "plugin_params":
            continue
        holding = [p for p in parts if f"| `{name}` |" in p]
        assert len(holding) == 1, name
        assert holding[0].lower().startswith(section), (name, section)


def test_every_relative_link_and_image_in_the_docs_resolves():
    missing = []
    for page in PAGES:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text(encoding="utf-8")):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            if not (page.parent / target.split("#")[0]).exists():
                missing.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not missing


def test_the_readme_is_a_short_front_door_with_the_two_commands():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 150
    commands = [ln.strip() for ln in readme.splitlines() if ln.startswith("    python3 -m venv")]
    assert commands == [
        "python3 -m venv .venv && . .venv/bin/activate && pip install -e . && gyrodemo serve",
        'python3 -m venv .venv && . .venv/bin/activate && pip install -e ".[test]"'
        " && python -m pytest -q",
    ]


#: A path in the repository as text cites it: app/…, gyrodemo/…, tests/…, docs/…, …
CITED_PATH = re.compile(
    r"(?<![\w./-])((?:app|gyrodemo|tests|docs|assets|examples|\.ci)/[\w./-]*\w)"
)
CITING_SUFFIXES = {".py", ".md", ".toml", ".txt", ""}


def _repository_files() -> list[Path]:
    listed = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=False
    ).stdout.split()
    if listed:
        return [ROOT / name for name in listed]
    return [p for p in ROOT.rglob("*") if p.is_file() and ".git" not in p.parts]  # no git


def test_nothing_in_the_repository_cites_a_file_that_is_not_in_it():
    missing = []
    for path in _repository_files():
        if path.suffix not in CITING_SUFFIXES or not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for cited in CITED_PATH.findall(text):
            cited = cited.rstrip(".")
            if "*" not in cited and not (ROOT / cited).exists():
                missing.append(f"{path.relative_to(ROOT)} cites {cited}")
    assert not missing, "\n".join(missing)
