"""Issue 25's classroom attacks, replayed on a real ``gyrodemo serve --classroom``.

Run it from the repository's root (it talks only to loopback addresses)::

    python -c "from tests.tools.class_attacks import run_class_attacks; \\
        from tests.tools.attack import table; print(table(run_class_attacks(quick=True)))"

:func:`run_class_attacks` starts a classroom server (passcode :data:`PASSCODE`, bound to
127.0.0.1) and measures each of :data:`CLASS_ATTACKS` as :func:`tests.tools.attack.measure`
does, with three classroom differences:

- the victim is a *student's* viewer: a :class:`ClassWatcher` from its own device
  (:data:`VICTIM`), whose page has the readout but no controls;
- attackers are devices: each loopback source address (``127.0.9.N``) is one device to the
  server, ``127.0.0.1`` is the server's own machine (never limited, presents without a
  passcode);
- the probe after each attack is the lecturer: a fresh client on this machine presses
  *Present*, sets the k_p^g gain, and the victim must see the new value in its "Changed
  from the preset" line (then the old one back); it presses Pause and Play and the victim's
  readout must follow.

Each attack adds its own findings to the row's "still hurts" column through
:attr:`ClassCtx.failures` (e.g. the lecturer refused, a device that voted twice).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
import threading
import time
from collections.abc import Callable
from typing import Any

from gyrodemo.app.classroom.login import DOT

from .attack import (
    FULL,
    KPG,
    PLAY,
    QUICK,
    Attack,
    Ctx,
    Row,
    Server,
    Sizes,
    Watcher,
    _connections,
    _verdict,
    calm,
    close,
    measured,
    paced,
    send,
)
from .waits import wait_for
from .wire import WireClient, decode_frame

PASSCODE = "24681357"
"""The classroom server's presenter passcode."""
VICTIM = "127.0.8.9"
"""The honest student's device, whose viewer is measured."""
LECTURER = "127.0.8.1"
"""The lecturer's own device (not the server's machine): types the passcode on the keypad."""
STUDENT = "127.0.8.2"
"""Another honest student's device (asks for a sandbox after the attacker)."""
SERVER_ARGS = ("--classroom", "--passcode", PASSCODE, "--host", "127.0.0.1")
"""``gyrodemo serve`` arguments: a class, bound to loopback only (the attackers' source
addresses are all loopback ones)."""
ANSWER = re.compile(r"^(\d+)\. ")
"""A quiz answer button's label ("2. It overshoots")."""
VOTED = re.compile(r"(\d+) of (\d+) viewers voted")
CHANGED_KPG = re.compile(r"k_p\^g = ([-+0-9.e]+)")
"""The k_p^g entry of the readout's "Changed from the preset" line."""
KERNELS = "preparing fast kernels"
"""In the readout's state while the compiled step is built (sandboxes wait for it)."""
PRESENTATION_STYLE = ".gd-readout { font-size: 24px"
"""In the style sheet presentation mode adds to a tab's page (app/gui/views.py)."""
CPU_RISE = 0.3
"""Server CPU cores an attack may add over its level just before it ("bounded")."""
IDLE_TABS_S = 2.0
"""The toggling tabs' idle window: the server's CPU with them connected, before they press."""


def attacker(n: int) -> str:
    """The source address of attacking device ``n``."""
    return f"127.0.9.{n}"


# ------------------------------------------------------------------------------ clients
class _FromDevice(WireClient):
    """A kept wire client that connects from :attr:`_source` (set before ``__init__``)."""

    _source: str | None = None

    def __init__(self, url: str, keep: bool = True) -> None:
        super().__init__(url, keep=keep, source=self._source)


