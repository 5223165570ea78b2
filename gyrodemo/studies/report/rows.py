"""Report building blocks: a row beside the thesis, a section, small formatters."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

from gyrodemo.scenario import scenario
from gyrodemo.scenario_fields import Scenario
from gyrodemo.simulation import Result

Runs = Mapping[str, Result]
Extra = dict[str, dict[str, float]]

TOLERANCE = 0.30
"""Relative difference from the thesis above which a row needs a cause in its note."""


@dataclasses.dataclass(kw_only=True)
class Row:
    """One reported number: the thesis's value beside ours (every field by name)."""

    scenario: str
    ref: str
    quantity: str
    thesis: float | None
    ours: float | None
    unit: str = ""
    note: str = ""
    thesis_text: str = ""
    """Shown instead of ``thesis`` (qualitative claims, bounds such as '≤ 1.5')."""
    ours_text: str = ""
    """Shown instead of ``ours`` (lists of sweep values)."""
    bound: bool = False
    """The thesis value is an upper bound: ours matches if it is below."""

    @property
    def ratio(self) -> float | None:
        """Ours / thesis, when both are numbers."""
        if self.thesis is None or self.ours is None or self.thesis == 0:
            return None
        return self.ours / self.thesis

    @property
    def off(self) -> bool:
        """True when ours differs from the thesis by more than :data:`TOLERANCE`."""
        r = self.ratio
        if r is None:
            return False
        if self.bound:
            return r > 1.0 + TOLERANCE
        return abs(r - 1.0) > TOLERANCE


@dataclasses.dataclass
class Section:
    """A scenario's part of the report."""

    id: str
    title: str
    ref: str
    body: str
    rows: list[Row]
    figures: list[tuple[str, str]]
    """(file name in the figure directory, caption)."""
    beyond: bool = False
    """Beyond the thesis (its Ch. 5 future work): reported after the thesis's results."""


def m(res: Result, key: str) -> float:
    """A metric of a run (NaN when absent)."""
    return float(res.metrics.get(key, math.nan))


def thesis(res: Result, run_id: str, key: str, scale: float = 1.0) -> float:
    """The thesis's number for metric ``key`` of run ``run_id``, from its scenario file.

    A preset's run reads the scenario's ``[thesis]`` table; a variant ``preset/variant``
    reads ``[thesis_runs."variant"]``, and falls back to ``[thesis]`` when the variant is
    the preset itself: a sweep point ``name=value`` at the preset's own value. ``scale``
    converts the unit (100: metres to centimetres).

    Raises:
        KeyError: The scenario file has no such number; the message names the table.

    """
    sc = res.scenario
    table: Mapping[str, float] = sc.thesis
    if "/" in run_id:
        preset, variant = run_id.split("/", 1)
        table = sc.thesis_runs.get(variant, {})
        if key not in table and _is_the_preset(scenario(preset), variant):
            table = sc.thesis
    if key not in table:
        raise KeyError(f"no thesis number {key!r} for {run_id} in its scenario file")
    return float(table[key]) * scale


def _is_the_preset(preset: Scenario, variant: str) -> bool:
    """True when ``variant`` is ``name=value`` pairs that the preset already has."""
    try:
        pairs = [part.split("=", 1) for part in variant.split(",")]
        return all(float(preset.value(name)) == float(value) for name, value in pairs)
    except (ValueError, TypeError):  # not name=value, an unknown name, or not a number
        return False


def cm(x: float) -> str:
    """Metres as a centimetre string with one decimal."""
    return f"{100 * x:.1f}"


def start_label(res: Result) -> str:
    """Legend label of a run by its start position."""
    return f"start ({res.x[0, 0]:.2f}, {res.x[0, 1]:.2f})"


def kpg_sweep_row(
    scenario: str,
    ref: str,
    gains: tuple[float, ...] | list[float],
    deviations: list[float],
    thesis_text: str,
) -> Row:
    """The row of a k_p^g sweep: max line deviation per gain, and whether it is monotone."""
    monotone = all(a >= b for a, b in zip(deviations, deviations[1:]))
    return Row(
        scenario=scenario,
        ref=ref,
        quantity="max line deviation for k_p^g = " + ", ".join(f"{k:g}" for k in gains),
        thesis=None,
        ours=None,
        unit="cm",
        note="Monotone in k_p^g" if monotone else "Not monotone in k_p^g",
        thesis_text=thesis_text,
        ours_text=", ".join(cm(d) for d in deviations),
    )
