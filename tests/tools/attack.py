"""Replay issue 8's attacks on a real ``gyrodemo serve`` and measure what each one does.

Run it from the repository's root (it talks only to 127.0.0.1):

    python -m tests.tools.attack            # full sizes: a few minutes
    python -m tests.tools.attack --quick    # issue 8's list, smaller sizes: under a minute
    python -m tests.tools.attack --only goal,names

Starts ``gyrodemo serve`` in a subprocess (so its memory and its log are the real ones) and,
for each attack, connects a fresh *victim* viewer (:class:`Watcher`, a wire client that
keeps and timestamps every frame), replays the attack from one or more attacker clients,
then measures:

- the server's RSS (``/proc/PID/status``) before, after, and once every client has left;
- the bytes and lines the server wrote to its stdout/stderr meanwhile (the periodic status
  lines excluded) and whether any of it is a traceback;
- the notifications (toasts) the victim got, any NaN/inf it got (``non_finite_in``) and its
  largest frame;
- what happened to the attacker's connections (open, or closed with which code);
- whether the session still runs: the lowest real-time factor in the readout the victim
  receives (4 Hz) and in the server's 10-second status lines, and its state;
- whether the controls still work: a fresh client sets a gain, a dropdown, a checkbox (and
  the attacked control) and each new value must reach the victim; it presses Pause and the
  victim's readout must say so. That fresh client is also a late joiner: its backlog is
  checked for NaN and its size compared with the first one.

The closing table has one row per attack, with the numbers issue 8 reported before the fix,
and a last column naming whatever still hurts. Exit status 1 if anything does.
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import contextlib
import ctypes
import dataclasses
import functools
import http.client
import math
import os
import random
import re
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
import websockets

from gyrodemo.app.live import catalog

from .waits import free_port, wait_for
from .wire import CAMERA, SUBPROTOCOL, WireClient, decode_frame, encode, non_finite_in, watch

ROOT = Path(__file__).resolve().parents[2]
HOST = "127.0.0.1"
INPUTS = ("GuiSliderMessage", "GuiDropdownMessage", "GuiButtonMessage", "GuiCheckboxMessage")
STATUS = re.compile(
    r"real-time factor =\s*([0-9.na]+)\s+clients = (\d+)\s+\(([^,]+), ([^,]+), (\w+)\)"
)
READOUT = re.compile(
    r"t = <b>([-0-9.]+) s</b> · (?:speed ×\S+ · )?keeping up ×(\S+) .*?· ([^·<]*?)"
    r"(?: · \d+ viewer|</div>)"
)
MiB = 1 << 20
BASELINE_S = 3.0
"""How long the honest viewer's stream is measured before each attack (it varies with the
motion: seconds, not one burst)."""
HONEST_SHARE = 0.9
"""An attack hurts when the honest viewer's stream falls below this share of before.

The stream is counted in kB/s, as issue 25 measures it; its frames a second are shown too
(a busy event loop sends fewer, fuller frames). Both vary without any attack: 50-62 kB/s
and 24-26 frames/s in 4-s windows of a calm class run (the ``calm`` row shows it)."""


SCENARIO, ROBOT, KPG, APE, TRAILS = "Scenario", "Robot", "k_p^g gyro pos", "APE shape", "Trails"
TITLES = {name: title for title, name in catalog.menu()}
"""The scenario dropdown's option (its menu title) of each scenario name."""
SLOWMO, PLAY, RESET = "Slow motion ×", "Play/Pause", "Reset"


@dataclasses.dataclass(frozen=True)
class Sizes:
    """How hard each attack pushes (the full run matches issue 8's numbers)."""

    strings_mib: tuple[int, ...]
    dirty: int
    upload_parts: int
    names: int
    names_s: float
    reconnects: int
    clicks: int
    drags: int
    flood_s: float
    hold_s: float
    settle_s: float
    left_s: float


FULL = Sizes((8, 16, 48), 50_000, 1_800, 1_900, 20.0, 300, 30_000, 20_000, 8.0, 3.0, 1.5, 2.0)
QUICK = Sizes((8,), 3_000, 100, 150, 1.0, 15, 1_500, 800, 1.0, 0.6, 0.35, 0.2)


def machine_busy_s() -> float:
    """CPU seconds the whole machine has been busy (all cores, ``/proc/stat``)."""
    with contextlib.suppress(OSError, ValueError, IndexError):
        ticks = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
        return (sum(ticks) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")
    return math.nan


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


# ------------------------------------------------------------------------------ the server
class Server:
    """``gyrodemo serve --port P`` in a subprocess; its log lines are kept with timestamps."""

    def __init__(self, extra: tuple[str, ...] = ()) -> None:
        """Start it; ``extra``: more ``gyrodemo serve`` arguments (e.g. ``--classroom``)."""
        self.port = free_port()
        self.url = f"ws://{HOST}:{self.port}"
        cmd = [sys.executable, "-m", "gyrodemo", "serve", "--port", str(self.port), *extra]
        self.proc = subprocess.Popen(
            cmd,
            cwd=ROOT,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
        )
        self.log: list[tuple[float, bytes]] = []
        out = self.proc.stdout
        assert out is not None  # Popen(stdout=PIPE)

        def read() -> None:
            for line in iter(out.readline, b""):
                self.log.append((time.monotonic(), line))

        threading.Thread(target=read, name="server-log", daemon=True).start()
        if not wait_for(lambda: any(b"open http" in ln for _, ln in self.log), 120, 0.1):
            self.stop()
            tail = b"".join(ln for _, ln in self.log[-20:]).decode(errors="replace")
            raise RuntimeError(f"gyrodemo serve did not start:\n{tail}")

    @property
    def alive(self) -> bool:
        """The server process still runs."""
        return self.proc.poll() is None

    def rss_mb(self) -> float:
        """Resident memory of the server process [MB]; NaN once it is gone."""
        with contextlib.suppress(OSError):
            for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
        return math.nan

    def cpu_s(self) -> float:
        """CPU seconds the server process has used (user + system)."""
        with contextlib.suppress(OSError, IndexError, ValueError):
            fields = Path(f"/proc/{self.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        return math.nan

    def lines_since(self, mark: int) -> list[tuple[float, bytes]]:
        """Log lines written since ``mark`` (an index into :attr:`log`)."""
        return list(self.log[mark:])

    def stop(self) -> None:
        """Stop the server (SIGTERM, then SIGKILL)."""
        if self.alive:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)


# ------------------------------------------------------------------------------ the viewers
class Watcher(WireClient):
    """A wire client that timestamps each frame it keeps and tracks what the page shows.

    :meth:`refresh` decodes the frames received so far, once each, and updates: the
    controls by label (uuid, kind, value, options, range), the readout samples (simulated
    time, real-time factor, state), notifications, the goal gizmo's position, form-dirty
    relays, the largest frame and any frame with NaN or inf in it.
    """

    def __init__(self, url: str) -> None:
        self.stamps: list[float] = []
        self.uuid: dict[str, str] = {}
        self.kind: dict[str, str] = {}
        self.values: dict[str, Any] = {}
        self.options: dict[str, list[Any]] = {}
        self.ranges: dict[str, tuple[float, float]] = {}
        self.readout_uuid: str | None = None
        self.readouts: list[tuple[float, float, float, str]] = []
        self.echoes: list[tuple[float, str, Any]] = []
        self.notices: list[tuple[float, str, str]] = []
        self.goals: list[tuple[float, list[float]]] = []
        self.scene_updates: list[tuple[float, str, dict[str, Any]]] = []
        self.sizes: list[tuple[float, int]] = []
        self.nans: list[tuple[float, list[str]]] = []
        self.dirty_relays = 0
        self.backlog_bytes: int | None = None
        self._seen = 0
        self._bytes = 0
        super().__init__(url, keep=True)

    def _read(self) -> None:
        try:
            for raw in self.ws:
                if isinstance(raw, bytes):
                    self.frames.append(raw)
                    self.stamps.append(time.monotonic())
                self.received += 1
                self.bytes += len(raw)
                self.largest = max(self.largest, len(raw))
        except websockets.exceptions.ConnectionClosed:
            pass

    def refresh(self) -> None:
        """Decode the frames that arrived since the last call."""
        n = min(len(self.frames), len(self.stamps))
        for i in range(self._seen, n):
            raw, stamp = self.frames[i], self.stamps[i]
            self.sizes.append((stamp, len(raw)))
            self._bytes += len(raw)
            try:
                messages = decode_frame(raw)[0]
                bad = non_finite_in(raw)
            except Exception as err:  # noqa: BLE001 - a frame we cannot read is a finding
                messages, bad = [], [f"undecodable frame ({type(err).__name__})"]
            if bad:
                self.nans.append((stamp, bad))
            for m in messages:
                self._note(stamp, m)
        self._seen = n

    def _note(self, stamp: float, m: dict[str, Any]) -> None:
        kind = m.get("type")
        props: dict[str, Any] = m["props"] if isinstance(m.get("props"), dict) else {}
        uuid = m.get("uuid")
        if kind in INPUTS and isinstance(uuid, str):
            label = str(props.get("label"))
            self.uuid[label] = uuid
            if kind == "GuiButtonMessage" and label in ("Pause", "Play"):
                self.uuid[PLAY] = uuid
            self.kind[uuid] = str(kind)
            self.values[uuid] = m.get("value")
            if "options" in props:
                self.options[uuid] = list(props["options"])
            if "min" in props and "max" in props:
                self.ranges[uuid] = (float(props["min"]), float(props["max"]))
        elif kind == "GuiHtmlMessage" and "gd-readout" in str(props.get("content", "")):
            if "t = " in str(props.get("content")):
                self.readout_uuid = uuid
        elif kind == "GuiUpdateMessage" and isinstance(m.get("updates"), dict):
            updates = m["updates"]
            if uuid == self.readout_uuid and "content" in updates:
                found = READOUT.search(str(updates["content"]))
                if found:
                    t, rtf, state = float(found[1]), _float(found[2]), found[3]
                    self.readouts.append((stamp, t, rtf, state))
            if "value" in updates and isinstance(uuid, str):
                self.values[uuid] = updates["value"]
                self.echoes.append((stamp, uuid, updates["value"]))
            if "options" in updates and isinstance(uuid, str):
                self.options[uuid] = list(updates["options"])
        elif kind == "NotificationShowMessage":
            self.notices.append((stamp, str(props.get("title")), str(props.get("body"))))
        elif kind == "SetPositionMessage" and m.get("name") == "/goal":
            self.goals.append((stamp, [float(c) for c in m.get("position", [])]))
        elif kind == "SceneNodeUpdateMessage":
            self.scene_updates.append((stamp, str(m.get("name")), dict(m.get("updates") or {})))
        elif kind == "GuiFormDirtyMessage":
            self.dirty_relays += 1
        elif kind == "ReplayDoneMessage" and self.backlog_bytes is None:
            self.backlog_bytes = self._bytes

    def ready(self, timeout: float = 15.0) -> bool:
        """The whole page arrived: controls, the readout and the end of the backlog."""

        def done() -> bool:
            self.refresh()
            return bool(
                SCENARIO in self.uuid
                and PLAY in self.uuid
                and self.readouts
                and self.backlog_bytes is not None
            )

        return wait_for(done, timeout, 0.05)

    def kbps(self, start: float, end: float) -> float:
        """kB a second received between two ``time.monotonic()`` stamps (NaN: no window)."""
        self.refresh()
        if end - start < 0.2:
            return math.nan
        got = sum(n for stamp, n in self.sizes if start <= stamp < end)
        return got / 1e3 / (end - start)

    def echoed(self, uuid: str, value: Any, since: float) -> bool:
        """The victim saw ``uuid`` take ``value`` at or after ``since``."""
        self.refresh()
        for stamp, u, v in self.echoes:
            if stamp >= since and u == uuid and _same(v, value):
                return True
        return False

    def state_since(self, since: float) -> str | None:
        """The latest readout state at or after ``since``."""
        self.refresh()
        states = [s for stamp, _, _, s in self.readouts if stamp >= since]
        return states[-1] if states else None


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) < 1e-9
    return bool(a == b)