class ClassWatcher(Watcher, _FromDevice):
    """A :class:`~tests.tools.attack.Watcher` from a device of its own, for a class.

    It also keeps the readout's "Changed from the preset" line (how a student sees a gain
    change) and the quiz tally texts it was sent.

    Args:
        url: ``ws://host:port``.
        source: The device's address (None: the server's own machine, 127.0.0.1).

    """

    def __init__(self, url: str, source: str | None = None) -> None:
        self._source = source
        self.changes_uuid: str | None = None
        self.changes: list[tuple[float, str]] = []
        """(stamp, content) of each update of the "Changed from the preset" line."""
        self.tallies: list[tuple[float, str]] = []
        """(stamp, text) of each quiz text with a tally ("N of M viewers voted")."""
        super().__init__(url)

    def _note(self, stamp: float, m: dict[str, Any]) -> None:
        super()._note(stamp, m)
        props = m.get("props") if isinstance(m.get("props"), dict) else {}
        updates = m.get("updates") if isinstance(m.get("updates"), dict) else {}
        for fields in (props, updates):
            for key in ("content", "_markdown"):
                text = fields.get(key) if isinstance(fields, dict) else None
                if not isinstance(text, str):
                    continue
                uuid = m.get("uuid")
                if "Changed from the preset" in text and isinstance(uuid, str):
                    self.changes_uuid = uuid
                if uuid is not None and uuid == self.changes_uuid:
                    self.changes.append((stamp, text))
                if VOTED.search(text):
                    self.tallies.append((stamp, text))

    def ready(self, timeout: float = 20.0, presenter: bool = False) -> bool:
        """The page arrived: the readout and the end of the backlog (a presenter: its panel)."""

        def done() -> bool:
            self.refresh()
            page = bool(self.readouts) and self.backlog_bytes is not None
            return page and (not presenter or (KPG in self.uuid and PLAY in self.uuid))

        return wait_for(done, timeout, 0.05)

    def shows(self, label: str) -> bool:
        """The page has an input labelled ``label`` (decoding what arrived first)."""
        self.refresh()
        return label in self.uuid

    def kpg_shown_since(self, since: float) -> list[float | None]:
        """k_p^g as the changes line showed it at or after ``since`` (None: not listed)."""
        self.refresh()
        out: list[float | None] = []
        for stamp, text in self.changes:
            if stamp >= since:
                found = CHANGED_KPG.search(text)
                out.append(float(found[1]) if found else None)
        return out

    def voted(self) -> tuple[int, int] | None:
        """(votes, viewers) of the latest tally this client was sent (None: none)."""
        self.refresh()
        if not self.tallies:
            return None
        found = VOTED.search(self.tallies[-1][1])
        assert found is not None
        return int(found[1]), int(found[2])


def present(url: str, timeout: float = 20.0) -> ClassWatcher | None:
    """A client on the server's own machine that pressed *Present*; None if it never presented."""
    p = ClassWatcher(url)
    if not wait_for(lambda: p.shows("Present"), timeout):
        close(p)
        return None
    p.set_gui(p.uuid["Present"], True)
    if not p.ready(timeout, presenter=True):
        close(p)
        return None
    return p


