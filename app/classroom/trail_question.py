"""Which of these trails: candidate runs simulated headless, one of them the class's.

The presenter asks over the class setup as it is: the hand's trail under its k_p^g, and
under other k_p^g values (none, and a larger or smaller one). Each candidate is a headless
run of the class scenario from its start (:func:`gyrodemo.simulate`); the candidates are
shuffled and labelled A, B, C, so the right answer's place tells nothing. Revealing plays
the class run from its start, whose trail then lies on the right curve.

A question is only worth asking if the class can tell the curves apart. Every pair of
candidates must be at least :data:`APART_PX` apart, as the class camera draws them on a
1280×720 screen (:data:`CANVAS_PX`), along at least :data:`APART_SHARE` of each curve's
on-screen length (:func:`separation_px`); the runs share their start and their goal, so
no pair is apart everywhere. A candidate too close to another is dropped and the next gain
of :func:`candidate_gains` tried in its place; if none can be told from the class's, there
is no question (:class:`NoTrailQuestion` says why).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import random
from collections.abc import Sequence

import numpy as np

import gyrodemo as gd
from gyrodemo.paths.base import moves_goal

from ..lessons.questions import Question
from ..live.session import Session
from ..scene import VFOV_RAD, camera_view
from ..scene.framing import MAIN_WIDTH_PX

LABELS = ("A", "B", "C")
RUN_S = 6.0
"""Longest candidate run (s): the motion of every preset settles within it."""
POINTS = 300
"""Points each candidate trail is drawn with."""
NO_GYRO_GAIN = 30.0
"""k_p^g of the steered candidate when the class runs with none."""
CANVAS_PX = (1280 - MAIN_WIDTH_PX, 720)
"""The 3-D canvas (width, height) of a 1280×720 screen: the control panel is docked right
(896×720, as Chromium reports it under the one-column layout)."""
APART_PX = 8.0
"""Least distance on the canvas (px) between two curves told apart (each is drawn 6 px
wide: a gap shows between them)."""
APART_SHARE = 0.6
"""The share of each curve's on-screen length that must lie :data:`APART_PX` from the other.

Every run leaves the start along the same line (the gyroscopic force grows with the speed
squared: nil at rest) and ends on the goal, so even plainly different trails meet near both
ends: the class's run and the k_p^g = 0 one share 12-35 % of their length in the shipped
scenarios that get a question (50-70 % on the Panda, UR5 and xArm: no question). The pairs
seen to overlap (k_p^g and a quarter or four times it) are apart along 0-45 % of it."""
MEASURE_POINTS = 200
"""Points along each curve's on-screen length at which the separation is measured."""


class NoTrailQuestion(ValueError):
    """The class setup makes no trail question; the message says why."""


@dataclasses.dataclass(frozen=True)
class Candidate:
    """One labelled candidate run: the gain it used and its hand's trail."""

    label: str
    k_pg: float
    trail: np.ndarray
    """End-effector positions (POINTS, 3), world frame, evenly spaced in time."""


@dataclasses.dataclass(frozen=True)
class Camera:
    """A pinhole camera as viser's (three.js) draws the scene: world +z is up on screen."""

    look_at: np.ndarray
    """The point at the centre of the canvas [m]."""
    eye: np.ndarray
    """The camera's position [m]."""
    vfov_rad: float
    """Vertical field of view."""
    width_px: int
    height_px: int

    def project(self, points: np.ndarray) -> np.ndarray:
        """Canvas pixels (n, 2) of ``points`` (n, 3): x right, y down; NaN behind the eye."""
        forward = self.look_at - self.eye
        forward = forward / np.linalg.norm(forward)
        right = np.cross(forward, [0.0, 0.0, 1.0])
        if np.linalg.norm(right) < 1e-6:  # straight down: image up is +y (as fit_view)
            right = np.array([1.0, 0.0, 0.0])
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        rel = np.asarray(points, dtype=float) - self.eye
        depth = rel @ forward
        focal = 0.5 * self.height_px / math.tan(0.5 * self.vfov_rad)
        with np.errstate(divide="ignore", invalid="ignore"):
            px = np.stack(
                [
                    0.5 * self.width_px + focal * (rel @ right) / depth,
                    0.5 * self.height_px - focal * (rel @ up) / depth,
                ],
                axis=1,
            )
        px[depth <= 1e-6] = np.nan
        return px

    def on_canvas(self, px: np.ndarray) -> np.ndarray:
        """Which of the pixels ``px`` (n, 2) lie on the canvas."""
        with np.errstate(invalid="ignore"):
            return (
                (px[:, 0] >= 0.0)
                & (px[:, 0] <= self.width_px)
                & (px[:, 1] >= 0.0)
                & (px[:, 1] <= self.height_px)
            )


