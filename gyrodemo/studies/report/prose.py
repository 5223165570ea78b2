"""The report's prose, kept in ``prose.md`` beside this module rather than in the code.

Each block of ``prose.md`` starts at an ``<!-- key -->`` marker and is one paragraph (its
lines are joined with spaces); ``{name:spec}`` fields are filled with the numbers the
section's code measured.
"""

from __future__ import annotations

import functools
import importlib.resources
import re

_MARKER = re.compile(r"^<!-- ([\w-]+) -->$")


@functools.lru_cache(maxsize=1)
def _blocks() -> dict[str, str]:
    source = importlib.resources.files("gyrodemo.studies.report").joinpath("prose.md").read_text()
    blocks: dict[str, list[str]] = {}
    key: str | None = None
    for line in source.splitlines():
        found = _MARKER.match(line.strip())
        if found:
            key = found.group(1)
            blocks[key] = []
        elif key is not None and line.strip():
            blocks[key].append(line.strip())
    return {k: " ".join(lines) for k, lines in blocks.items()}


def text(key: str, **values: object) -> str:
    """The paragraph ``key`` of ``prose.md`` with its fields filled from ``values``.

    Raises:
        KeyError: No such block, or a field the block names is not in ``values``.

    """
    try:
        template = _blocks()[key]
    except KeyError:
        raise KeyError(f"prose.md has no block {key!r}") from None
    return template.format(**values)
