"""Render the report's sections as markdown."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from gyrodemo.studies.report import prose
from gyrodemo.studies.report.rows import Row, Section


# ------------------------------------------------------------------------- markdown
def _fmt(x: float | None, text: str) -> str:
    if text:
        return text
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x:.3g}"


def _row_md(row: Row) -> str:
    ratio = row.ratio
    rtxt = "—" if ratio is None else f"{ratio:.2f}" + (" ⚠" if row.off else "")
    unit = f" {row.unit}" if row.unit else ""
    cells = [
        row.scenario,
        row.ref,
        row.quantity + (f" ({row.unit})" if row.unit else ""),
        _fmt(row.thesis, row.thesis_text),
        _fmt(row.ours, row.ours_text),
        rtxt,
        row.note,
    ]
    del unit
    return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"


def render(sections: list[Section], doc: Mapping[str, Any], fig_rel: str) -> str:
    """The report as markdown: summary, one table of every number, then a section per scenario."""
    thesis_sections = [s for s in sections if not s.beyond]
    beyond = [s for s in sections if s.beyond]
    rows = [r for s in thesis_sections for r in s.rows]
    off = [r for r in rows if r.off]
    quick = " — QUICK mode: shortened runs" if doc["quick"] else ""
    lines = [
        "# Reproduction of the thesis's results",
        "",
        prose.text("report-intro"),
        "",
        f"Runs: {doc['runs']}; wall time {doc['wall_time_s']:.0f} s (simulation "
        f"{doc['simulation_time_s']:.0f} s){quick}. "
        f"{len(rows)} rows, {len(off)} beyond 30 %.",
        "",
        "| scenario | thesis | quantity | thesis value | ours | ratio | note |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [_row_md(r) for r in rows]
    lines += _sections_md(thesis_sections, "##", fig_rel)
    if beyond:
        lines += ["", "## Beyond the thesis", "", prose.text("beyond-intro"), ""]
        lines += [
            "| scenario | ref | quantity | thesis's method or value | ours | ratio | note |",
            "|---|---|---|---|---|---|---|",
        ]
        lines += [_row_md(r) for s in beyond for r in s.rows]
        lines += _sections_md(beyond, "###", fig_rel)
    return "\n".join(lines) + "\n"


def _sections_md(sections: list[Section], heading: str, fig_rel: str) -> list[str]:
    lines: list[str] = []
    for s in sections:
        lines += ["", f"{heading} {s.title} ({s.ref})", "", f'<a id="{s.id}"></a>', "", s.body, ""]
        for name, caption in s.figures:
            lines += [f"![{caption}]({fig_rel}/{name})", "", f"*{caption}*", ""]
    return lines


def write_report(
    path: Path, sections: list[Section], doc: Mapping[str, Any], fig_dir: Path
) -> None:
    """Write the markdown report; figure links are relative to the report."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        rel = fig_dir.resolve().relative_to(path.parent.resolve()).as_posix()
    except ValueError:
        rel = fig_dir.resolve().as_posix()
    path.write_text(render(sections, doc, rel))
