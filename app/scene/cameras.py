"""Each viewer's camera put onto the workspace, for its own canvas.

:class:`SceneCameras` is the part of :class:`~.draw.Scene` that moves viser's cameras:
the initial one (new clients) and each connected client's, with the aspect it told
(:meth:`~SceneCameras.frame_for`) or its camera reports. Where the camera goes is
:mod:`.framing`'s.
"""

from __future__ import annotations

import math
import threading

import numpy as np
import viser

from ..live.snapshot import Snapshot
from .framing import ASPECT, VFOV_RAD, camera_view, view_direction


class SceneCameras:
    """The cameras' part of :class:`~.draw.Scene`: every viewer framed onto the workspace.

    The scene's constructor sets what is declared below; :meth:`_frame_camera` runs in
    each build, with the view direction the build chose.
    """

    server: viser.ViserServer
    _snap: Snapshot | None
    _view: np.ndarray | None
    _way: np.ndarray | None
    _aspects: dict[int, float]
    _gizmo_lock: threading.Lock

    def _frame_camera(self, snap: Snapshot) -> None:
        """Every viewer's camera onto the arm's workspace: start, goal, path and the arm.

        New clients get the framing for :data:`ASPECT`; connected ones for their canvas (as
        told to :meth:`frame_for`, else as their camera reports it).
        """
        centre, eye = camera_view(snap, view=self._view, way=self._way)
        cam = self.server.initial_camera
        cam.position, cam.look_at = eye, centre
        for client in self.server.get_clients().values():
            self._frame(client, snap, None)

    def frame_for(self, client: viser.ClientHandle, aspect: float | None = None) -> None:
        """Frame one client's camera so the workspace fills its canvas.

        The workspace: the arm, path, goal and both trails as they are now (see
        :func:`workspace`); the view direction stays the one chosen at the last build.

        Args:
            client: Whose camera.
            aspect: That client's canvas width / height; default: as its camera reports
                (``image_width / image_height``), else :data:`ASPECT`. Remembered for the
                next rebuild (another scenario or robot).

        """
        if aspect is not None:
            if not (math.isfinite(aspect) and aspect > 0.0):
                raise ValueError(f"aspect must be a positive number, not {aspect!r}")
            with self._gizmo_lock:
                if client.client_id in self.server.get_clients():  # not one that has left
                    self._aspects[client.client_id] = float(aspect)
        snap = self._snap
        if snap is None:
            return
        self._frame(client, snap, aspect, trails=True)

    def _frame(
        self,
        client: viser.ClientHandle,
        snap: Snapshot,
        aspect: float | None,
        trails: bool = False,
    ) -> None:
        with self._gizmo_lock:
            told = self._aspects.get(client.client_id)
        cam = client.camera
        fov = VFOV_RAD
        try:
            fov = cam.fov or VFOV_RAD
            if aspect is None and told is None and cam.image_height > 0:
                aspect = cam.image_width / cam.image_height
        except AssertionError:  # a client that has not reported its camera yet
            pass
        aspect = aspect or told or ASPECT
        if self._view is None:
            self._view = view_direction(snap)
        look_at, eye = camera_view(snap, fov, aspect, view=self._view, trails=trails, way=self._way)
        try:
            # position first: viser's position setter drags look_at along with it
            cam.position = eye
            cam.look_at = look_at
        except AssertionError:
            pass
