"""Memory of tabs that left goes back to the system: trimmed once departures settle."""

from __future__ import annotations

from tools.waits import wait_for
from tools.wire import WireClient

from gyrodemo.app.wire import memory


def test_a_class_leaving_at_once_is_trimmed_once_after_the_last_departure():
    calls: list[float] = []
    trimmer = memory.Trimmer(trim=lambda: calls.append(1.0), after_s=0.2, every_s=0.5)
    try:
        for _ in range(30):  # thirty tabs leave in a burst
            trimmer.left()
        assert wait_for(lambda: trimmer.trims == 1)
        trimmer.left()  # one more soon after: waits out the interval, then once more
        assert wait_for(lambda: trimmer.trims == 2)
        assert len(calls) == 2
    finally:
        trimmer.close()


def test_nothing_is_trimmed_after_close_and_a_libc_without_it_is_no_error():
    calls: list[int] = []
    trimmer = memory.Trimmer(trim=lambda: calls.append(1), after_s=0.05)
    trimmer.left()
    trimmer.close()
    trimmer.left()
    assert calls == [] and trimmer.trims == 0
    assert memory.malloc_trim() is not None  # glibc here; elsewhere None and left() returns


def test_the_server_trims_after_its_tabs_leave(live_app):
    app = live_app()
    assert app.trimmer is not None
    app.trimmer.after_s = 0.1
    tabs = [WireClient(f"ws://127.0.0.1:{app.port}") for _ in range(3)]
    assert wait_for(lambda: len(app.server.get_clients()) == 3)
    for tab in tabs:
        tab.close()
    assert wait_for(lambda: app.trimmer.trims >= 1)
