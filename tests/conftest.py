"""What every test shares: one factory for a live app, and marks that keep the inner loop fast.

The marks (declared in pyproject.toml):

- ``live``: the test serves the app (a viser server on loopback, in process or as a child);
- ``browser``: it drives headless Chromium;
- ``cluster``: it starts a Dask cluster;
- ``slow``: a long physics run, or many.

``pytest -m "not live and not browser and not cluster"`` is the inner loop. A test that uses
:func:`live_app` (or a fixture built on it) is marked ``live`` by collection; a test that starts
a server, a browser or a cluster some other way without its mark fails at that moment, with the
mark to add, so that the inner loop cannot quietly grow a server again.
"""

from __future__ import annotations

import functools
import subprocess
from collections.abc import Iterator
from typing import Any

import pytest

LIVE_FIXTURES = ("live_app", "live_app_module")
"""Fixtures that serve the app: a test that uses one is marked ``live``."""

_running: list[pytest.Item] = []
"""The test being set up, run or torn down (one at a time: the suite runs in one process)."""


def _require(mark: str, what: str) -> None:
    """Fail the running test unless it carries ``mark`` (a test outside any: nothing checked)."""
    if _running and _running[0].get_closest_marker(mark) is None:
        raise RuntimeError(
            f"{_running[0].nodeid} {what} but is not marked {mark!r}: add "
            f"@pytest.mark.{mark} (or pytestmark = pytest.mark.{mark}) so that the inner loop "
            f'(pytest -m "not live and not browser and not cluster") leaves it out'
        )


def _guard(owner: Any, name: str, mark: str, what: str) -> None:
    """Wrap ``owner.name`` so that calling it requires ``mark`` of the running test."""
    original = getattr(owner, name)

    @functools.wraps(original)
    def guarded(*args: Any, **kwargs: Any) -> Any:
        _require(mark, what)
        return original(*args, **kwargs)

    setattr(owner, name, guarded)


def _words(args: Any) -> list[str]:
    """A child's command line as words."""
    return [str(a) for a in args] if isinstance(args, (list, tuple)) else str(args).split()


def pytest_configure(config: pytest.Config) -> None:
    """Guard the three expensive things a test can start: a server, a browser, a cluster."""
    import viser

    _guard(viser.ViserServer, "__init__", "live", "starts a viser server")
    original_popen_init = subprocess.Popen.__init__

    @functools.wraps(original_popen_init)
    def popen_init(self: subprocess.Popen, args: Any, *rest: Any, **kwargs: Any) -> None:
        words = _words(args)
        if "serve" in words and any("gyrodemo" in w for w in words):
            _require("live", "serves the app in a child process")
        if "--dask" in words:
            _require("cluster", "runs a sweep on Dask in a child process")
        original_popen_init(self, args, *rest, **kwargs)

    subprocess.Popen.__init__ = popen_init  # type: ignore[method-assign]
    try:
        from playwright.sync_api import BrowserType
    except ImportError:  # pragma: no cover - the test extra carries playwright
        pass
    else:
        _guard(BrowserType, "launch", "browser", "launches Chromium")
    from gyrodemo.studies import sweeps

    _guard(sweeps, "_run_dask", "cluster", "runs a sweep on Dask")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark ``live`` every test that uses a live-app fixture, directly or through another."""
    for item in items:
        if any(name in LIVE_FIXTURES for name in getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.live)


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    _running[:] = [item]


@pytest.hookimpl(trylast=True)
def pytest_runtest_teardown(item: pytest.Item, nextitem: pytest.Item | None) -> None:
    # a module's fixtures end in its last test's teardown, still that test's business
    _running[:] = [nextitem] if nextitem is not None else []


class LiveApps:
    """Serves apps for a test (or a module) and stops every one it served, the newest first.

    ``live_app(**options)`` serves as :func:`gyrodemo.app.server.serve` does, with a free
    loopback port, not blocking and printing nothing unless given;
    ``live_app.classroom(**options)`` serves a class as :data:`tools.pages.CLASSROOM` sets it
    (passcode :data:`tools.pages.PASSCODE`, a documentation address for students' URL).
    """

    def __init__(self) -> None:
        self.started: list[Any] = []

    def __call__(self, **options: Any) -> Any:
        from tools.waits import free_port

        from gyrodemo.app.server import serve

        options.setdefault("port", free_port())
        options.setdefault("block", False)
        options.setdefault("print_status", False)
        app = serve(**options)
        self.started.append(app)
        return app

    def classroom(self, **options: Any) -> Any:
        """A classroom app on loopback (``options``: serve's, over the class's own)."""
        from tools.pages import CLASSROOM

        return self(**{**CLASSROOM, **options})

    def stop_all(self) -> None:
        """Stop every app served (stopping one that a test stopped already does nothing)."""
        while self.started:
            self.started.pop().stop()


def _served() -> Iterator[LiveApps]:
    apps = LiveApps()
    try:
        yield apps
    finally:
        apps.stop_all()


@pytest.fixture
def live_app() -> Iterator[LiveApps]:
    """Apps served for one test, all stopped after it (see :class:`LiveApps`)."""
    yield from _served()


@pytest.fixture(scope="module")
def live_app_module() -> Iterator[LiveApps]:
    """Apps served for a module's tests, stopped after its last (see :class:`LiveApps`)."""
    yield from _served()
