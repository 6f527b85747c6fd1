"""The parts of a scene file ⇄ the engine's values: obstacles and their motions, switches, gains; and a
robot's own defaults, read as a scene's (its description's ``defaults``, docs/ROBOTS.md).

Each ``*_from_dict`` checks its mapping (errors name the key path, :mod:`scenes.validate`); each
``*_to_dict`` writes plain Python types that read back to the same value.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

import forcelets
import robots
from forcelets.motion import Motion
from robots.geometry import Box, Cylinder, Obstacle, Sphere
from scenes.robot_cache import load_robot
from scenes.validate import (
    MAX_DURATION_S,
    MAX_SIZE_M,
    MAX_SPEED_M_S,
    MAX_WAYPOINTS,
    SceneError,
    bounded_list,
    check_keys,
    direction,
    is_number,
    join_key,
    mapping,
    number,
    position,
    positive,
    quaternion,
    show,
    unit_axis,
    unknown_name,
    vector,
)

MOTION_KEYS = ("velocity", "waypoints")
SWITCH_MODES = {"damping": tuple(forcelets.DAMPING_MODES), "joint_limits": tuple(forcelets.LIMIT_MODES)}
SHAPE_KEYS = {
    "cylinder": {"required": ("center", "radius", "length"), "optional": ("axis", "orientation")},
    "sphere": {"required": ("center", "radius"), "optional": ()},
    "box": {"required": ("center", "size"), "optional": ("axis", "orientation")},
}
VERTICAL = (0.0, 0.0, 1.0)


def motion_from_dict(data: Any, key: str = "motion", velocity_allowed: bool = True) -> Motion:
    """A motion from its scene-file mapping: ``{velocity: [vx, vy, vz]}`` (m/s, from t = 0) or
    ``{waypoints: [[t, x, y, z], ...]}`` (s, m; times ascending from 0, the last point held)."""
    data = mapping(key, data, "velocity or waypoints")
    allowed = MOTION_KEYS if velocity_allowed else ("waypoints",)
    for k in data:
        if k == "velocity" and not velocity_allowed:
            raise SceneError("the target moves by waypoints only", join_key(key, k))
    check_keys(key, data, allowed)
    if len(data) != 1:
        raise SceneError(f"must give one of {' or '.join(allowed)}", key)
    if "velocity" in data:
        v = vector(f"{key}.velocity", data["velocity"], 3, "numbers (vx, vy, vz in m/s)")
        speed = math.sqrt(sum(x * x for x in v))
        if speed > MAX_SPEED_M_S:
            raise SceneError(f"must be at most {MAX_SPEED_M_S:g} m/s fast, got {speed:.3g} m/s", f"{key}.velocity")
        return Motion(velocity_m_s=np.array(v))
    rows = bounded_list(data["waypoints"], f"{key}.waypoints", "a list of waypoints [t, x, y, z] (s, m)",
                         MAX_WAYPOINTS, "waypoints")
    if not rows:
        raise SceneError("must hold at least one waypoint [t, x, y, z]", f"{key}.waypoints")
    times, points = [], []
    for i, row in enumerate(rows):
        k = f"{key}.waypoints[{i}]"
        t, *p = vector(k, row, 4, "numbers (t in s, x, y, z in m)")
        position(k + "[1:]", p)
        if i == 0 and t != 0.0:
            raise SceneError(f"the first waypoint's time must be 0, got {show(t)}", f"{k}[0]")
        if i > 0 and t <= times[-1]:
            raise SceneError(f"times must ascend: {show(t)} s is not after {show(times[-1])} s", f"{k}[0]")
        if t > MAX_DURATION_S:
            raise SceneError(f"must be at most {MAX_DURATION_S:g} s, got {show(t)}", f"{k}[0]")
        times.append(t)
        points.append(p)
    return Motion(times_s=np.array(times), points_m=np.array(points))


def motion_to_dict(motion: Motion) -> dict:
    """The scene-file mapping of a motion (plain Python floats)."""
    if motion.velocity_m_s is not None:
        return {"velocity": [float(x) for x in motion.velocity_m_s]}
    return {"waypoints": [[float(t), *(float(x) for x in p)] for t, p in zip(motion.times_s, motion.points_m)]}


def obstacle_and_motion_from_dict(data: Any, key: str = "obstacle") -> tuple[Obstacle, Motion | None]:
    """An obstacle and its motion (None: it stands still) from its scene-file mapping. With
    ``motion: {waypoints: ...}`` the ``center`` is omitted: the first waypoint is the centre at t = 0."""
    data = mapping(key, data, "an obstacle with a shape")
    if "motion" not in data:
        return obstacle_from_dict(data, key), None
    motion = motion_from_dict(data["motion"], f"{key}.motion")
    rest = {k: v for k, v in data.items() if k != "motion"}
    if motion.velocity_m_s is None:
        if "center" in rest:
            raise SceneError("must be omitted when the obstacle moves by waypoints (the first waypoint is "
                             "its centre at t = 0)", f"{key}.center")
        rest["center"] = [float(x) for x in motion.points_m[0]]
    return obstacle_from_dict(rest, key), motion


def obstacle_from_dict(data: Any, key: str = "obstacle") -> Obstacle:
    """An obstacle from its scene-file mapping, e.g. ``{shape: sphere, center: [...], radius: 0.05}``."""
    data = mapping(key, data, "an obstacle with a shape")
    if "shape" not in data:
        raise SceneError("required key missing (one of " + ", ".join(SHAPE_KEYS) + ")", f"{key}.shape")
    shape = data["shape"]
    if shape not in SHAPE_KEYS:
        raise SceneError(f"must be one of {', '.join(SHAPE_KEYS)}, got {show(shape)}", f"{key}.shape")
    spec = SHAPE_KEYS[shape]
    check_keys(key, data, ("shape", *spec["required"], *spec["optional"], "motion"), spec["required"])
    if "motion" in data:
        raise SceneError("a moving obstacle is read by obstacle_and_motion_from_dict", f"{key}.motion")
    center = position(f"{key}.center", data["center"])
    if shape == "sphere":
        return Sphere(center, positive(f"{key}.radius", data["radius"], "m", MAX_SIZE_M))
    if "orientation" in data:
        if "axis" in data:
            raise SceneError("give axis or orientation, not both (axis is the shorthand of an orientation "
                             "whose z axis it is)", f"{key}.orientation")
        axis, orientation = None, quaternion(f"{key}.orientation", data["orientation"])
    else:
        axis, orientation = unit_axis(direction(f"{key}.axis", data.get("axis", VERTICAL))), None
    if shape == "cylinder":
        return Cylinder(center, axis, positive(f"{key}.radius", data["radius"], "m", MAX_SIZE_M),
                        positive(f"{key}.length", data["length"], "m", MAX_SIZE_M), orientation=orientation)
    size = vector(f"{key}.size", data["size"], 3, "positive numbers (edge lengths in m)")
    for i, x in enumerate(size):
        positive(f"{key}.size[{i}]", x, "m", MAX_SIZE_M)
    return Box(center, size, axis, orientation=orientation)


def _pose_to_dict(obstacle: Cylinder | Box) -> dict:
    """``orientation`` when the obstacle was given one, else ``axis``."""
    if obstacle.orientation is not None:
        return {"orientation": [float(x) for x in obstacle.orientation]}
    return {"axis": [float(x) for x in obstacle.axis]}


def obstacle_to_dict(obstacle: Obstacle) -> dict:
    """The scene-file mapping of an obstacle (plain Python floats)."""
    center = [float(x) for x in obstacle.center]
    if isinstance(obstacle, Cylinder):
        return {"shape": "cylinder", "center": center, **_pose_to_dict(obstacle),
                "radius": float(obstacle.radius), "length": float(obstacle.length)}
    if isinstance(obstacle, Sphere):
        return {"shape": "sphere", "center": center, "radius": float(obstacle.radius)}
    if isinstance(obstacle, Box):
        return {"shape": "box", "center": center, "size": [float(x) for x in obstacle.size],
                **_pose_to_dict(obstacle)}
    raise SceneError(f"unsupported obstacle type {type(obstacle).__name__}", "obstacles")


# ---------------------------------------------------------------------------- switches and gains


def switches_from_dict(data: Any, key: str = "forcelets") -> forcelets.Switches:
    """forcelets.Switches from a mapping of some of its fields (flags true/false, modes as strings)."""
    data = mapping(key, data, "which forcelets act")
    fields = {f.name: f for f in dataclasses.fields(forcelets.Switches)}
    check_keys(key, data, fields)
    values: dict[str, Any] = {}
    for name, value in data.items():
        default = fields[name].default
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise SceneError(f"must be true or false, got {show(value)}", f"{key}.{name}")
        elif is_number(default):
            value = number(f"{key}.{name}", value)
        else:
            modes = SWITCH_MODES.get(name)
            if not isinstance(value, str) or (modes is not None and value not in modes):
                allowed = f"one of {', '.join(modes)}" if modes is not None else "a string"
                raise SceneError(f"must be {allowed}, got {show(value)}", f"{key}.{name}")
            try:  # the modes Switches itself checks (more may be added there)
                forcelets.Switches(**{name: value})
            except ValueError as exc:
                problem = str(exc).removeprefix(f"{name} ")
                raise SceneError(problem, f"{key}.{name}") from None
        values[name] = value
    return forcelets.Switches(**values)


def robot_defaults(robot: robots.Robot) -> tuple[dict[str, Any], dict[str, float]]:
    """A robot's own default switches (a mapping, as a scene's ``forcelets``) and gains (as its
    ``gains``), from its description's ``defaults`` (docs/ROBOTS.md), checked against the engine's
    names; an error names the robot and the key. Empty for a robot without defaults (CoRA)."""
    if not robot.default_switches and not robot.default_gains:
        return {}, {}
    try:
        switches_from_dict(robot.default_switches, "defaults.forcelets")
        gains = gains_from_dict(robot.default_gains, "defaults.gains")
    except SceneError as exc:
        raise SceneError(f"the description of robot '{robot.name}': {exc}", "robot") from None
    return dict(robot.default_switches), gains


def default_switches(robot_ref: str) -> forcelets.Switches:
    """The switches a scene of this robot has when it names none: the robot's defaults over the engine's."""
    return switches_from_dict(robot_defaults(load_robot(robot_ref))[0])


def gains_from_dict(data: Any, key: str = "gains") -> dict[str, float]:
    data = mapping(key, data, "gain name: value")
    names = forcelets.Gains.names()
    out = {}
    for name, value in data.items():
        if not isinstance(name, str):
            raise SceneError(f"keys must be strings, got {show(name)}", key)
        if name not in names:
            raise SceneError(unknown_name(name, names, "gain") + " (the names are forcelets.Gains.names())",
                             f"{key}.{name}")
        out[name] = number(f"{key}.{name}", value)
    return out

