"""What a setting's control shows and takes: the declared sliders, their labels, exact values.

The sliders' ends, steps and labels are the settings' own declarations (``gd.SLIDERS``);
the valid range (``gd.PARAM_RANGES``) is the gate's and the library's. The presenter's
panel and a student's sandbox both build theirs from here.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable

import gyrodemo as gd
from gyrodemo import gains, paths
from gyrodemo.messages import quote
from gyrodemo.preset_changes import CHOICE_LABELS

SliderSpec = tuple[str, str, float, float, float]
"""(field, label, UI low, UI high, step): a setting's declared slider (``gd.SLIDERS``)."""


def declared_sliders(fields: Iterable[str], prefix: str = "") -> tuple[SliderSpec, ...]:
    """The sliders of ``fields`` as the settings declare them (labels after ``prefix``).

    The ends are the UI's; the valid range (``gd.PARAM_RANGES``) is the gate's and the
    library's. The presenter's panel and a student's sandbox both build theirs from here.
    """
    return tuple(
        (field, prefix + s.label, s.low, s.high, s.step)
        for field, s in ((field, gd.SLIDERS[field]) for field in fields)
    )


GAIN_SLIDERS = declared_sliders(("K_p", "C_d", "k_pg", "k_og", "lam", "gamma", "lam_o", "k_jg"))
PATH_SLIDERS = declared_sliders(name for name, p in paths.path_params().items() if p.slider)
"""Every registered path's sliders, from the parameters each path declares."""
PATH_FIELDS = frozenset(field for field, *_ in PATH_SLIDERS)
SCHEDULE_SLIDERS = declared_sliders(name for name, p in gains.gain_params().items() if p.slider)
"""Every registered k_p^g schedule's sliders, shown while that schedule is chosen."""
SCHEDULE_FIELDS = frozenset(field for field, *_ in SCHEDULE_SLIDERS)
SIM_SLIDERS = declared_sliders(("control_rate_hz", "velocity_noise"))
LABELS: dict[str, str] = {
    **{
        field: label
        for field, label, *_ in (*GAIN_SLIDERS, *SCHEDULE_SLIDERS, *PATH_SLIDERS, *SIM_SLIDERS)
    },
    **CHOICE_LABELS,
}
"""Each slider's and dropdown's scenario field and the label the student sees."""


def in_labels(message: str) -> str:
    """A library message in the panel's words.

    ``k_pg=-5 is out of range`` becomes ``-5 is out of range`` (the notice's title names
    the control), and a field named elsewhere in it gets its label, in quotes.
    """
    for field, label in LABELS.items():
        message = re.sub(rf"\b{re.escape(field)}=", "", message, count=1)
        message = re.sub(rf"\b{re.escape(field)}\b", f"“{label}”", message)
    return message


EXACT_LABEL = "Exact value"
EXACT_MAX_CHARS = 64
WORD_LABEL = "Word to write"
WORD_MAX_CHARS = 64
"""What the gate lets through; the path's own check then says what it writes (a-z, 12)."""


def parse_exact(text: str) -> tuple[str, float]:
    """Parse an "Exact value" entry, ``NAME = NUMBER``, to (scenario field, value).

    NAME is a scenario field (``k_pg``) or a slider's label (``k_p^g gyro pos``), any
    case; NUMBER is any finite float Python reads (``1000``, ``1e3``, ``2.5e1``).

    Raises:
        ValueError: Not of that form, an unknown name or not a finite number; the message
            says what is valid.

    """
    name, sep, number = text.rpartition("=")  # a label may hold "=" ("0=all")
    if not sep:
        raise ValueError("type NAME = NUMBER, e.g. k_pg = 1000")
    key = " ".join(name.split()).casefold()
    fields = {f.casefold(): f for f in LABELS} | {lb.casefold(): f for f, lb in LABELS.items()}
    if key not in fields:
        raise ValueError(f"{quote(name.strip())} is not a slider; use one of {', '.join(LABELS)}")
    try:
        value = float(number.strip())
    except ValueError:
        raise ValueError(f"{quote(number.strip())} is not a number (e.g. 1000 or 1e3)") from None
    if not math.isfinite(value):
        raise ValueError(f"{quote(number.strip())} is not a finite number")
    return fields[key], value


def shown_value(value: float | tuple[float, ...]) -> float:
    """A per-axis gain as one slider value: its largest entry."""
    return float(max(value)) if isinstance(value, tuple) else float(value)


def scaled(current: float | tuple[float, ...], value: float) -> float | tuple[float, ...]:
    """Apply a slider value to a gain: a per-axis tuple is scaled so its largest entry = value."""
    if not isinstance(current, tuple):
        return float(value)
    top = max(current)
    if top <= 0.0:
        return tuple(float(value) for _ in current)
    return tuple(c * float(value) / top for c in current)


def slider_range(field: str, lo: float, hi: float, value: float) -> tuple[float, float]:
    """UI range clipped to the library's valid range, widened to show ``value``."""
    plo, phi = gd.PARAM_RANGES[field]
    return max(plo, min(lo, value)), min(phi, max(hi, value))
