"""A path of your own: register the arc plug-in of ``arc_path.py`` and steer along it.

Once registered, ``path = "arc"`` and its parameter ``arc_height`` are settings like any
other: in ``gd.with_changes``, a scenario file or ``--set``. The 3-DoF arm of thesis
Fig 3.8 then follows an arc 6 cm above its line; without the gyroscopic force (k_p^g = 0)
it goes its own way.

    python examples/custom_path.py
"""

from __future__ import annotations

import arc_path  # beside this script

import gyrodemo as gd
from gyrodemo import paths


def main() -> None:
    """Run line-3dof on the arc, with and without gyroscopic steering."""
    paths.register(arc_path.ArcPath)
    sc = gd.with_changes(gd.scenario("line-3dof"), path="arc", arc_height=0.06, k_pg=150.0)
    for label, k_pg in (("steered", 150.0), ("k_p^g = 0", 0.0)):
        result = gd.simulate(gd.with_changes(sc, k_pg=k_pg))
        off = 100 * result.metrics["max_path_deviation_m"]
        print(f"{label:10s} worst distance from the arc {off:5.2f} cm")


if __name__ == "__main__":
    main()
