"""The 3-D scene: the arm and its ghost, trails, desired path, goal gizmo and arrows.

- :mod:`.framing`: camera framing as pure NumPy (what the view must hold, how much of the
  path the arm hides, where the camera goes); it never imports viser;
- :mod:`.draw`: the scene drawn with viser (:class:`Scene`, the goal gizmo, the colours).

It draws from the session's snapshots and the flat modules beside it (kinematics, meshes,
trails) and gates its gizmos through ``wire``. ``tests/test_layers.py`` holds the line below.

App imports: wire, flat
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