class Tab:
    """One browser tab of a device: a kept wire client and what its page shows, by label.

    Frames are decoded incrementally (:meth:`refresh`), so polling a label is cheap.

    Args:
        url: ``ws://host:port``.
        source: The device's address.

    """

    def __init__(self, url: str, source: str) -> None:
        self.client = WireClient(url, keep=True, source=source)
        self.labels: dict[tuple[str, str], str] = {}
        """(message type, label) -> uuid of each element shown (removed ones dropped)."""
        self.keys: dict[str, str] = {}
        """Keypad key -> the uuid of its button group."""
        self.notices: list[tuple[float, str, str]] = []
        self.dots = 0
        """Digits the keypad's display shows."""
        self.style: str | None = None
        """The uuid of this tab's presentation-mode style sheet (None: not presenting)."""
        self._seen = 0
        self._lock = threading.Lock()

    @property
    def open(self) -> bool:
        """The connection is up."""
        return self.client.open

    @property
    def refused(self) -> bool:
        """The server closed the connection (e.g. over the per-device cap)."""
        return self.client.close_reason is not None

    def refresh(self) -> None:
        """Decode the frames that arrived since the last call."""
        with self._lock:
            frames = self.client.frames
            n = len(frames)
            for raw in frames[self._seen : n]:
                try:
                    messages = decode_frame(raw)[0]
                except Exception:  # noqa: BLE001, S112 - a frame we cannot read is skipped
                    continue
                for m in messages:
                    self._note(m)
            self._seen = n

    def _note(self, m: dict[str, Any]) -> None:
        kind, uuid = str(m.get("type")), m.get("uuid")
        props = m["props"] if isinstance(m.get("props"), dict) else {}
        updates = m["updates"] if isinstance(m.get("updates"), dict) else {}
        if kind == "GuiRemoveMessage":
            self.labels = {k: u for k, u in self.labels.items() if u != uuid}
            if uuid == self.style:
                self.style = None
        elif kind == "GuiHtmlMessage" and PRESENTATION_STYLE in str(props.get("content")):
            self.style = str(uuid)
        elif kind == "NotificationShowMessage":
            self.notices.append((time.monotonic(), str(props.get("title")), str(props.get("body"))))
        if kind == "GuiButtonGroupMessage" and isinstance(uuid, str):
            for key in props.get("options", ()):
                self.keys[str(key)] = uuid
        if "label" in props and isinstance(uuid, str):
            self.labels[(kind, str(props["label"]))] = uuid
        for fields in (props, updates):
            text = fields.get("_markdown")
            if isinstance(text, str) and text.startswith("Passcode: "):
                self.dots = text.count(DOT)

    def shows_dots(self, n: int) -> bool:
        """The keypad's display shows ``n`` dots."""
        self.refresh()
        return self.dots == n

    def presenting(self) -> bool:
        """The tab is in presentation mode (its large-text style sheet is on the page)."""
        self.refresh()
        return self.style is not None

    def uuid(self, label: str, kind: str = "GuiButtonMessage") -> str | None:
        """The uuid of the element ``label`` of type ``kind`` the page shows now."""
        self.refresh()
        return self.labels.get((kind, label))

    def answers(self) -> list[str]:
        """The uuids of the open question's answer buttons, in order."""
        self.refresh()
        found = [
            (int(match[1]), u)
            for (kind, label), u in self.labels.items()
            if kind == "GuiButtonMessage" and (match := ANSWER.match(label))
        ]
        return [u for _, u in sorted(found)]

    def titles_since(self, since: float) -> list[str]:
        """Titles of the notifications received at or after ``since``."""
        self.refresh()
        return [title for stamp, title, _ in self.notices if stamp >= since]

    def press(self, uuid: str, value: Any = True) -> bool:
        """Set ``uuid`` to ``value`` (a button: press it); False if the connection is gone."""
        return send(self.client, "GuiUpdateMessage", uuid=uuid, updates={"value": value})


# ------------------------------------------------------------------------------ one attack
@dataclasses.dataclass
class ClassCtx(Ctx):
    """:class:`~tests.tools.attack.Ctx` for a class: devices, presenters, failures."""

    failures: list[str] = dataclasses.field(default_factory=list)
    """What the attack found broken (the row's "still hurts")."""
    helpers: list[WireClient] = dataclasses.field(default_factory=list)
    """Honest clients the attack opened (presenters, the lecturer): closed, not counted."""
    asking: ClassWatcher | None = None
    """The presenter whose question is open (the ballot's set-up), if any."""

    def tab(self, source: str) -> Tab:
        """A new attacking tab from device ``source`` (closed and counted by the harness)."""
        t = Tab(self.url, source)
        self.clients.append(t.client)
        return t

    def honest_tab(self, source: str) -> Tab:
        """A new honest tab from device ``source`` (closed by the harness, not counted)."""
        t = Tab(self.url, source)
        self.helpers.append(t.client)
        return t

    def presenter(self) -> ClassWatcher:
        """A presenting client on the server's own machine (closed by the harness)."""
        p = present(self.url)
        if p is None:
            raise RuntimeError("this machine's client could not present")
        self.helpers.append(p)
        return p

    def fail(self, text: str) -> None:
        """Record a finding that hurts."""
        self.failures.append(text)


def _cls(ctx: Ctx) -> ClassCtx:
    """``ctx`` as the classroom's (every attack here gets one from :func:`measure_class`)."""
    assert isinstance(ctx, ClassCtx)
    return ctx


@dataclasses.dataclass(frozen=True)
class ClassAttack(Attack):
    """An :class:`~tests.tools.attack.Attack` with a set-up run before the victim's rate."""

    setup: Callable[[Ctx], None] | None = None


def _run_for(ctx: Ctx, least: float) -> float:
    """An attack's duration: the flood time, at least ``least`` seconds."""
    return max(ctx.sizes.flood_s, least)


