"""Scenario changes written as text, the way ``gyrodemo run --set`` takes them."""

from __future__ import annotations

import gyrodemo as gd
from gyrodemo.settings_text import parse_assignments


def with_text(sc: gd.Scenario, **text: str) -> gd.Scenario:
    """``gd.with_changes`` with every value given as ``--set`` text (parsed, then checked)."""
    return gd.with_changes(sc, **parse_assignments([f"{k}={v}" for k, v in text.items()]))
