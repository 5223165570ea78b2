"""Where the project's data lives: the repository's assets/ and example-robot-data."""

from __future__ import annotations

import os
import sysconfig
from pathlib import Path

ASSETS_DIR = Path(os.environ.get("GYRODEMO_ASSETS", Path(__file__).resolve().parents[1] / "assets"))
"""The shipped robot descriptions and scenario files (override with $GYRODEMO_ASSETS)."""

SCENARIO_DIR = ASSETS_DIR / "scenarios"


def example_robot_data_dir() -> Path:
    """The ``share/example-robot-data`` folder of the installed example-robot-data.

    example-robot-data 6 ships only data under ``<site-packages>/cmeel.prefix/share``.

    Raises:
        FileNotFoundError: example-robot-data is not installed.

    """
    candidates = [Path(sysconfig.get_paths()["purelib"]), Path(sysconfig.get_paths()["platlib"])]
    try:
        import pinocchio

        candidates.append(Path(pinocchio.__file__).resolve().parents[4])
    except Exception:  # noqa: BLE001 - only a hint for the search
        pass
    for base in candidates:
        path = base / "cmeel.prefix" / "share" / "example-robot-data"
        if path.is_dir():
            return path
    raise FileNotFoundError(
        "example-robot-data not found; install it with `pip install example-robot-data`"
    )