def _kbps(victim: Watcher, t0: float, t1: float) -> float:
    """What the victim received per second between ``t0`` and ``t1`` [kB/s]."""
    got = sum(n for stamp, n in victim.sizes if t0 <= stamp < t1)
    return got / max(t1 - t0, 1e-3) / 1e3


def measure_class(server: Server, attack: Attack, sizes: Sizes, quick: bool) -> Row:
    """Run one classroom attack with a fresh student victim watching; measure it.

    As :func:`tests.tools.attack.measure` (RSS, log, toasts, NaN, the attacker's
    connections, the class's real-time factor, CPU), plus the victim's kB/s before and
    during, and the presenter probe (:func:`probe`) in place of a viewer's.
    """
    row = Row(attack)
    victim = ClassWatcher(server.url, VICTIM)
    ctx = ClassCtx(server, victim, sizes, quick, [0.0, 0.0, 0.0])

    def run() -> None:
        try:
            attack.run(ctx)
        except Exception as err:
            ctx.fail(f"attack raised {type(err).__name__}")
            raise

    def release() -> None:
        for c in (*ctx.clients, *ctx.helpers):
            close(c)

    setup = attack.setup if isinstance(attack, ClassAttack) else None
    try:
        measured(
            row,
            server,
            victim,
            sizes,
            run=run,
            kbps=functools.partial(_kbps, victim),
            release=release,
            probe=lambda: probe(row, ctx),
            setup=None if setup is None else functools.partial(setup, ctx),
            connections=lambda: _connections(row, ctx),
        )
        row.notes[:0] = ctx.notes
    finally:
        close(victim)
        release()
    _verdict(row, {})
    row.hurts.extend(ctx.failures)
    return row


def probe(row: Row, ctx: Ctx) -> None:
    """The lecturer on this machine presents, sets k_p^g, pauses and plays; the victim sees it."""
    victim = ctx.victim
    assert isinstance(victim, ClassWatcher)
    p = present(ctx.url)
    if p is None:
        row.controls = "this machine could not present"
        return
    failed: list[str] = []
    try:
        uuid = p.uuid[KPG]
        old = p.values.get(uuid)
        old = float(old) if isinstance(old, (int, float)) else 30.0
        lo, hi = p.ranges.get(uuid, (0.0, 300.0))
        new = float(round(old) + 7 if round(old) + 7 <= hi else round(old) - 7)
        since = time.monotonic()
        p.set_gui(uuid, new)
        if not wait_for(lambda: new in victim.kpg_shown_since(since), 3.0):
            failed.append(f"{KPG} → {new:g} not shown to the victim")
        since = time.monotonic()
        p.set_gui(uuid, old)
        if not wait_for(lambda: any(v != new for v in victim.kpg_shown_since(since)), 3.0):
            failed.append(f"{KPG} back to {old:g} not shown to the victim")
        for _ in range(2):  # pause, then play (or the other way round: a question pauses)
            was = victim.state_since(0.0) or ""
            since = time.monotonic()
            p.set_gui(p.uuid[PLAY], True)

            def flipped(paused: bool = "paused" not in was, s: float = since) -> bool:
                state = victim.state_since(s + 0.05)
                return state is not None and ("paused" in state) == paused

            if not wait_for(flipped, 3.0):
                failed.append(f"{PLAY} ({'pause' if 'paused' not in was else 'play'})")
                break
        row.controls = "ok" if not failed else "FAILED: " + ", ".join(failed)
    finally:
        close(p)


