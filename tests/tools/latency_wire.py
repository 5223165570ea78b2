"""The class's five waits as the server delivers them: over the wire, without a browser.

:mod:`tests.tools.latency` measures in headless Chromium, whose software WebGL on this
machine's two cores costs far more than the server (19.6 CPU-s of the browser against 2.3 of
the server for a page's first controls). This measures the same intervals up to the moment
the last message a browser needs has arrived, with viser wire clients in place of the pages:
what the server controls, whatever the students' devices then take to draw it.

- *open*: a student connects → its "Try it yourself" button has arrived;
- *present*: the presenter (this machine: no passcode) presses Present → its Gains slider
  ("k_p^g gyro pos") and "Which trail?" button have arrived;
- *ask*: "Ask the class" → the first answer's button has arrived at the student;
- *which trail*: "Which trail?" → "1. Trail A" has arrived at the student;
- *try it*: the student presses "Try it yourself" → its own run's status line (written once its
  own arm has moved) has arrived;

and *which trail* and *try it* again, warm. The student connects from 127.0.0.7, another
device. Run it from the repository's root:

    python -m tests.tools.latency_wire --rounds 3
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

from .latency import TARGETS_S, Server, _load
from .waits import wait_for
from .wire import WireClient, decode_frame

STUDENT = "127.0.0.7"
"""The student's device (any loopback address but 127.0.0.1 is another device)."""
TIMEOUT_S = 60.0


class _Seen:
    """What a wire client has been sent, decoded once per frame (polling decodes only news)."""

    def __init__(self, c: WireClient) -> None:
        self.c = c
        self._messages: list[dict[str, Any]] = []
        self._frames = 0

    def messages(self) -> list[dict[str, Any]]:
        frames = list(self.c.frames)
        for raw in frames[self._frames :]:
            self._messages += decode_frame(raw)[0]
        self._frames = len(frames)
        return self._messages

    def label(self, label: str, since: int = 0) -> bool:
        """A GUI element labelled ``label`` came in message ``since`` or later."""
        return any(
            m["type"].startswith("Gui") and m.get("props", {}).get("label") == label
            for m in self.messages()[since:]
        )

    def text(self, pattern: re.Pattern[str], since: int) -> bool:
        """A GUI element's label or text from message ``since`` on matches ``pattern``."""
        for m in self.messages()[since:]:
            props = m.get("props") or m.get("updates") or {}
            for key in ("label", "content", "_markdown", "markdown"):
                text = props.get(key)
                if isinstance(text, str) and pattern.search(text):
                    return True
        return False


def _timed(start: Callable[[], None], arrived: Callable[[], bool]) -> float:
    t0 = time.monotonic()
    start()
    if not wait_for(arrived, TIMEOUT_S, 0.02):
        raise RuntimeError(f"never arrived ({TIMEOUT_S:.0f} s)")
    return time.monotonic() - t0


def _press(c: WireClient, label: str) -> None:
    uuid = c.uuid_of(label)
    if uuid is None:
        raise RuntimeError(f"no {label!r} control")
    c.send("GuiUpdateMessage", uuid=uuid, updates={"value": True})


def one_round(scenario: str | None, env: dict[str, str]) -> dict[str, float]:
    """Start a classroom server, measure every interval once over the wire, stop it."""
    server = Server(scenario, env)
    ws = server.url.replace("http", "ws")
    presenter: Any = None
    student: Any = None
    try:
        presenter = WireClient(ws)
        assert wait_for(lambda: presenter.uuid_of("Present") is not None, TIMEOUT_S)
        out: dict[str, float] = {}
        holder: list[WireClient] = []

        def connect() -> None:
            holder.append(WireClient(ws, source=STUDENT))

        out["open"] = _timed(
            connect, lambda: bool(holder) and holder[0].uuid_of("Try it yourself") is not None
        )
        student = holder[0]
        seen = _Seen(student)
        out["present"] = _timed(
            lambda: _press(presenter, "Present"),
            lambda: (
                presenter.uuid_of("k_p^g gyro pos") is not None
                and presenter.uuid_of("Which trail?") is not None
            ),
        )
        time.sleep(1.0)
        mark = len(seen.messages())
        out["ask"] = _timed(
            lambda: _press(presenter, "Ask the class"),
            lambda: seen.text(re.compile(r"^1\. "), mark),
        )
        _press(presenter, "End question")
        time.sleep(1.0)

        def which_trail() -> float:
            mark = len(seen.messages())
            return _timed(
                lambda: _press(presenter, "Which trail?"), lambda: seen.label("1. Trail A", mark)
            )

        def try_it() -> float:
            mark = len(seen.messages())
            try:
                return _timed(
                    lambda: _press(student, "Try it yourself"),
                    lambda: seen.text(re.compile(r"real-time factor"), mark),
                )
            except RuntimeError:
                after = seen.messages()[mark:]
                told = [m["props"].get("body") for m in after if "Notification" in m["type"]]
                raise RuntimeError(f"the student's own run never showed; told {told}") from None

        out["which trail"] = which_trail()
        _press(presenter, "End question")
        out["try it"] = try_it()
        _press(student, "Back to class")
        assert wait_for(lambda: student.uuid_of("Try it yourself") is not None, TIMEOUT_S)
        time.sleep(3.5)  # past the fork and trail-question rate limits
        out["which trail again"] = which_trail()
        _press(presenter, "End question")
        out["try it again"] = try_it()
        return out
    finally:
        for c in (presenter, student):
            if c is not None:
                c.close()
        server.close()


def main(argv: list[str] | None = None) -> int:
    """Command line: ``[--rounds N] [--scenario NAME]``."""
    parser = argparse.ArgumentParser(prog="python -m tests.tools.latency_wire")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--scenario")
    args = parser.parse_args(argv)
    rounds = []
    for i in range(args.rounds):
        print(f"round {i + 1}: load before {_load()}", flush=True)
        r = one_round(args.scenario, dict(os.environ))
        rounds.append(r)
        shown = "  ".join(f"{k} {v:.2f} s" for k, v in r.items())
        print(f"round {i + 1}: load after {_load()}  {shown}", flush=True)
    print(f"median of {len(rounds)} (s), over the wire:")
    for key, target in TARGETS_S.items():
        values = [r[key] for r in rounds]
        median = statistics.median(values)
        verdict = "ok" if median <= target else "OVER"
        listed = ", ".join(f"{v:.2f}" for v in values)
        print(f"  {key:18s} {median:6.2f}  (target {target:g}; {listed})  {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