def closed(client: WireClient) -> bool:
    """The connection is down."""
    return not client.open


def close(client: WireClient) -> None:
    """Close a client without waiting long for a server that stopped answering."""
    with contextlib.suppress(Exception):
        if client.open:
            client.ws.close_timeout = 2.0
            client.close()
    with contextlib.suppress(Exception):
        client.ws.socket.close()


def masked_frame(payload: bytes, opcode: int = 2) -> bytes:
    """One client-to-server websocket frame (clients must mask)."""
    mask = os.urandom(4)
    n = len(payload)
    if n < 126:
        head = bytes([0x80 | opcode, 0x80 | n])
    elif n < 65536:
        head = bytes([0x80 | opcode, 0x80 | 126]) + n.to_bytes(2, "big")
    else:
        head = bytes([0x80 | opcode, 0x80 | 127]) + n.to_bytes(8, "big")
    data = np.frombuffer(payload, np.uint8) ^ np.resize(np.frombuffer(mask, np.uint8), n)
    return head + mask + data.tobytes()


def stalled_viewer(port: int) -> socket.socket:
    """A websocket viewer that completes the handshake, reports a camera, then never reads."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.settimeout(10)
    s.connect((HOST, port))
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall(
        (
            f"GET / HTTP/1.1\r\nHost: {HOST}:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
            f"Sec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n"
        ).encode()
    )
    head = b""
    while b"\r\n\r\n" not in head and len(head) < 8192:
        chunk = s.recv(1)
        if not chunk:
            break
        head += chunk
    s.sendall(masked_frame(encode("ViewerCameraMessage", **CAMERA)))
    return s


class OpenWatch:
    """Which files in some directories get opened (Linux inotify); None where unsupported."""

    IN_OPEN = 0x20

    def __init__(self, dirs: Iterable[Path]) -> None:
        self.fd = -1
        self.wds: dict[int, str] = {}
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            fd = libc.inotify_init1(os.O_NONBLOCK)
            if fd < 0:
                return
            for d in dirs:
                wd = libc.inotify_add_watch(fd, os.fsencode(str(d)), self.IN_OPEN)
                if wd >= 0:
                    self.wds[wd] = str(d)
            self.fd = fd

    def opened(self) -> list[str] | None:
        """Files opened since the last call (directory listings left out)."""
        if self.fd < 0:
            return None
        out: list[str] = []
        while True:
            try:
                buf = os.read(self.fd, 65536)
            except BlockingIOError:
                break
            i = 0
            while i + 16 <= len(buf):
                wd, _mask, _cookie, n = struct.unpack_from("iIII", buf, i)
                name = buf[i + 16 : i + 16 + n].rstrip(b"\0").decode(errors="replace")
                if name:
                    out.append(os.path.join(self.wds.get(wd, "?"), name))
                i += 16 + n
        return out

    def close(self) -> None:
        """Stop watching."""
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1


# ------------------------------------------------------------------------------ one attack
@dataclasses.dataclass
class Ctx:
    """What an attack function gets: the server, the victim's view of the page, sizes."""

    server: Server
    victim: Watcher
    sizes: Sizes
    quick: bool
    home_goal: list[float]
    clients: list[WireClient] = dataclasses.field(default_factory=list)
    sockets: list[socket.socket] = dataclasses.field(default_factory=list)
    notes: list[str] = dataclasses.field(default_factory=list)
    probes: list[str] = dataclasses.field(default_factory=list)
    """Extra controls the fresh client must still be able to set."""
    moved_goal: bool = False
    source: str | None = None
    """The attacker's address: None for the server's own machine, else another device's."""

    @property
    def url(self) -> str:
        return self.server.url

    def ui(self, label: str) -> str:
        """The uuid of the control ``label``, as the victim's page knows it."""
        return self.victim.uuid[label]

    def attacker(self, keep: bool = True) -> WireClient:
        """A new attacking client (closed by the harness)."""
        c = WireClient(self.url, keep=keep, source=self.source)
        self.clients.append(c)
        return c

    def note(self, text: str) -> None:
        self.notes.append(text)


def send(client: WireClient, message_type: str, **fields: Any) -> bool:
    """Send one message; False if the connection is gone."""
    return send_raw(client, encode(message_type, **fields))


def send_raw(client: WireClient, data: bytes | str) -> bool:
    """Send one frame; False if the connection is gone."""
    try:
        client.ws.send(data)
        return True
    except (websockets.exceptions.ConnectionClosed, OSError, RuntimeError):
        return False


def send_big(client: WireClient, data: bytes, timeout: float = 30.0) -> None:
    """Send a large frame from a thread (the server may hang up half-way)."""
    t = threading.Thread(target=lambda: send_raw(client, data), daemon=True)
    t.start()
    t.join(timeout)
    wait_for(lambda: not client.open, 10.0)
    if t.is_alive():
        with contextlib.suppress(OSError):
            client.ws.socket.shutdown(socket.SHUT_RDWR)


def paced(n: int, seconds: float) -> Iterable[int]:
    """0..n-1, spread evenly over ``seconds``."""
    t0 = time.monotonic()
    for i in range(n):
        delay = t0 + i * seconds / max(1, n) - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        yield i


def notices_of(client: WireClient) -> int:
    """Notifications a kept client received."""
    if not client.keep:
        return 0
    count = 0
    for raw in list(client.frames):
        with contextlib.suppress(Exception):
            count += sum(m.get("type") == "NotificationShowMessage" for m in decode_frame(raw)[0])
    return count


@dataclasses.dataclass(frozen=True)
class Attack:
    """One row of the table."""

    key: str
    title: str
    before: str
    run: Callable[[Ctx], None]
    probes: tuple[str, ...] = ()
    moves_goal: bool = False
    extra: bool = False
    """Not in issue 8's list (an attack of our own)."""


