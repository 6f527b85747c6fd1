"""A scene: the robot, its start, the target, the obstacles, the switches and gains, the time limit.

:class:`Scene` is a frozen dataclass; building one validates it (every problem raises
:class:`SceneError`, whose message names the scene file's key path, e.g.
``obstacles[1].radius: must be a positive number, got -0.1``). :func:`from_dict` reads the
mapping of a scene file (see ``scenes/bundled/default.yaml``), :meth:`Scene.to_dict` writes it
back. Key paths in messages are the file's keys (``target.position``, ``duration``, ``dt``), not
the field names.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import numbers
import os
import threading
from collections import OrderedDict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import forcelets
import robots
from forcelets.motion import Motion
from robots.geometry import Box, Cylinder, Obstacle, Sphere

__all__ = ["MAX_DURATION_S", "MAX_STEPS", "Scene", "SceneError", "from_dict", "load_robot"]

MAX_DURATION_S = 3600.0  # s, the longest time limit a scene may ask for
MAX_STEPS = 200_000  # integration steps (duration / dt): bounds the trajectory's memory
MAX_COORDINATE_M = 100.0  # m, |coordinate| of any position: a sanity bound, not a workspace
MAX_SIZE_M = 100.0  # m, the largest radius, length or edge
MAX_OBSTACLES = 100
MAX_INTERMEDIATE_GOALS = 16
MAX_TEXT_CHARS = 10_000  # name and description
MAX_WAYPOINTS = 256  # per motion
MAX_SPEED_M_S = 10.0  # |velocity| of a moving obstacle: a sanity bound

TOP_KEYS = ("name", "description", "robot", "start", "start_velocity", "target", "obstacles",
            "intermediate_goals", "forcelets", "gains", "duration", "dt")
REQUIRED_KEYS = ("robot", "start", "target")
TARGET_KEYS = ("position", "axis", "motion")
MOTION_KEYS = ("velocity", "waypoints")
SWITCH_MODES = {"damping": tuple(forcelets.DAMPING_MODES), "joint_limits": tuple(forcelets.LIMIT_MODES)}
SHAPE_KEYS = {
    "cylinder": {"required": ("center", "radius", "length"), "optional": ("axis",)},
    "sphere": {"required": ("center", "radius"), "optional": ()},
    "box": {"required": ("center", "size"), "optional": ("axis",)},
}
VERTICAL = (0.0, 0.0, 1.0)
ROBOT_FILE_SUFFIXES = (".urdf", ".yaml", ".yml")  # what robots.load reads as a path


class SceneError(ValueError):
    """A scene that cannot be used. ``key`` is the offending key path ("" for the whole file),
    ``problem`` what is wrong with it, ``source`` the file (or "" when read from text)."""

    def __init__(self, problem: str, key: str = "", source: str = ""):
        self.problem = problem
        self.key = key
        self.source = source
        parts = [p for p in (source, key) if p]
        super().__init__(": ".join([*parts, problem]))

    def __reduce__(self):
        return (SceneError, (self.problem, self.key, self.source))

    def with_source(self, source: str) -> SceneError:
        return SceneError(self.problem, self.key, source)


# ---------------------------------------------------------------------------- values


def _show(value: Any, limit: int = 60) -> str:
    """A value as a scene file would spell it, shortened."""
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        text = json.dumps(value, ensure_ascii=False)
    elif isinstance(value, Mapping):
        text = "a mapping"
    elif isinstance(value, (list, tuple)):
        text = f"a list of {len(value)} values" if len(value) > 8 else \
            "[" + ", ".join(_show(v, 20) for v in value) + "]"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _number(key: str, value: Any) -> float:
    if not _is_number(value):
        raise SceneError(f"must be a number, got {_show(value)}", key)
    try:
        x = float(value)
    except OverflowError:
        x = math.inf
    if not math.isfinite(x):
        raise SceneError(f"must be a finite number, got {_show(value)}", key)
    return x


def _positive(key: str, value: Any, unit: str, limit: float) -> float:
    x = _number(key, value)
    if x <= 0.0:
        raise SceneError(f"must be a positive number, got {_show(value)}", key)
    if x > limit:
        raise SceneError(f"must be at most {limit:g} {unit}, got {_show(value)}", key)
    return x


def _vector(key: str, value: Any, length: int | None, what: str = "numbers") -> tuple[float, ...]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        want = f"a list of {length} {what}" if length is not None else f"a list of {what}"
        raise SceneError(f"must be {want}, got {_show(value)}", key)
    if length is not None and len(value) != length:
        raise SceneError(f"must be a list of {length} {what}, got {len(value)} values", key)
    return tuple(_number(f"{key}[{i}]", v) for i, v in enumerate(value))


def _position(key: str, value: Any) -> tuple[float, float, float]:
    p = _vector(key, value, 3, "numbers (x, y, z in m)")
    for i, x in enumerate(p):
        if abs(x) > MAX_COORDINATE_M:
            raise SceneError(f"must be within ±{MAX_COORDINATE_M:g} m, got {_show(x)}", f"{key}[{i}]")
    return p  # type: ignore[return-value]


def _axis(key: str, value: Any) -> tuple[float, float, float]:
    a = _vector(key, value, 3, "numbers (a direction)")
    norm = math.sqrt(sum(x * x for x in a))
    if norm < 1e-9 or not math.isfinite(norm):
        raise SceneError(f"must be a non-zero direction, got {_show(list(a))}", key)
    return a  # type: ignore[return-value]


def unit_axis(a: Iterable[float]) -> tuple[float, float, float]:
    """``a`` scaled to unit length, nudged by an ulp or two where needed so that its norm is
    exactly 1.0: normalising it again (as robots.geometry does) leaves it unchanged, so a scene
    saved and loaded again keeps its obstacle axes bit for bit."""
    v = np.asarray(tuple(a), dtype=float)
    v = v / float(np.linalg.norm(v))
    big = int(np.argmax(np.abs(v)))
    for _ in range(8):
        norm = float(np.linalg.norm(v))
        if norm == 1.0:
            break
        v[big] = np.nextafter(v[big], 0.0 if norm > 1.0 else math.copysign(2.0, v[big]))
    return tuple(float(x) for x in v)  # type: ignore[return-value]


def _string(key: str, value: Any) -> str:
    if not isinstance(value, str):
        raise SceneError(f"must be a string, got {_show(value)}", key)
    if len(value) > MAX_TEXT_CHARS:
        raise SceneError(f"must be at most {MAX_TEXT_CHARS} characters, got {len(value)}", key)
    return value


def _mapping(key: str, value: Any, what: str) -> Mapping:
    if not isinstance(value, Mapping):
        raise SceneError(f"must be a mapping ({what}), got {_show(value)}", key)
    return value


def _check_keys(prefix: str, data: Mapping, allowed: Iterable[str], required: Iterable[str] = (),
                kind: str = "key") -> None:
    allowed = tuple(allowed)
    for k in data:
        if not isinstance(k, str):
            raise SceneError(f"keys must be strings, got {_show(k)}", prefix)
        if k not in allowed:
            raise SceneError(_unknown(k, allowed, kind), _join(prefix, k))
    for k in required:
        if k not in data:
            raise SceneError("required key missing", _join(prefix, k))


def _unknown(name: str, allowed: Iterable[str], kind: str = "key") -> str:
    allowed = list(allowed)
    close = difflib.get_close_matches(name, allowed, n=1, cutoff=0.6)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    listing = f" (allowed: {', '.join(allowed)})" if len(allowed) <= 12 else ""
    return f"unknown {kind}{hint}{listing}"


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


# ---------------------------------------------------------------------------- obstacles


def motion_from_dict(data: Any, key: str = "motion", velocity_allowed: bool = True) -> Motion:
    """A motion from its scene-file mapping: ``{velocity: [vx, vy, vz]}`` (m/s, from t = 0) or
    ``{waypoints: [[t, x, y, z], ...]}`` (s, m; times ascending from 0, the last point held)."""
    data = _mapping(key, data, "velocity or waypoints")
    allowed = MOTION_KEYS if velocity_allowed else ("waypoints",)
    for k in data:
        if k == "velocity" and not velocity_allowed:
            raise SceneError("the target moves by waypoints only", _join(key, k))
    _check_keys(key, data, allowed)
    if len(data) != 1:
        raise SceneError(f"must give one of {' or '.join(allowed)}", key)
    if "velocity" in data:
        v = _vector(f"{key}.velocity", data["velocity"], 3, "numbers (vx, vy, vz in m/s)")
        speed = math.sqrt(sum(x * x for x in v))
        if speed > MAX_SPEED_M_S:
            raise SceneError(f"must be at most {MAX_SPEED_M_S:g} m/s fast, got {speed:.3g} m/s", f"{key}.velocity")
        return Motion(velocity_m_s=np.array(v))
    rows = _bounded_list(data["waypoints"], f"{key}.waypoints", "a list of waypoints [t, x, y, z] (s, m)",
                         MAX_WAYPOINTS, "waypoints")
    if not rows:
        raise SceneError("must hold at least one waypoint [t, x, y, z]", f"{key}.waypoints")
    times, points = [], []
    for i, row in enumerate(rows):
        k = f"{key}.waypoints[{i}]"
        t, *p = _vector(k, row, 4, "numbers (t in s, x, y, z in m)")
        _position(k + "[1:]", p)
        if i == 0 and t != 0.0:
            raise SceneError(f"the first waypoint's time must be 0, got {_show(t)}", f"{k}[0]")
        if i > 0 and t <= times[-1]:
            raise SceneError(f"times must ascend: {_show(t)} s is not after {_show(times[-1])} s", f"{k}[0]")
        if t > MAX_DURATION_S:
            raise SceneError(f"must be at most {MAX_DURATION_S:g} s, got {_show(t)}", f"{k}[0]")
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
    data = _mapping(key, data, "an obstacle with a shape")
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
    data = _mapping(key, data, "an obstacle with a shape")
    if "shape" not in data:
        raise SceneError("required key missing (one of " + ", ".join(SHAPE_KEYS) + ")", f"{key}.shape")
    shape = data["shape"]
    if shape not in SHAPE_KEYS:
        raise SceneError(f"must be one of {', '.join(SHAPE_KEYS)}, got {_show(shape)}", f"{key}.shape")
    spec = SHAPE_KEYS[shape]
    _check_keys(key, data, ("shape", *spec["required"], *spec["optional"], "motion"), spec["required"])
    if "motion" in data:
        raise SceneError("a moving obstacle is read by obstacle_and_motion_from_dict", f"{key}.motion")
    center = _position(f"{key}.center", data["center"])
    if shape == "sphere":
        return Sphere(center, _positive(f"{key}.radius", data["radius"], "m", MAX_SIZE_M))
    axis = unit_axis(_axis(f"{key}.axis", data.get("axis", VERTICAL)))
    if shape == "cylinder":
        return Cylinder(center, axis, _positive(f"{key}.radius", data["radius"], "m", MAX_SIZE_M),
                        _positive(f"{key}.length", data["length"], "m", MAX_SIZE_M))
    size = _vector(f"{key}.size", data["size"], 3, "positive numbers (edge lengths in m)")
    for i, x in enumerate(size):
        _positive(f"{key}.size[{i}]", x, "m", MAX_SIZE_M)
    return Box(center, size, axis)


def obstacle_to_dict(obstacle: Obstacle) -> dict:
    """The scene-file mapping of an obstacle (plain Python floats)."""
    center = [float(x) for x in obstacle.center]
    if isinstance(obstacle, Cylinder):
        return {"shape": "cylinder", "center": center, "axis": [float(x) for x in obstacle.axis],
                "radius": float(obstacle.radius), "length": float(obstacle.length)}
    if isinstance(obstacle, Sphere):
        return {"shape": "sphere", "center": center, "radius": float(obstacle.radius)}
    if isinstance(obstacle, Box):
        return {"shape": "box", "center": center, "size": [float(x) for x in obstacle.size],
                "axis": [float(x) for x in obstacle.axis]}
    raise SceneError(f"unsupported obstacle type {type(obstacle).__name__}", "obstacles")


# ---------------------------------------------------------------------------- switches and gains


def switches_from_dict(data: Any, key: str = "forcelets") -> forcelets.Switches:
    """forcelets.Switches from a mapping of some of its fields (flags true/false, modes as strings)."""
    data = _mapping(key, data, "which forcelets act")
    fields = {f.name: f for f in dataclasses.fields(forcelets.Switches)}
    _check_keys(key, data, fields)
    values: dict[str, Any] = {}
    for name, value in data.items():
        default = fields[name].default
        if isinstance(default, bool):
            if not isinstance(value, bool):
                raise SceneError(f"must be true or false, got {_show(value)}", f"{key}.{name}")
        elif _is_number(default):
            value = _number(f"{key}.{name}", value)
        else:
            modes = SWITCH_MODES.get(name)
            if not isinstance(value, str) or (modes is not None and value not in modes):
                allowed = f"one of {', '.join(modes)}" if modes is not None else "a string"
                raise SceneError(f"must be {allowed}, got {_show(value)}", f"{key}.{name}")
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
    data = _mapping(key, data, "gain name: value")
    names = forcelets.Gains.names()
    out = {}
    for name, value in data.items():
        if not isinstance(name, str):
            raise SceneError(f"keys must be strings, got {_show(name)}", key)
        if name not in names:
            raise SceneError(_unknown(name, names, "gain") + " (the names are forcelets.Gains.names())",
                             f"{key}.{name}")
        out[name] = _number(f"{key}.{name}", value)
    return out


class _ReadOnlyDict(dict):
    """A dict that refuses changes (the gain overrides of a frozen Scene); pickles as a dict."""

    def _read_only(self, *args, **kwargs):
        raise TypeError("a scene's gains are read-only: use Scene.with_gains(...)")

    __setitem__ = __delitem__ = __ior__ = clear = pop = popitem = setdefault = update = _read_only

    def __reduce__(self):
        return (_ReadOnlyDict, (dict(self),))

    def __deepcopy__(self, memo):
        return self

    def __copy__(self):
        return self


# ---------------------------------------------------------------------------- the scene


def _bounded_list(value: Any, key: str, what: str, maximum: int, plural: str) -> list:
    """``value`` as a list (an array's rows too), refused when it is not a list or has more than
    ``maximum`` items: the error names ``key``."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (Mapping, str)) or not isinstance(value, Iterable):
        raise SceneError(f"must be {what}, got {_show(value)}", key)
    value = list(value)
    if len(value) > maximum:
        raise SceneError(f"at most {maximum} {plural} are allowed, got {len(value)}", key)
    return value


@dataclass(frozen=True, eq=False)
class Scene:
    """One movement task, as a scene file describes it. Construction validates (SceneError).

    ``robot`` is a bundled name (``"cora"``) or a URDF / robot-description path; a relative path
    resolves against ``base_dir`` (the scene file's folder; the working directory when None).
    ``gain_overrides`` holds only the gains the scene sets; :meth:`gains` applies them to the
    defaults. Obstacle axes are kept as unit vectors.
    """

    robot: str
    start: tuple[float, ...]  # rad, one per joint
    target_position: tuple[float, float, float]  # m, world frame
    target_axis: tuple[float, float, float] = VERTICAL  # object axis (any length, not zero)
    obstacles: tuple[Obstacle, ...] = ()
    # which forcelets act: a Switches, or a mapping of some switches over the robot's defaults (its
    # description's ``defaults.forcelets``, docs/ROBOTS.md), or None: the robot's defaults
    switches: forcelets.Switches | Mapping[str, Any] | None = None
    gain_overrides: Mapping[str, float] = field(default_factory=dict)
    duration_s: float = 60.0
    dt_s: float = 0.025
    start_velocity: tuple[float, ...] | None = None  # rad/s; None: at rest
    # the user's intermediate goals of the tool point (m, world), used when
    # switches.intermediate_goals is on (the planner then leaves them alone; forcelets/planning/detour.py)
    intermediate_goals: tuple[tuple[float, float, float], ...] = ()
    name: str = ""
    description: str = ""
    base_dir: Path | None = None  # resolves a relative robot path; not part of equality
    # beyond the paper (forcelets/motion.py): one Motion or None per obstacle (or (): none moves), an
    # obstacle with waypoints has its first point as its centre; the target's waypoints (its position
    # is the first point)
    obstacle_motions: tuple[Motion | None, ...] = ()
    target_motion: Motion | None = None

    def __post_init__(self) -> None:
        put = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731
        put("name", _string("name", self.name))
        put("description", _string("description", self.description))
        if not isinstance(self.robot, (str, Path)) or not str(self.robot).strip():
            raise SceneError(f"must be a robot name or a URDF path, got {_show(self.robot)}", "robot")
        put("robot", str(self.robot))
        put("base_dir", None if self.base_dir is None else Path(self.base_dir))
        put("start", _vector("start", self.start, None, "joint angles in rad"))
        put("target_position", _position("target.position", self.target_position))
        put("target_axis", _axis("target.axis", self.target_axis))
        obstacles = _bounded_list(self.obstacles, "obstacles", "a list of obstacles", MAX_OBSTACLES, "obstacles")
        self._put_obstacles(obstacles)
        self._put_target_motion()
        goals = _bounded_list(self.intermediate_goals, "intermediate_goals", "a list of points [x, y, z] (m)",
                              MAX_INTERMEDIATE_GOALS, "intermediate goals")
        put("intermediate_goals", tuple(_position(f"intermediate_goals[{i}]", g) for i, g in enumerate(goals)))
        given = None  # the switches the scene names, over its robot's defaults (merged below)
        if self.switches is not None and not isinstance(self.switches, forcelets.Switches):
            given = dict(_mapping("forcelets", self.switches, "which forcelets act"))
            switches_from_dict(given)  # its own errors, named as the scene's, before the robot's
        put("gain_overrides", _ReadOnlyDict(gains_from_dict(self.gain_overrides)))
        duration = _positive("duration", self.duration_s, "s", MAX_DURATION_S)
        dt = _number("dt", self.dt_s)
        if dt <= 0.0:
            raise SceneError(f"must be a positive number, got {_show(self.dt_s)}", "dt")
        if dt > duration:
            raise SceneError(f"must not exceed the duration ({duration:g} s), got {_show(self.dt_s)}", "dt")
        steps = duration / dt
        if steps > MAX_STEPS:
            raise SceneError(f"{dt:g} s over {duration:g} s makes {steps:.3g} steps; "
                             f"at most {MAX_STEPS} are allowed", "dt")
        put("duration_s", duration)
        put("dt_s", dt)
        if self.start_velocity is not None:
            put("start_velocity", _vector("start_velocity", self.start_velocity, None, "joint rates in rad/s"))
        robot = self._check_robot()
        if not isinstance(self.switches, forcelets.Switches):
            put("switches", switches_from_dict({**robot_defaults(robot)[0], **(given or {})}))

    def _put_obstacles(self, obstacles: list) -> None:
        """Shapes rebuilt from their mapping (the same checks and unit axes for every source), with
        their motions: from a mapping's ``motion``, or ``obstacle_motions`` (one per obstacle)."""
        given = _bounded_list(self.obstacle_motions, "obstacle_motions", "a list of motions (or null), one per "
                              "obstacle", MAX_OBSTACLES, "motions")
        if given and len(given) != len(obstacles):
            raise SceneError(f"must hold one motion (or null) per obstacle ({len(obstacles)}), got {len(given)}",
                             "obstacle_motions")
        shapes, motions = [], []
        for i, o in enumerate(obstacles):
            key = f"obstacles[{i}]"
            if isinstance(o, Mapping):
                shape, motion = obstacle_and_motion_from_dict(o, key)
            else:
                shape, motion = obstacle_from_dict(obstacle_to_dict(o), key), None
            if motion is None and given and given[i] is not None:
                if not isinstance(given[i], Motion):
                    raise SceneError(f"must be a motion or null, got {_show(given[i])}", f"obstacle_motions[{i}]")
                motion = motion_from_dict(motion_to_dict(given[i]), f"{key}.motion")
                if motion.velocity_m_s is None and np.any(motion.points_m[0] != shape.center):
                    # a shape whose centre is not its path's first point (a drag of it): the path moves with it
                    motion = Motion(times_s=motion.times_s, points_m=motion.points_m - motion.points_m[0] + shape.center)
            shapes.append(shape)
            motions.append(motion)
        object.__setattr__(self, "obstacles", tuple(shapes))
        object.__setattr__(self, "obstacle_motions", tuple(motions) if any(m is not None for m in motions) else ())

    def _put_target_motion(self) -> None:
        motion = self.target_motion
        if motion is None:
            return
        if isinstance(motion, Mapping):
            motion = motion_from_dict(motion, "target.motion", velocity_allowed=False)
        elif not isinstance(motion, Motion):
            raise SceneError(f"must be waypoints, got {_show(motion)}", "target.motion")
        else:
            motion = motion_from_dict(motion_to_dict(motion), "target.motion", velocity_allowed=False)
        if np.any(motion.points_m[0] != np.array(self.target_position)):  # the path moves with the target
            motion = Motion(times_s=motion.times_s,
                            points_m=motion.points_m - motion.points_m[0] + np.array(self.target_position))
        object.__setattr__(self, "target_motion", motion)

    @property
    def moving(self) -> bool:
        """An obstacle or the target moves (forcelets/motion.py)."""
        return bool(self.obstacle_motions) or self.target_motion is not None

    def _check_robot(self) -> robots.Robot:
        try:
            robot = load_robot(self.robot_ref)
        except robots.RobotError as exc:
            raise SceneError(str(exc), "robot") from None
        n = robot.n_joints
        if len(self.start) != n:
            raise SceneError(f"must be a list of {n} joint angles (rad) for robot '{self.robot}', "
                             f"got {len(self.start)} values", "start")
        for j, (q, lo, hi) in enumerate(zip(self.start, robot.lower_rad, robot.upper_rad)):
            if not lo <= q <= hi:
                raise SceneError(f"{q!r} rad is outside the limits of joint '{robot.joint_names[j]}' "
                                 f"[{lo:.4f}, {hi:.4f}] rad", f"start[{j}]")
        if self.start_velocity is not None and len(self.start_velocity) != n:
            raise SceneError(f"must be a list of {n} joint rates (rad/s), got {len(self.start_velocity)} values",
                             "start_velocity")
        return robot

    # -- what the engine needs

    @property
    def robot_ref(self) -> str:
        """What :func:`robots.load` is given: the bundled name, or the resolved path."""
        if self.robot in robots.BUNDLED or Path(self.robot).suffix.lower() not in ROBOT_FILE_SUFFIXES:
            return self.robot  # a name (robots.load says when it does not know it)
        path = Path(self.robot).expanduser()
        if not path.is_absolute() and self.base_dir is not None:
            path = self.base_dir / path
        return str(path.resolve())

    def gains(self) -> forcelets.Gains:
        """The engine's default gains, then the robot's own defaults (docs/ROBOTS.md), then this
        scene's overrides."""
        _, robot_gains = robot_defaults(self.load_robot())
        return forcelets.Gains().replace(**{**robot_gains, **self.gain_overrides})

    def task(self) -> forcelets.Task:
        """The engine's task; the scene's intermediate goals are in it only when the switch is on."""
        goals = self.intermediate_goals if self.switches.intermediate_goals else ()
        return forcelets.Task(target_position=np.array(self.target_position),
                              target_axis=np.array(self.target_axis), obstacles=self.obstacles,
                              intermediate_goals=np.array(goals, dtype=float).reshape(-1, 3),
                              obstacle_motions=self.obstacle_motions, target_motion=self.target_motion)

    def load_robot(self) -> robots.Robot:
        """The scene's robot (cached per thread; see :func:`load_robot`)."""
        return load_robot(self.robot_ref)

    # -- changes

    def with_changes(self, **changes: Any) -> Scene:
        """A validated copy with fields replaced, e.g. ``scene.with_changes(target_position=(0.6, 0.1, 0.2))``."""
        return dataclasses.replace(self, **changes)

    def with_gains(self, **gains: float | None) -> Scene:
        """A copy with these gain overrides added or changed; ``None`` removes one (back to its default)."""
        merged = dict(self.gain_overrides)
        for name, value in gains.items():
            if value is None:
                merged.pop(name, None)
            else:
                merged[name] = value
        return dataclasses.replace(self, gain_overrides=merged)

    # -- as data

    def to_dict(self) -> dict:
        """The scene-file mapping (plain Python types, floats exact)."""
        out: dict[str, Any] = {}
        if self.name:
            out["name"] = self.name
        if self.description:
            out["description"] = self.description
        out["robot"] = self.robot
        out["start"] = list(self.start)
        if self.start_velocity is not None:
            out["start_velocity"] = list(self.start_velocity)
        out["target"] = {"position": list(self.target_position), "axis": list(self.target_axis)}
        if self.target_motion is not None:  # the first waypoint is the position
            del out["target"]["position"]
            out["target"]["motion"] = motion_to_dict(self.target_motion)
        out["obstacles"] = [obstacle_to_dict(o) for o in self.obstacles]
        for o, motion in zip(out["obstacles"], self.obstacle_motions):
            if motion is not None:
                if motion.velocity_m_s is None:  # the first waypoint is the centre
                    del o["center"]
                o["motion"] = motion_to_dict(motion)
        if self.intermediate_goals:
            out["intermediate_goals"] = [list(g) for g in self.intermediate_goals]
        switches = self.switches.as_dict()
        for name in robot_defaults(self.load_robot())[0]:  # a switch the robot sets is written even where
            switches.setdefault(name, getattr(self.switches, name))  # as_dict leaves it out: read back, it holds
        out["forcelets"] = switches
        out["gains"] = dict(self.gain_overrides)
        out["duration"] = self.duration_s
        out["dt"] = self.dt_s
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scene):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(json.dumps(self.to_dict(), sort_keys=True))


