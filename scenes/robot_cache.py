"""The robot of a scene: :func:`load_robot`, ``robots.load`` cached by name or path, one copy per thread."""

from __future__ import annotations

import dataclasses
import os
import threading
from collections import OrderedDict

import robots

_ROBOT_CACHE_SIZE = 32
_robot_cache: OrderedDict[tuple, robots.Robot] = OrderedDict()
_robot_cache_lock = threading.Lock()


def load_robot(ref: str) -> robots.Robot:
    """``robots.load(ref)``, cached by name or path (and the file's modification time).

    A Robot holds pinocchio work data and is not safe to share between threads, so each
    thread gets its own copy: the first thread loads it, any other gets the same model and
    geometry (read only) with work data of its own, without loading it again (a real arm takes
    seconds to load, and the workbench validates scenes in viser's callback threads). Raises
    :class:`robots.RobotError`.
    """
    stamp = 0
    if ref not in robots.BUNDLED:
        try:
            stamp = os.stat(ref).st_mtime_ns
        except OSError:
            stamp = -1  # let robots.load give its message
    key = (ref, stamp, threading.get_ident())
    with _robot_cache_lock:
        robot = _robot_cache.get(key)
        if robot is not None:
            _robot_cache.move_to_end(key)
            return robot
        loaded = next((r for (k_ref, k_stamp, _), r in _robot_cache.items() if (k_ref, k_stamp) == key[:2]), None)
    robot = robots.load(ref) if loaded is None else dataclasses.replace(loaded, _data=loaded.model.createData())
    with _robot_cache_lock:
        _robot_cache[key] = robot
        while len(_robot_cache) > _ROBOT_CACHE_SIZE:
            _robot_cache.popitem(last=False)
    return robot
