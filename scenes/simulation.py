"""Running a scene: :func:`simulate` (its robot comes from :func:`scenes.scene.load_robot`, cached)."""

from __future__ import annotations

from typing import Any

import forcelets
from scenes.scene import Scene

__all__ = ["simulate"]


def simulate(scene: Scene, **kwargs: Any) -> forcelets.Trajectory:
    """Integrate the scene's movement: ``forcelets.integrate`` with the scene's robot, task, start,
    gains, switches, duration and dt. Keyword arguments go through to it (``should_stop``,
    ``path``, ``criteria``, ``chunk_steps``); a ``should_stop`` that fires raises
    :class:`forcelets.Cancelled`."""
    robot = scene.load_robot()
    return forcelets.integrate(robot, scene.task(), scene.start, scene.gains(), scene.switches,
                               duration_s=scene.duration_s, dt_s=scene.dt_s, dq0=scene.start_velocity, **kwargs)
