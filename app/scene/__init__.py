"""The 3-D scene: the arm and its ghost, trails, desired path, goal gizmo and arrows.

- :mod:`.framing`: camera framing as pure NumPy (what the view must hold, where the camera
  goes); it never imports viser, nor does :mod:`.arm_surface` (points on the arm's surface,
  how much of the path they hide from a view, the wrist's reach);
- :mod:`.draw`: the scene drawn with viser (:class:`Scene`, the colours), with its parts
  :mod:`.goal` (the goal marker, the presenters' goal gizmos) and :mod:`.cameras` (each
  viewer's camera framed for its canvas);
- :mod:`.meshes`, :mod:`.trails`, :mod:`.trail_look`, :mod:`.pose_deltas`, :mod:`.occlusion`,
  :mod:`.obstacle`: the arm's meshes, trails sent in chunks, how the arm's trail is
  coloured and widened off the path, which link frames to resend, what the arm hides from a
  camera, the obstacle and its gizmo;
- :mod:`.contrast`: a browser's own high-contrast look of the class scene.

It draws the live run's snapshots (``live``) and gates its gizmos through ``wire``.
``tests/test_layers.py`` holds the line below.

App imports: live, wire
"""

from .draw import GHOST_RGB, Display, Scene
from .framing import ASPECT, VFOV_RAD, camera_view, goal_kind, goal_matters
from .goal import goal_gizmo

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
