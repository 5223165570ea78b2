"""Quote a user's value in an error message without echoing all of it."""

from __future__ import annotations

import reprlib

QUOTE_LIMIT = 40
"""Most characters of a bad value that an error message repeats."""

_REPR = reprlib.Repr()
_REPR.maxstring = QUOTE_LIMIT
_REPR.maxother = QUOTE_LIMIT
_REPR.maxlong = QUOTE_LIMIT
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 6
_REPR.maxlevel = 2


def quote(value: object, limit: int = QUOTE_LIMIT) -> str:
    """``repr(value)``, cut to at most ``limit`` characters (plus ``...`` when cut).

    Long strings and containers are shortened before they are formatted, so quoting a
    megabyte of input costs no more than quoting a word.

    Args:
        value: What the user gave.
        limit: Most characters of the representation to keep.

    Returns:
        The shortened representation.

    """
    text = _REPR.repr(value)
    return text if len(text) <= limit else text[:limit] + "..."
