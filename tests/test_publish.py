"""Publishing a run opens no listening socket and prints no banner; the page still plays."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import viser
from tools.waits import free_port

import gyrodemo as gd
from gyrodemo.app.jobs.publish import RECORDING, publish, publish_zip
from gyrodemo.app.wire.offline import offline_server

LISTEN = "0A"
"""The state column of a listening TCP socket in /proc/net/tcp."""


def listeners(pid: int | str) -> set[str]:
    """The inodes of the TCP sockets (IPv4 and IPv6) process ``pid`` listens on."""
    owned: set[str] = set()
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue  # closed meanwhile
            if target.startswith("socket:["):
                owned.add(target[len("socket:[") : -1])
        rows: list[list[str]] = []
        for table in ("tcp", "tcp6"):
            with open(f"/proc/{pid}/net/{table}") as f:
                rows += [line.split() for line in f.readlines()[1:]]
    except (FileNotFoundError, ProcessLookupError):
        return set()  # the process has ended
    return {row[9] for row in rows if row[3] == LISTEN and row[9] in owned}


def test_listeners_sees_a_listening_socket():
    """The probe itself: a socket this process listens on is found, and gone once closed."""
    import socket

    before = listeners("self")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        assert len(listeners("self") - before) == 1
    assert listeners("self") <= before


@pytest.mark.live
def test_the_offline_server_has_every_attribute_a_real_one_has():
    """offline_server builds a ViserServer as viser 1.1's __init__ does; a changed one fails."""
    real = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        offline = offline_server()
        try:
            assert set(vars(offline)) == set(vars(real))
            assert set(vars(offline._websock_server)) == set(vars(real._websock_server))
            box = offline.scene.add_box("/box", dimensions=(0.1, 0.1, 0.1), color=(10, 20, 200))
            serializer = offline.get_scene_serializer()
            box.position = (0.0, 0.0, 1.0)
            serializer.insert_sleep(0.1)
            assert len(serializer.serialize()) > 100
        finally:
            offline.stop()
    finally:
        real.stop()


@pytest.mark.slow
def test_export_opens_no_listening_socket_and_prints_no_banner(tmp_path):
    out = tmp_path / "page"
    proc = subprocess.Popen(
        [sys.executable, "-m", "gyrodemo", "export", "line-2dof", "--set", "duration_s=3"]
        + ["--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    seen: set[str] = set()
    samples = 0
    while proc.poll() is None:
        seen |= listeners(proc.pid)
        samples += 1
        time.sleep(0.01)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 0, stderr
    assert samples > 20  # it ran long enough to be watched
    assert not seen, f"export listened on {len(seen)} socket(s)"
    assert stderr == ""  # viser's banner and "(viser) Server stopped" are gone
    assert stdout.splitlines() == [stdout.strip()] and stdout.startswith(f"wrote {out}")
    assert (out / RECORDING).stat().st_size > 1000


@pytest.mark.slow
def test_the_apps_publish_opens_no_listening_socket(tmp_path):
    """The app's Publish as web page (``publish_zip``) runs in-process here, watched."""
    from test_replay import drive

    sc = gd.with_changes(gd.scenario("line-2dof"), duration_s=2.0)
    tape, _ = drive(sc, gd.load_robot(sc.robot))
    before = listeners("self")
    new: set[str] = set()
    done = threading.Event()

    def watch() -> None:
        while not done.is_set():
            new.update(listeners("self") - before)
            time.sleep(0.005)

    watcher = threading.Thread(target=watch)
    watcher.start()
    try:
        name, content = publish_zip(tape)
    finally:
        done.set()
        watcher.join()
    assert not new
    assert name == "line-2dof-page.zip" and len(content) > 10_000


def test_a_published_scenario_holds_a_recording_the_player_reads(tmp_path):
    sc = gd.with_changes(gd.scenario("line-2dof"), duration_s=1.0)
    result = publish(tmp_path, scenario=sc)
    data = (tmp_path / RECORDING).read_bytes()
    assert result.frames == 30 and len(data) == result.recording_bytes > 1000
    assert f"playbackPath={RECORDING}" in (tmp_path / "index.html").read_text()
    assert Path(tmp_path / "player.html").stat().st_size > 100_000


def test_export_refuses_a_folder_of_other_files_an_empty_name_and_a_run_over_budget(
    tmp_path, capsys
):
    from gyrodemo.cli import main

    home = tmp_path / "home"
    home.mkdir()
    (home / "thesis.tex").write_text("my work")
    assert main(["export", "line-2dof", "--out", str(home)]) == 2
    assert "holds other files (thesis.tex)" in capsys.readouterr().err
    assert sorted(p.name for p in home.iterdir()) == ["thesis.tex"]  # nothing written
    assert main(["export", "line-2dof", "--out", ""]) == 2
    assert "give a folder name" in capsys.readouterr().err
    big = ["--set", "duration_s=120", "--set", "dt_s=1e-5", "--out", str(tmp_path / "big")]
    assert main(["export", "wam7-gyro-axis", *big]) == 2  # at once, before any recording
    assert "memory budget" in capsys.readouterr().err
    assert not (tmp_path / "big").exists()


@pytest.mark.slow
def test_export_replaces_its_own_page_and_a_link_in_it_is_replaced_not_followed(tmp_path):
    from gyrodemo.app.jobs.publish import FILES
    from gyrodemo.cli import main

    out, outside = tmp_path / "page", tmp_path / "outside.txt"
    outside.write_text("not yours")
    out.mkdir()
    (out / "README.txt").symlink_to(outside)
    args = ["export", "line-2dof", "--set", "duration_s=0.5", "--out", str(out)]
    assert main(args) == 0
    assert outside.read_text() == "not yours"
    assert not (out / "README.txt").is_symlink()
    assert main(args) == 0  # again: its own page is replaced
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)
    (out / "notes.md").write_text("mine")
    assert main([*args, "--force"]) == 0  # beside other files, which stay
    assert (out / "notes.md").read_text() == "mine"


def test_run_out_refuses_a_symbolic_link(tmp_path, capsys):
    from gyrodemo.cli import main

    target = tmp_path / "elsewhere.csv"
    target.write_text("keep")
    link = tmp_path / "traj.csv"
    link.symlink_to(target)
    assert main(["run", "line-2dof", "--set", "duration_s=0.1", "--out", str(link)]) == 2
    assert "is a symbolic link" in capsys.readouterr().err
    assert target.read_text() == "keep"