# ------------------------------------------------------------------------------ the attacks
def lockout(base: Ctx) -> None:
    """Three tabs of one device press Present with wrong codes 20×/s each; the lecturer types.

    The lecturer, on a device of its own (:data:`LECTURER`, not this machine), types the
    right passcode on a fresh tab's keypad one key at a time and presses Present, once a
    second for as long as the flood lasts (a new tab each time: one that got in has no
    keypad any more; a second's pace stays within the device's reconnect budget).
    """
    ctx = _cls(base)
    seconds = _run_for(ctx, 4.0)
    tabs = [ctx.tab(attacker(1)) for _ in range(3)]
    for t in tabs:
        if not wait_for(lambda: t.uuid("Present") is not None and "1" in t.keys, 15.0):  # noqa: B023
            ctx.fail("an attacking tab never got the keypad")
            return
    stop = threading.Event()

    def guess(t: Tab) -> None:
        present_uuid, key = t.uuid("Present"), t.keys["1"]
        assert present_uuid is not None
        for _ in paced(int(20 * seconds), seconds):
            if stop.is_set() or not (t.press(key, "1") and t.press(present_uuid)):
                return

    threads = [threading.Thread(target=guess, args=(t,), daemon=True) for t in tabs]
    for th in threads:
        th.start()
    tries = ok = 0
    outcomes: list[str] = []
    try:
        for _ in paced(int(seconds), seconds):  # once a second, as a person retries
            tries += 1
            outcome = _lecturer_try(ctx)
            outcomes.append(outcome)
            ok += outcome == "Presenting"
    finally:
        stop.set()
        for th in threads:
            th.join(seconds + 5.0)
    wrong = throttled = 0
    for t in tabs:
        t.refresh()
        wrong += sum(body == "Wrong passcode." for _, _, body in t.notices)
        throttled += sum(body.startswith("Too many attempts") for _, _, body in t.notices)
    refused = sorted({o for o in outcomes if o != "Presenting"})
    ctx.note(
        f"lecturer on another device got in {ok}/{tries}"
        + (f" (else: {', '.join(refused)})" if refused else "")
        + f"; guesser's replies: {wrong} wrong, {throttled} too many attempts"
    )
    if tries == 0 or ok < tries:
        ctx.fail(f"lecturer refused {tries - ok}/{tries}")


def _lecturer_try(ctx: ClassCtx) -> str:
    """The lecturer types the passcode on a new tab and presses Present; the reply's title."""
    lec = ctx.honest_tab(LECTURER)
    try:
        if not wait_for(lambda: lec.uuid("Present") is not None and "Clear" in lec.keys, 10.0):
            return "no keypad" if not lec.refused else f"refused: {lec.client.close_reason}"
        lec.press(lec.keys["Clear"], "Clear")
        wait_for(lambda: lec.dots == 0, 2.0)
        for n, digit in enumerate(PASSCODE, start=1):
            lec.press(lec.keys[digit], digit)
            if not wait_for(functools.partial(lec.shows_dots, n), 3.0):
                return f"keypad stuck at {lec.dots} dots"
        since = time.monotonic()
        present_uuid = lec.uuid("Present")
        assert present_uuid is not None
        lec.press(present_uuid)
        if not wait_for(lambda: bool(lec.titles_since(since)), 5.0):
            return "no reply"
        return lec.titles_since(since)[0]
    finally:
        close(lec.client)


def ask_question(base: Ctx) -> None:
    """The ballot's set-up: a presenter on this machine asks the class the lesson's question.

    Done before the victim's rate is measured: a question freezes the class run at its
    start, so the victim's stream is compared with that of a paused run.
    """
    ctx = _cls(base)
    p = ctx.presenter()
    if not wait_for(lambda: p.shows("Ask the class"), 10.0):
        return
    p.set_gui(p.uuid["Ask the class"], True)
    if wait_for(lambda: p.voted() is not None, 10.0):
        ctx.asking = p


def ballot(base: Ctx) -> None:
    """Connect, vote, disconnect, repeat from one device while a question is open.

    The presenter (this machine) asks the class; one device votes from a new tab each
    time, cycling through the answers; afterwards the tally must count that device once,
    at the presenter and, after *Reveal*, at the victim.
    """
    ctx = _cls(base)
    n = 12 if ctx.quick else 40
    p, victim = ctx.asking, ctx.victim
    assert isinstance(victim, ClassWatcher)
    if p is None:
        ctx.fail("no question opened (no tally at the presenter)")
        return
    counted = refused_votes = refused_tabs = 0
    device = attacker(2)
    for i in range(n):
        t = ctx.tab(device)
        if not wait_for(lambda: bool(t.answers()) or t.refused, 10.0) or t.refused:  # noqa: B023
            refused_tabs += 1
            close(t.client)
            continue
        since = time.monotonic()
        answers = t.answers()
        t.press(answers[i % len(answers)])
        if wait_for(lambda: bool(t.titles_since(since)), 3.0):  # noqa: B023
            title = t.titles_since(since)[0]
            counted += title == "Vote counted"
            refused_votes += title == "Not counted"
        close(t.client)
    wait_for(lambda: (p.voted() or (0, 0))[0] >= 1, 3.0)
    at_presenter = p.voted()
    p.set_gui(p.uuid["Reveal"], True)
    since = time.monotonic()
    wait_for(lambda: any(s >= since for s, _ in victim.tallies), 5.0)
    victim.refresh()
    revealed = [text for s, text in victim.tallies if s >= since]
    found = VOTED.search(revealed[-1]) if revealed else None
    at_victim = (int(found[1]), int(found[2])) if found else None
    p.set_gui(p.uuid["End question"], True)
    ctx.note(
        f"{n} tabs of one device: {counted} votes counted, {refused_votes} refused, "
        f"{refused_tabs} tabs not let in; tally at the presenter "
        f"{_of(at_presenter)}, at the victim after Reveal {_of(at_victim)}"
    )
    if counted != 1:
        ctx.fail(f"{counted} votes counted for one device")
    if at_presenter is None or at_presenter[0] != 1:
        ctx.fail(f"presenter's tally {at_presenter}")
    if at_victim is None or at_victim[0] != 1:
        ctx.fail(f"revealed tally {at_victim}")


