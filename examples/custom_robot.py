"""Your own arm from a URDF: a UR3 (example-robot-data's file) under the one-axis law.

``gd.load_robot(urdf=..., ee_frame=...)`` loads any fixed-base serial arm; a scenario's
settings then run on it unchanged. Here the UR5 demo's law (a straight line with the tool
held vertical) drives a UR3 to a goal within its reach, with and without steering.

    python examples/custom_robot.py
"""

from __future__ import annotations

import gyrodemo as gd
from gyrodemo.resources import example_robot_data_dir


def main() -> None:
    """Load the UR3 from its URDF, run the one-axis law on it with and without k^g."""
    share = example_robot_data_dir()
    robot = gd.load_robot(
        urdf=share / "robots" / "ur_description" / "urdf" / "ur3_robot.urdf",
        ee_frame="tool0",
        package_dirs=[share.parent],  # where its package:// meshes resolve
        q_home=(0.0, -1.571, 1.571, -1.571, -1.571, 0.0),
    )
    print(f"loaded {robot.model.nq} joints, end effector {robot.ee_frame}")
    sc = gd.with_changes(gd.scenario("ur5-gyro-axis"), goal_position=(0.25, 0.2, 0.3))
    for label, changes in (("steered", {}), ("k^g = 0", {"k_pg": 0.0, "k_og": 0.0})):
        m = gd.simulate(gd.with_changes(sc, **changes), robot=robot).metrics
        print(
            f"{label:8s} off the line {100 * m['max_path_deviation_m']:5.2f} cm, "
            f"tool tilt {m['max_tilt_deg']:5.2f} deg, "
            f"at the goal after {m['time_to_goal_s']:.2f} s"
        )


if __name__ == "__main__":
    main()
