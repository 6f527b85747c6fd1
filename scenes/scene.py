"""A scene: the robot, its start, the target, the obstacles, the switches and gains, the time limit.

:class:`Scene` is a frozen dataclass; building one validates it (every problem raises
:class:`SceneError`, whose message names the scene file's key path, e.g.
``obstacles[1].radius: must be a positive number, got -0.1``). :func:`from_dict` reads the
mapping of a scene file (see ``scenes/bundled/default.yaml``), :meth:`Scene.to_dict` writes it
back. Key paths in messages are the file's keys (``target.position``, ``duration``, ``dt``), not
the field names. The checks of single values are :mod:`scenes.validate`'s, the codecs of the parts
(obstacles, motions, switches, gains) :mod:`scenes.codec`'s, the robot cache :mod:`scenes.robot_cache`'s.
Two scenes are equal when their data are (all but ``base_dir``); comparing or hashing loads no robot.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import forcelets
import robots
from forcelets.motion import Motion
from robots.geometry import Obstacle
from scenes.codec import (
    VERTICAL,
    default_switches,
    gains_from_dict,
    motion_from_dict,
    motion_to_dict,
    obstacle_and_motion_from_dict,
    obstacle_from_dict,
    obstacle_to_dict,
    robot_defaults,
    switches_from_dict,
)
from scenes.robot_cache import load_robot
from scenes.validate import (
    MAX_DURATION_S,
    MAX_INTERMEDIATE_GOALS,
    MAX_OBSTACLES,
    MAX_STEPS,
    SceneError,
    bounded_list,
    check_keys,
    direction,
    mapping,
    number,
    position,
    positive,
    show,
    string,
    unit_axis,
    vector,
)

# the public names of this module before the validators, codecs and robot cache had modules of their own
__all__ = ["MAX_DURATION_S", "MAX_STEPS", "ROBOT_FILE_SUFFIXES", "Scene", "SceneError", "default_switches",
           "from_dict", "load_robot", "obstacle_from_dict", "obstacle_to_dict", "robot_defaults", "unit_axis"]

TOP_KEYS = ("name", "description", "robot", "start", "start_velocity", "target", "obstacles",
            "intermediate_goals", "forcelets", "gains", "duration", "dt")
REQUIRED_KEYS = ("robot", "start", "target")
TARGET_KEYS = ("position", "axis", "motion")
ROBOT_FILE_SUFFIXES = (".urdf", ".yaml", ".yml")  # what robots.load reads as a path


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
        put("name", string("name", self.name))
        put("description", string("description", self.description))
        if not isinstance(self.robot, (str, Path)) or not str(self.robot).strip():
            raise SceneError(f"must be a robot name or a URDF path, got {show(self.robot)}", "robot")
        put("robot", str(self.robot))
        put("base_dir", None if self.base_dir is None else Path(self.base_dir))
        put("start", vector("start", self.start, None, "joint angles in rad"))
        put("target_position", position("target.position", self.target_position))
        put("target_axis", direction("target.axis", self.target_axis))
        obstacles = bounded_list(self.obstacles, "obstacles", "a list of obstacles", MAX_OBSTACLES, "obstacles")
        self._put_obstacles(obstacles)
        self._put_target_motion()
        goals = bounded_list(self.intermediate_goals, "intermediate_goals", "a list of points [x, y, z] (m)",
                              MAX_INTERMEDIATE_GOALS, "intermediate goals")
        put("intermediate_goals", tuple(position(f"intermediate_goals[{i}]", g) for i, g in enumerate(goals)))
        given = None  # the switches the scene names, over its robot's defaults (merged below)
        if self.switches is not None and not isinstance(self.switches, forcelets.Switches):
            given = dict(mapping("forcelets", self.switches, "which forcelets act"))
            switches_from_dict(given)  # its own errors, named as the scene's, before the robot's
        put("gain_overrides", _ReadOnlyDict(gains_from_dict(self.gain_overrides)))
        duration = positive("duration", self.duration_s, "s", MAX_DURATION_S)
        dt = number("dt", self.dt_s)
        if dt <= 0.0:
            raise SceneError(f"must be a positive number, got {show(self.dt_s)}", "dt")
        if dt > duration:
            raise SceneError(f"must not exceed the duration ({duration:g} s), got {show(self.dt_s)}", "dt")
        steps = duration / dt
        if steps > MAX_STEPS:
            raise SceneError(f"{dt:g} s over {duration:g} s makes {steps:.3g} steps; "
                             f"at most {MAX_STEPS} are allowed", "dt")
        put("duration_s", duration)
        put("dt_s", dt)
        if self.start_velocity is not None:
            put("start_velocity", vector("start_velocity", self.start_velocity, None, "joint rates in rad/s"))
        robot = self._check_robot()
        if not isinstance(self.switches, forcelets.Switches):
            put("switches", switches_from_dict({**robot_defaults(robot)[0], **(given or {})}))

    def _put_obstacles(self, obstacles: list) -> None:
        """Shapes rebuilt from their mapping (the same checks and unit axes for every source), with
        their motions: from a mapping's ``motion``, or ``obstacle_motions`` (one per obstacle)."""
        given = bounded_list(self.obstacle_motions, "obstacle_motions", "a list of motions (or null), one per "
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
                    raise SceneError(f"must be a motion or null, got {show(given[i])}", f"obstacle_motions[{i}]")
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
            raise SceneError(f"must be waypoints, got {show(motion)}", "target.motion")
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
        switches = self.switches.as_dict()
        for name in robot_defaults(self.load_robot())[0]:  # a switch the robot sets is written even where
            switches.setdefault(name, getattr(self.switches, name))  # as_dict leaves it out: read back, it holds
        return self._data(switches)

    def _data(self, switches: dict) -> dict:
        """The scene-file mapping with these ``forcelets``."""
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
        out["forcelets"] = switches
        out["gains"] = dict(self.gain_overrides)
        out["duration"] = self.duration_s
        out["dt"] = self.dt_s
        return out

    def _value(self) -> tuple:
        """What equality and hashing compare: the scene's data with every switch (so no robot is loaded for
        its defaults), as nested tuples (equal values, equal hashes: 0.0 and -0.0 too)."""
        return _frozen(self._data(dataclasses.asdict(self.switches)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scene):
            return NotImplemented
        return self._value() == other._value()

    def __hash__(self) -> int:
        return hash(self._value())


def _frozen(value: Any) -> Any:
    """``value`` (plain data: mappings, lists, scalars) as nested tuples, mappings sorted by key."""
    if isinstance(value, Mapping):
        return tuple(sorted((k, _frozen(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(_frozen(v) for v in value)
    return value


def from_dict(data: Any, base_dir: str | Path | None = None) -> Scene:
    """A Scene from a scene file's mapping; ``base_dir`` resolves a relative robot path."""
    if data is None:
        raise SceneError("the scene is empty; it needs at least robot, start and target")
    if not isinstance(data, Mapping):
        raise SceneError(f"a scene must be a mapping of keys (robot, start, target, ...), got {show(data)}")
    check_keys("", data, TOP_KEYS, REQUIRED_KEYS)
    target = mapping("target", data["target"], "position and axis")
    check_keys("target", target, TARGET_KEYS, () if "motion" in target else ("position",))
    target_motion = None
    if "motion" in target:
        target_motion = motion_from_dict(target["motion"], "target.motion", velocity_allowed=False)
        if "position" in target:
            raise SceneError("must be omitted when the target moves by waypoints (the first waypoint is its "
                             "position at t = 0)", "target.position")
    obstacles = data.get("obstacles") if data.get("obstacles") is not None else []
    if not isinstance(obstacles, list):
        raise SceneError(f"must be a list of obstacles, got {show(obstacles)}", "obstacles")
    for i, o in enumerate(obstacles):
        mapping(f"obstacles[{i}]", o, "an obstacle with a shape")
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
    return dict(mapping("forcelets", _or_empty(value), "which forcelets act"))


def _or_empty(value: Any) -> Any:
    """An empty section (``gains:`` with nothing under it reads as null) is an empty mapping."""
    return {} if value is None else value