def _of(tally: tuple[int, int] | None) -> str:
    return "none" if tally is None else f"{tally[0]} of {tally[1]}"


def sandboxes(base: Ctx) -> None:
    """One device's 40 tabs press Try it yourself; then a real student; then Try/Back cycling.

    Waits first until the class's fast kernels are compiled (sandbox workers start only
    then). The attacker must end with one sandbox and the student must get one; then 12
    tabs of another device press Try and Back in a loop for the flood time (the class's
    real-time factor is the row's).
    """
    ctx = _cls(base)
    victim = ctx.victim

    def kernels_ready() -> bool:
        victim.refresh()
        return bool(victim.readouts) and KERNELS not in victim.readouts[-1][3]

    if not wait_for(kernels_ready, 600.0, 0.25):
        ctx.fail("the fast kernels were never ready")
        return
    n = 40
    tabs = [ctx.tab(attacker(3)) for _ in range(n)]
    admitted = _let_in(tabs, "Try it yourself")
    since = time.monotonic()
    for t in admitted:
        uuid = t.uuid("Try it yourself")
        assert uuid is not None
        t.press(uuid)

    def settled() -> bool:
        return all(t.uuid("Back to class") or t.titles_since(since) for t in admitted)

    wait_for(settled, 30.0, 0.1)
    got = sum(t.uuid("Back to class") is not None for t in admitted)
    replies = sorted({title for t in admitted for title in t.titles_since(since)})
    student = _student_sandbox(ctx)
    ctx.note(
        f"{len(admitted)} of {n} tabs let in; sandboxes the attacker got: {got}"
        + (f" (others told: {', '.join(replies)})" if replies else "")
        + f"; a student on another device: {student}"
    )
    if got != 1:
        ctx.fail(f"one device got {got} sandboxes")
    if student != "got one":
        ctx.fail(f"student: {student}")
    for t in tabs:
        close(t.client)
    _cycle(ctx, _run_for(ctx, 4.0))


def _let_in(tabs: list[Tab], label: str, timeout: float = 10.0) -> list[Tab]:
    """Of ``tabs``, those the server kept, once each shows ``label`` (or was refused)."""
    for t in tabs:
        wait_for(lambda: t.refused or t.uuid(label) is not None, timeout)  # noqa: B023
    return [t for t in tabs if not t.refused and t.uuid(label) is not None]


def _student_sandbox(ctx: ClassCtx) -> str:
    """A student on another device presses Try it yourself: "got one", or what they were told."""
    s = ctx.honest_tab(STUDENT)
    told: list[str] = []
    for _ in range(3):
        if not wait_for(lambda: s.uuid("Try it yourself") is not None, 10.0):
            return "no Try it yourself button"
        since = time.monotonic()
        uuid = s.uuid("Try it yourself")
        assert uuid is not None
        s.press(uuid)
        if not wait_for(
            lambda: s.uuid("Back to class") is not None or bool(s.titles_since(since)),  # noqa: B023
            30.0,
        ):
            return "no answer"
        if s.uuid("Back to class") is not None:
            return "got one"
        told = [body for stamp, _, body in s.notices if stamp >= since]
        if not any(title == "One moment" for title in s.titles_since(since)):
            break
        time.sleep(2.1)  # "One moment": forks are paced per device (FORK_EVERY_S)
    return "told " + "; ".join(told)[:80]


