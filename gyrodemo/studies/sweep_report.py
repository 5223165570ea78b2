"""A sweep's table, figure and summary, written to a folder.

- ``results.csv``: one row per run, one column per varied field, one per metric, and
  ``diverged``; ``results.parquet`` too when pyarrow is installed;
- ``map.png``: a heat map of the first metric over the first two fields (a line per
  value of the second field when there is one field, or more than two);
- ``summary.md``: what ran, how long it took, and the best and worst cells of each metric.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from gyrodemo.studies.sweeps import Row, SweepSpec


def columns(spec: SweepSpec) -> list[str]:
    """The table's columns: the varied fields, the metrics, ``diverged``."""
    return [*spec.grid, *spec.metrics, "diverged"]


def write_csv(rows: Sequence[Row], spec: SweepSpec, path: Path) -> None:
    """The table as CSV (NaN as an empty field, diverged as true/false)."""
    names = columns(spec)
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(names)
        for row in rows:
            writer.writerow([_cell(row[name]) for name in names])


def write_parquet(rows: Sequence[Row], spec: SweepSpec, path: Path) -> bool:
    """The table as Parquet if pyarrow is installed; False (nothing written) if not."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    names = columns(spec)
    table = pa.table({name: [row[name] for row in rows] for name in names})
    pq.write_table(table, path)
    return True


def write_figure(rows: Sequence[Row], spec: SweepSpec, path: Path) -> None:
    """A heat map of the first metric over the first two fields, or lines over one field."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metric = spec.metrics[0]
    fields = list(spec.grid)
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if len(fields) >= 2:
        xs, ys = spec.grid[fields[0]], spec.grid[fields[1]]
        grid = np.full((len(ys), len(xs)), np.nan)
        rows = [r for r in rows if all(r[f] == spec.grid[f][0] for f in fields[2:])]
        for row in rows:  # (a 2-D slice: any further field at its first value)
            i, j = ys.index(row[fields[1]]), xs.index(row[fields[0]])
            if not row["diverged"]:
                grid[i, j] = row[metric]
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs], rotation=45)
        ax.set_yticks(range(len(ys)), [f"{y:g}" for y in ys])
        ax.set_xlabel(fields[0])
        ax.set_ylabel(fields[1])
        fig.colorbar(image, ax=ax, label=metric)
        for row in rows:
            if row["diverged"]:
                i, j = ys.index(row[fields[1]]), xs.index(row[fields[0]])
                ax.text(j, i, "×", ha="center", va="center", color="red")
        ax.set_title(f"{spec.base.name}: {metric} (× diverged)")
    else:
        xs = spec.grid[fields[0]]
        values = [row[metric] if not row["diverged"] else math.nan for row in rows]
        ax.plot(xs, values, "o-")
        ax.set_xlabel(fields[0])
        ax.set_ylabel(metric)
        ax.set_title(spec.base.name)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary(rows: Sequence[Row], spec: SweepSpec, seconds: float, where: str) -> str:
    """The markdown summary: the sweep, its timing, best and worst cell of each metric."""
    diverged = sum(1 for row in rows if row["diverged"])
    grid = ", ".join(f"{k} ∈ {{{', '.join(f'{v:g}' for v in vs)}}}" for k, vs in spec.grid.items())
    lines = [
        f"# Sweep of {spec.base.name}",
        "",
        f"{len(rows)} runs ({grid}) in {seconds:.1f} s on {where}; {diverged} diverged.",
        "",
        "| metric | lowest | at | highest | at |",
        "|---|---|---|---|---|",
    ]
    ok = [row for row in rows if not row["diverged"]]
    for metric in spec.metrics:
        valued = [row for row in ok if math.isfinite(row[metric])]
        if not valued:
            lines.append(f"| {metric} | – | – | – | – |")
            continue
        lo = min(valued, key=lambda r: r[metric])
        hi = max(valued, key=lambda r: r[metric])
        low, high = f"{lo[metric]:.4g} | {_at(lo, spec)}", f"{hi[metric]:.4g} | {_at(hi, spec)}"
        lines.append(f"| {metric} | {low} | {high} |")
    return "\n".join(lines) + "\n"


def write_all(
    rows: Sequence[Row], spec: SweepSpec, out: Path, seconds: float, where: str
) -> list[Path]:
    """Write the table, figure and summary into ``out``; the files written."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "results.csv", out / "map.png", out / "summary.md"]
    write_csv(rows, spec, written[0])
    write_figure(rows, spec, written[1])
    written[2].write_text(summary(rows, spec, seconds, where), encoding="utf-8")
    if write_parquet(rows, spec, out / "results.parquet"):
        written.append(out / "results.parquet")
    return written


def _cell(value: object) -> object:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return ""
    if isinstance(value, float):
        return f"{value:.9g}"
    return value


def _at(row: Row, spec: SweepSpec) -> str:
    return ", ".join(f"{k} = {row[k]:g}" for k in spec.grid)
