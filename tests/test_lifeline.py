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
def test_a_hanging_cleanup_still_ends_by_the_signal_after_the_deadline(signum):
    process = started("0.5")
    try:
        process.send_signal(signum)
        # the cleanup sleeps 600 s; the deadline ends the process by the signal
        assert process.wait(timeout=60) == -signum
    finally:
        process.kill()
        process.wait()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGHUP])
def test_a_signal_ignored_at_start_still_ends_the_program(signum):
    # a shell starts a background job with SIGINT ignored, nohup with SIGHUP ignored
    process = started("0.5", ignore=(signal.SIGINT, signal.SIGHUP))
    try:
        process.send_signal(signum)
        assert process.wait(timeout=60) == -signum
    finally:
        process.kill()
        process.wait()
