"""Running a scene: its robot (cached) and :func:`simulate`."""

from __future__ import annotations

import os
import threading
from collections import OrderedDict
from typing import TYPE_CHECKING, Any

import forcelets
import robots

if TYPE_CHECKING:
    from scenes.scene import Scene

__all__ = ["cached_robot", "simulate"]

_CACHE_SIZE = 32
_cache: OrderedDict[tuple, robots.Robot] = OrderedDict()
_lock = threading.Lock()


def cached_robot(ref: str) -> robots.Robot:
    """``robots.load(ref)``, cached by name or path (and the file's modification time).

    A Robot holds pinocchio work data and is not safe to share between threads, so each
    thread gets its own copy. Raises :class:`robots.RobotError`.
    """
    stamp = 0
    if ref not in robots.BUNDLED:
        try:
            stamp = os.stat(ref).st_mtime_ns
        except OSError:
            stamp = -1  # let robots.load give its message
    key = (ref, stamp, threading.get_ident())
    with _lock:
        robot = _cache.get(key)
        if robot is not None:
            _cache.move_to_end(key)
            return robot
    robot = robots.load(ref)
    with _lock:
        _cache[key] = robot
        while len(_cache) > _CACHE_SIZE:
            _cache.popitem(last=False)
    return robot


def simulate(scene: Scene, **kwargs: Any) -> forcelets.Trajectory:
    """Integrate the scene's movement: ``forcelets.integrate`` with the scene's robot, task, start,
    gains, switches, duration and dt. Keyword arguments go through to it (``should_stop``,
    ``path``, ``criteria``, ``chunk_steps``); a ``should_stop`` that fires raises
    :class:`forcelets.Cancelled`."""
    robot = scene.load_robot()
    return forcelets.integrate(robot, scene.task(), scene.start, scene.gains(), scene.switches,
                               duration_s=scene.duration_s, dt_s=scene.dt_s, dq0=scene.start_velocity, **kwargs)
