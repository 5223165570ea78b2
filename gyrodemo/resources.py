"""Where the package's data lives: ``gyrodemo.assets`` and example-robot-data.

The data is found through :mod:`importlib.resources`, never through a path relative to the
repository, so an installed wheel works from any directory. Pinocchio's URDF parser needs
real files, so the functions here return file-system paths and refuse to run from a
zipped install.
"""

from __future__ import annotations

import importlib.resources
import sysconfig
from pathlib import Path


def package_data_dir(package: str) -> Path:
    """The folder of an installed data package, as a real path.

    Args:
        package: A dotted package name, e.g. ``"gyrodemo.assets"``.

    Raises:
        FileNotFoundError: The package is not installed as plain files (e.g. zipped).

    """
    root = importlib.resources.files(package)
    if not isinstance(root, Path):
        raise FileNotFoundError(
            f"{package} is not installed as plain files ({root!r}); "
            "install gyrodemo with pip into a virtual environment"
        )
    return root


def assets_dir() -> Path:
    """The shipped robot descriptions and scenario files (``gyrodemo.assets``)."""
    return package_data_dir("gyrodemo.assets")


def robots_dir() -> Path:
    """The shipped URDFs of the thesis's arms."""
    return assets_dir() / "robots"


def scenarios_dir() -> Path:
    """The shipped preset scenarios, one TOML file each."""
    return assets_dir() / "scenarios"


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
