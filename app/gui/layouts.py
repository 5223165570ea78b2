"""Which layout a client's view gets: the layouts, their sizes, the rule that switches them.

Pure: the rules of :mod:`app.gui.views` without viser. "auto" switches with hysteresis (the
aspect is measured under the layout in force, so the thresholds differ by direction).
"""

from __future__ import annotations

AUTO, WIDE, COMPACT = "auto", "side by side", "one column"
LAYOUTS = (AUTO, WIDE, COMPACT)
PLOTS_WIDTH_PX = 460
"""The plot panel docked left (side by side)."""
COLUMN_WIDTH_PX = 340
"""The one column of controls above plots (1024 px wide: 62 % left for the 3-D view)."""
PRESENTATION_COLUMN_PX = 360
"""The column in presentation mode (1280 px wide: 68 % left for the 3-D view)."""
PANEL_EDGE_PX = 4
"""What viser adds to a docked panel's width (its resize handle)."""
LESSON_RAIL_PX = 640 - COLUMN_WIDTH_PX - 2 * PANEL_EDGE_PX - 8
"""The lesson opened beside a column: with the column, at most half of a 1280-px screen."""
PRESENTATION_LESSON_RAIL_PX = 640 - PRESENTATION_COLUMN_PX - 2 * PANEL_EDGE_PX - 8
TOO_NARROW = 0.75
"""Canvas width / height, side by side, below which "auto" goes to one column.

1600×900 gives 0.84 (stays), 1280×720 0.6 and 1024×768 0.23 (one column)."""
ROOM_FOR_SIDE_BY_SIDE = 1.9
"""Canvas width / height, in one column, above which "auto" goes back to side by side
(at 900 px of height: a window wider than ~2100 px)."""


def next_layout(current: str, aspect: float) -> str:
    """The layout "auto" picks for a canvas of ``aspect`` (width / height) under ``current``."""
    if current == WIDE and aspect < TOO_NARROW:
        return COMPACT
    if current == COMPACT and aspect > ROOM_FOR_SIDE_BY_SIDE:
        return WIDE
    return current