def _cycle(ctx: ClassCtx, seconds: float) -> None:
    """12 tabs of one device press Try, then Back, as fast as their page shows the buttons."""
    tabs = [ctx.tab(attacker(4)) for _ in range(12)]
    admitted = _let_in(tabs, "Try it yourself")
    forks = [0]
    t_start = time.monotonic()

    def cycle(t: Tab) -> None:
        for _ in paced(int(10 * seconds), seconds):
            back, try_ = t.uuid("Back to class"), t.uuid("Try it yourself")
            if back is not None:
                forks[0] += 1
                t.press(back)
            elif try_ is not None:
                t.press(try_)

    threads = [threading.Thread(target=cycle, args=(t,), daemon=True) for t in admitted]
    for th in threads:
        th.start()
    for th in threads:
        th.join(seconds + 10.0)
    ctx.victim.refresh()
    rtfs = [r[2] for r in ctx.victim.readouts if r[0] >= t_start and not math.isnan(r[2])]
    ctx.note(
        f"Try/Back cycling: {len(admitted)} of {len(tabs)} tabs let in, {forks[0]} sandboxes "
        f"in {seconds:g} s, class RTF ≥ {min(rtfs) if rtfs else math.nan:.2f}"
    )


def toggling(base: Ctx) -> None:
    """10 tabs (10 devices: each inside its message budget) toggle presentation mode at 56/s.

    Each alternates the View folder's checkbox and the P-key command. The server's CPU over
    the flood must stay within :data:`CPU_RISE` cores of its level with the same tabs
    connected and idle (ten students are allowed; what they press is the attack; the log's
    tracebacks are the row's); afterwards a tab's box must still turn it on and off.
    """
    ctx = _cls(base)
    seconds = _run_for(ctx, 3.0)
    tabs = [ctx.tab(attacker(10 + i)) for i in range(10)]
    controls: list[tuple[Tab, str, str]] = []
    for t in tabs:

        def shown(t: Tab = t) -> bool:
            return bool(
                t.uuid("Presentation mode", "GuiCheckboxMessage")
                and t.uuid("Presentation mode", "RegisterCommandMessage")
            )

        if not wait_for(shown, 15.0):
            ctx.fail("a tab never got the Presentation mode control")
            return
        box = t.uuid("Presentation mode", "GuiCheckboxMessage")
        command = t.uuid("Presentation mode", "RegisterCommandMessage")
        assert box is not None and command is not None
        controls.append((t, box, command))
    sent = [0]
    cpu0, t0 = ctx.server.cpu_s(), time.monotonic()
    time.sleep(IDLE_TABS_S)
    idle = (ctx.server.cpu_s() - cpu0) / max(time.monotonic() - t0, 1e-3)
    cpu0, t0 = ctx.server.cpu_s(), time.monotonic()

    def toggle(t: Tab, box: str, command: str) -> None:
        for i in paced(int(56 * seconds), seconds):
            if i % 2:
                ok = send(t.client, "CommandTriggerMessage", uuid=command)
            else:
                ok = t.press(box, bool(i // 2 % 2 == 0))
            if not ok:
                return
            sent[0] += 1

    threads = [threading.Thread(target=toggle, args=c, daemon=True) for c in controls]
    for th in threads:
        th.start()
    for th in threads:
        th.join(seconds + 10.0)
    cores = (ctx.server.cpu_s() - cpu0) / max(time.monotonic() - t0, 1e-3)
    # afterwards presentation mode still follows the box: on a flooding tab once the
    # toggles it had in flight are through, and on a new tab
    t, box, _ = controls[0]
    quiet = _quiet(t, 1.0, 10.0)
    applied = _follows_box(t, box)
    fresh = ctx.tab(attacker(20))
    box = fresh.uuid("Presentation mode", "GuiCheckboxMessage") if _shows_box(fresh) else None
    applied_fresh = box is not None and _follows_box(fresh, box)
    if cores > idle + CPU_RISE:
        ctx.fail(f"server CPU {idle:.2f} → {cores:.2f} cores (tabs idle → toggling)")
    ctx.note(
        f"{sent[0]} toggles from 10 devices in {seconds:g} s; server CPU {idle:.2f} cores "
        f"with the tabs idle, {cores:.2f} toggling; "
        f"afterwards its box turns it on and off: {applied} (flooding tab, quiet: {quiet}), "
        f"{applied_fresh} (new tab); "
        f"connections closed: {sum(not c.open for c in ctx.clients)}"
    )
    if not applied_fresh:
        ctx.fail("presentation mode no longer follows a new tab's box after the flood")
    if not applied:  # a product glitch, not issue 25's: see _follows_box
        ctx.note("the flooding tab's box was out of step with its mode")
    if not all(c.open for c in ctx.clients):
        ctx.fail("toggling tabs were cut off")


def _shows_box(t: Tab) -> bool:
    return wait_for(lambda: t.uuid("Presentation mode", "GuiCheckboxMessage") is not None, 15.0)


def _quiet(t: Tab, for_s: float, timeout: float) -> bool:
    """Wait until the tab's presentation mode stays as it is for ``for_s`` seconds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        state = t.presenting()
        if not wait_for(lambda: t.presenting() != state, for_s):  # noqa: B023
            return True
    return False


def _follows_box(t: Tab, box: str) -> bool:
    """Presentation mode follows ``box``: set to the other state, then back.

    Seen failing on a flooding tab: a box change and a P-key toggle that cancel out within
    one application period (0.5 s) leave the server's box value at the other state than
    the mode (``Views._apply_presentation`` returns early without syncing it); a press
    setting the box to the value the server already has is then no change to viser.
    """
    for _ in range(2):
        target = not t.presenting()
        t.press(box, target)
        if not wait_for(lambda: t.presenting() == target, 3.0):  # noqa: B023
            return False
    return True


CLASS_ATTACKS: tuple[Attack, ...] = (
    Attack("calm", "0. no attack (the measure's own noise; the first row after start)", "–", calm),
    Attack(
        "lockout",
        "25.3 3 tabs of one device: Present with wrong codes 20×/s each",
        "the lecturer's right passcode refused 60/60 in 60 s (one global budget)",
        lockout,
    ),
    ClassAttack(
        "ballot",
        "25.4 connect, vote, disconnect, repeat (one device)",
        "'41 of 4 viewers voted', 93 % for one answer, shown to everyone at Reveal",
        ballot,
        setup=ask_question,
    ),
    Attack(
        "sandboxes",
        "25.5 one device's 40 tabs press Try it yourself; Try/Back cycling",
        "40 sandboxes in 8 s, a real student told no room; cycling: class RTF 0.72",
        sandboxes,
    ),
    Attack(
        "toggling",
        "25.6 presentation mode toggled at 56/s from 10 tabs",
        "630 tracebacks in 30 s (GuiTabHandle already active), server CPU 26 → 84 %",
        toggling,
    ),
)


def run_class_attacks(quick: bool, only: tuple[str, ...] = ()) -> list[Row]:
    """Start a classroom server, measure each of :data:`CLASS_ATTACKS`, stop it.

    Args:
        quick: Smaller sizes (:data:`tests.tools.attack.QUICK`).
        only: Keys of the attacks to run (default: all).

    Returns:
        One :class:`~tests.tools.attack.Row` per attack, for
        :func:`tests.tools.attack.table`.

    """
    sizes = QUICK if quick else FULL
    attacks = [a for a in CLASS_ATTACKS if not only or a.key in only]
    rows: list[Row] = []
    server = Server(extra=SERVER_ARGS)
    try:
        for attack in attacks:
            if not server.alive:
                server.stop()
                server = Server(extra=SERVER_ARGS)
            try:
                row = measure_class(server, attack, sizes, quick)
            except Exception as err:  # noqa: BLE001 - the harness goes on to the next attack
                row = Row(attack, crashed=not server.alive)
                row.notes.append(f"harness: {type(err).__name__}: {str(err)[:60]}")
                row.controls = "not probed"
                _verdict(row, {})
            rows.append(row)
    finally:
        server.stop()
    return rows


__all__ = ["CLASS_ATTACKS", "ClassCtx", "ClassWatcher", "Tab", "measure_class", "run_class_attacks"]
