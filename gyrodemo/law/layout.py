"""Buffer layouts declared as tables: each field's name and size, its offset computed.

The compiled law exchanges flat float buffers (the law's parameters, the task state, the
step's output); each buffer's layout is one table of ``(name, size)`` in order, and every
offset is read from it, so adding a field touches one table, never a column of numbers.
"""

from __future__ import annotations

from collections.abc import Sequence

SIZE = "SIZE"
"""The key of :func:`offsets`'s result that holds the buffer's whole length."""


def offsets(fields: Sequence[tuple[str, int]]) -> dict[str, int]:
    """Each field's offset in a buffer holding ``fields`` in order, and ``SIZE``, the total.

    Args:
        fields: ``(name, size)`` pairs, in buffer order; names unique, sizes ≥ 1.

    Raises:
        ValueError: A repeated name, ``SIZE`` used as a name, or a size under 1.

    """
    found: dict[str, int] = {}
    at = 0
    for name, size in fields:
        if name in found or name == SIZE:
            raise ValueError(f"field {name!r} is declared twice (or is the reserved {SIZE!r})")
        if size < 1:
            raise ValueError(f"field {name!r} has size {size}; sizes are at least 1")
        found[name] = at
        at += size
    found[SIZE] = at
    return found
