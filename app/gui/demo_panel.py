"""A presenter's "Demo & export" folder: save, open and publish a demo; the plots as files.

- **Save demo** downloads the current run's tape (:mod:`gyrodemo.demo_file`) with this
  presenter's camera: the run since its last reset or switch, or, if that is under a
  second old, the run before it.
- **Open demo** uploads one, through the gate's upload path (size-capped, its parts
  checked) and :func:`gyrodemo.demo_file.from_json` (every key, type and range): a bad file
  gets a message naming what is wrong, to that presenter, and changes nothing. A good one
  plays, looping, until someone drags or changes a setting, and that presenter's camera
  moves to the view it was saved with.
- **Publish as web page** downloads a zip of :func:`app.jobs.publish.publish`'s folder: the run
  re-simulated headless and recorded, with viser's player, in a background worker (one
  publish at a time).
- **Clip the last 10 s** downloads an MP4 of the run's last 10 s for a slide
  (:func:`app.jobs.clip.clip_of_tape`: the tape replayed and painted in a worker).
- **Plots as CSV** and **Plots as PNG** download the live plots' window.
"""

from __future__ import annotations

import functools
import threading
from typing import Any

import viser

import gyrodemo as gd
from gyrodemo import demo_file

from ..jobs.background import Background
from ..jobs.clip import clip_of_tape
from ..jobs.publish import publish_zip
from ..live.commands import Play
from ..live.session import Session
from ..wire.controls import Controls
from ..wire.inbound import Gate
from .plot_export import plots_csv, plots_png

MIN_TAPE_S = 1.0
"""A run younger than this saves the run before it instead (a reset just happened)."""
HEAVY = threading.Lock()
"""One publish or plot figure at a time for the whole server: each is seconds of CPU on
the server's own interpreter, and a presenter pressing in a loop must not stall the class."""


def demo_tape(session: Session) -> gd.Tape:
    """The tape Save demo and Publish use: the current run's, or the last one's if it is new."""
    tape = session.tape()
    last = session.last_tape
    if tape.duration_s < MIN_TAPE_S and last is not None and last.duration_s >= MIN_TAPE_S:
        return last
    return tape


def camera_view(client: viser.ClientHandle) -> demo_file.View | None:
    """Where ``client``'s camera stands and looks (None before it has reported one)."""
    try:
        p, a = client.camera.position, client.camera.look_at
    except AssertionError:  # no camera report yet
        return None
    return demo_file.View(
        (float(p[0]), float(p[1]), float(p[2])), (float(a[0]), float(a[1]), float(a[2]))
    )


def add_demo_folder(
    gui: Any, session: Session, gate: Gate, owner: int | None, background: Background
) -> Any:
    """Add the folder to the panel being built; its controls are registered for ``owner``.

    ``background`` runs the publishing (its quick lane).
    """
    busy = HEAVY
    controls = Controls(gui, gate, owner)

    def save(client: viser.ClientHandle) -> None:
        tape = demo_tape(session)
        if tape.steps < 1:
            client.add_notification("Nothing to save", "Let the run go first.", color="yellow")
            return
        demo = demo_file.Demo(tape, camera_view(client))
        name = f"{demo.tape.scenario.name}-demo.json"
        client.send_file_download(name, demo_file.to_json(demo).encode(), save_immediately=True)

    def open_demo(client: viser.ClientHandle, upload: Any) -> None:
        try:
            demo = demo_file.from_json(upload.content)
        except demo_file.InvalidDemo as err:
            client.add_notification("Demo not opened", str(err), color="red")
            return
        except Exception as err:  # noqa: BLE001 - whatever a hostile file provokes
            client.add_notification(
                "Demo not opened", f"unreadable file ({type(err).__name__})", color="red"
            )
            return
        session.intent.put(Play(demo.tape))
        if demo.view is not None:  # the camera it was saved with, for this presenter
            client.camera.position = demo.view.position
            client.camera.look_at = demo.view.look_at
        client.add_notification(
            "Demo playing",
            f"{demo.tape.scenario.name}, {demo.tape.duration_s:.1f} s, looping: drag the goal"
            " or move a slider to take over.",
            color="green",
        )

    def publish(client: viser.ClientHandle) -> None:
        if not busy.acquire(blocking=False):
            client.add_notification("One moment", "A page is being published.", color="yellow")
            return
        try:
            tape = demo_tape(session)
            if tape.duration_s <= 0.0:
                client.add_notification(
                    "Nothing to publish", "Let the run go first.", color="yellow"
                )
                return
            try:  # re-simulated and recorded in a background worker
                name, content = background.run(publish_zip, tape)
            except (ValueError, gd.SimulationDiverged) as err:
                client.add_notification("Not published", str(err), color="red")
                return
            client.send_file_download(name, content, save_immediately=True)
        finally:
            busy.release()

    def clip(client: viser.ClientHandle) -> None:
        if not busy.acquire(blocking=False):
            client.add_notification("One moment", "Another file is being made.", color="yellow")
            return
        try:
            tape = demo_tape(session)
            if tape.duration_s < MIN_TAPE_S:
                client.add_notification("Nothing to clip", "Let the run go first.", color="yellow")
                return
            client.add_notification(
                "Making the clip", "The last 10 s, replayed and painted: about half a minute.",
                color="blue", auto_close_seconds=6,
            )  # fmt: skip
            try:  # replayed and painted in a background worker
                name, content = background.run(clip_of_tape, tape)
            except (ValueError, RuntimeError, gd.SimulationDiverged) as err:
                client.add_notification("No clip", str(err), color="red")
                return
            client.send_file_download(name, content, save_immediately=True)
        finally:
            busy.release()

    def plots_file(kind: str, client: viser.ClientHandle) -> None:
        snap = session.latest()
        rows, sc, nv = snap.plots, snap.scenario, snap.robot.nv
        if not busy.acquire(blocking=False):
            client.add_notification("One moment", "Another file is being made.", color="yellow")
            return
        try:
            content = plots_csv(rows, sc, nv) if kind == "csv" else plots_png(rows, sc, nv)
        except ValueError as err:
            client.add_notification("No plots yet", str(err), color="yellow")
            return
        finally:
            busy.release()
        client.send_file_download(f"{sc.name}-plots.{kind}", content, save_immediately=True)

    with gui.add_folder("Demo & export", expand_by_default=False) as folder:
        controls.button("Save demo", save, hint="Download this run's inputs and view (JSON)")
        controls.upload(
            "Open demo",
            demo_file.MAX_BYTES,
            open_demo,
            mime_type="application/json",
            hint="Play a saved demo, looping",
        )
        controls.button(
            "Publish as web page",
            publish,
            hint="Download a folder that plays this run in any browser",
        )
        controls.button(
            "Clip the last 10 s",
            clip,
            hint="Download the run's last 10 s as a video for your slides (MP4)",
        )
        controls.button("Plots as CSV", functools.partial(plots_file, "csv"))
        controls.button("Plots as PNG", functools.partial(plots_file, "png"))
    return folder