@functools.lru_cache(maxsize=8)
def class_camera(sc: gd.Scenario, canvas_px: tuple[int, int] = CANVAS_PX) -> Camera:
    """The camera the app frames for ``sc``'s start on a canvas of ``canvas_px`` (w, h).

    The framing :func:`app.scene.camera_view` gives a client whose canvas has that size,
    at viser's default field of view, with the run at its start (the question resets it).
    Kept for the next question over the same setup (a session and the view's search cost
    about 0.5 CPU-s; the worker that asks lives on).
    """
    snap = Session(sc).run_headless(0.0)
    width, height = canvas_px
    look_at, eye = camera_view(snap, VFOV_RAD, width / height)
    return Camera(look_at, eye, VFOV_RAD, width, height)


def _along_screen(px: np.ndarray, points: int) -> np.ndarray:
    """``points`` pixels evenly spaced along the polyline ``px``'s length (NaN rows left out)."""
    px = px[~np.isnan(px).any(axis=1)]
    if len(px) == 0:
        return np.full((points, 2), np.nan)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(px, axis=0), axis=1))])
    at = np.linspace(0.0, s[-1], points)
    return np.stack([np.interp(at, s, px[:, k]) for k in range(2)], axis=1)


def _distance_to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Each of ``points`` (m, 2)' distance to the nearest point of the polyline ``line``."""
    line = line[~np.isnan(line).any(axis=1)]
    if len(line) == 0:
        return np.full(len(points), np.nan)
    if len(line) == 1:
        return np.linalg.norm(points - line[0], axis=1)
    a, b = line[:-1], line[1:]
    ab = b - a
    rel = points[:, None, :] - a[None, :, :]
    length2 = np.maximum(np.einsum("kd,kd->k", ab, ab), 1e-12)
    u = np.clip(np.einsum("mkd,kd->mk", rel, ab) / length2, 0.0, 1.0)
    nearest = a[None] + u[..., None] * ab[None]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


def separation_px(
    trails: Sequence[np.ndarray], camera: Camera, points: int = MEASURE_POINTS
) -> dict[tuple[int, int], np.ndarray]:
    """How far apart the curves are on ``camera``'s canvas, pair by pair.

    Args:
        trails: World curves (n_i, 3) [m].
        camera: The camera that draws them.
        points: Samples along each curve.

    Returns:
        For each ordered pair (i, j), i ≠ j: at ``points`` samples evenly spaced along
        curve i's on-screen length, each one's distance [px] to the nearest point of
        curve j as drawn. NaN where the sample is off the canvas (it cannot be seen).

    """
    screen = [camera.project(t) for t in trails]
    samples = [_along_screen(px, points) for px in screen]
    out = {}
    for i, j in itertools.permutations(range(len(trails)), 2):
        d = _distance_to_polyline(samples[i], screen[j])
        d[~camera.on_canvas(samples[i])] = np.nan
        out[(i, j)] = d
    return out


def apart_share(a: np.ndarray, b: np.ndarray, camera: Camera) -> float:
    """The smaller of the shares of ``a``'s and ``b``'s on-screen length apart from the other.

    Apart: at least :data:`APART_PX` from the other curve, on the canvas.
    """
    with np.errstate(invalid="ignore"):
        return min(float(np.mean(d >= APART_PX)) for d in separation_px([a, b], camera).values())


def apart(a: np.ndarray, b: np.ndarray, camera: Camera) -> bool:
    """The class can tell ``a`` from ``b``: :func:`apart_share` reaches :data:`APART_SHARE`."""
    return apart_share(a, b, camera) >= APART_SHARE


def candidate_gains(k_pg: float) -> tuple[float, ...]:
    """The k_p^g of each candidate to try: the class's first, then the alternatives.

    In order of preference: none (the ghost's), one a quarter or four times the class's,
    then others further off, tried when a nearer one's trail looks like another's. All
    within k_p^g's valid range.
    """
    if k_pg <= 0.0:
        g = NO_GYRO_GAIN
        gains: tuple[float, ...] = (0.0, g, 4 * g, g / 4, 10 * g, g / 10, 30 * g)
    else:
        near = (k_pg / 4, 4 * k_pg) if k_pg >= 40.0 else (4 * k_pg, k_pg / 4)
        gains = (k_pg, 0.0, *near, k_pg / 8, k_pg / 16, k_pg / 2, 16 * k_pg, k_pg / 32)
    low, high = gd.PARAM_RANGES["k_pg"]
    return tuple(g for i, g in enumerate(gains) if i == 0 or low <= g <= high)


