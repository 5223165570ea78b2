"""The readout every viewer sees: time, real-time factor, state, viewers, the scenario.

Server-scoped HTML with the class ``gd-readout``, which presentation mode enlarges per
client. Its status line is pinned (:data:`PINNED_CSS`): it stays in view however far the
panel is scrolled.
"""

from __future__ import annotations

import dataclasses
import html
import math

import viser

from ..live import catalog
from ..live.snapshot import Snapshot
from ..scene.trail_look import key_html

PINNED_CSS = """<style>
.mantine-ScrollArea-viewport div[style*="overflow: hidden"]:has(.gd-status) {
  overflow: clip !important; }
div:has(> .gd-status) { position: sticky; top: 0; bottom: 0; z-index: 20;
  background: var(--mantine-color-body); box-shadow: 0 1px 0 rgba(0, 0, 0, 0.08); }
div:has(> .mantine-Slider-root [data-disabled]) > .mantine-NumberInput-root {
  visibility: hidden; }
:focus-visible, input:focus { outline: 3px solid #1864ab !important;
  outline-offset: 1px !important; }
:root { --mantine-primary-color-filled: #b3261e; --mantine-primary-color-filled-hover: #921f19; }
p[unselectable] > label[for] { color: #495057 !important; }
@media (max-width: 36em) {
  .mantine-Paper-root[style*="position: fixed"][style*="width: 20em"],
  .mantine-Paper-root[style*="position: fixed"][style*="width: 20em"] div[style="width: 20em;"] {
    width: 100% !important; } }
</style>"""
"""Pins the status line in its panel (viser 1.1's DOM: each GUI element in a ``div`` of the
panel's scrolled column; a folder's ``overflow: hidden`` body made a scroll container
that held a sticky element still, ``clip`` clips the same without). Also hides the number
box beside a disabled slider: viser 1.1 disables the slider but leaves its box typeable
(a locked student's sandbox sliders; hidden, it is out of the Tab order too). Draws a focus
ring a keyboard user can see on whatever Tab reaches (Mantine's inputs only tint their
border, and the 3-D canvas none: WCAG 2.4.7), and gives text its contrast (WCAG 1.4.3):
the buttons' red, derived by Mantine from the brand colour, was #df5152 under white
(3.9 : 1), now #b3261e (6.6 : 1); the control labels' grey #868e96 (3.3 : 1), now #495057.
And on a phone
(viser's mobile breakpoint, 36 em) the control sheet spans the screen's width: viser fixes it
at 20 em of its own type, right-aligned, which left a third of a 390-px screen beside it
empty and clipped presentation mode's larger type at the right edge."""


@dataclasses.dataclass
class Readout:
    """The server-scoped status line and scenario description every viewer sees.

    HTML with the class ``gd-readout``, which presentation mode enlarges per client; the
    status line also has ``gd-status``, by which :data:`PINNED_CSS` keeps it in view.
    """

    status: viser.GuiHtmlHandle
    description: viser.GuiHtmlHandle
    changes: viser.GuiHtmlHandle
    """What the run changed from its preset (hidden when nothing): for everyone."""
    key: viser.GuiHtmlHandle | None = None
    """What the scene's colours and widths mean (:func:`key_html`), above the plots."""
    pin: viser.GuiHtmlHandle | None = None
    """The style sheet that pins :attr:`status` (no box of its own)."""
    shown_scenario: str = ""
    shown_changes: str = ""

    @classmethod
    def build(cls, server: viser.ViserServer) -> Readout:
        """Add the readout at the top of the server's panel."""
        return cls(
            server.gui.add_html(_readout_html("t = 0.00 s", status=True)),
            server.gui.add_html(_readout_html("")),
            server.gui.add_html(_readout_html(""), visible=False),
            None,  # the plot panel's (server.py gives it)
            server.gui.add_html(PINNED_CSS, order=-1e6),
        )

    def show(self, snap: Snapshot, viewers: int | None) -> None:
        """Time, playback speed, real-time factor, state, viewers (a class); the scenario."""
        rtf = "–" if math.isnan(snap.rtf) else f"{snap.rtf:.2f}"
        if snap.rtf < 0.95:
            rtf += " <b>(falling behind)</b>"
        speed = "" if math.isnan(snap.playback) else f"speed ×{snap.playback:.2f} · "
        state = "paused" if snap.paused else "running"
        if snap.replay_in_s is not None and not snap.paused:
            state = f"settled, replay in {snap.replay_in_s:.1f} s"
        if snap.playing_demo and not snap.paused:
            state = "playing a demo (drag or change a gain to take over)"
        if snap.scrubbed_t is not None:
            state = f"back at t = {snap.scrubbed_t:.2f} s: <b>Fork here</b> or Play goes on from it"
        if snap.status == "diverged":
            state = "<b>diverged: press Reset</b>"
        if snap.compiling is not None:  # the run goes on uncompiled meanwhile
            state += f" · preparing fast kernels, {100 * snap.compiling:.0f} %"
        who = "" if viewers is None else f" · {viewers} viewer(s)"
        warn = "<br>⚠️ <b>goal out of reach</b>" if not snap.reachable else ""
        content = _readout_html(
            f"t = <b>{snap.t:.2f} s</b> · {speed}keeping up ×{rtf} · {state}{who}{warn}",
            status=True,
        )
        if self.status.content != content:
            self.status.content = content
        sc = snap.scenario
        if sc.name != self.shown_scenario:
            self.shown_scenario = sc.name
            text = html.escape(sc.description or sc.name)
            self.description.content = _readout_html(
                f"<i>{text}</i><br>{html.escape(snap.robot.description)}"
            )
        key = key_html(snap)
        if self.key is not None and self.key.content != key:
            self.key.content = key
        changed = catalog.changed_from_preset(sc)
        if changed != self.shown_changes:
            self.shown_changes = changed
            self.changes.content = _readout_html(changed_html(changed))
            self.changes.visible = bool(changed)


def changed_html(changed: str) -> str:
    """The "changed from the preset" line as the readout and the panel show it."""
    return f"⚠️ <b>Changed from the preset:</b> {html.escape(changed)}" if changed else ""


def _readout_html(inner: str, status: bool = False) -> str:
    style = "font-size:15px;margin:2px 0 6px 0;padding:0 0.6em"
    classes = "gd-readout gd-status" if status else "gd-readout"
    return f'<div class="{classes}" style="{style}">{inner}</div>'
