"""Every colour gyrodemo draws with, named by what it means, in two palettes.

One place for the colours of the 3-D scene (the arm's trail on and off the path, the ghost,
the desired path, the goal, the force arrows, a quiz's candidate trails, the obstacle) and of
the live plots, so that the app, its sandboxes and the exported clips say the same thing in
the same colour, and one test (``tests/test_palette.py``) can hold every pair that must be
told apart by colour to a CIEDE2000 difference of at least :data:`MIN_DIFFERENCE`, in normal
vision and under simulated protanopia, deuteranopia and tritanopia (Machado et al. 2009).

Marks told apart by their shape are not paired: a candidate trail is dashed and the arm's
trail is solid, an arrow is not a line. The trail's distance from the path is also drawn
without colour (the scene draws the trail wider where it is off the path; the legend says
so), and a torque chart's later joints are dashed, so a colour is reused only with a dash.

:data:`STANDARD` draws on the light ground and the white plots; :data:`HIGH_CONTRAST` draws
the scene on a dark ground with thicker lines, for a washed-out projector (each browser
chooses in View). The plots, on the light panel, always draw with :data:`STANDARD`. The
palettes were chosen by searching the sRGB cube near each colour's meaning (green-blue on
the path, red off it, orange path, blue ghost) for the largest worst-pair difference.
"""

from __future__ import annotations

import dataclasses

RGB = tuple[int, int, int]
"""An sRGB colour, 0-255 per channel."""

MIN_DIFFERENCE = 20.0
"""CIEDE2000 difference every pair of :data:`MUST_DIFFER` keeps in every vision tested."""


