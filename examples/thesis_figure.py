"""Simulate a thesis figure and plot it: Fig 4.6, the 7-DoF WAM carrying a cup upright.

Runs the scenario and its k^g = 0 twin (pure transpose-Jacobian control) and plots each
one's distance from the straight line over time, as the thesis's figure compares them.

    python examples/thesis_figure.py [OUT.png]
"""

from __future__ import annotations

import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

import gyrodemo as gd
from gyrodemo.measures import segment_deviation


def main(out: str = "thesis_figure.png") -> None:
    """Run wam7-gyro-axis with and without gyroscopic steering, plot the path deviation."""
    steered = gd.simulate(gd.scenario("wam7-gyro-axis"))
    plain = gd.simulate(gd.scenario("wam7-gyro-axis-kg0"))
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for result, label in ((steered, "with gyroscopic forces"), (plain, "k^g = 0")):
        off_line = segment_deviation(result.p[:, :3], result.anchor[:3], result.goal[:3])
        ax.plot(result.t, 100 * off_line, label=label)
        worst = 100 * result.metrics["max_path_deviation_m"]
        print(f"{label:24s} worst distance from the line {worst:5.2f} cm")
    ax.set(xlabel="time [s]", ylabel="distance from the line [cm]", title="Thesis Fig 4.6")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
