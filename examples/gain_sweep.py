"""A gain sweep: how the gyroscopic gain k_p^g straightens the 2-DoF arm's path.

Runs the thesis's Fig 3.7 scenario over a grid of k_p^g and the field sharpness ρ, on a
local process pool, and prints the worst distance from the line for each pair.

    python examples/gain_sweep.py
"""

from __future__ import annotations

import gyrodemo as gd


def main() -> None:
    """Sweep k_pg x rho on line-2dof and print the table."""
    rows = gd.sweep(
        "line-2dof",
        {"k_pg": [0.0, 25.0, 50.0, 100.0], "rho": [10.0, 100.0]},
        ["max_path_deviation_m"],
        workers=2,
    )
    print(f"{'k_pg':>6} {'rho':>6}  worst deviation")
    for row in rows:
        cm = 100 * row["max_path_deviation_m"]
        print(f"{row['k_pg']:6.0f} {row['rho']:6.0f}  {cm:6.2f} cm")


if __name__ == "__main__":
    main()
