"""The sections of ``gyrodemo reproduce``'s report: rows beside the thesis, figures, notes.

Each ``section_*`` function takes the runs of :func:`gyrodemo.studies.reproduce.plan`, draws its
figures and returns a :class:`Section`; derived numbers that are not library metrics
(chattering measures, roll-pitch-yaw at the worst instant, fits) go into ``extra`` so the
JSON carries them too.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from gyrodemo.studies.report.beyond_gain import section_speed_normalised
from gyrodemo.studies.report.beyond_obstacle import section_obstacle
from gyrodemo.studies.report.beyond_orientation import section_orientation_friction
from gyrodemo.studies.report.beyond_writing import section_writing
from gyrodemo.studies.report.chatter import chatter_measures, gyro_torque, section_chatter
from gyrodemo.studies.report.joint import band_fit, section_joint_gyro
from gyrodemo.studies.report.markdown import render, write_report
from gyrodemo.studies.report.planar import (
    section_friction,
    section_line_2dof,
    section_line_3dof,
    section_tj_starts,
)
from gyrodemo.studies.report.planar_circle_se2 import section_circle, section_se2
from gyrodemo.studies.report.rows import TOLERANCE, Extra, Row, Runs, Section
from gyrodemo.studies.report.wam import section_wam4, section_wam7_axis, section_wam7_full

SECTIONS: tuple[Callable[[Runs, Path, Extra], Section], ...] = (
    section_tj_starts,
    section_line_2dof,
    section_friction,
    section_chatter,
    section_line_3dof,
    section_circle,
    section_wam4,
    section_se2,
    section_wam7_full,
    section_wam7_axis,
    section_joint_gyro,
    section_writing,
    section_speed_normalised,
    section_orientation_friction,
    section_obstacle,
)


def build_sections(runs: Runs, fig_dir: Path) -> tuple[list[Section], Extra]:
    """Every section of the report (drawing figures into ``fig_dir``) and the derived metrics."""
    fig_dir.mkdir(parents=True, exist_ok=True)
    extra: Extra = {}
    return [build(runs, fig_dir, extra) for build in SECTIONS], extra


__all__ = [
    "TOLERANCE",
    "Extra",
    "Row",
    "Runs",
    "Section",
    "band_fit",
    "build_sections",
    "chatter_measures",
    "gyro_torque",
    "render",
    "write_report",
]
