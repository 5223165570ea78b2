"""Who gets which GUI: presenters' panels and gizmos, viewers' login, the join panel.

viser's server-scoped GUI takes an update from any client and re-broadcasts it to all,
which is why every tab used to drive every tab. Here every control that changes the class
run is per-client GUI (``client.gui``, ``client.scene``), created only for presenters and
registered with the inbound gate for that one client; viewers get the server-scoped
readout, plots, lesson and the passive goal marker, and a login (:mod:`.login`). A viewer that
replays a presenter's messages, uuids and all, is dropped by the gate (the controls are
not its own) and by viser (they are not in its GUI scope).

On loopback every client presents from the start (one person at the machine). In a
classroom the "Join this class" folder, server-scoped so the projector shows it, gives
the URL and its QR code; the passcode is printed in the terminal only.
"""

from __future__ import annotations

import ipaddress
import socket
import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
import segno
import viser

from .classroom.candidate_trails import CandidateTrails
from .classroom.login import Login
from .classroom.quiz_viewers import QuizViewers
from .classroom.roles import Roles
from .gui.explore_panel import Explorer
from .gui.panel import Panel, Shared
from .gui.panel_folders import make_panel
from .gui.replay_view import ReplayView
from .jobs.background import Background
from .live.session import Session
from .live.snapshot import Snapshot
from .sandbox.pool import DEFAULT_MAX_SANDBOXES
from .sandbox.views import Sandboxes
from .scene import Scene
from .wire import presence
from .wire.devices import device_of, local_tab
from .wire.inbound import Gate
from .wire.viser_compat import on_this_machine


def lan_addresses() -> list[str]:
    """IPv4 addresses of this machine other than loopback, best first.

    The first is the one a default route would use (found by "connecting" a UDP socket,
    which sends nothing); then every address the host name resolves to.
    """
    found: list[str] = []
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
            probe.connect(("10.255.255.255", 1))
            found.append(probe.getsockname()[0])
    except OSError:
        pass
    try:
        for info in socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET):
            found.append(str(info[4][0]))
    except OSError:
        pass
    return [a for a in dict.fromkeys(found) if not a.startswith("127.") and a != "0.0.0.0"]


def is_loopback(host: str) -> bool:
    """True if ``host`` is this machine only: no other device can reach it.

    That is 127.x, ::1, localhost, or a name that resolves to loopback addresses alone
    (Debian maps the host name to 127.0.1.1).
    """
    name = host.strip().strip("[]")
    if name.casefold() in ("localhost", "localhost.localdomain", "ip6-localhost"):
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        pass
    try:
        found = {str(info[4][0]) for info in socket.getaddrinfo(name, None)}
    except (OSError, UnicodeError):
        return False
    return bool(found) and all(ipaddress.ip_address(a.split("%")[0]).is_loopback for a in found)


def class_urls(host: str, port: int) -> list[str]:
    """Where students open the app: the bound address, or every LAN address for 0.0.0.0.

    None for a loopback address: no other device can reach it.
    """
    if host in ("0.0.0.0", "::", ""):
        return [f"http://{a}:{port}" for a in lan_addresses()]
    if is_loopback(host):
        return []
    return [f"http://{_bracketed(host)}:{port}"]


def _bracketed(host: str) -> str:
    """An IPv6 address in a URL goes in brackets."""
    return f"[{host}]" if ":" in host and not host.startswith("[") else host


def loopback_warning(host: str) -> str:
    """What the terminal tells a lecturer who started a class on a loopback address."""
    return (
        f"[gyrodemo] warning: --host {host} is a loopback address: no other device (a "
        "student's phone or laptop, the projector's computer) can reach this server, so "
        "nobody can join the class.\n"
        "[gyrodemo]          For a class, leave out --host (a classroom listens on every "
        "interface) or give --host 0.0.0.0."
    )