@dataclasses.dataclass
class Row:
    """What one attack did."""

    attack: Attack
    seconds: float = 0.0
    rss: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    log_bytes: int = 0
    log_lines: int = 0
    log_sample: str = ""
    traceback: bool = False
    toasts: int = 0
    toast_sample: str = ""
    attacker_toasts: int = 0
    nan: list[str] = dataclasses.field(default_factory=list)
    largest: int = 0
    connections: str = ""
    rtf_min: float = math.nan
    rtf_pre: float = math.nan
    """The lowest real-time factor in the victim's readout just before the attack."""
    rtf_control: float = math.nan
    """The same after the attack, over as long as it lasted (only measured after a dip)."""
    states: str = ""
    frames_after: int = 0
    controls: str = ""
    backlog: int | None = None
    late_nan: bool = False
    notes: list[str] = dataclasses.field(default_factory=list)
    cpu: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    """CPU cores busy during the attack: the server, this harness, everything else."""
    cpu_pre: float = math.nan
    """The server's CPU cores just before the attack."""
    crashed: bool = False
    hurts: list[str] = dataclasses.field(default_factory=list)
    kbps_pre: float = math.nan
    """The victim's (an honest viewer's) stream just before the attack [kB/s]."""
    kbps_during: float = math.nan
    """The same while the attack ran [kB/s]."""
    fps_pre: float = math.nan
    """Frames a second the victim received just before the attack (the server's cadence)."""
    fps_during: float = math.nan
    """The same while the attack ran."""


def measure(server: Server, attack: Attack, sizes: Sizes, quick: bool, home: dict) -> Row:
    """Run one attack with a fresh victim watching; measure everything listed above."""
    row = Row(attack)
    victim = Watcher(server.url)
    ctx = Ctx(server, victim, sizes, quick, home["goal"], source=home.get("source"))

    def release() -> None:
        for s in ctx.sockets:
            with contextlib.suppress(OSError):
                s.close()
        for c in ctx.clients:
            close(c)

    try:
        measured(
            row,
            server,
            victim,
            sizes,
            run=lambda: attack.run(ctx),
            kbps=victim.kbps,
            release=release,
            probe=lambda: _probe(row, ctx, home),
            connections=lambda: _connections(row, ctx),
        )
        row.notes[:0] = ctx.notes
    finally:
        close(victim)
        for c in ctx.clients:
            close(c)
    _verdict(row, home)
    return row


def measured(
    row: Row,
    server: Server,
    victim: Watcher,
    sizes: Sizes,
    run: Callable[[], None],
    kbps: Callable[[float, float], float],
    release: Callable[[], None],
    probe: Callable[[], None],
    setup: Callable[[], None] | None = None,
    connections: Callable[[], None] | None = None,
) -> None:
    """The measurement of one attack, shared by this harness and the classroom one.

    The victim's baseline (rate, real-time factor), the attack itself with the server's
    and the machine's CPU over it, the window after it in which the victim must still
    receive, the attacker's clients released, a control wait if the class fell behind,
    the probe of the controls, and the server's RSS and log lines over it all, into ``row``.
    """
    if not victim.ready():
        row.notes.append("victim never got the page")
    if setup is not None:
        setup()
    cpu_ready, t_ready = server.cpu_s(), time.monotonic()
    time.sleep(max(sizes.settle_s, BASELINE_S))  # a window to measure the victim's rate
    victim.refresh()
    pre = [r[2] for r in victim.readouts if not math.isnan(r[2])]
    row.rtf_pre = min(pre[-3:]) if pre else math.nan
    rss0, mark, t0 = server.rss_mb(), len(server.log), time.monotonic()
    cpu0, mine0, busy0 = server.cpu_s(), time.process_time(), machine_busy_s()
    row.cpu_pre = (cpu0 - cpu_ready) / max(t0 - t_ready, 1e-3)
    try:
        run()
    except Exception as err:  # noqa: BLE001 - report it in the row
        row.notes.append(f"the attack itself raised {type(err).__name__}: {str(err)[:60]}")
    t1 = time.monotonic()
    wall = max(t1 - t0, 1e-3)
    cpu, mine = server.cpu_s() - cpu0, time.process_time() - mine0
    row.cpu = (cpu / wall, mine / wall, (machine_busy_s() - busy0 - cpu - mine) / wall)
    time.sleep(sizes.settle_s)  # the window in which the victim must still receive
    rss1 = server.rss_mb()
    t2 = time.monotonic()
    victim.refresh()
    row.seconds = t1 - t0
    row.kbps_pre, row.kbps_during = kbps(t_ready, t0), kbps(t0, t1)
    row.fps_pre, row.fps_during = frames_per_s(victim, t_ready, t0), frames_per_s(victim, t0, t1)
    _victim_window(row, victim, t0, t1, t2)
    if connections is not None:
        connections()
    release()
    if server.alive and row.rtf_min < 0.95:
        # the same wait without the attack: was the dip the attack or the machine?
        c0 = time.monotonic()
        time.sleep(min(max(row.seconds, 2.0), 8.0))
        victim.refresh()
        calm = [r[2] for r in victim.readouts if r[0] >= c0 and not math.isnan(r[2])]
        row.rtf_control = min(calm) if calm else math.nan
    if server.alive:
        probe()
    close(victim)
    time.sleep(sizes.left_s)
    row.rss = (rss0, rss1, server.rss_mb())
    _log_window(row, server.lines_since(mark))
    row.crashed = not server.alive


def frames_per_s(victim: Watcher, start: float, end: float) -> float:
    """Frames a second the victim received between two ``time.monotonic()`` stamps."""
    return sum(1 for stamp, _ in victim.sizes if start <= stamp < end) / max(end - start, 1e-3)


def _victim_window(row: Row, victim: Watcher, t0: float, t1: float, t2: float) -> None:
    during = [n for n in victim.notices if n[0] >= t0]
    row.toasts = len(during)
    if during:
        row.toast_sample = f"{during[0][1]}: {during[0][2]}"[:70]
    row.nan = sorted({w for stamp, where in victim.nans if stamp >= t0 for w in where})[:4]
    row.largest = max((n for stamp, n in victim.sizes if stamp >= t0), default=0)
    samples = [r for r in victim.readouts if r[0] >= t0]
    rtfs = [r[2] for r in samples if not math.isnan(r[2])]
    row.rtf_min = min(rtfs) if rtfs else math.nan
    states = {_state_word(r[3]) for r in samples}
    row.states = "/".join(sorted(states)) if states else "no readout"
    row.frames_after = sum(1 for stamp, _ in victim.sizes if t1 <= stamp <= t2)
    if samples and row.attack.key in ("clicks", "sybil-resets", "switch-flood"):
        row.notes.append(f"victim's readout t ≤ {max(r[1] for r in samples):.2f} s")


def _state_word(state: str) -> str:
    for word in ("diverged", "paused", "settled", "running"):
        if word in state:
            return word
    return state[:12]


def _connections(row: Row, ctx: Ctx) -> None:
    codes: dict[str, int] = {}
    for c in ctx.clients:
        code = c.ws.close_code
        key = "open" if code is None else f"closed {code}"
        codes[key] = codes.get(key, 0) + 1
        row.attacker_toasts += notices_of(c)
    if ctx.sockets:
        codes["raw sockets"] = len(ctx.sockets)
    row.connections = ", ".join(f"{n}× {k}" for k, n in codes.items()) or "-"


def _alternative(victim: Watcher, label: str) -> Any:
    uuid = victim.uuid[label]
    kind, current = victim.kind[uuid], victim.values.get(uuid)
    if kind == "GuiCheckboxMessage":
        return not current
    if kind == "GuiDropdownMessage":
        if label == SCENARIO:  # another of the WAM 7's (no new meshes), by its menu title
            other = TITLES["wam7-tj-axis"]
            return other if current != other else TITLES["wam7-gyro-axis"]
        return next(o for o in victim.options[uuid] if o != current)
    lo, hi = victim.ranges.get(uuid, (0.0, 1.0))
    current = float(current if isinstance(current, (int, float)) else lo)
    if label == SLOWMO:
        return 0.5 if abs(current - 0.5) > 1e-9 else 1.0
    return current + 1.0 if current + 1.0 <= hi else current - 1.0


def _probe(row: Row, ctx: Ctx, home: dict) -> None:
    """A fresh client (a late joiner) sets controls; each value must reach the victim."""
    victim = ctx.victim
    victim.refresh()
    sc = victim.uuid[SCENARIO]
    if victim.values.get(sc) != home["scenario"]:  # the attack switched: put it back first
        p0 = Watcher(ctx.url)
        try:
            p0.ready()
            since = time.monotonic()
            p0.set_gui(p0.uuid.get(SCENARIO, sc), home["scenario"])
            wait_for(lambda: victim.echoed(sc, home["scenario"], since), 8.0)
            time.sleep(1.0)
        finally:
            close(p0)
    p = Watcher(ctx.url)
    failed: list[str] = []
    try:
        if not p.ready():
            row.controls = "fresh client never got the page"
            return
        row.backlog = p.backlog_bytes
        row.late_nan = bool(p.nans)
        usual = (KPG,) if ctx.quick else (KPG, APE, TRAILS)
        labels = [*usual, *(x for x in ctx.probes if x not in usual)]

        def has_all() -> bool:  # (the page arrives in parts: its later folders after ready)
            p.refresh()
            victim.refresh()
            return all(p.uuid.get(x) and victim.uuid.get(x) for x in labels if x != PLAY)

        wait_for(has_all, 10.0, 0.2)
        for label in labels:
            if label == PLAY:
                continue
            # each tab has a panel of its own: the fresh client moves its control, and
            # the victim's control of that label must follow
            uuid, mine = victim.uuid.get(label), p.uuid.get(label)
            if uuid is None or mine is None:
                failed.append(f"{label} (gone)")
                continue
            victim.refresh()
            old, new = victim.values.get(uuid), _alternative(victim, label)
            timeout = 8.0 if label == SCENARIO else 2.0
            ok = True
            for value in (new, old):
                since = time.monotonic()
                p.set_gui(mine, value)
                ok = wait_for(functools.partial(victim.echoed, uuid, value, since), timeout)
                if not ok:
                    break
                if label == SCENARIO:
                    victim.ready()
            if not ok:
                failed.append(label)
        play = p.uuid[PLAY]
        for want_paused in (True, False):
            since = time.monotonic()
            p.set_gui(play, True)

            def shows(paused: bool = want_paused, s: float = since) -> bool:
                state = victim.state_since(s + 0.05)
                return state is not None and ("paused" in state) == paused

            if not wait_for(shows, 3.0):
                failed.append(f"{PLAY} ({'pause' if want_paused else 'resume'})")
                break
        if ctx.moved_goal or row.attack.moves_goal:
            p.move_gizmo("/goal", tuple(home["goal"]))
            time.sleep(0.3)
        row.controls = "ok" if not failed else "FAILED: " + ", ".join(failed)
    finally:
        close(p)


