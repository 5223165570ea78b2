"""The style sheets a client's view applies: presentation mode, a presenter's column.

viser has no media queries and no way to style one client's page: these are client-scoped
HTML elements carrying a style sheet, matched against viser 1.1's DOM.
"""

from __future__ import annotations

PANEL_SELECTOR = ".mantine-ScrollArea-viewport:has(.gd-status)"
"""The control panel's scrolled column in viser 1.1's DOM (the one holding the status line)."""
PRESENTATION_LABEL_PX = 16.5
"""Presentation mode's smallest label in the control panel. viser sizes labels, folder
titles in em (0.875 of the panel's type), its buttons and boxes in rem, slider ticks in rem
(0.6)."""
PRESENTATION_TICK_PX = 14
PRESENTATION_CSS = f"""<style>
.gd-readout {{ font-size: 24px !important; line-height: 1.35 !important; }}
.gd-legend {{ font-size: 20px !important; }}
.u-title {{ font-size: 22px !important; }}
{PANEL_SELECTOR} {{ font-size: {PRESENTATION_LABEL_PX / 0.875:.2f}px; }}
{PANEL_SELECTOR} .mantine-Slider-markLabel {{ font-size: {PRESENTATION_TICK_PX}px !important; }}
{PANEL_SELECTOR} :is(.mantine-Button-root, .mantine-Input-input) {{
  font-size: {PRESENTATION_LABEL_PX}px !important; }}
{PANEL_SELECTOR} .mantine-Slider-root {{ margin-bottom: 0.4em; }}
</style>"""
"""What presentation mode restyles, for one client (the classes the app's HTML carries)."""
PRESENTATION_AXIS_PX = 20
SHOWN_IN_PRESENTATION = ("Simulation", "Gains")
"""A presenter's folders kept in presentation mode; the others are hidden."""
FIRST_IN_PRESENTATION = "Gains"
"""The folder presentation mode puts first (Simulation's buttons have keys: Space, S, R, G)."""
PRESENTER_COLUMN_CSS = """<style>
div[style*="flex: 0.5 1 0px"]:has(.gd-status) { flex: 0.6 1 0px !important; }
div[style*="flex: 0.5 1 0px"]:has(.gd-status) ~ div[style*="flex: 0.5 1 0px"] {
  flex: 0.4 1 0px !important; }
</style>"""
"""A presenter's one column: 60 % of its height for the controls, 40 % for the plots below.

viser 1.1 splits a column in equal flex shares and sends no way to set them; this matches
only the untouched equal split, so dragging the divider still resizes."""