def announce(urls: Sequence[str], passcode: str, here: str | None = None) -> str:
    """What the terminal shows a lecturer: the URL(s), a QR code, the passcode.

    Args:
        urls: Where students open the app (none: they cannot).
        passcode: The presenter passcode.
        here: For a loopback server, the address for a browser on this machine (no QR
            code: no other device can open it).

    """
    passcode_line = (
        f"[gyrodemo] presenter passcode: {passcode}  (open the panel's Presenter folder and "
        "enter it; it is shown here only)"
    )
    if not urls and here is not None:
        return "\n".join(
            [
                f"[gyrodemo] classroom on this machine only: open {here} in a browser on "
                "this computer; students cannot join (no QR code)",
                passcode_line,
            ]
        )
    if not urls:
        return (
            "[gyrodemo] classroom: no network address found; students cannot join "
            f"(presenter passcode: {passcode})"
        )
    lines = [f"[gyrodemo] classroom: students open {urls[0]}"]
    lines += [f"[gyrodemo]            or {url}" for url in urls[1:]]
    lines.append(qr_terminal(urls[0]))
    lines.append(passcode_line)
    return "\n".join(lines)


def qr_image(url: str, scale: int = 6) -> np.ndarray:
    """The QR code of ``url`` as an RGB image (H, W, 3), black on white, with a quiet zone."""
    qr = segno.make(url, error="m")
    dark = np.array([[bool(v) for v in row] for row in qr.matrix], dtype=bool)
    dark = np.pad(dark, 4)  # the quiet zone QR readers need
    pixels = np.where(np.kron(dark, np.ones((scale, scale), dtype=bool)), 0, 255)
    return np.repeat(pixels[:, :, None], 3, axis=2).astype(np.uint8)


def qr_terminal(url: str) -> str:
    """The QR code of ``url`` drawn with block characters for a terminal."""
    import io

    out = io.StringIO()
    segno.make(url, error="m").terminal(out=out, compact=True)
    return out.getvalue()


