"""Serve the app: ``serve()`` builds the viser server, session, scene, classroom and plots.

One session thread steps the physics; one render thread draws its snapshots at 30 Hz
(plots at 10 Hz), keeps every presenter's panel in sync and prints a status line every
10 s. viser's share link is hidden and its share-URL request refused on the server side,
so no client can open a public tunnel.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import socket
import sys
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

import viser

from gyrodemo import demo_file, lifeline
from gyrodemo.law import kernel_prep

from .classroom.roles import Roles, passcode_problem
from .clients import Classroom, announce, class_urls, is_loopback, loopback_warning
from .gui.panel import Panel
from .gui.plots import Plots
from .gui.readout import Readout
from .gui.views import Views
from .lessons import lesson as lessons
from .live import catalog
from .live.commands import MoveGoal, Play, Reset
from .live.session import NoticeColor, Session
from .sandbox.pool import DEFAULT_MAX_SANDBOXES
from .scene import Scene
from .wire import admission, devices, memory, presence, quiet_logs, receive_loop, viser_compat
from .wire.admission import DEFAULT_MAX_CLIENTS, Admission
from .wire.inbound import Gate

FRAME_S = 1.0 / 30.0
PLOT_S = 0.2
NOTICE_REPEAT_S = 5.0
"""A notice to everyone is not repeated within this time."""
STATUS_S = 0.25
PRINT_S = 10.0


@dataclasses.dataclass
class App:
    """A running app: what tests and the CLI hold on to."""

    server: viser.ViserServer
    session: Session
    scene: Scene
    classroom: Classroom
    readout: Readout
    plots: Plots
    views: Views
    host: str
    port: int
    gate: Gate
    draw_errors: collections.deque[str]
    """The latest drawing errors (bounded)."""
    _stop: threading.Event
    _render: threading.Thread | None = None
    frames_drawn: int = 0
    _noise: quiet_logs.HandshakeNoise | None = None

    urls: tuple[str, ...] = ()
    """Where students open the app (classroom: this machine's network addresses)."""
    admission: Admission = dataclasses.field(default_factory=Admission)
    """The connection caps, and what they refused."""
    trimmer: memory.Trimmer | None = None
    """Hands the memory of tabs that left back to the system."""

    @property
    def url(self) -> str:
        """Where to open the app on this machine."""
        host = "localhost" if self.host in ("127.0.0.1", "0.0.0.0", "::") else self.host
        if ":" in host and not host.startswith("["):
            host = f"[{host}]"  # an IPv6 address
        return f"http://{host}:{self.port}"

    @property
    def roles(self) -> Roles:
        """Who presents; the passcode."""
        return self.classroom.roles

    def panel_of(self, client_id: int) -> Panel:
        """A presenter's own panel.

        Raises:
            KeyError: ``client_id`` does not present.

        """
        return self.classroom.panels[client_id]

    def status_line(self) -> str:
        """Simulated time, playback speed, real-time factor and connected clients.

        The real-time factor counts slow motion: 1.0 means the computation keeps up.
        """
        snap = self.session.latest()
        rtf = "  –  " if math.isnan(snap.rtf) else f"{snap.rtf:5.3f}"
        speed = "  –  " if math.isnan(snap.playback) else f"{snap.playback:5.3f}"
        line = (
            f"[gyrodemo] t_sim = {snap.t:8.2f} s  speed = {speed}  real-time factor = {rtf}  "
            f"clients = {viser_compat.connections(self.server)}  "
            f"({snap.robot.name}, {snap.scenario.name}, {snap.status})"
        )
        if self.session.kernels is not None:
            line += (
                "  kernels compiled"
                if snap.compiling is None
                else f"  preparing fast kernels {100 * snap.compiling:.0f} %"
            )
        if self.roles.classroom:
            count, worst = self.classroom.sandboxes.counts()
            low = "  –  " if math.isnan(worst) else f"{worst:5.3f}"
            line += f"  sandboxes = {count}  sandbox real-time factor min = {low}"
        return line

    def stop(self) -> None:
        """Stop drawing, the session and the server; the port is free afterwards.

        Stopping an app that has stopped does nothing.
        """
        if self._stop.is_set():
            return
        self._stop.set()
        if self._render is not None:
            self._render.join(5.0)
        self.session.stop()
        self.classroom.sandboxes.close()
        if self.classroom.shared.explorer is not None:
            self.classroom.shared.explorer.close()
        self.server.stop()
        if self.trimmer is not None:
            self.trimmer.close()
        if self._noise is not None:
            quiet_logs.uninstall(self._noise)

    def _render_loop(self, print_status: bool, status_every_s: float = PRINT_S) -> None:
        last_plot = last_status = 0.0
        last_print = time.perf_counter()  # the first line once there is a real-time factor
        serial = -1
        while not self._stop.is_set():
            t0 = time.perf_counter()
            try:
                snap = self.session.latest()
                if snap.version != self.scene.version:
                    self.scene.build(snap)
                    self.classroom.sync(snap)
                    self.plots.build(snap)
                    self.plots.lesson.content = lessons.wrapped(snap.scenario.name)
                    self.views.rebuilt(snap.scenario.name)
                if snap.serial != serial:
                    serial = snap.serial
                    self.scene.draw(snap, self.classroom.shared.display)
                    self.frames_drawn += 1
                if self.roles.classroom:
                    self.classroom.sandboxes.draw()
                if t0 - last_plot >= PLOT_S:
                    last_plot = t0
                    self.plots.update(snap)
                    if self.roles.classroom:
                        self.classroom.sandboxes.update_plots()
                if t0 - last_status >= STATUS_S:
                    last_status = t0
                    viewers = self.classroom.viewers() if self.roles.classroom else None
                    self.readout.show(snap, viewers)
                    self.views.describe(snap)
                    self.classroom.sync(snap)
                if print_status and t0 - last_print >= status_every_s:
                    last_print = t0
                    print(self.status_line(), flush=True)
            except Exception:  # noqa: BLE001 - drawing must never stop the app
                self.draw_errors.append(traceback.format_exc())
                if len(self.draw_errors) < 5:
                    print(self.draw_errors[-1], file=sys.stderr)
            self._stop.wait(max(0.0, FRAME_S - (time.perf_counter() - t0)))


def _obstacle_mover(session: Session) -> Callable[[tuple[float, ...]], None]:
    """A presenter's drag of the obstacle: its new centre, the radius kept, as a change."""

    def move(center: tuple[float, ...]) -> None:
        obstacle = session.scenario.obstacle
        if obstacle is None or len(center) != len(obstacle) - 1:
            return
        try:
            session.propose(obstacle=(*center, obstacle[-1]))
        except ValueError:  # the gate bounds the pose; the session refuses the rest
            pass

    return move


def serve(
    robot: str | None = None,
    scenario: str | None = None,
    host: str | None = None,
    port: int = 8080,
    block: bool = True,
    print_status: bool = True,
    classroom: bool = False,
    passcode: str | None = None,
    urls: Sequence[str] = (),
    max_sandboxes: int = DEFAULT_MAX_SANDBOXES,
    demo: str | None = None,
    local_presenter: bool = True,
    compile_in_background: bool = False,
    status_every_s: float = PRINT_S,
    max_clients: int = DEFAULT_MAX_CLIENTS,
) -> App:
    """Start the app.

    Args:
        robot: A robot name (``gd.robot_names()``); default: the scenario's robot.
        scenario: A scenario name (``gd.scenario_names()``); default: ``wam7-gyro-axis``
            (see :data:`gyrodemo.app.live.catalog.DEFAULT_SCENARIO`), else a preset for ``robot``.
        host: Interface to bind; default 127.0.0.1, or every interface (0.0.0.0) for a
            classroom.
        port: TCP port.
        block: Serve until Ctrl-C, then stop; False returns the running :class:`App`.
        print_status: Print the URL and a status line every 10 s.
        classroom: Clients are viewers until they enter the passcode (else all present).
        passcode: The presenter passcode (classroom); default: a random one.
        urls: Where students open the app, shown in the join panel (classroom); default:
            this machine's network addresses.
        max_sandboxes: Most students' own experiments at once (classroom).
        demo: A demo file (:mod:`gyrodemo.demo_file`) to play, looping, until someone
            drags the goal or changes a setting, which takes over from there.
        local_presenter: In a classroom, a browser on this machine presents without the
            passcode (False behind a reverse proxy, where every browser comes from here).
        compile_in_background: Run the law uncompiled while a child process compiles its
            kernels (what ``gyrodemo serve`` does): on a fresh install the arm moves at
            once instead of after the compile; the readout says how far it has come.
        status_every_s: Seconds between two printed status lines.
        max_clients: Most connections from other devices at once (each device at most
            :data:`gyrodemo.app.wire.admission.PER_DEVICE`; this machine is never refused).

    Raises:
        ValueError: Unknown robot or scenario (the message lists the valid ones), or a
            demo file that cannot be used (the message says why).
        OSError: The port is taken.

    """
    viser_compat.check()
    if host is None:
        host = "0.0.0.0" if classroom else "127.0.0.1"
    tape = None
    if demo is not None:
        tape = demo_file.load(demo).tape
        sc = tape.scenario
    else:
        sc = catalog.choose(robot, scenario)
    problem = None if passcode is None else passcode_problem(passcode)
    if problem is not None:
        raise ValueError(problem)
    _check_port_free(host, port)
    receive_loop.gate_receive_loops()  # before it listens: no connection goes ungated
    server = viser.ViserServer(host=host, port=port, label="gyrodemo", verbose=False)

    def tell_sender(client_id: int, label: str, reason: str, handle: Any) -> None:
        client = server.get_clients().get(client_id)
        if client is None:
            return
        client.add_notification(
            "Not applied", f"{label}: {reason}", color="red", auto_close_seconds=6.0
        )
        if handle is not None:
            viser_compat.restore_value(server, client_id, handle)

    gate = Gate(on_refused=tell_sender, device_of=lambda cid: devices.device_of(server, cid))
    receive_loop.install_gate(server, gate)
    receive_loop.count_handled(server, gate.handled)
    caps = Admission(max_clients=max_clients)
    admission.install(server, caps)
    viser_compat.refuse_share_requests(server, lambda client_id: None)  # and the gate drops them
    server.gui.configure_theme(
        show_share_button=False, control_width="large", show_logo=False, brand_color=(214, 39, 40)
    )
    server.gui.main_panel.dock_right()

    told: dict[tuple[str, str], float] = {}

    def notify(title: str, body: str, color: NoticeColor) -> None:
        # the same notice at most once per NOTICE_REPEAT_S: a fault that recurs every tick
        # must not flood every screen
        now = time.monotonic()
        if now - told.get((title, body), -math.inf) < NOTICE_REPEAT_S:
            return
        told[(title, body)] = now
        if len(told) > 100:
            told.clear()
        for client in server.get_clients().values():
            client.add_notification(title, body, color=color, auto_close_seconds=8.0)

    try:
        roles = Roles(classroom, passcode) if passcode else Roles(classroom)
        local_only = classroom and not urls and is_loopback(host)
        if classroom and not urls:
            urls = class_urls(host, server.get_port())  # none on loopback
        kernels = kernel_prep.Preparation() if compile_in_background else None
        session = Session(sc, notify=notify, kernels=kernels)
        if tape is not None:
            session.intent.put(Play(tape))
        scene = Scene(
            server,
            on_goal=lambda position, rotation: session.intent.put(MoveGoal(position, rotation)),
            gate=gate,
            on_obstacle=_obstacle_mover(session),
        )
        readout = Readout.build(server)
        plots = Plots(server)
        readout.key = plots.key
        scene.contrast.key = (plots.key, plots.tab_plots)
        room = Classroom(
            server,
            session,
            gate,
            scene,
            roles,
            urls,
            max_sandboxes,
            plots_tab=plots.tab_plots,
            class_status=readout.status,
            local_presenter=local_presenter,
            local_only=local_only,
        )
    except Exception:
        server.stop()
        raise
    views = Views(
        server,
        gate,
        plots,
        presenter_folders=lambda client_id: (
            list(room.panels[client_id].folders) if client_id in room.panels else []
        ),
        reframe=getattr(scene, "frame_for", None),
        contrast=scene.contrast,
        status=readout.status,
        column_hides=(readout.description,),
        scenario_name=lambda: session.scenario.name,
    )
    _replay_for_first_viewer(server, session)
    app = App(
        server,
        session,
        scene,
        room,
        readout,
        plots,
        views,
        host,
        server.get_port(),
        gate,
        collections.deque(maxlen=100),
        threading.Event(),
        urls=tuple(urls),
        admission=caps,
        trimmer=memory.install(server),
    )
    app._noise = quiet_logs.install(lambda line: print(line, file=sys.stderr, flush=True))
    session.start()
    app._render = threading.Thread(
        target=app._render_loop,
        args=(print_status, status_every_s),
        name="gyrodemo-render",
        daemon=True,
    )
    app._render.start()
    if print_status:
        if classroom:
            print(f"[gyrodemo] serving {sc.name} on {sc.robot} to a class", flush=True)
            if local_only:
                print(loopback_warning(host), file=sys.stderr, flush=True)
            here = app.url if local_only else None
            print(announce(app.urls, roles.passcode, here=here), flush=True)
        else:
            print(f"[gyrodemo] serving {sc.name} on {sc.robot}: open {app.url}", flush=True)
        if not classroom and not is_loopback(host):
            print(
                f"[gyrodemo] warning: serving on {host} without --classroom: anyone who can "
                "reach this port drives the run; use --classroom for a class",
                file=sys.stderr,
                flush=True,
            )
    if block:
        # Ctrl-C, SIGTERM (a service manager) and SIGHUP (a closed terminal) stop the app
        # and its workers in order; the process then ends by that signal
        with lifeline.ended_by_signals():
            try:
                while True:
                    time.sleep(1.0)
            finally:
                app.stop()
    return app


def _replay_for_first_viewer(server: viser.ViserServer, session: Session) -> None:
    """Start the run over when a viewer connects to an empty room.

    The motion is the point, and an unwatched run has long settled at the goal.
    """
    lock = threading.Lock()
    viewers: set[int] = set()

    def arrived(client: viser.ClientHandle) -> None:
        with lock:
            first = not viewers
            viewers.add(client.client_id)
        if first:
            tape = session.playing
            if tape is not None:
                session.intent.put(Play(tape))  # a demo starts over, still playing
            else:
                session.intent.put(Reset())

    def left(client: viser.ClientHandle) -> None:
        with lock:
            viewers.discard(client.client_id)

    presence.track(server, arrived, left)


def _check_port_free(host: str, port: int) -> None:
    """Viser silently moves to the next port when one is taken; we would rather say so."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as err:
            raise OSError(f"port {port} on {host} is in use ({err}); pass --port N") from None
