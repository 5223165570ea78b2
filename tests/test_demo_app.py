"""gyrodemo serve --demo: the demo plays, loops, and a drag or a slider takes over."""

from __future__ import annotations

import numpy as np
from test_replay import drive
from tools.waits import free_port, wait_for
from tools.wire import WireClient

import gyrodemo as gd
from gyrodemo import demo_file
from gyrodemo.app.server import serve


def test_a_served_demo_plays_until_someone_drags_the_goal(tmp_path, live_app):
    sc = gd.scenario("wam7-gyro-axis")
    tape, qs = drive(sc, gd.load_robot(sc.robot))
    path = tmp_path / "demo.json"
    demo_file.save(demo_file.Demo(tape), str(path))
    app = live_app(demo=str(path))
    assert wait_for(lambda: app.session.playing is not None)  # the session thread's tick
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: app.session.latest().t > 1.0, 30)
        assert app.session.playing is not None  # the first viewer restarted it, playing
        arm, _ = app.session.checkpoint()
        assert np.allclose(arm.q, qs[arm.step_count - 1], rtol=0, atol=1e-9)  # the demo's run
        assert wait_for(lambda: c.gizmo_owner("/goal") is not None, 30)
        goal = app.session.latest().goal + np.array([0.0, -0.1, 0.0])
        c.move_gizmo("/goal", tuple(goal))
        assert wait_for(lambda: app.session.playing is None, 10)  # taken over
        assert wait_for(lambda: np.linalg.norm(app.session.latest().goal - goal) < 0.03)
    finally:
        c.close()
    assert not app.session.errors and not app.draw_errors


def test_serve_refuses_a_bad_demo_file_before_starting(tmp_path):
    path = tmp_path / "demo.json"
    path.write_text('{"format": "gyrodemo-demo", "version": 1}')
    try:
        serve(port=free_port(), block=False, print_status=False, demo=str(path))
    except ValueError as err:
        assert "missing key" in str(err)
    else:
        raise AssertionError("a bad demo file was served")


def downloads(c: WireClient) -> dict[str, bytes]:
    """{file name: content} of every download ``c`` was sent."""
    names: dict[str, str] = {}
    parts: dict[str, list[tuple[int, bytes]]] = {}
    for m in c.messages_with_arrays():
        if m["type"] == "FileTransferStartDownload":
            names[m["transfer_uuid"]] = m["filename"]
        elif m["type"] == "FileTransferPart" and m["transfer_uuid"] in names:
            content = m["content"]
            data = content.tobytes() if isinstance(content, np.ndarray) else bytes(content)
            parts.setdefault(m["transfer_uuid"], []).append((m["part_index"], data))
    return {names[u]: b"".join(d for _, d in sorted(ps)) for u, ps in parts.items() if u in names}