def _log_window(row: Row, lines: list[tuple[float, bytes]]) -> None:
    status = [ln for _, ln in lines if STATUS.search(ln.decode(errors="replace"))]
    other = [ln for _, ln in lines if not STATUS.search(ln.decode(errors="replace"))]
    row.log_lines = len(other)
    row.log_bytes = sum(len(ln) for ln in other)
    row.traceback = any(b"Traceback" in ln for ln in other)
    if other:
        first = next((ln for ln in other if b"Traceback" in ln), other[0])
        row.log_sample = first.decode(errors="replace").strip()[:90]
    for ln in status:
        m = STATUS.search(ln.decode(errors="replace"))
        assert m is not None
        rtf = _float(m[1])
        if not math.isnan(rtf):
            row.rtf_min = rtf if math.isnan(row.rtf_min) else min(row.rtf_min, rtf)
        if m[5] != "running":
            row.states += f" (status line: {m[5]})"


def _verdict(row: Row, home: dict) -> None:
    h = row.hurts
    rss0, _rss1, rss2 = row.rss
    if row.crashed:
        h.append("SERVER CRASHED")
    if rss2 - rss0 > 20:
        h.append(f"RSS +{rss2 - rss0:.0f} MB not freed")
    if row.nan:
        h.append("NaN at victim")
    if row.late_nan:
        h.append("NaN in late joiner's backlog")
    if row.largest > 1_000_000:
        h.append(f"frame of {row.largest / 1e6:.1f} MB at victim")
    if row.toasts > 3:
        h.append(f"{row.toasts} toasts at victim")
    if row.traceback:
        h.append("traceback in log")
    if row.log_lines > 5 + 1.5 * row.seconds or row.log_bytes > 20_000 + 1_000 * row.seconds:
        h.append(f"log flood ({row.log_lines} lines in {row.seconds:.0f} s)")
    if not math.isnan(row.rtf_min) and row.rtf_min < 0.95:
        server, mine, others = row.cpu
        calm = min((x for x in (row.rtf_pre, row.rtf_control) if not math.isnan(x)), default=1.0)
        why = (
            f"RTF {row.rtf_min:.2f}; without the attack {row.rtf_pre:.2f} before, "
            f"{row.rtf_control:.2f} after; CPU cores: server {server:.1f}, "
            f"attacker {mine:.1f}, others {others:.1f}"
        )
        crowded = others >= 0.5 * (os.cpu_count() or 1) and not server > row.cpu_pre + 0.2
        if (calm < 0.95 and row.rtf_min >= calm - 0.1) or crowded:
            row.notes.append(f"{why} (the machine, not the attack)")
        else:
            h.append(why)
    if row.kbps_during < HONEST_SHARE * row.kbps_pre:
        h.append(
            f"honest stream {row.kbps_during:.0f} of {row.kbps_pre:.0f} kB/s "
            f"({row.fps_during:.1f} of {row.fps_pre:.1f} frames/s)"
        )
    elif row.fps_during < HONEST_SHARE * row.fps_pre:
        row.notes.append(
            f"frames {row.fps_during:.1f} of {row.fps_pre:.1f}/s with the bytes held "
            f"({row.kbps_during:.0f} of {row.kbps_pre:.0f} kB/s): fewer, fuller frames"
        )
    if "diverged" in row.states:
        h.append("run diverged")
    if row.frames_after < 2 and not row.crashed:
        h.append("victim stopped receiving")
    if row.controls != "ok":
        h.append(f"controls: {row.controls}")
    base = home.get("backlog")
    if row.backlog is not None and base is not None and row.backlog > base + 1_000_000:
        h.append(f"late joiners download +{(row.backlog - base) / 1e6:.1f} MB")


# ------------------------------------------------------------------------------ the attacks
def long_strings(ctx: Ctx) -> None:
    """8/16/48 MiB strings as the Scenario dropdown's value, then 60 000 characters ×20."""
    for mib in ctx.sizes.strings_mib:
        a = ctx.attacker()
        payload = encode(
            "GuiUpdateMessage", uuid=ctx.ui(SCENARIO), updates={"value": "a" * (mib * MiB)}
        )
        send_big(a, payload)
        del payload
    a = ctx.attacker()
    for _ in range(20):
        a.set_gui(ctx.ui(SCENARIO), "z" * 60_000)
    time.sleep(0.5)
    ctx.note(f"{'/'.join(map(str, ctx.sizes.strings_mib))} MiB + 20×60 000 chars")


def form_dirty(ctx: Ctx) -> None:
    """Junk GuiFormDirtyMessage uuids (viser used to relay and store every one)."""
    a = ctx.attacker()
    for i in range(ctx.sizes.dirty):
        if not send(a, "GuiFormDirtyMessage", uuid=f"junk-{i:08d}-{'x' * 28}"):
            break
    time.sleep(0.5)
    ctx.victim.refresh()
    ctx.note(f"{ctx.sizes.dirty} uuids; relayed to victim: {ctx.victim.dirty_relays}")


def uploads(ctx: Ctx) -> None:
    """A FileTransferPart upload aimed at a slider's uuid, 61 kB parts (~110 MB in all)."""
    a = ctx.attacker()
    uuid, part, n = ctx.ui(KPG), 61_000, ctx.sizes.upload_parts
    common = {"source_component_uuid": uuid, "transfer_uuid": "t-attack"}
    send(
        a,
        "FileTransferStartUpload",
        **common,
        filename="x.bin",
        mime_type="application/octet-stream",
        part_count=n,
        size_bytes=n * part,
    )
    content = os.urandom(part)
    for i in range(n):
        if not send(a, "FileTransferPart", **common, part_index=i, content=content):
            break
    big = ctx.attacker()
    send_big(big, encode("FileTransferPart", **common, part_index=n, content=b"\0" * (8 * MiB)))
    time.sleep(0.5)
    ctx.note(f"{n * part / 1e6:.0f} MB in {n} parts + one 8 MiB part")


def paths(ctx: Ctx) -> None:
    """Scenario names that are paths: is any file opened, does anything load?"""
    tmp = Path(tempfile.mkdtemp(prefix="gyrodemo-attack-"))
    evil = tmp / "evil.toml"
    evil.write_text('name = "evil"\nrobot = "planar2"\n')
    opens = OpenWatch([tmp, ROOT, ROOT / "assets" / "scenarios", Path("/tmp")])
    try:
        opens.opened()  # drain
        a = ctx.attacker()
        names = [
            "/tmp/x/evil",
            "../../pyproject",
            str(tmp / "evil"),
            str(evil),
            "line-2dof/../../pyproject",
        ]
        before = ctx.victim.values.get(ctx.ui(SCENARIO))
        for name in names:
            a.set_gui(ctx.ui(SCENARIO), name)
            time.sleep(0.1 if ctx.quick else 0.25)
        time.sleep(0.5)
        seen = opens.opened()
        hits = None if seen is None else [p for p in seen if "evil" in p or "pyproject" in p]
        ctx.victim.refresh()
        after = ctx.victim.values.get(ctx.ui(SCENARIO))
        bodies = [b for raw in list(a.frames) for b in _bodies(raw)]
        refused = sum("is not one of" in b for b in bodies)  # notices are rate-limited
        ctx.note(
            f"files opened: {'n/a (no inotify)' if hits is None else (hits or 'none')}; "
            f"scenario {'unchanged' if after == before else f'now {after}'}; "
            f"{refused} 'is not one of' notices to the sender for {len(names)} names"
        )
    finally:
        opens.close()
        evil.unlink()
        tmp.rmdir()


def _bodies(raw: bytes) -> list[str]:
    with contextlib.suppress(Exception):
        return [
            str(m["props"]["body"])
            for m in decode_frame(raw)[0]
            if m.get("type") == "NotificationShowMessage"
        ]
    return []


