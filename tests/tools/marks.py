"""Marks the tests share: which cases of a test over many run in the inner loop."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import pytest


def slow_but(cases: Iterable[Any], *fast: Any) -> list[Any]:
    """``cases`` for ``parametrize``, each marked ``slow`` but the ``fast`` ones.

    A test over every scenario (or path, or lesson) keeps a case or two in the inner loop;
    the full suite runs them all.
    """
    cases = list(cases)
    missing = [f for f in fast if f not in cases]
    assert not missing, f"not among the cases: {missing}"
    return [case if case in fast else pytest.param(case, marks=pytest.mark.slow) for case in cases]
