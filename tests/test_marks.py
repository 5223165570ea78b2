"""The marks cannot rot: a test that starts a server, a browser or a cluster needs its mark."""

from __future__ import annotations

import subprocess
import sys

import pytest
import viser
from tools.waits import free_port

from gyrodemo.studies import sweeps


def test_an_unmarked_test_may_not_start_a_viser_server():
    with pytest.raises(RuntimeError, match="not marked 'live'"):
        viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)


def test_an_unmarked_test_may_not_serve_the_app_in_a_child():
    with pytest.raises(RuntimeError, match="serves the app in a child process"):
        subprocess.Popen([sys.executable, "-m", "gyrodemo", "serve", "--port", "1"])


def test_an_unmarked_test_may_not_sweep_on_dask():
    with pytest.raises(RuntimeError, match="not marked 'cluster'"):
        list(sweeps._run_dask([], "local", 1))
    with pytest.raises(RuntimeError, match="not marked 'cluster'"):
        subprocess.Popen([sys.executable, "-m", "gyrodemo", "sweep", "x.toml", "--dask", "local"])


def test_an_unmarked_test_may_not_launch_chromium():
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        with pytest.raises(RuntimeError, match="not marked 'browser'"):
            p.chromium.launch(executable_path="/nonexistent/chromium")


def test_other_children_start_as_ever():
    assert subprocess.run([sys.executable, "-c", "print('ok')"], capture_output=True).stdout


def test_a_test_that_uses_the_factory_is_marked_live_by_collection(request, live_app):
    assert request.node.get_closest_marker("live") is not None


@pytest.mark.live
def test_a_marked_test_gets_past_the_guard():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    server.stop()