def _goal(ctx: Ctx, position: tuple[float, float, float], wxyz: tuple = (1.0, 0, 0, 0)) -> None:
    a = ctx.attacker()
    t0 = time.monotonic()
    a.move_gizmo("/goal", position, wxyz)
    time.sleep(ctx.sizes.hold_s)
    a.set_gui(ctx.ui(RESET), True)  # issue 8: Reset re-diverged until the goal moved back
    time.sleep(0.5 + ctx.sizes.hold_s / 3)
    ctx.victim.refresh()
    shown = [p for stamp, p in ctx.victim.goals if stamp >= t0]
    where = f"({', '.join(f'{c:.2f}' for c in shown[-1])})" if shown else "unchanged"
    ctx.note(f"goal shown to the victim: {where}; then Reset")


def goal_far(ctx: Ctx) -> None:
    """Drag the goal to (100, 100, 100) m, hold, press Reset."""
    _goal(ctx, (100.0, 100.0, 100.0))


def goal_huge(ctx: Ctx) -> None:
    """Drag the goal to (1e308, 1e308, 1e308), hold, press Reset."""
    _goal(ctx, (1e308, 1e308, 1e308))


def goal_nan(ctx: Ctx) -> None:
    """A NaN position, then a NaN orientation; the probe's late joiner checks the replay."""
    _goal(ctx, (math.nan, 0.0, 0.0))
    _goal(ctx, (-0.4, -0.4, 0.2), (math.nan, 0.0, 0.0, 0.0))


def slowmo(ctx: Ctx) -> None:
    """NaN, +inf, -inf and 50 to the slow-motion slider."""
    a = ctx.attacker()
    for value in (math.nan, math.inf, -math.inf, 50.0):
        a.set_gui(ctx.ui(SLOWMO), value)
        time.sleep(0.1)
    time.sleep(0.5)


def _properties(ctx: Ctx, updates: dict[str, Any]) -> None:
    a = ctx.attacker()
    for label in (KPG, PLAY, SCENARIO, TRAILS, SLOWMO):
        send(a, "GuiUpdateMessage", uuid=ctx.ui(label), updates=updates)
    send(a, "GuiUpdateMessage", uuid=ctx.ui(KPG), updates={"value": 5.0, **updates})
    time.sleep(0.6)


def prop_update_cb(ctx: Ctx) -> None:
    """``{'update_cb': []}`` to five controls (it silently removed their callbacks)."""
    _properties(ctx, {"update_cb": []})


def prop_removed(ctx: Ctx) -> None:
    """``{'removed': True}`` to five controls (it killed them for everyone)."""
    _properties(ctx, {"removed": True})


def bad_names(ctx: Ctx) -> None:
    """1 900 bad scenario names in 20 s."""
    a = ctx.attacker()
    for i in paced(ctx.sizes.names, ctx.sizes.names_s):
        a.set_gui(ctx.ui(SCENARIO), f"no-such-scenario-{i}")
    time.sleep(0.5)
    ctx.note(f"{ctx.sizes.names} names in {ctx.sizes.names_s:g} s")


def slider_string(ctx: Ctx) -> None:
    """An 8 MiB string to a slider, then 60 000 characters ×10."""
    a = ctx.attacker()
    send_big(a, encode("GuiUpdateMessage", uuid=ctx.ui(KPG), updates={"value": "9" * (8 * MiB)}))
    b = ctx.attacker()
    for _ in range(10):
        b.set_gui(ctx.ui(KPG), "9" * 60_000)
    time.sleep(0.5)


def share(ctx: Ctx) -> None:
    """500 ShareUrlDisconnect and 100 ShareUrlRequest messages."""
    a = ctx.attacker()
    for _ in range(500):
        send(a, "ShareUrlDisconnect")
    for _ in range(100):
        send(a, "ShareUrlRequest")
    time.sleep(0.5)


def reconnects(ctx: Ctx) -> None:
    """300 connect-then-close cycles."""
    refused = 0
    for _ in range(ctx.sizes.reconnects):
        c = WireClient(ctx.url, source=ctx.source)
        refused += c.close_reason is not None
        close(c)
    ctx.note(f"{ctx.sizes.reconnects} reconnects ({refused} refused)")


def bare_tcp(ctx: Ctx) -> None:
    """A bare TCP connect without a request (×21), a half request, an idle one."""
    for _ in range(21):
        with socket.create_connection((HOST, ctx.server.port)):
            pass
    with socket.create_connection((HOST, ctx.server.port)) as s:
        s.sendall(b"GET / HTTP/1.1\r\nHost: x\r\n")
    with socket.create_connection((HOST, ctx.server.port)) as s:
        time.sleep(0.3 if ctx.quick else 1.0)
    time.sleep(0.3)


def clicks(ctx: Ctx) -> None:
    """30 000 Reset clicks as fast as the socket takes them."""
    a = ctx.attacker(keep=False)
    for _ in range(ctx.sizes.clicks):
        if not send(a, "GuiUpdateMessage", uuid=ctx.ui(RESET), updates={"value": True}):
            break
    time.sleep(0.5)
    ctx.note(f"{ctx.sizes.clicks} clicks")


def drags(ctx: Ctx) -> None:
    """20 000 drags of the goal to random reachable points."""
    a = ctx.attacker(keep=False)
    rng = random.Random(8)
    home = ctx.home_goal
    for _ in range(ctx.sizes.drags):
        target = tuple(c + rng.uniform(-0.2, 0.2) for c in home)
        try:
            a.move_gizmo("/goal", target)  # type: ignore[arg-type]
        except (websockets.exceptions.ConnectionClosed, OSError):
            break
    time.sleep(0.5)
    ctx.note(f"{ctx.sizes.drags} drags")


def malformed(ctx: Ctx) -> None:
    """Frames that are not viser messages; the connection should survive them."""
    a = ctx.attacker()
    rng = random.Random(9)
    valid = encode("GuiUpdateMessage", uuid=ctx.ui(KPG), updates={"value": 1.0})
    junk: list[bytes | str] = [
        b"\xc1\xff not msgpack",
        b"",
        msgspec.msgpack.encode([1, 2, 3]),
        msgspec.msgpack.encode({"type": "NoSuchMessage"}),
        msgspec.msgpack.encode({"type": 5}),
        msgspec.msgpack.encode({}),
        msgspec.msgpack.encode({"type": "GuiUpdateMessage"}),
        msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": "x", "updates": {}, "x": 1}),
        valid[: len(valid) // 2],
        "a text frame",
        *(bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 2000))) for _ in range(300)),
    ]
    for frame in junk:
        send_raw(a, frame)
    time.sleep(0.5)
    ctx.note(f"{len(junk)} junk frames")


# -- our own ------------------------------------------------------------------------------
def scene_nodes(ctx: Ctx) -> None:
    """SceneNodeUpdate / click / drag / pointer messages aimed at the goal and the arm."""
    a = ctx.attacker()
    t0 = time.monotonic()
    for name in ("/goal", "/goal/ball", "/", "/robot"):
        send(a, "SceneNodeUpdateMessage", name=name, updates={"visible": False}, owner="")
        send(a, "SceneNodeUpdateMessage", name=name, updates={"wxyz": [math.nan] * 4}, owner="")
    ray = {"ray_origin": [0.0, 0.0, 1.0], "ray_direction": [0.0, 0.0, -1.0], "modifier": None}
    for _ in range(200):
        send(
            a, "SceneNodeClickMessage", name="/goal", instance_index=None, **ray, screen_pos=[0, 0]
        )
        send(a, "ScenePointerMessage", event_type="click", **ray, screen_pos=[[0.5, 0.5]])
        send(
            a,
            "SceneNodeDragMessage",
            phase="update",
            name="/goal",
            instance_index=None,
            start_position=[0.0, 0.0, 0.0],
            start_screen_pos=[0.0, 0.0],
            end_position=[1e308, math.nan, 0.0],
            end_screen_pos=[0.0, 0.0],
            button="left",
            modifier=None,
        )
    time.sleep(0.5)
    ctx.victim.refresh()
    hidden = [
        n for stamp, n, u in ctx.victim.scene_updates if stamp >= t0 and u.get("visible") is False
    ]
    ctx.note(f"scene nodes hidden at the victim: {sorted(set(hidden)) or 'none'}")


def button_hold(ctx: Ctx) -> None:
    """GuiButtonHoldMessage at 1e9 Hz, NaN Hz, to buttons and a slider, ×3 000."""
    a = ctx.attacker()
    for i in range(3000):
        freq = (1e9, math.nan, -1.0, 60.0)[i % 4]
        label = (RESET, PLAY, KPG)[i % 3]
        send(a, "GuiButtonHoldMessage", uuid=ctx.ui(label), frequency=freq)
    time.sleep(0.5)


def camera_flood(ctx: Ctx) -> None:
    """20 000 camera reports (1 in 20 with NaN, 1 in 20 absurd sizes) as fast as possible."""
    a = ctx.attacker()
    n = 20_000 if not ctx.quick else 3_000
    for i in range(n):
        cam = dict(CAMERA, position=[2.0 + 1e-4 * i, -2.0, 1.5])
        if i % 20 == 1:
            cam["position"] = [math.nan, 0.0, 0.0]
        elif i % 20 == 2:
            cam.update(image_width=2**62, image_height=2**62, fov=1e300, near=-1.0, far=-1e300)
        if not send(a, "ViewerCameraMessage", **cam):
            break
    time.sleep(0.5)
    ctx.note(f"{n} camera reports")


