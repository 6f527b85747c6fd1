"""Scene edits as pure functions: (scene, what changed) → a new scene.

Each returns the very same scene object when the edit changes nothing, so the
app can skip a re-run (``new is old``). Obstacles are ``robots.geometry``
shapes; a pose from a transform gizmo is a position and a unit quaternion
(w, x, y, z) whose local z axis is the shape's (or the target's) axis.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from viser import transforms as vtf

import forcelets
import robots
from robots.geometry import quaternion_from_rotation, rotation_from_z

OBSTACLE_KINDS = ("cylinder", "sphere", "box")
_TOL = 1e-9


# ---- rotations (viser.transforms.SO3) ------------------------------------------------------

def axis_from_wxyz(wxyz) -> np.ndarray:
    """The local z axis of a pose quaternion (w, x, y, z), in the parent frame."""
    return vtf.SO3(np.asarray(wxyz, dtype=float)).normalize().as_matrix()[:, 2]


def wxyz_from_axis(axis) -> np.ndarray:
    """The unit quaternion (w ≥ 0) of the canonical frame whose z axis is ``axis`` (robots.geometry's convention)."""
    wxyz = vtf.SO3.from_matrix(rotation_from_z(np.asarray(axis, dtype=float))).normalize().wxyz
    return wxyz if wxyz[0] >= 0 else -wxyz


def obstacle_wxyz(obstacle) -> np.ndarray:
    """The unit quaternion (w ≥ 0) of the obstacle's frame (``rotation``; a sphere's: the identity)."""
    if isinstance(obstacle, robots.Sphere):
        return np.array([1.0, 0.0, 0.0, 0.0])
    wxyz = vtf.SO3.from_matrix(obstacle.rotation).normalize().wxyz
    return wxyz if wxyz[0] >= 0 else -wxyz


def _same(a, b) -> bool:
    return bool(np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=0.0, atol=_TOL))


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float).reshape(-1)
    n = float(np.linalg.norm(v))
    if v.shape != (3,) or not np.all(np.isfinite(v)) or n < 1e-9:
        raise ValueError(f"an axis must be a non-zero 3-vector, got {v.tolist()}")
    return v / n


# ---- target -------------------------------------------------------------------------------

def move_target(scene, position=None, axis=None):
    """The scene with the target at ``position`` and/or its object axis along ``axis``."""
    changes = {}
    if position is not None:
        p = np.asarray(position, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"the target position must be 3 finite numbers, got {p.tolist()}")
        if not _same(p, scene.target_position):
            changes["target_position"] = tuple(float(v) for v in p)
    if axis is not None:
        a = _unit(axis)
        if not _same(a, _unit(scene.target_axis)):
            changes["target_axis"] = tuple(float(v) for v in a)
    return dataclasses.replace(scene, **changes) if changes else scene


def set_duration(scene, duration_s: float):
    duration_s = float(duration_s)
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"the time limit must be positive, got {duration_s}")
    if abs(duration_s - float(scene.duration_s)) < _TOL:
        return scene
    return dataclasses.replace(scene, duration_s=duration_s)


# ---- obstacles ----------------------------------------------------------------------------

def default_obstacle(scene, kind: str):
    """A new obstacle of ``kind`` half way between the robot's start tool point and the target."""
    if kind not in OBSTACLE_KINDS:
        raise ValueError(f"obstacle kind must be one of {', '.join(OBSTACLE_KINDS)}, got {kind!r}")
    target = np.asarray(scene.target_position, dtype=float)
    try:
        tool, _ = scene.load_robot().tool_pose(np.asarray(scene.start, dtype=float))
    except Exception:  # noqa: BLE001 - a placement hint only
        tool = np.array([0.3, -0.6, 0.4])
    mid = 0.5 * (tool + target)
    if kind == "cylinder":
        return robots.Cylinder([mid[0], mid[1], 0.15], [0, 0, 1], 0.04, 0.3)
    if kind == "sphere":
        return robots.Sphere([mid[0], mid[1], max(mid[2], 0.1)], 0.06)
    return robots.Box([mid[0], mid[1], 0.1], [0.1, 0.1, 0.2])


def add_obstacle(scene, kind: str = "cylinder", obstacle=None):
    obstacle = default_obstacle(scene, kind) if obstacle is None else obstacle
    motions = scene.obstacle_motions + (None,) if scene.obstacle_motions else ()  # the new one stands still
    return dataclasses.replace(scene, obstacles=tuple(scene.obstacles) + (obstacle,), obstacle_motions=motions)


def remove_obstacle(scene, index: int):
    obstacles = list(scene.obstacles)
    if not 0 <= index < len(obstacles):
        raise IndexError(f"no obstacle {index} (the scene has {len(obstacles)})")
    del obstacles[index]
    motions = scene.obstacle_motions[:index] + scene.obstacle_motions[index + 1:]  # () stays ()
    return dataclasses.replace(scene, obstacles=tuple(obstacles), obstacle_motions=motions)


def _replace_obstacle(scene, index: int, new):
    obstacles = list(scene.obstacles)
    obstacles[index] = new
    return dataclasses.replace(scene, obstacles=tuple(obstacles))


