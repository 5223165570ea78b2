"""The 3-D scene: the arm and its ghost, trails, desired path, goal gizmo and arrows.

- :mod:`.framing`: camera framing as pure NumPy (what the view must hold, how much of the
  path the arm hides, where the camera goes); it never imports viser;
- :mod:`.draw`: the scene drawn with viser (:class:`Scene`, the goal gizmo, the colours);
- :mod:`.meshes`, :mod:`.trails`, :mod:`.pose_deltas`, :mod:`.occlusion`,
  :mod:`.obstacle`: the arm's meshes, trails sent in chunks, which link frames to resend,
  what the arm hides from a camera, the obstacle and its gizmo.

It draws the live run's snapshots (``live``) and gates its gizmos through ``wire``.
``tests/test_layers.py`` holds the line below.

App imports: live, wire
"""

from .draw import GHOST_RGB, Display, Scene, goal_gizmo
from .framing import ASPECT, VFOV_RAD, camera_view, goal_kind, goal_matters

__all__ = [
    "ASPECT",
    "GHOST_RGB",
    "VFOV_RAD",
    "Display",
    "Scene",
    "camera_view",
    "goal_gizmo",
    "goal_kind",
    "goal_matters",
]