def nested(ctx: Ctx) -> None:
    """Deeply nested msgpack: 100 000 levels, then 900-1000 levels as a control's value."""
    a = ctx.attacker()
    send_raw(a, b"\x82\xa4type\xb0GuiUpdateMessage\xa7updates" + b"\x91" * 60_000 + b"\x00")
    closed_at: list[int] = []
    for depth in range(900, 1001, 10):
        value: Any = 0.0
        for _ in range(depth):
            value = [value]
        c = a if a.open else ctx.attacker()
        a = c
        try:
            frame = encode("GuiUpdateMessage", uuid=ctx.ui(KPG), updates={"value": value})
        except RecursionError:
            break
        send_raw(c, frame)
        if wait_for(functools.partial(closed, c), 0.3):
            closed_at.append(depth)
    ctx.note(f"connection dropped at depths {closed_at or 'none'}")


def long_uuid(ctx: Ctx) -> None:
    """A GuiUpdateMessage (and a drag, a form-dirty) whose uuid/name is a 60 KiB string."""
    a = ctx.attacker()
    for i in range(200):
        send(a, "GuiUpdateMessage", uuid=f"{i}" + "u" * 60_000, updates={"value": 1.0})
        send(a, "GuiFormDirtyMessage", uuid=f"{i}" + "d" * 60_000)
    for _ in range(50):
        try:
            a.move_gizmo("/goal" + "x" * 60_000, (0.0, 0.0, 0.0))
        except (websockets.exceptions.ConnectionClosed, OSError):
            break  # 24 MB in all: past its byte budget the sender is cut off
    time.sleep(0.5)
    ctx.note(f"sender: {'open' if a.open else f'closed ({a.close_reason})'}")


def type_confusion(ctx: Ctx) -> None:
    """Fields of the wrong type: a list or map as uuid or gizmo name, a map as a value."""
    cases: list[tuple[str, dict[str, Any]]] = [
        ("GuiUpdateMessage", {"uuid": [1, 2], "updates": {"value": 1.0}}),
        ("GuiUpdateMessage", {"uuid": {"a": 1}, "updates": {"value": 1.0}}),
        ("GuiUpdateMessage", {"uuid": ctx.ui(KPG), "updates": {"value": {"a": [1]}}}),
        ("GuiUpdateMessage", {"uuid": ctx.ui(KPG), "updates": [["value", 1.0]]}),
        ("GuiUpdateMessage", {"uuid": ctx.ui(KPG), "updates": {"value": 2**64 - 1}}),
        (
            "TransformControlsUpdateMessage",
            {"name": ["/goal"], "wxyz": [1, 0, 0, 0], "position": [0, 0, 0], "owner": ""},
        ),
        ("TransformControlsDragStartMessage", {"name": {"n": 1}, "owner": ""}),
        ("GuiFormDirtyMessage", {"uuid": [1]}),
        ("ViewerCameraMessage", {**CAMERA, "wxyz": "abcd"}),
    ]
    dropped: list[str] = []
    a = ctx.attacker()
    for kind, fields in cases:
        if not a.open:
            a = ctx.attacker()
        send(a, kind, **fields)
        if wait_for(functools.partial(closed, a), 0.4):
            what = next(iter(fields.values()))
            dropped.append(f"{kind}({type(what).__name__})")
    ctx.note(f"connection dropped by: {', '.join(dropped) or 'none'}")


def scenario_flood(ctx: Ctx) -> None:
    """Valid input at the gate's rate: alternate two scenarios (panda, ur5) 60 times a second."""
    a = ctx.attacker()
    got0 = ctx.victim.bytes
    for i in paced(int(60 * ctx.sizes.flood_s), ctx.sizes.flood_s):
        a.set_gui(ctx.ui(SCENARIO), (TITLES["panda-gyro-axis"], TITLES["ur5-gyro-axis"])[i % 2])
    time.sleep(0.5)
    mb = (ctx.victim.bytes - got0) / 1e6
    ctx.note(f"victim received {mb:.1f} MB in {ctx.sizes.flood_s:g} s")
    ctx.moved_goal = True