def from_dict(data: Any, base_dir: str | Path | None = None) -> Scene:
    """A Scene from a scene file's mapping; ``base_dir`` resolves a relative robot path."""
    if data is None:
        raise SceneError("the scene is empty; it needs at least robot, start and target")
    if not isinstance(data, Mapping):
        raise SceneError(f"a scene must be a mapping of keys (robot, start, target, ...), got {_show(data)}")
    _check_keys("", data, TOP_KEYS, REQUIRED_KEYS)
    target = _mapping("target", data["target"], "position and axis")
    _check_keys("target", target, TARGET_KEYS, () if "motion" in target else ("position",))
    target_motion = None
    if "motion" in target:
        target_motion = motion_from_dict(target["motion"], "target.motion", velocity_allowed=False)
        if "position" in target:
            raise SceneError("must be omitted when the target moves by waypoints (the first waypoint is its "
                             "position at t = 0)", "target.position")
    obstacles = data.get("obstacles") if data.get("obstacles") is not None else []
    if not isinstance(obstacles, list):
        raise SceneError(f"must be a list of obstacles, got {_show(obstacles)}", "obstacles")
    for i, o in enumerate(obstacles):
        _mapping(f"obstacles[{i}]", o, "an obstacle with a shape")
    kwargs: dict[str, Any] = dict(
        robot=data["robot"],
        start=data["start"],
        target_position=target["position"] if target_motion is None else target_motion.points_m[0].tolist(),
        target_motion=target_motion,
        target_axis=target.get("axis", VERTICAL),
        obstacles=obstacles,
        switches=_switches_given(data.get("forcelets")),
        gain_overrides=_or_empty(data.get("gains")),
        base_dir=None if base_dir is None else Path(base_dir),
    )
    for file_key, field_name in (("duration", "duration_s"), ("dt", "dt_s"), ("start_velocity", "start_velocity"),
                                 ("name", "name"), ("description", "description")):
        if file_key in data:
            kwargs[field_name] = data[file_key]
    if data.get("intermediate_goals") is not None:  # an empty section reads as null: no goals
        kwargs["intermediate_goals"] = data["intermediate_goals"]
    return Scene(**kwargs)


def _switches_given(value: Any) -> dict[str, Any]:
    """A scene file's ``forcelets`` section (checked by :class:`Scene`); what it leaves out is the robot's."""
    return dict(_mapping("forcelets", _or_empty(value), "which forcelets act"))


def _or_empty(value: Any) -> Any:
    """An empty section (``gains:`` with nothing under it reads as null) is an empty mapping."""
    return {} if value is None else value


# ---------------------------------------------------------------------------- the robot of a scene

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