def upload(c: WireClient, button: str, content: bytes, size: int | None = None) -> None:
    """Send ``content`` to the upload button ``button`` as viser's browser side does."""
    uuid = c.uuid_of(button)
    transfer = f"t-{len(c.messages())}"
    part = 512 * 1024
    c.send(
        "FileTransferStartUpload",
        source_component_uuid=uuid,
        transfer_uuid=transfer,
        filename="demo.json",
        mime_type="application/json",
        part_count=-(-(size or len(content)) // part),
        size_bytes=size or len(content),
    )
    for i in range(0, len(content), part):
        c.send(
            "FileTransferPart",
            source_component_uuid=uuid,
            transfer_uuid=transfer,
            part_index=i // part,
            content=content[i : i + part],
        )


def test_save_a_demo_open_it_again_and_export_the_plots(tmp_path, live_app):
    import zipfile

    from test_classroom import notices

    app = live_app()
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: c.uuid_of("Save demo") is not None, 30)
        assert wait_for(lambda: app.session.latest().t > 1.2, 30)
        c.set_gui(c.uuid_of("Save demo"), True)
        name = f"{app.session.scenario.name}-demo.json"
        assert wait_for(lambda: name in downloads(c), 10)
        saved = demo_file.from_json(downloads(c)[name])
        assert saved.tape.scenario == app.session.scenario and saved.tape.steps > 1000
        # open it again: it plays
        moved = demo_file.Demo(saved.tape, demo_file.View((1.5, -1.2, 1.1), (0.0, 0.0, 0.2)))
        upload(c, "Open demo", demo_file.to_json(moved).encode())
        assert wait_for(lambda: app.session.playing is not None, 10)
        assert wait_for(
            lambda: any(
                np.allclose(m["position"], (1.5, -1.2, 1.1))
                for m in c.messages()
                if m["type"] == "SetCameraPositionMessage"
            )
        )  # and the camera goes where it was saved
        assert app.session.playing.steps == saved.tape.steps
        # a bad file: a message naming the problem, and the demo plays on
        upload(c, "Open demo", b'{"format": "gyrodemo-demo", "version": 3}')
        assert wait_for(lambda: any("version 3 is not supported" in n for n in notices(c)))
        assert app.session.playing is not None
        # a file announced over the cap is refused before any part is taken
        upload(c, "Open demo", b"{}", size=demo_file.MAX_BYTES + 1)
        assert wait_for(lambda: any("a file of 1 B to 1024 kB" in n for n in notices(c)))
        # the plots as a table and a figure (once the replayed demo has some)
        assert wait_for(lambda: len(app.session.latest().plots) > 10, 10)
        # one file after the other, as a person clicks (a click while one is being made
        # is told "One moment")
        stem = app.session.scenario.name
        c.set_gui(c.uuid_of("Plots as CSV"), True)
        assert wait_for(lambda: f"{stem}-plots.csv" in downloads(c), 30)
        c.set_gui(c.uuid_of("Plots as PNG"), True)
        assert wait_for(lambda: f"{stem}-plots.png" in downloads(c), 30)
        table = downloads(c)[f"{stem}-plots.csv"].decode().splitlines()
        assert table[0].startswith("t,dev,dev_ghost") and len(table) > 10
        assert downloads(c)[f"{stem}-plots.png"][:8] == b"\x89PNG\r\n\x1a\n"
        # and the run as a web page
        c.set_gui(c.uuid_of("Publish as web page"), True)
        page = f"{stem}-page.zip"
        assert wait_for(lambda: page in downloads(c), 60)
        archive = tmp_path / page
        archive.write_bytes(downloads(c)[page])
        with zipfile.ZipFile(archive) as z:
            files = {n.split("/", 1)[1] for n in z.namelist()}
        assert {"index.html", "player.html", "recording.viser", "plots.png"} <= files
        # and the run's end as a clip for the slides (replayed and painted in a worker)
        c.set_gui(c.uuid_of("Clip the last 10 s"), True)
        clip = f"{stem}-clip.mp4"
        assert wait_for(lambda: clip in downloads(c), 120)
        (tmp_path / clip).write_bytes(downloads(c)[clip])
        import imageio_ffmpeg

        reader = imageio_ffmpeg.read_frames(str(tmp_path / clip))
        meta = next(reader)
        frames = sum(1 for _ in reader)
        assert meta["codec"] == "h264" and meta["size"] == (1280, 720)
        # the run's end, up to 10 s of it at 30 frames a second (the run went on meanwhile)
        assert 30 <= frames <= 300, frames
    finally:
        c.close()
    assert not app.session.errors and not app.draw_errors


def test_replay_my_motion_with_these_gains_plays_it_beside_the_recorded_run(live_app):
    from test_classroom import notices

    app = live_app()
    app.session.intent.set_loop(False)
    c = WireClient(f"ws://127.0.0.1:{app.port}")
    try:
        assert wait_for(lambda: c.gizmo_owner("/goal") is not None, 30)
        assert wait_for(lambda: app.session.latest().t > 1.0, 30)
        goal = app.session.latest().goal + np.array([0.0, 0.1, 0.0])
        c.move_gizmo("/goal", tuple(goal))  # a hand motion to replay
        assert wait_for(lambda: app.session.latest().t > 2.5, 30)
        slider = [u for u in [c.uuid_of("k_p^g gyro pos")] if u][0]
        c.set_gui(slider, 0.0)
        assert wait_for(lambda: app.session.scenario.k_pg == 0.0)
        recorded = app.session.tape()
        c.set_gui(c.uuid_of("Replay my motion with these gains"), True)
        # the presenter is told at once that something is being prepared
        assert wait_for(lambda: any("Simulating the recorded motion" in n for n in notices(c)))
        assert wait_for(lambda: app.session.playing is not None, 60)
        assert app.session.held == {"k_pg": 0.0}
        assert app.session.playing.steps >= recorded.steps - 100
        assert wait_for(lambda: "/replay/recorded" in {m.get("name") for m in c.messages()})

        def titles() -> set[str]:
            return {m["props"].get("title") for m in c.messages() if m["type"] == "GuiUplotMessage"}

        # both runs are simulated in the quick background lane, at nice 10: about a tenth of
        # a core when the app's own run keeps both busy, so a loaded machine takes its time
        assert wait_for(lambda: "Path deviation over the whole motion" in titles(), 300)
        # the notice follows the drawn comparison: wait for it rather than race it
        assert wait_for(
            lambda: any("The same hand motion with k_pg = 0" in n for n in notices(c)), 20
        )
        # the arm replays the motion with k_pg held at 0 from the start
        assert wait_for(lambda: app.session.latest().t > 0.5, 20)
        assert app.session.scenario.k_pg == 0.0
        # a drag takes over: the comparison goes
        c.move_gizmo("/goal", tuple(goal + np.array([0.0, -0.05, 0.0])))
        assert wait_for(lambda: app.session.playing is None, 10)
        removed = lambda: {  # noqa: E731
            m.get("name") for m in c.messages() if m["type"] == "RemoveSceneNodeMessage"
        }
        assert wait_for(lambda: "/replay/recorded" in removed(), 10)
    finally:
        c.close()
        app.stop()