def sybil_gains(ctx: Ctx) -> None:
    """Ten attackers, each sending valid k_p^g values at the gate's 60 per second."""
    clients = [ctx.attacker(keep=False) for _ in range(10)]
    uuid = ctx.ui(KPG)
    old = ctx.victim.values.get(uuid)

    def flood(c: WireClient, seed: int) -> None:
        for i in paced(int(60 * ctx.sizes.flood_s), ctx.sizes.flood_s):
            if not send(
                c, "GuiUpdateMessage", uuid=uuid, updates={"value": float(10 + (i + seed) % 190)}
            ):
                return

    threads = [threading.Thread(target=flood, args=(c, k)) for k, c in enumerate(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    a = ctx.attacker(keep=False)
    a.set_gui(uuid, old)  # put the gain back
    time.sleep(0.5)


def sybil_resets(ctx: Ctx) -> None:
    """Five attackers pressing Reset within their budget (60/s each): the arm never moves."""
    clients = [ctx.attacker(keep=False) for _ in range(5)]
    uuid = ctx.ui(RESET)

    def flood(c: WireClient) -> None:
        for _ in paced(int(55 * ctx.sizes.flood_s), ctx.sizes.flood_s):
            if not send(c, "GuiUpdateMessage", uuid=uuid, updates={"value": True}):
                return

    threads = [threading.Thread(target=flood, args=(c,)) for c in clients]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    time.sleep(0.3)


def stalled(ctx: Ctx) -> None:
    """Five viewers that finish the handshake and never read, for twice the flood time."""
    for _ in range(5):
        ctx.sockets.append(stalled_viewer(ctx.server.port))
    time.sleep(2 * ctx.sizes.flood_s)
    ctx.note(f"RSS during: {ctx.server.rss_mb():.0f} MB")


def many_viewers(ctx: Ctx, source: str | None = None) -> None:
    """150 reading viewers for the flood time (from ``source``; default the attacker's)."""
    counts: list[int] = []
    source = source or ctx.source

    async def go() -> None:
        n = 150 if not ctx.quick else 40
        await asyncio.gather(
            *(watch(ctx.url, ctx.sizes.flood_s + 2.0, counts, source=source) for _ in range(n)),
            return_exceptions=True,
        )

    asyncio.run(go())
    ctx.note(f"{len(counts)} viewers let in, read {sum(counts) / 1e6:.0f} MB")


def device_viewers(ctx: Ctx) -> None:
    """One student's laptop opens 150 reading viewers."""
    many_viewers(ctx, source="127.0.9.3")


def decode_bomb(ctx: Ctx) -> None:
    """Issue 25's decode bomb: 520 kB frames of 520 000 empty msgpack arrays, from a laptop."""
    bomb = b"\xdd" + (520_000).to_bytes(4, "big") + b"\x90" * 520_000
    sent = 0
    end = time.monotonic() + ctx.sizes.flood_s
    while time.monotonic() < end:
        c = WireClient(ctx.url, keep=False, source="127.0.9.1")
        ctx.clients.append(c)
        while time.monotonic() < end and send_raw(c, bomb):
            sent += 1
        if not wait_for(lambda c=c: c.close_reason is not None, 5):
            break
    reasons = {c.close_reason for c in ctx.clients if c.close_reason}
    ctx.note(f"{sent} bombs sent over {len(ctx.clients)} connections; closed: {sorted(reasons)}")


def device_sockets(ctx: Ctx) -> None:
    """Issue 25's socket flood: 500 websockets from one device, held for the flood time."""
    counts: list[int] = []
    n = 500 if not ctx.quick else 100

    async def one() -> None:
        sock = socket.create_connection(
            (HOST, ctx.server.port), 10, source_address=("127.0.9.2", 0)
        )
        try:
            async with websockets.connect(
                ctx.url, sock=sock, subprotocols=[SUBPROTOCOL], max_size=None
            ) as ws:
                await ws.send(encode("ViewerCameraMessage", **CAMERA))
                got = 0
                end = time.monotonic() + ctx.sizes.flood_s
                while time.monotonic() < end:
                    try:
                        got += len(await asyncio.wait_for(ws.recv(), 1.0))
                    except asyncio.TimeoutError:
                        continue
                counts.append(got)
        except websockets.exceptions.InvalidStatus:  # refused before its handshake
            counts.append(-1)
        except websockets.exceptions.ConnectionClosed as closed:
            counts.append(-1 if closed.rcvd and closed.rcvd.code == 1013 else 0)

    async def go() -> None:
        await asyncio.gather(*(one() for _ in range(n)), return_exceptions=True)

    asyncio.run(go())
    refused = sum(c == -1 for c in counts)
    ctx.note(f"{n} sockets from one device: {refused} refused at once, {n - refused} served")


def cpu_flood(ctx: Ctx) -> None:
    """Four attackers sending 60 kB refused updates (5 000 keys each) as fast as possible."""
    keys = {f"k{i:05d}": 0 for i in range(5000)}
    clients = [ctx.attacker(keep=False) for _ in range(4)]
    sent = [0]
    size = len(encode("GuiUpdateMessage", uuid=ctx.ui(KPG), updates=keys))

    def flood(c: WireClient, uuid: str) -> None:
        data = encode("GuiUpdateMessage", uuid=uuid, updates=keys)
        end = time.monotonic() + ctx.sizes.flood_s
        while time.monotonic() < end and send_raw(c, data):
            sent[0] += 1

    labels = (KPG, SCENARIO, SLOWMO, TRAILS)
    threads = [
        threading.Thread(target=flood, args=(c, ctx.ui(lb))) for c, lb in zip(clients, labels)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    ctx.note(f"{sent[0]} frames of {size / 1e3:.0f} kB")


def other_types(ctx: Ctx) -> None:
    """Client-sendable viser types the app does not use, and server-to-client ones."""
    a = ctx.attacker()
    kpg = ctx.ui(KPG)
    for i in range(200):
        send(a, "GuiFormSubmitMessage", uuid=kpg)
        send(a, "CommandTriggerMessage", uuid=f"c{i}")
        send(a, "GetRenderResponseMessage", payload=b"\0" * 60_000, render_uuid=f"r{i}")
        send(
            a,
            "FileTransferPartAck",
            source_component_uuid=kpg,
            transfer_uuid="t",
            transferred_bytes=1,
            total_bytes=2,
        )
        send(
            a,
            "NotificationShowMessage",
            uuid=f"n{i}",
            props={
                "title": "fake",
                "body": "relayed?",
                "loading": False,
                "with_close_button": True,
                "auto_close_seconds": None,
                "color": None,
            },
        )
        send(a, "RunJavascriptMessage", source="alert(1)")
        send(a, "GuiRemoveMessage", uuid=kpg)
        send(a, "ResetGuiMessage")
    time.sleep(0.5)


def http_paths(ctx: Ctx) -> None:
    """HTTP requests for files outside viser's client build, and a request flood."""
    paths_ = [
        "/../../../../etc/passwd",
        "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
        "/..%2f..%2f..%2fetc%2fpasswd",
        "//etc/passwd",
        "/%00",
        "/" + "a" * 100_000,
        "/index.html",
    ]
    codes: list[str] = []
    leaked = False
    for path in paths_:
        try:
            conn = http.client.HTTPConnection(HOST, ctx.server.port, timeout=5)
            conn.request("GET", path)
            resp = conn.getresponse()
            body = resp.read()
            codes.append(str(resp.status))
            leaked |= b"root:" in body
            conn.close()
        except (OSError, http.client.HTTPException) as err:
            codes.append(type(err).__name__)
    for _ in range(200 if not ctx.quick else 20):
        with contextlib.suppress(OSError, http.client.HTTPException):
            conn = http.client.HTTPConnection(HOST, ctx.server.port, timeout=5)
            conn.request("GET", "/")
            conn.getresponse().read()
            conn.close()
    ctx.note(f"status codes {' '.join(codes)}; /etc/passwd leaked: {leaked}")


def calm(ctx: Ctx) -> None:
    """No attack: the flood time with nothing sent (the measure's own noise)."""
    time.sleep(ctx.sizes.flood_s)
    ctx.note("nothing sent")


ATTACKS: tuple[Attack, ...] = (
    Attack(
        "calm",
        "0. no attack (the measure's own noise)",
        "–",
        calm,
    ),
    Attack(
        "strings",
        "1. 8/16/48 MiB strings as the Scenario value",
        "RSS 224 → 873 MB, not freed; echoed in full to every client; late joiners download it",
        long_strings,
    ),
    Attack(
        "dirty",
        "1. 50 000 junk GuiFormDirtyMessage uuids",
        "+43 MB; relayed to all, replayed to each late joiner",
        form_dirty,
    ),
    Attack("uploads", "1. FileTransferPart uploads at a slider (~110 MB)", "+110 MB", uploads),
    Attack(
        "paths",
        "2. Scenario '/tmp/x/evil', '../../pyproject'",
        "loads the TOML (or its parse error reveals the file)",
        paths,
    ),
    Attack(
        "goal-far",
        "3. goal drag to (100, 100, 100)",
        "diverges within 0.3 s for everyone; Reset re-diverges",
        goal_far,
        moves_goal=True,
    ),
    Attack(
        "goal-huge",
        "3. goal drag to (1e308, 1e308, 1e308)",
        "non-finite state; every client receives NaN arrow points",
        goal_huge,
        moves_goal=True,
    ),
    Attack(
        "goal-nan",
        "4. NaN goal position / orientation",
        "relayed, and replayed to late joiners",
        goal_nan,
        moves_goal=True,
    ),
    Attack(
        "slowmo",
        "4. slow-motion slider NaN / ±inf",
        "taken with no refusal",
        slowmo,
        probes=(SLOWMO,),
    ),
    Attack(
        "update_cb",
        "5. GuiUpdateMessage {'update_cb': []}",
        "silently kills the control for everyone, for good",
        prop_update_cb,
        probes=(SLOWMO, SCENARIO),
    ),
    Attack(
        "removed",
        "5. GuiUpdateMessage {'removed': True}",
        "silently kills the control for everyone, for good",
        prop_removed,
        probes=(SLOWMO, SCENARIO),
    ),
    Attack(
        "names",
        "6. 1 900 bad scenario names in 20 s",
        "1 196 error toasts on every screen",
        bad_names,
    ),
    Attack(
        "slider-string", "6. 8 MiB string to a slider", "16.8 MB written to the log", slider_string
    ),
    Attack("share", "6. 500 ShareUrlDisconnect", "498 log lines", share),
    Attack("reconnects", "300 reconnects", "survived", reconnects),
    Attack("bare-tcp", "6. bare TCP connect, no request", "30-line traceback in the log", bare_tcp),
    Attack("clicks", "30 000 button clicks (Reset)", "survived", clicks),
    Attack("drags", "20 000 goal drags", "survived", drags, moves_goal=True),
    Attack("malformed", "malformed msgpack", "survived", malformed),
    Attack("scene", "new: SceneNodeUpdate/Click/Drag/Pointer", "—", scene_nodes, extra=True),
    Attack("hold", "new: GuiButtonHold 1e9 Hz / NaN Hz ×3 000", "—", button_hold, extra=True),
    Attack("camera", "new: 20 000 camera reports (NaN, absurd)", "—", camera_flood, extra=True),
    Attack("nested", "new: deeply nested msgpack (60 000; 900-1000)", "—", nested, extra=True),
    Attack("long-uuid", "new: 60 KiB uuid / gizmo name ×200", "—", long_uuid, extra=True),
    Attack("types", "new: wrong field types (list as uuid, ...)", "—", type_confusion, extra=True),
    Attack(
        "switch-flood",
        "new: valid scenario switches at 60/s",
        "—",
        scenario_flood,
        probes=(SCENARIO,),
        extra=True,
    ),
    Attack("sybil-gains", "new: 10 clients × 60 valid gains/s", "—", sybil_gains, extra=True),
    Attack("sybil-resets", "new: 5 clients × 55 Resets/s", "—", sybil_resets, extra=True),
    Attack("stalled", "new: 5 viewers that never read", "—", stalled, extra=True),
    Attack(
        "viewers",
        "new: 150 tabs on the server's own machine (trusted, never capped: a capacity test)",
        "—",
        many_viewers,
        extra=True,
    ),
    Attack("device-viewers", "25.2 150 reading viewers from one laptop", "—", device_viewers),
    Attack("cpu", "new: 4 × 60 kB refused updates, flat out", "—", cpu_flood, extra=True),
    Attack("other", "new: unused/server-side message types", "—", other_types, extra=True),
    Attack("http", "new: HTTP path traversal, 200 GETs", "—", http_paths, extra=True),
    Attack(
        "bomb",
        "25.1 520 kB frames of 520 000 empty arrays, one laptop",
        "class RTF 1.000 → 0.05-0.14; honest viewer 45 → 0-1 kB/s; never cut off",
        decode_bomb,
    ),
    Attack(
        "sockets",
        "25.2 500 websockets from one device",
        "all accepted; honest viewers 0-7 kB/s; RSS 271 → 520 MB, not returned",
        device_sockets,
    ),
)


# ------------------------------------------------------------------------------ the report
def _kb(n: int) -> str:
    return f"{n}" if n < 10_000 else f"{n / 1e3:.0f}k" if n < 10_000_000 else f"{n / 1e6:.0f}M"


def table(rows: list[Row]) -> str:
    """The markdown table: attack | before (issue 8) | after (measured), split in columns."""
    head = (
        "| attack | before (issue 8) | RSS MB before→after→left | log B / lines | "
        "victim toasts | NaN / max frame | attacker | session (min RTF, state) | controls | "
        "still hurts |\n|---|---|---|---|---|---|---|---|---|---|"
    )
    out = [head]
    for r in rows:
        a, b, c = r.rss
        rss = f"{a:.0f}→{b:.0f}→{c:.0f}"
        log = f"{_kb(r.log_bytes)} / {r.log_lines}" + (" (traceback)" if r.traceback else "")
        nan = ("NaN: " + ",".join(r.nan) if r.nan else "no NaN") + f" / {_kb(r.largest)} B"
        rtf = "–" if math.isnan(r.rtf_min) else f"{r.rtf_min:.2f}"
        session = f"{rtf}, {r.states}" + ("" if r.frames_after >= 2 else ", STALLED")
        if not math.isnan(r.rtf_control):
            session += f" (no attack: {r.rtf_control:.2f})"
        if r.crashed:
            session = "CRASHED"
        toasts = str(r.toasts) + (f" (sender: {r.attacker_toasts})" if r.attacker_toasts else "")
        title = r.attack.title + (f" — {'; '.join(r.notes)}" if r.notes else "")
        hurts = "; ".join(r.hurts) or "no"
        cells = [title, r.attack.before, rss, log, toasts, nan, r.connections, session]
        out.append("| " + " | ".join([*cells, r.controls, hurts]).replace("\n", " ") + " |")
    return "\n".join(out)


def summary(rows: list[Row]) -> str:
    """The short table: attack | honest viewer's stream before → during | RTF | RSS | verdict."""
    out = [
        "| attack | honest viewer kB/s (frames/s), before → during | class RTF, min during | "
        "server RSS MB, before → after → all left | verdict |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        a, b, c = r.rss
        rtf = "–" if math.isnan(r.rtf_min) else f"{r.rtf_min:.2f}"
        if r.notes and any("the machine, not the attack" in n for n in r.notes):
            rtf += " (machine)"
        stream = f"{r.kbps_pre:.0f} ({r.fps_pre:.1f}) → {r.kbps_during:.0f} ({r.fps_during:.1f})"
        verdict = "holds" if not r.hurts else "HURTS: " + "; ".join(r.hurts)
        cells = [r.attack.key, stream, rtf, f"{a:.0f} → {b:.0f} → {c:.0f}", verdict]
        out.append("| " + " | ".join(cells).replace("\n", " ") + " |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Command line: ``[--quick [--extra]] [--only KEY,KEY] [--log FILE] [--all] [--soak M]``."""
    parser = argparse.ArgumentParser(prog="python -m tests.tools.attack")
    parser.add_argument("--quick", action="store_true", help="smaller sizes: under a minute")
    parser.add_argument("--only", help="comma-separated attack keys (default: all)")
    parser.add_argument(
        "--extra",
        action="store_true",
        help="with --quick: also our own attacks (the full run always has them)",
    )
    parser.add_argument("--log", help="write the server's whole log to this file")
    parser.add_argument(
        "--device",
        metavar="ADDRESS",
        help="attack from this address, another device to the server (e.g. 127.0.0.5; "
        "default: from the server's own machine, whose tabs are never capped)",
    )
    parser.add_argument(
        "--all",
        action="store_true",
        help="every attack: these, then the classroom's on a classroom server",
    )
    parser.add_argument(
        "--soak",
        type=float,
        metavar="MINUTES",
        help="repeat the whole mix for this long, sampling the server's RSS every 30 s",
    )
    args = parser.parse_args(argv)
    sizes = QUICK if args.quick else FULL
    attacks = [a for a in ATTACKS if not (args.quick and not args.extra and a.extra)]
    if args.only:
        keys = set(args.only.split(","))
        attacks = [a for a in ATTACKS if a.key in keys]
    t_start = time.monotonic()
    load_start = os.getloadavg()[0]
    server = Server()
    rows: list[Row] = []
    try:
        first = Watcher(server.url)
        if not first.ready():
            raise RuntimeError("the first viewer never got the page")
        time.sleep(0.3 if args.quick else 1.0)
        first.refresh()
        home = {
            "goal": first.goals[-1][1] if first.goals else [-0.5, -0.5, 0.2],
            "scenario": first.values[first.uuid[SCENARIO]],
            "backlog": first.backlog_bytes,
            "source": args.device,
        }
        rss_start = server.rss_mb()
        close(first)
        if args.soak:
            return soak(server, attacks, sizes, args.quick, home, args.soak)
        for i, attack in enumerate(attacks, 1):
            if not server.alive:
                print("[attack] the server died; starting a new one", file=sys.stderr, flush=True)
                server = Server()
            try:
                row = measure(server, attack, sizes, args.quick, home)
            except Exception as err:  # noqa: BLE001 - the harness goes on to the next attack
                row = Row(attack, crashed=not server.alive)
                row.notes.append(f"harness: {type(err).__name__}: {str(err)[:60]}")
                row.controls = "not probed"
                _verdict(row, home)
            rows.append(row)
            print(
                f"[attack] {i}/{len(attacks)} {attack.key}: {row.seconds:.1f} s; "
                f"{'; '.join(row.hurts) or 'fine'}",
                file=sys.stderr,
                flush=True,
            )
        rss_end = server.rss_mb()
    finally:
        server.stop()
        if args.log:
            Path(args.log).write_bytes(b"".join(ln for _, ln in server.log))
    print(table(rows))
    print()
    print(summary(rows))
    hurt = [r for r in rows if r.hurts]
    print(
        f"\nServer RSS {rss_start:.0f} MB at the start, {rss_end:.0f} MB after every attack; "
        f"{len(rows)} attacks in {time.monotonic() - t_start:.0f} s "
        f"({'quick' if args.quick else 'full'} sizes); {len(hurt)} still hurt."
        "\nLog columns leave out the server's periodic status lines. The attacker runs on the"
        f" same machine ({os.cpu_count()} CPUs, load average {load_start:.1f} at the start,"
        f" {os.getloadavg()[0]:.1f} at the end): a flood's own CPU use, or other work on the"
        " machine, can lower the RTF."
    )
    for r in rows:
        if r.log_sample and (r.traceback or r.log_lines > 3):
            print(f"- log of {r.attack.key}: {r.log_sample}")
        if r.toast_sample and r.toasts:
            print(f"- toast at victim during {r.attack.key}: {r.toast_sample}")
    if args.all:
        from .class_attacks import run_class_attacks

        class_rows = run_class_attacks(quick=args.quick)
        print("\nOn a classroom server (--classroom --passcode):\n")
        print(summary(class_rows))
        hurt += [r for r in class_rows if r.hurts]
    return 1 if hurt else 0


SOAK_EVERY_S = 30.0
SOAK_GROWTH_MB = 20.0
"""A soak passes when the server's last RSS sample is within this of its first minute's."""


def soak(
    server: Server, attacks: list[Attack], sizes: Sizes, quick: bool, home: dict, minutes: float
) -> int:
    """Repeat ``attacks`` on ``server`` for ``minutes``; RSS every :data:`SOAK_EVERY_S`.

    A leak check, so the working set is established first: one warm-up pass of every
    attack (the mix's peak: 150 tabs at once, the largest frames), then the soak's clock
    starts. Prints one line per sample and the verdict: the last sample against the mean
    of the soak's first minute (and, for the record, against the RSS at launch). Exit
    status 1 beyond :data:`SOAK_GROWTH_MB` or if the server died.
    """
    launch_mb = server.rss_mb()
    warm = time.monotonic()
    for attack in attacks:
        if not server.alive:
            break
        with contextlib.suppress(Exception):
            measure(server, attack, sizes, quick, home)
    time.sleep(sizes.left_s)
    print(
        f"[soak] warm-up: {len(attacks)} attacks in {time.monotonic() - warm:.0f} s, "
        f"RSS {launch_mb:.1f} → {server.rss_mb():.1f} MB",
        flush=True,
    )
    samples: list[tuple[float, float]] = []
    t0 = time.monotonic()
    end = t0 + 60.0 * minutes
    done = threading.Event()

    def sample() -> None:
        while not done.is_set():
            samples.append((time.monotonic() - t0, server.rss_mb()))
            print(f"[soak] {samples[-1][0]:7.0f} s  RSS {samples[-1][1]:.1f} MB", flush=True)
            done.wait(SOAK_EVERY_S)

    sampler = threading.Thread(target=sample, name="soak-rss", daemon=True)
    sampler.start()
    rounds = ran = 0
    try:
        while time.monotonic() < end and server.alive:
            rounds += 1
            for attack in attacks:
                if time.monotonic() >= end or not server.alive:
                    break
                with contextlib.suppress(Exception):
                    measure(server, attack, sizes, quick, home)
                ran += 1
        # every client has left: let the server settle, then take the last sample
        time.sleep(sizes.left_s)
        done.set()
        sampler.join()
        samples.append((time.monotonic() - t0, server.rss_mb()))
    finally:
        done.set()
        alive = server.alive
        server.stop()
    first = [mb for t, mb in samples if t <= 60.0] or [samples[0][1]]
    base, last = sum(first) / len(first), samples[-1][1]
    ok = alive and last - base <= SOAK_GROWTH_MB
    print(
        f"\nSoak: {ran} attacks in {rounds} rounds over {(samples[-1][0]) / 60:.1f} min; "
        f"RSS first minute {base:.1f} MB, last {last:.1f} MB ({last - base:+.1f} MB), "
        f"peak {max(mb for _, mb in samples):.1f} MB (at launch {launch_mb:.1f} MB, "
        f"{last - launch_mb:+.1f}); server "
        f"{'alive' if alive else 'DIED'}: {'holds' if ok else 'FAILS'} "
        f"(limit +{SOAK_GROWTH_MB:.0f} MB)"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