def steers(sc: gd.Scenario) -> bool:
    """The class can be asked which trail its hand draws: it follows a fixed path.

    Not under the joint-space law or without a path; nor when the goal itself moves along
    the path (writing): the hand then chases the goal, and every k_p^g writes the same word.
    """
    if sc.law == "joint":
        return False
    kind = gd.path_type(sc.path)
    return bool(kind.steers) and not moves_goal(kind)


def candidates(
    sc: gd.Scenario,
    robot: gd.Robot | None = None,
    rng: random.Random | None = None,
    camera: Camera | None = None,
) -> list[Candidate]:
    """2-3 candidate runs of ``sc``, the class's among them, shuffled and labelled.

    The gains of :func:`candidate_gains` are run in turn, until two of them draw trails
    :func:`apart` from each other and from the class's under ``camera`` (the first such
    pair in that order); failing that, the first one apart from the class's. Runs that
    diverge are left out.

    Args:
        sc: The class setup.
        robot: Its robot (loaded if not given).
        rng: Shuffles the labels.
        camera: The class camera (default :func:`class_camera`: a 1280×720 screen).

    Raises:
        NoTrailQuestion: The scenario follows no path, its run diverges, or no other
            gain's trail can be told from the class's.

    """
    if not steers(sc):
        if sc.law != "joint" and moves_goal(gd.path_type(sc.path)):
            raise NoTrailQuestion(
                "the hand chases a goal moving along the path: every k_p^g writes the same"
                " word, there is no trail to guess"
            )
        raise NoTrailQuestion("this scenario's hand follows no path: there is no trail to guess")
    run = gd.with_changes(sc, duration_s=min(sc.duration_s, RUN_S))
    robot = robot or gd.load_robot(sc.robot)  # once for every candidate
    camera = camera or class_camera(sc)
    own, *others = candidate_gains(sc.k_pg)
    try:
        chosen = [(own, _trail(run, own, robot))]
    except gd.SimulationDiverged:
        raise NoTrailQuestion("the class run diverges: press Reset first") from None
    distinct: list[tuple[float, np.ndarray]] = []  # apart from the class's trail
    for gain in others:
        try:
            trail = _trail(run, gain, robot)
        except gd.SimulationDiverged:
            continue
        if not apart(chosen[0][1], trail, camera):
            continue
        partner = next((d for d in distinct if apart(d[1], trail, camera)), None)
        if partner is not None:
            chosen += [partner, (gain, trail)]
            break
        distinct.append((gain, trail))
    else:
        if not distinct:
            raise NoTrailQuestion(
                f"no other k_p^g draws a trail the class can tell from its own (k_p^g ="
                f" {sc.k_pg:g}): on a 1280×720 screen each lies within {APART_PX:g} px of"
                f" it along more than {1 - APART_SHARE:.0%} of its length; change the gains"
                " or the goal first"
            )
        chosen.append(distinct[0])
    (rng or random.Random()).shuffle(chosen)
    return [Candidate(label, gain, trail) for label, (gain, trail) in zip(LABELS, chosen)]


def _trail(run: gd.Scenario, k_pg: float, robot: gd.Robot) -> np.ndarray:
    """The hand's trail of ``run`` under ``k_pg`` (:data:`POINTS` rows)."""
    return _resampled(gd.simulate(gd.with_changes(run, k_pg=k_pg), robot).x)


def question(sc: gd.Scenario, found: list[Candidate]) -> Question:
    """The question over ``found``: which trail the class's k_p^g draws."""
    correct = next(i for i, c in enumerate(found) if c.k_pg == sc.k_pg)
    return Question(
        text=f"With k_p^g = {sc.k_pg:g} (the class's gains), which dashed trail will the hand"
        " draw?",
        answers=tuple(f"Trail {c.label}" for c in found),
        correct=correct,
        changes={},
        check=None,
    )


def label_points(found: list[Candidate]) -> list[np.ndarray]:
    """Where each trail's label goes: where it is farthest from the others' mean."""
    stack = np.stack([c.trail for c in found])
    out = []
    for i, c in enumerate(found):
        others = np.delete(stack, i, axis=0).mean(axis=0)
        out.append(c.trail[int(np.argmax(np.linalg.norm(c.trail - others, axis=1)))])
    return out


def _resampled(x: np.ndarray, points: int = POINTS) -> np.ndarray:
    """``points`` rows of ``x`` evenly spaced in time, its first and last included."""
    idx = np.linspace(0, len(x) - 1, points).round().astype(int)
    return np.asarray(x[idx], dtype=float)
