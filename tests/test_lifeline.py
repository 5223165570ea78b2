"""An ending signal ends the program, even when its cleanup hangs or the signal was ignored."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap

import pytest

HANGING_CLEANUP = textwrap.dedent(
    """
    import sys, time
    from gyrodemo import lifeline

    with lifeline.ended_by_signals(deadline_s=float(sys.argv[1])):
        try:
            print("ready", flush=True)
            time.sleep(600)
        finally:
            time.sleep(600)  # a cleanup that never ends: a join without a timeout
    """
)


def started(*argv: str, ignore: tuple[int, ...] = ()) -> subprocess.Popen:
    """The hanging program, once it is inside ``ended_by_signals`` (it printed "ready")."""

    def ignoring() -> None:
        for signum in ignore:
            signal.signal(signum, signal.SIG_IGN)

    process = subprocess.Popen(
        [sys.executable, "-c", HANGING_CLEANUP, *argv],
        stdout=subprocess.PIPE,
        text=True,
        preexec_fn=ignoring,
    )
    assert process.stdout is not None
    assert process.stdout.readline().strip() == "ready"
    return process


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
@pytest.mark.parametrize(
    "ignored",
    [(), (signal.SIGINT, signal.SIGHUP)],
    ids=["as-started", "ignored-at-start"],  # a shell's background job, nohup
)
def test_an_ending_signal_ends_the_program_by_the_deadline_whatever_waits(signum, ignored):
    process = started("0.5", ignore=ignored)
    try:
        process.send_signal(signum)
        # the cleanup sleeps 600 s; the deadline ends the process by the signal
        assert process.wait(timeout=60) == -signum
    finally:
        process.kill()
        process.wait()
