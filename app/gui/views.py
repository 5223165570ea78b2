"""Each client's own view of the class run: a layout that fits its screen, presentation mode.

viser has no media queries, and the plot panel, the readout and the lesson are server-scoped
(drawn once for everyone). Each client reports its canvas size with every camera message;
from its aspect the server picks that client's layout and places the plot panel for that
client alone (:func:`gyrodemo.app.wire.viser_compat.place_panel_for`):

- **side by side** (wide screens): plots above the lesson docked left, controls right;
- **one column** (a projector's 1280×720, a tablet): the plots docked below the controls on
  the right, so the 3-D view keeps most of the width and the readout stays at the top of the
  column; the lesson is a minimized rail on the left edge that opens beside the plots, narrow
  enough that the 3-D view keeps half of a 1280-px screen. A presenter's controls get 60 % of
  the column's height (:data:`PRESENTER_COLUMN_CSS`).

"auto" switches with hysteresis (the aspect is measured under the layout in force, so the
thresholds differ by direction). **Presentation mode** (the P key) enlarges the readout,
legends, chart titles and ticks, the control panel's labels and slider ticks, and the
lesson for that client only (a client-scoped style sheet, plus the charts' tick fonts); it
hides a presenter's less essential folders and puts *Gains* first.

Every client gets a "View" folder; its inputs are registered with the gate for that client.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import math
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

import viser

from ..lessons import lesson as lessons
from ..live.snapshot import Snapshot
from ..scene.contrast import ContrastLayers
from ..scene.framing import MAIN_WIDTH_PX
from ..wire import presence
from ..wire.controls import Controls
from ..wire.inbound import Gate
from ..wire.viser_compat import MAIN_PANEL, handle_uuid, place_panel_for, remove_once, set_props_for
from .description import DESCRIBE_EVERY_S, describe, description_html
from .layouts import (
    AUTO,
    COLUMN_WIDTH_PX,
    COMPACT,
    LAYOUTS,
    LESSON_RAIL_PX,
    PLOTS_WIDTH_PX,
    PRESENTATION_COLUMN_PX,
    PRESENTATION_LESSON_RAIL_PX,
    WIDE,
    next_layout,
)
from .plots import AXIS_FONT_PX, Plots, axes_for
from .styles import (
    FIRST_IN_PRESENTATION,
    PRESENTATION_AXIS_PX,
    PRESENTATION_CSS,
    SHOWN_IN_PRESENTATION,
)

PRESENTATION_EVERY_S = 0.5
"""Shortest time between two applications of one client's presentation mode."""


REFRAME_AFTER_S = 1.0
"""The camera is framed this long after the canvas report that asks for it."""

KEYS_TEXT = (
    "Keys: **Space** play/pause · **S** step · **R** reset · **G** reset goal · "
    "**P** presentation mode · **arrows**, **PageUp**/**PageDown** move the goal 1 cm "
    "(**Shift**: 5 cm), **T** turns it instead · **Tab** through every control "
    "(or Ctrl+K for all commands)"
)


@dataclasses.dataclass
class ClientView:
    """One client's view settings and the handles of its "View" folder."""

    client: viser.ClientHandle
    choice: str = AUTO
    layout: str = WIDE
    """The layout in force (the server default is side by side)."""
    presentation: bool = False
    aspect: float = 0.0
    """The last reported canvas width / height."""
    reframe_due: bool = True
    """Frame the camera on the next camera report (the first one, or after a layout change)."""
    framed_aspect: float = 0.0
    """The aspect the camera was last framed for."""
    refits: int = 0
    """Reports that may still re-frame for a canvas whose size arrived late."""
    reframe_pending: bool = False
    """A framing is scheduled (see :meth:`Views._reframe_soon`)."""
    layout_box: viser.GuiDropdownHandle | None = None
    presentation_box: viser.GuiCheckboxHandle | None = None
    contrast_box: viser.GuiCheckboxHandle | None = None
    describe_box: viser.GuiCheckboxHandle | None = None
    description: viser.GuiHtmlHandle | None = None
    """The run told in words (:mod:`.description`), while asked for."""
    described: str = ""
    described_at: float = -math.inf
    style: viser.GuiHtmlHandle | None = None
    lesson: viser.GuiHtmlHandle | None = None
    """This client's large lesson (presentation mode), in place of the server's."""
    orders: dict[str, float] = dataclasses.field(default_factory=dict)
    """The presenter's folders' own places, by label, while presentation mode moves one."""
    wanted: bool = False
    """Presentation mode as last asked for (applied at most every :data:`PRESENTATION_EVERY_S`)."""
    presentation_at: float = -math.inf
    """When presentation mode was last applied (monotonic seconds)."""
    presentation_pending: bool = False
    """An application of :attr:`wanted` is scheduled or under way (one at a time)."""