@dataclasses.dataclass(frozen=True)
class Palette:
    """The semantic colours of one look (standard or high contrast).

    Attributes:
        ground: The scene's ground as seen (the plane over the background).
        background: The scene's background behind the ground.
        trail_on: The arm's trail on the path (its deviation zero).
        trail_off: The arm's trail fully off the path (the colour scale's far end).
        ghost: The k^g = 0 ghost arm, its trail and its plot series.
        path: The desired path (and its field arrows).
        goal: The goal marker (ball, axis, ring).
        pen_up: A writing trail where the pen was up (faint by design).
        velocity: The hand's velocity arrow (black); the total energy V in the plots.
        ape: The potential (APE) force arrow (navy); its power and Û in the plots.
        damping: The damping force arrow (lavender) and its power.
        gyro: The gyroscopic force arrow (vermilion) and its power.
        candidates: A quiz's candidate trails A, B and C (dashed).
        recorded: A replay's recorded trail.
        obstacle: The obstacle sphere.
        tool: A held tool the robot description does not draw (the WAM's pen).
        cup: The cup an axis goal holds upright.
        arm_light: The arm's light links (where its description gives no colour).
        arm_dark: The arm's dark links.
        plot_background: Behind the live plots.
        plot_main: The class run's series in the plots (deviation, orientation, θ).
        plot_kinetic: The kinetic energy T.
        band: A reference band the thesis reports (drawn dashed).
        line_px: The arm's trail width [screen px]; the ghost's trail and the path are
            thinner by the ratios the scene keeps.
        off_path_width: How much wider the trail is drawn where it is off the path.

    """

    ground: RGB
    background: RGB
    trail_on: RGB
    trail_off: RGB
    ghost: RGB
    path: RGB
    goal: RGB
    pen_up: RGB
    velocity: RGB
    ape: RGB
    damping: RGB
    gyro: RGB
    candidates: tuple[RGB, RGB, RGB]
    recorded: RGB
    obstacle: RGB
    tool: RGB
    cup: RGB
    arm_light: RGB
    arm_dark: RGB
    plot_background: RGB
    plot_main: RGB
    plot_kinetic: RGB
    band: RGB
    line_px: float
    off_path_width: float

    def torque_styles(self, n: int) -> list[tuple[RGB, bool]]:
        """(colour, dashed) of ``n`` joint series: four colours, solid then dashed."""
        four = (self.velocity, self.ape, self.damping, self.gyro)
        return [(four[i % 4], (i // 4) % 2 == 1) for i in range(n)]


STANDARD = Palette(
    ground=(245, 245, 240),
    background=(255, 255, 255),
    trail_on=(30, 105, 105),
    trail_off=(165, 30, 15),
    ghost=(0, 135, 255),
    path=(240, 150, 30),
    goal=(0, 0, 15),
    pen_up=(205, 205, 200),
    velocity=(30, 15, 0),
    ape=(0, 60, 105),
    damping=(120, 135, 255),
    gyro=(225, 90, 60),
    candidates=((120, 30, 180), (225, 90, 60), (135, 135, 150)),
    recorded=(150, 120, 90),
    obstacle=(105, 90, 75),
    tool=(45, 30, 0),
    cup=(250, 250, 250),
    arm_light=(200, 205, 215),
    arm_dark=(70, 80, 100),
    plot_background=(255, 255, 255),
    plot_main=(135, 0, 0),
    plot_kinetic=(180, 120, 0),
    band=(150, 150, 150),
    line_px=4.0,
    off_path_width=2.5,
)

HIGH_CONTRAST = dataclasses.replace(
    STANDARD,
    ground=(30, 30, 30),
    background=(0, 0, 0),
    trail_on=(150, 135, 135),
    trail_off=(180, 75, 0),
    path=(240, 240, 15),
    goal=(225, 255, 255),
    pen_up=(60, 75, 75),
    velocity=(240, 255, 240),
    ape=(0, 105, 180),
    damping=(240, 165, 255),
    gyro=(195, 75, 15),
    line_px=8.0,
)
"""The scene on a dark ground: the lines a browser redraws for itself (trails, path, goal,
arrows) change; the ghost, the obstacle, the pen and the dashed marks (candidates, the
recorded trail), which every browser shares, keep colours that read on either ground."""

PALETTES = {"standard": STANDARD, "high contrast": HIGH_CONTRAST}

SCENE_LINES = ("trail_on", "trail_off", "ghost", "path", "goal")
"""Solid lines in the scene, all seen together: each pair apart, and each from the ground."""
ARROWS = ("velocity", "ape", "damping", "gyro")


def _pairs(names: tuple[str, ...]) -> list[tuple[str, str]]:
    return [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]


MUST_DIFFER: tuple[tuple[str, str], ...] = tuple(
    _pairs(SCENE_LINES)
    + [(n, "ground") for n in SCENE_LINES + ARROWS]
    + [("pen_up", "trail_on"), ("pen_up", "trail_off")]  # the ink and where the pen was up
    + _pairs(ARROWS)
    # dashed marks, told from the solid ones by their dashes: apart from either look's
    # ground (every browser shares them), and a question's three candidates from one another
    + [(n, "ground") for n in ("candidates[0]", "candidates[1]", "candidates[2]", "recorded")]
    + _pairs(("candidates[0]", "candidates[1]", "candidates[2]"))
    # meshes over one another: the translucent ghost over the arm, the pen, the obstacle
    + [(n, "ghost") for n in ("arm_light", "arm_dark", "obstacle", "tool")]
)
"""The scene's pairs told apart by colour alone, by field name (``candidates[i]`` indexes)."""

PLOT_CHARTS: dict[str, tuple[str, ...]] = {
    "deviation": ("plot_main", "ghost"),
    "energy": ("velocity", "plot_kinetic", "ape", "ghost"),
    "power": ("ape", "damping", "gyro"),
    "kinetic": ("plot_kinetic", "ghost"),
    "theta": ("plot_main", "ghost"),
}
"""Each chart's solid series by palette field (orientation draws as deviation; torques are
four colours, then the same four dashed)."""

PLOT_MUST_DIFFER: tuple[tuple[str, str], ...] = tuple(
    sorted(
        {pair for series in PLOT_CHARTS.values() for pair in _pairs(series)}
        | {(s, "plot_background") for series in PLOT_CHARTS.values() for s in series}
    )
)
"""The plots' pairs told apart by colour: the series of one chart, and each from the white."""


def color_of(palette: Palette, name: str) -> RGB:
    """The colour a :data:`MUST_DIFFER` name stands for, e.g. ``"candidates[1]"``."""
    if name.endswith("]"):
        field, index = name[:-1].split("[")
        return getattr(palette, field)[int(index)]
    return getattr(palette, name)


def hex_of(rgb: RGB) -> str:
    """``rgb`` as CSS, e.g. ``#1e6969``."""
    return "#{:02x}{:02x}{:02x}".format(*rgb)
