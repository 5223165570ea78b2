"""The ``gyrodemo`` command: serve, run, export, sweep, reproduce, bench, list.

:func:`main` is the console script's entry point (``gyrodemo.cli:main``, and
``python -m gyrodemo``). Its modules:

- :mod:`gyrodemo.cli.parser`: the argument parser, every subcommand and option.
- :mod:`gyrodemo.cli.serve`: ``serve`` (the browser app) and its option checks.
- :mod:`gyrodemo.cli.runs`: ``list``, ``run`` and ``export`` (one scenario or demo).
- :mod:`gyrodemo.cli.batch`: ``sweep``, ``bench`` and ``reproduce`` (many runs).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from gyrodemo import lifeline
from gyrodemo.cli.parser import build_parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gyrodemo`` console script."""
    args = build_parser().parse_args(argv)
    try:
        # Ctrl-C, SIGTERM and SIGHUP unwind the command (its pools stop), then end the
        # process by that signal: the conventional status (130, 143, 129 in a shell)
        with lifeline.ended_by_signals():
            return int(args.func(args) or 0)
    except (ValueError, OSError) as err:
        print(f"gyrodemo: error: {err}", file=sys.stderr)
        return 2