class Views:
    """Every client's view: its layout, presentation mode and the P shortcut.

    Args:
        server: The viser server.
        gate: The inbound gate (each client's View inputs are registered for it).
        plots: The server-scoped plot panel the layouts place.
        presenter_folders: A client's presenter folders (empty for a viewer), to reduce in
            presentation mode.
        reframe: Frames one client's camera for a canvas aspect (width / height).
        column_hides: Server-scoped elements a one-column layout hides for its client (the
            scenario's description: the lesson has it), to keep the controls in view.
        scenario_name: The scenario running (whose lesson presentation mode enlarges).
        contrast: The scene's high-contrast layers, which each client's View turns on.
        status: The readout's status line, under which a client's description goes.

    """

    def __init__(
        self,
        server: viser.ViserServer,
        gate: Gate,
        plots: Plots,
        presenter_folders: Callable[[int], list[Any]] = lambda client_id: [],
        reframe: Callable[[viser.ClientHandle, float], None] | None = None,
        column_hides: tuple[Any, ...] = (),
        scenario_name: Callable[[], str] = lambda: "",
        contrast: ContrastLayers | None = None,
        status: Any = None,
    ) -> None:
        self.server, self.gate, self.plots = server, gate, plots
        self.column_hides = column_hides
        self.scenario_name = scenario_name
        self.presenter_folders = presenter_folders
        self.reframe = reframe
        self.contrast = contrast
        self.status = status
        self.descriptions = 0
        """Descriptions sent to browsers (for tests)."""
        self.views: dict[int, ClientView] = {}
        self.errors: collections.deque[str] = collections.deque(maxlen=20)
        """The latest errors of camera framing (bounded; the app keeps running)."""
        self._lock = threading.Lock()
        self.restyles = 0
        """Presentation-mode changes applied (for tests and the attack tool)."""
        self._presenting = threading.Lock()
        """Held while one client's presentation mode is applied (see set_presentation)."""
        presence.track(server, self._connected, self._disconnected)

    # ---------------------------------------------------------------- lifecycle
    def _connected(self, client: viser.ClientHandle) -> None:
        view = ClientView(client)
        gui, owner = client.gui, client.client_id
        controls = Controls(gui, self.gate, owner)

        def presentation(_client: viser.ClientHandle, _on: bool) -> None:
            box = view.presentation_box  # (its last wish, not the box's value now)
            assert box is not None
            self.set_presentation(owner, bool(self.gate.sent_value(owner, box, box.value)))

        with gui.add_folder("View", expand_by_default=False, order=1e6):
            view.layout_box = controls.dropdown(
                "Layout",
                LAYOUTS,
                AUTO,
                lambda _client, layout: self.choose_layout(owner, str(layout)),
            )
            view.presentation_box = controls.checkbox(
                "Presentation mode",
                False,
                presentation,
                hint="Large text for the back row, fewer controls (key P)",
            )
            if self.contrast is not None:
                layers = self.contrast

                def contrast(client: viser.ClientHandle, _on: bool) -> None:
                    box = view.contrast_box
                    assert box is not None
                    layers.wants(client, bool(self.gate.sent_value(owner, box, box.value)))

                view.contrast_box = controls.checkbox(
                    "High contrast",
                    False,
                    contrast,
                    hint="Dark ground, thicker lines: for a washed-out projector (this browser)",
                )
            view.describe_box = controls.checkbox(
                "Describe the run",
                False,
                lambda client, _on: self._describe_wanted(view),
                hint="The run in words every 2 s, for a screen reader (this browser)",
            )
            gui.add_markdown(KEYS_TEXT)
        controls.command(
            "Presentation mode",
            "P",
            lambda _client: self.set_presentation(owner, not view.wanted),
            "Large text for the back row",
        )
        with self._lock:
            self.views[owner] = view

        @client.camera.on_update
        def _(camera: viser.CameraHandle) -> None:
            self._camera_reported(owner, camera.image_width, camera.image_height)

        # viser counts a client as connected on its first camera report and runs this
        # callback only then, so that report came before the handler above: take it now.
        # A phone's canvas never resizes afterwards (its control sheet floats over it), and
        # a camera left alone reports nothing more: waiting for a second report left every
        # phone that joined a running class with the framing made for another screen.
        try:
            width, height = client.camera.image_width, client.camera.image_height
        except AssertionError:  # no report yet: the handler above takes the first one
            return
        self._camera_reported(owner, width, height)

    def _describe_wanted(self, view: ClientView) -> None:
        box = view.describe_box
        assert box is not None
        on = bool(self.gate.sent_value(view.client.client_id, box, box.value))
        with self._lock:
            if on:
                if view.description is None:
                    order = None if self.status is None else self.status.order + 0.5
                    view.description = view.client.gui.add_html(
                        description_html("The description starts in a moment."), order=order
                    )
                    view.described, view.described_at = "", -math.inf
                return
            gone, view.description = view.description, None
        if gone is not None:
            remove_once(gone)

    def describe(self, snap: Snapshot, now: float | None = None) -> None:
        """Tell each browser that asked the run in words, at most every 2 s, if it changed."""
        now = time.monotonic() if now is None else now
        with self._lock:
            due = [
                v
                for v in self.views.values()
                if v.description is not None and now - v.described_at >= DESCRIBE_EVERY_S
            ]
        if not due:
            return
        text = describe(snap)
        for view in due:
            if text == view.described or view.description is None:
                continue
            with contextlib.suppress(RuntimeError):  # its tab closed meanwhile
                view.description.content = description_html(text)
                view.described, view.described_at = text, now
                self.descriptions += 1

    def _disconnected(self, client: viser.ClientHandle) -> None:
        if self.contrast is not None:
            self.contrast.forget(client.client_id)
        with self._lock:
            self.views.pop(client.client_id, None)
        # and its View controls, whose callbacks hold the ClientView (and so the tab's
        # ClientHandle): a CI run kept one of a closed tab through a closure; forgetting
        # them here does not depend on another tracker's departure running after this one
        self.gate.forget(client.client_id)

    def _view(self, client_id: int) -> ClientView | None:
        with self._lock:
            return self.views.get(client_id)

    # ---------------------------------------------------------------- layout
    def _camera_reported(self, client_id: int, width: int, height: int) -> None:
        view = self._view(client_id)
        if view is None or width <= 0 or height <= 0:
            return
        with self._lock:
            view.aspect = width / height
            target = next_layout(view.layout, view.aspect) if view.choice == AUTO else view.layout
            changed = target != view.layout
            # a browser reports a resized canvas's old size first (its resize observer fires
            # before the renderer resizes): framing the camera makes it report again, so
            # a framing for a stale aspect is redone once the true one arrives
            stale = view.framed_aspect > 0 and abs(view.aspect / view.framed_aspect - 1) > 0.05
            reframe = not changed and (view.reframe_due or (stale and view.refits > 0))
            if reframe:
                view.refits = view.refits - 1 if not view.reframe_due else 2
                view.reframe_due = False
        if changed:
            self._apply_layout(view, target)
        elif reframe:
            self._reframe_soon(view)

    def _reframe_soon(self, view: ClientView) -> None:
        """Frame a client's camera :data:`REFRAME_AFTER_S` from now (once, however often asked).

        Not at once: the browser is still settling its canvas and camera (framing on a
        client's first report left some views zoomed in too far).
        """
        if self.reframe is None:
            return
        with self._lock:
            if view.reframe_pending:
                return
            view.reframe_pending = True
        timer = threading.Timer(REFRAME_AFTER_S, self._reframe_now, args=(view.client.client_id,))
        timer.daemon = True
        timer.start()

    def _reframe_now(self, client_id: int) -> None:
        view = self._view(client_id)
        if view is None:
            return
        with self._lock:
            view.reframe_pending = False
        if self.reframe is not None and view.aspect > 0:
            try:
                view.framed_aspect = view.aspect
                self.reframe(view.client, view.aspect)
            except Exception:  # noqa: BLE001 - a client that left mid-way, or a bad aspect
                self.errors.append(traceback.format_exc())

    def choose_layout(self, client_id: int, choice: str) -> None:
        """Set a client's layout: "auto", "side by side" or "one column"."""
        view = self._view(client_id)
        if view is None or choice not in LAYOUTS:
            return
        view.choice = choice
        target = choice if choice != AUTO else next_layout(view.layout, view.aspect)
        if target != view.layout:
            self._apply_layout(view, target)

    def _apply_layout(self, view: ClientView, layout: str) -> None:
        client = view.client
        wide_px = PLOTS_WIDTH_PX + 100 * view.presentation
        left = {"kind": "edge", "edge": "left"}
        if layout == COMPACT:
            column = PRESENTATION_COLUMN_PX if view.presentation else COLUMN_WIDTH_PX
            rail = PRESENTATION_LESSON_RAIL_PX if view.presentation else LESSON_RAIL_PX
            client.gui.main_panel.set_width(column)
            # the lesson on demand: a rail on the left edge that opens beside the plots
            # (out of the plots' stack first, or it would move with them)
            place_panel_for(client, self.plots.lesson_panel, left, rail, collapsed=True)
            split = {"kind": "split", "anchor_uuid": MAIN_PANEL, "side": "below"}
            place_panel_for(client, self.plots.side, split)
        else:
            client.gui.main_panel.set_width(MAIN_WIDTH_PX)
            place_panel_for(client, self.plots.side, left, wide_px)
            below_plots = {"kind": "split", "anchor_uuid": handle_uuid(self.plots.side)}
            below_plots["side"] = "below"
            place_panel_for(client, self.plots.lesson_panel, below_plots, collapsed=False)
        for handle in self.column_hides:
            set_props_for(self.server, client.client_id, handle, visible=layout != COMPACT)
        with self._lock:
            view.layout = layout
            # framed in a moment, and again if the canvas then reports a new size (a docked
            # panel resizes it; a phone's floating sheet does not, and sends no report)
            view.reframe_due = False
            view.refits = 2
        self._reframe_soon(view)

    # ---------------------------------------------------------------- presentation
    def set_presentation(self, client_id: int, on: bool) -> None:
        """Presentation mode on or off for one client.

        Applied at once, but at most every :data:`PRESENTATION_EVERY_S` per client, and
        one application at a time per client: a faster toggling is applied as its last
        wish when that time comes (nothing lost; a tab toggling 50 times a second costs the
        server 2 restyles a second, and presses that come while the server is busy with
        other tabs' restyles queue nothing but that one wish).
        """
        view = self._view(client_id)
        if view is None:
            return
        with self._lock:
            view.wanted = on
            if view.presentation_pending:  # an application is due or under way: it takes this
                return
            view.presentation_pending = True
            wait = view.presentation_at + PRESENTATION_EVERY_S - time.monotonic()
            if wait > 0.0:
                self._apply_later(client_id, wait)
                return
        self._apply_presentation(client_id)

    def _apply_later(self, client_id: int, wait_s: float) -> None:
        timer = threading.Timer(wait_s, self._apply_presentation, args=(client_id,))
        timer.daemon = True
        timer.start()

    def _apply_presentation(self, client_id: int) -> None:
        view = self._view(client_id)
        if view is None:
            return
        # one at a time for all clients: each adds its large lesson inside the server's
        # lesson tab, whose container context viser allows one holder of at once
        with self._presenting:
            with self._lock:
                view.presentation_at = time.monotonic()
                on = view.wanted
            try:
                self._present(view, on)
            finally:
                with self._lock:  # a wish that came meanwhile: its turn, once the time is due
                    if view.wanted != on and client_id in self.views:
                        self._apply_later(client_id, PRESENTATION_EVERY_S)
                    else:
                        view.presentation_pending = False

    def _present(self, view: ClientView, on: bool) -> None:
        """Show presentation mode ``on`` to ``view``'s client (no restyle if it has it)."""
        if on == view.presentation and (view.style is not None) == on:
            # no restyle, but a box and a key press that cancelled out within the
            # interval leave the box showing the other state: show this one
            box: Any = view.presentation_box  # (viser's typing hides the value setter)
            if box is not None and box.value != on:
                with contextlib.suppress(Exception):  # a client that left mid-way
                    box.value = on
            return
        try:
            self._restyle(view, on)
        except Exception:  # noqa: BLE001 - a client that left mid-way
            self.errors.append(traceback.format_exc())

    def _restyle(self, view: ClientView, on: bool) -> None:
        client_id = view.client.client_id
        self.restyles += 1
        view.presentation = on
        box: Any = view.presentation_box  # (viser's typing hides the value setter)
        if box is not None and box.value != on:
            box.value = on  # programmatic: its callback ignores it
        client = view.client
        if on and view.style is None:
            view.style = client.gui.add_html(PRESENTATION_CSS, order=-1e6)
            if view.lesson is None:
                with self.plots.tab_lesson:  # the client's own copy, in the server's tab
                    view.lesson = client.gui.add_html(
                        lessons.wrapped(self.scenario_name(), large=True)
                    )
            else:  # kept hidden since the last time: ~70 kB not sent again
                view.lesson.visible = True
        elif not on and view.style is not None:
            view.style.remove()
            view.style = None
            if view.lesson is not None:
                view.lesson.visible = False
        set_props_for(self.server, client_id, self.plots.lesson, visible=not on)
        self.restyle_charts(client_id)
        self._trim_panel(view, self.presenter_folders(client_id), on)
        self._apply_layout(view, view.layout)  # wider panels for larger text

    @staticmethod
    def _trim_panel(view: ClientView, folders: list[Any], on: bool) -> None:
        """Presentation mode: only the essential folders, :data:`FIRST_IN_PRESENTATION` first."""
        for folder in folders:
            view.orders.setdefault(folder.label, folder.order)
            folder.visible = (not on) or folder.label in SHOWN_IN_PRESENTATION
        kept = [view.orders[f.label] for f in folders if f.label in SHOWN_IN_PRESENTATION]
        for folder in folders:
            if folder.label == FIRST_IN_PRESENTATION:
                folder.order = min(kept) - 0.5 if on else view.orders[folder.label]

    def rebuilt(self, scenario_name: str) -> None:
        """The plots and lesson were rebuilt for ``scenario_name``: restyle for presenters."""
        self.restyle_charts()
        with self._lock:
            views = [v for v in self.views.values() if v.presentation]
        for view in views:
            if view.lesson is not None:
                view.lesson.content = lessons.wrapped(scenario_name, large=True)
            set_props_for(self.server, view.client.client_id, self.plots.lesson, visible=False)
        # a hidden large lesson is the old scenario's: made anew when next needed
        with self._presenting:  # (not while a restyle shows it again)
            with self._lock:
                hidden = [v for v in self.views.values() if not v.presentation and v.lesson]
                stale = [v.lesson for v in hidden]
                for view in hidden:
                    view.lesson = None
            for lesson in stale:
                with contextlib.suppress(Exception):  # a client that left mid-way
                    remove_once(lesson)

    def restyle_charts(self, client_id: int | None = None) -> None:
        """Give the charts their tick fonts for each presenting client (after a rebuild)."""
        with self._lock:
            views = [v for cid, v in self.views.items() if client_id in (None, cid)]
        for view in views:
            px = PRESENTATION_AXIS_PX if view.presentation else AXIS_FONT_PX
            if client_id is None and not view.presentation:
                continue  # a rebuild already has the normal fonts
            axes = axes_for(px)
            for handle in list(self.plots.handles.values()):
                set_props_for(self.server, view.client.client_id, handle, axes=axes)

    def presenting(self) -> list[int]:
        """Clients in presentation mode."""
        with self._lock:
            return [cid for cid, v in self.views.items() if v.presentation]