class Classroom:
    """Presenters and viewers of one class run.

    Args:
        server: The viser server.
        session: The class run.
        gate: The inbound gate (per-client controls are registered for their client).
        scene: Gives each presenter a goal gizmo.
        roles: Who presents; the passcode.
        urls: Where students open the app (shown in the join panel, classroom only).
        max_sandboxes: Most students' own experiments at once (classroom only).
        plots_tab: The class's plot tab, where a student's own charts go.
        class_status: The class's status line (hidden for a student watching their own run).
        local_presenter: A browser on the server's own machine presents without the
            passcode (see :mod:`gyrodemo.app.classroom.login`).
        local_only: The server listens on loopback: the join panel says students cannot
            join, and how to restart it.

    """

    def __init__(
        self,
        server: viser.ViserServer,
        session: Session,
        gate: Gate,
        scene: Scene,
        roles: Roles,
        urls: Sequence[str] = (),
        max_sandboxes: int = DEFAULT_MAX_SANDBOXES,
        plots_tab: Any = None,
        class_status: Any = None,
        local_presenter: bool = True,
        local_only: bool = False,
    ) -> None:
        self.local_presenter = local_presenter
        self.server, self.session, self.gate, self.scene, self.roles = (
            server,
            session,
            gate,
            scene,
            roles,
        )
        background = Background()  # the app's one scheduler of headless work
        self.shared = Shared(
            trails=CandidateTrails(server.scene),
            replay_view=ReplayView(server, plots_tab, background),
            explorer=Explorer(background),
        )
        self.quiz_viewers = QuizViewers(server, gate, self.shared.quiz)
        self.sandboxes = Sandboxes(
            server,
            session,
            scene,
            gate,
            max_sandboxes,
            plots_tab=plots_tab,
            class_status=class_status,
        )
        self.shared.bring_back = self.sandboxes.bring_back_all
        self.shared.send_setup = self.sandboxes.send_class_setup
        self.panels: dict[int, Panel] = {}
        self._logins: dict[int, Login] = {}
        self._here: set[int] = set()
        """Connected clients (a panel built for one that has left is thrown away)."""
        self._lock = threading.Lock()
        if roles.classroom:
            self._join_panel(urls, local_only)
        presence.track(server, self._connected, self._disconnected)

    # ---------------------------------------------------------------- lifecycle
    def _connected(self, client: viser.ClientHandle) -> None:
        with self._lock:
            self._here.add(client.client_id)
        if self.roles.joined(client.client_id):
            self._present(client)
        else:
            self._offer_login(client)
            if self.roles.classroom:
                self.sandboxes.offer(client)

    def _disconnected(self, client: viser.ClientHandle) -> None:
        self.roles.left(client.client_id)  # first: no moment with a panel gone, a role kept
        with self._lock:
            self._here.discard(client.client_id)
            self.panels.pop(client.client_id, None)
            self._logins.pop(client.client_id, None)
        self.scene.remove_gizmo(client.client_id)
        self.quiz_viewers.forget(client.client_id)
        self.sandboxes.withdraw(client.client_id)
        self.gate.forget(client.client_id)

    def _present(self, client: viser.ClientHandle) -> None:
        self.quiz_viewers.forget(client.client_id)  # a presenter asks, it does not vote
        self.sandboxes.withdraw(client.client_id)  # and drives the class, not a sandbox
        panel = make_panel(
            client.gui,
            self.session,
            self.gate,
            self.shared,
            owner=client.client_id,
            classroom=self.roles.classroom,
        )
        with self._lock:
            here = client.client_id in self._here
            if here:
                self.panels[client.client_id] = panel
        if not here:  # it left while its panel was built
            self.gate.forget(client.client_id)
            return
        self.scene.add_gizmo(client)
        with self._lock:
            here = client.client_id in self._here
        if not here:
            self.scene.remove_gizmo(client.client_id)
            self.gate.forget(client.client_id)

    def _offer_login(self, client: viser.ClientHandle) -> None:
        owner = client.client_id
        local = self.local_presenter and on_this_machine(self.server, owner)

        def presenting() -> None:
            with self._lock:
                self._logins.pop(owner, None)
            self._present(client)

        device = device_of(self.server, owner) or local_tab(owner)  # (left: it goes anyway)
        login = Login(client, self.gate, self.roles, local, presenting, device)
        with self._lock:
            self._logins[owner] = login

    def _join_panel(self, urls: Sequence[str], local_only: bool) -> None:
        gui = self.server.gui
        with gui.add_folder("Join this class", expand_by_default=False):
            if not urls and local_only:
                gui.add_markdown(
                    "This server listens on **this machine only** (loopback): no other "
                    "device can reach it, so students cannot join. Restart it with "
                    "`--host 0.0.0.0` (or without `--host`)."
                )
            elif not urls:
                gui.add_markdown("No network address found: students cannot join.")
            for url in urls[:3]:
                gui.add_markdown(f"Open **{url}** on your phone or laptop.")
            if urls:
                gui.add_image(qr_image(urls[0]), label=urls[0], format="png")

    # ---------------------------------------------------------------- drawing
    def viewers(self) -> int:
        """Devices watching: connected, not presenting (a device's tabs count once)."""
        presenters = self.roles.presenters()
        devices = {
            device_of(self.server, cid) or local_tab(cid)
            for cid in self.server.get_clients()
            if cid not in presenters
        }
        return len(devices)

    def sync(self, snap: Snapshot) -> None:
        """Every presenter's panel to the class's truth (a few times a second)."""
        with self._lock:
            panels = list(self.panels.values())
        viewers = self.viewers()
        for panel in panels:
            panel.sync(snap, viewers)
        if self.shared.replay_view is not None:
            self.shared.replay_view.sync(self.session.playing, self.session.held)
        if self.roles.classroom:
            presenters = set(self.roles.presenters())
            watching = [
                client for cid, client in self.server.get_clients().items() if cid not in presenters
            ]
            away = [
                c.client_id for c in watching if self.sandboxes.sandbox_of(c.client_id) is not None
            ]
            self.quiz_viewers.sync(watching, len(watching), away)
            if self.shared.trails is not None:
                self.shared.trails.clear_unless(self.shared.quiz.state().serial)
            self.sandboxes.set_locked(self.shared.locked)
