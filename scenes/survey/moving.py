"""The survey with a moving obstacle (beyond the paper; docs/SURVEY.md § a moving obstacle).

Each case of the survey, with its obstacle starting :data:`SIDE_OFFSET_M` to the side of its grid
position, along the grid's e2 (horizontal, perpendicular to the start–target line:
:func:`scenes.survey.design.grid_frame`), and moving at a constant ``speed_m_s`` along −e2: it
crosses the straight start–target line, passes its grid position at t = 0.15 m / speed, and goes
on. Ids, indices and every other number are the survey's (``workbench survey --moving-obstacle SPEED``).
"""

from __future__ import annotations

import math

import numpy as np

from forcelets.motion import Motion
from scenes.scene import Scene
from scenes.survey import design
from scenes.survey.design import SurveyCase

__all__ = ["SIDE_OFFSET_M", "moving_case"]

SIDE_OFFSET_M = 0.15  # m, to the side of the grid position at t = 0


def moving_case(rec: SurveyCase, speed_m_s: float) -> Scene:
    """The scene of case ``rec`` with its obstacle crossing the start–target line at ``speed_m_s`` (m/s)."""
    if not (math.isfinite(speed_m_s) and speed_m_s > 0.0):
        raise ValueError(f"the moving obstacle's speed must be a positive number of m/s, got {speed_m_s!r}")
    scene = design.case(rec)
    _, e2, _, _ = design.grid_frame(rec.start_position, rec.target_position)
    obstacle = scene.obstacles[0]
    start = np.asarray(obstacle.center, dtype=float) + SIDE_OFFSET_M * e2
    moved = type(obstacle)(start, obstacle.axis, obstacle.radius, obstacle.length)
    return scene.with_changes(
        obstacles=(moved,), obstacle_motions=(Motion(velocity_m_s=-speed_m_s * e2),),
        name=f"{scene.name}, obstacle moving at {speed_m_s:g} m/s",
        description=scene.description + f" The obstacle starts {SIDE_OFFSET_M:g} m to the side (e2) and "
                                        f"crosses the start-target line at {speed_m_s:g} m/s.")