def move_obstacle(scene, index: int, position=None, wxyz=None):
    """The scene with obstacle ``index`` moved to ``position`` and turned to the pose ``wxyz``: a box,
    or a shape with an orientation, turned whole (a frame other than its axis's shorthand becomes an
    ``orientation``: a box's turn about its axis is kept); a cylinder by its axis: its axis the pose's z."""
    old = scene.obstacles[index]
    changes = {}
    if position is not None:
        p = np.asarray(position, dtype=float).reshape(-1)
        if not _same(p, old.center):
            changes["center"] = p
    if wxyz is not None and hasattr(old, "axis"):
        R = vtf.SO3(np.asarray(wxyz, dtype=float)).normalize().as_matrix()
        if isinstance(old, robots.Box) or old.orientation is not None:
            if not _same(R, old.rotation):
                if old.orientation is None and _same(R, rotation_from_z(R[:, 2])):
                    changes["axis"] = R[:, 2]  # the axis's own frame: the shorthand stays
                else:
                    changes["orientation"], changes["axis"] = quaternion_from_rotation(R), None
        elif not _same(R[:, 2], old.axis):
            changes["axis"] = R[:, 2]
    if not changes:
        return scene
    return _replace_obstacle(scene, index, dataclasses.replace(old, **changes))


def set_obstacle_axis(scene, index: int, axis):
    """The scene with obstacle ``index`` along ``axis`` (the shorthand: its frame rotation_from_z's)."""
    old = scene.obstacles[index]
    if not hasattr(old, "axis"):
        raise ValueError(f"a {old.kind} has no axis")
    a = _unit(axis)
    if old.orientation is None and _same(a, old.axis):
        return scene
    return _replace_obstacle(scene, index, dataclasses.replace(old, axis=a, orientation=None))


def parse_quaternion(text: str) -> np.ndarray:
    """A typed orientation "x, y, z, w" (commas or spaces), normalised: the panel's input, not a scene file."""
    parts = [p for p in str(text).replace(",", " ").split() if p]
    try:
        q = np.array([float(p) for p in parts])
    except ValueError:
        q = np.zeros(0)
    if q.shape != (4,) or not np.all(np.isfinite(q)) or float(np.linalg.norm(q)) < 1e-9:
        raise ValueError(f"an orientation must be 4 numbers x, y, z, w (a quaternion, not zero), got {text!r}")
    return q / float(np.linalg.norm(q))


def format_quaternion(obstacle) -> str:
    """The obstacle's orientation as the panel shows it: x, y, z, w (of its frame, also when given by its axis)."""
    q = obstacle.orientation if obstacle.orientation is not None else quaternion_from_rotation(obstacle.rotation)
    return ", ".join(repr(float(v)) for v in q)


def set_obstacle_orientation(scene, index: int, orientation):
    """The scene with obstacle ``index`` (a cylinder or box) in the frame of the quaternion [x, y, z, w]."""
    old = scene.obstacles[index]
    if not hasattr(old, "axis"):
        raise ValueError(f"a {old.kind} has no orientation")
    q = np.asarray(orientation, dtype=float)
    if old.orientation is not None and np.array_equal(q, old.orientation):
        return scene
    return _replace_obstacle(scene, index, dataclasses.replace(old, axis=None, orientation=q))


def resize_obstacle(scene, index: int, **dims):
    """The scene with obstacle ``index`` resized: ``radius=``, ``length=`` or ``size=(x, y, z)`` (m)."""
    old = scene.obstacles[index]
    changes = {}
    for key, value in dims.items():
        if not hasattr(old, key):
            raise ValueError(f"a {old.kind} has no {key}")
        if not _same(value, getattr(old, key)):
            changes[key] = np.asarray(value, dtype=float) if np.ndim(value) else float(value)
    if not changes:
        return scene
    return _replace_obstacle(scene, index, dataclasses.replace(old, **changes))


# ---- gains and switches -------------------------------------------------------------------

def _with_exactly(scene, gains: forcelets.Gains):
    """The scene with exactly these gains (stored as overrides of the defaults)."""
    defaults = forcelets.Gains().flat()
    return scene.with_changes(gain_overrides={k: v for k, v in gains.flat().items() if v != defaults[k]})


def set_gain(scene, name: str, value: float):
    gains = scene.gains()
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"gain {name} must be finite, got {value}")
    if gains.flat()[name] == value:
        return scene
    return _with_exactly(scene, gains.replace(**{name: value}))


def set_all_gains(scene, gains: forcelets.Gains):
    if scene.gains().flat() == gains.flat():
        return scene
    return _with_exactly(scene, gains)


def set_switch(scene, name: str, value):
    """The scene with switch ``name`` (reaching, orientation, coupling, obstacles: bool; damping: one
    of ``forcelets.DAMPING_MODES``; joint_limits: one of ``forcelets.LIMIT_MODES``) set."""
    sw = scene.switches
    if not hasattr(sw, name):
        raise ValueError(f"unknown switch '{name}'")
    if getattr(sw, name) == value:
        return scene
    return dataclasses.replace(scene, switches=dataclasses.replace(sw, **{name: value}))


def obstacle_label(index: int, obstacle) -> str:
    return f"{index + 1}: {obstacle.kind}"
