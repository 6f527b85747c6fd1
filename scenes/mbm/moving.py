"""The moving sphere of ``workbench benchmark mbm --moving-obstacle SPEED`` (issue 29, point 5's third
bar; docs/MBM.md § The moving sphere): one sphere of radius :data:`SPHERE_RADIUS_M` added to a problem,
crossing its route mid-movement at a constant SPEED (m/s), defined once per problem and the same for
every planner (the engine alone, intermediate goals, the global route, the open-loop baseline).

Where it crosses: the open-loop baseline's movement of the problem without it (forcelets/planning/
open_loop.py: the route planned from the start with the request's goal configuration seeding its goal
search, RouteParams' seed, timed by TOPP-RA and sampled every Δt). Its tool path (the tool point at the
samples, joined by straight lines) has a point at half its arc length, which the tool passes at a time
t_cross (between two samples, linearly); the path's direction there is the chord of those two samples.
The sphere moves horizontally, along d = ẑ × tangent (normalised; x̂ where the tangent is vertical),
through that point at t_cross: it starts at t = 0 at point − SPEED · t_cross · d and goes on at SPEED
along d without end. Where no route (or no time law) exists the path is the straight segment from the
start's tool point to the target, its midpoint crossed at :data:`FALLBACK_CROSSING_S`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

import robots
from forcelets.motion import Motion
from forcelets.planning.open_loop import plan_open_loop
from forcelets.planning.route import Route
from forcelets.planning.timing import TimeLaw
from robots.geometry import Sphere
from scenes.scene import Scene

__all__ = ["FALLBACK_CROSSING_S", "SPHERE_RADIUS_M", "Crossing", "crossing", "tool_path", "with_moving_sphere"]

SPHERE_RADIUS_M = 0.05
FALLBACK_CROSSING_S = 1.0  # s: half a nominal 2 s movement (the open-loop law's median on MBM is ~2 s)
UP = np.array([0.0, 0.0, 1.0])


class Crossing(NamedTuple):
    """Where and when the sphere crosses the tool path, and how it moves (world frame, m, s)."""

    point_m: np.ndarray  # (3,) the tool path's point at half its arc length
    time_s: float  # when the sphere's centre is there
    direction: np.ndarray  # (3,) unit, horizontal: the sphere's direction of motion
    speed_m_s: float
    start_m: np.ndarray  # (3,) the sphere's centre at t = 0
    source: str  # "route": the open-loop movement's tool path; "straight": the fallback segment

    def center_at(self, t_s: float) -> np.ndarray:
        return self.start_m + self.speed_m_s * t_s * self.direction


def tool_path(robot: robots.Robot, q_rad: np.ndarray) -> np.ndarray:
    """The tool point (m, world) at each configuration of ``q_rad`` ((N, n) rad): (N, 3)."""
    state = robot.new_state()
    dq = np.zeros(robot.n_joints)
    out = np.empty((q_rad.shape[0], 3))
    for k, q in enumerate(q_rad):
        robot.kinematics(q, dq, out=state)
        out[k] = state.p_world_tool
    return out


def _across(tangent: np.ndarray) -> np.ndarray:
    d = np.cross(UP, tangent)
    norm = float(np.linalg.norm(d))
    return np.array([1.0, 0.0, 0.0]) if norm < 1e-9 else d / norm


def _half_arc(points_m: np.ndarray, t_s: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """The point at half the polyline's arc length, its time (linear between the samples), the chord there."""
    step = np.linalg.norm(np.diff(points_m, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(step)])
    half = 0.5 * arc[-1]
    k = int(np.clip(np.searchsorted(arc, half, side="right") - 1, 0, len(step) - 1))
    while step[k] <= 0.0 and k + 1 < len(step):  # a rest on the path: the next chord that moves
        k += 1
    share = 0.0 if step[k] <= 0.0 else (half - arc[k]) / step[k]
    point = points_m[k] + share * (points_m[k + 1] - points_m[k])
    return point, float(t_s[k] + share * (t_s[k + 1] - t_s[k])), points_m[k + 1] - points_m[k]


def crossing(scene: Scene, speed_m_s: float, goal_seeds_rad=()) -> tuple[Crossing, Route, TimeLaw | None]:
    """The sphere's crossing for ``scene`` (module docstring), and the open-loop route and time law it
    was found from (the open-loop baseline of the same problem plans the same: the caller may reuse them)."""
    if not (isinstance(speed_m_s, (int, float)) and math.isfinite(speed_m_s) and speed_m_s > 0.0):
        raise ValueError(f"the moving obstacle's speed must be a positive number of m/s, got {speed_m_s!r}")
    robot = scene.load_robot()
    task = scene.task()
    route, law = plan_open_loop(robot, task, np.array(scene.start), scene.dt_s, goal_seeds_rad=goal_seeds_rad)
    path = tool_path(robot, law.q_rad) if law is not None and law.found else None
    if path is not None and float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) > 1e-6:
        point, t_cross, chord = _half_arc(path, law.t_s)  # type: ignore[union-attr]
        source = "route"
    else:
        p0 = tool_path(robot, np.array(scene.start)[None, :])[0]
        p1 = np.asarray(task.target_position, dtype=float)
        point, t_cross, chord, source = 0.5 * (p0 + p1), FALLBACK_CROSSING_S, p1 - p0, "straight"
    direction = _across(chord)
    start = point - speed_m_s * t_cross * direction
    return Crossing(point, t_cross, direction, float(speed_m_s), start, source), route, law


def with_moving_sphere(scene: Scene, cross: Crossing) -> Scene:
    """``scene`` with the crossing sphere added as its last obstacle (its motion a constant velocity)."""
    sphere = Sphere(center=cross.start_m.copy(), radius=SPHERE_RADIUS_M)
    motions = tuple(scene.obstacle_motions) or (None,) * len(scene.obstacles)
    return scene.with_changes(
        obstacles=(*scene.obstacles, sphere),
        obstacle_motions=(*motions, Motion(velocity_m_s=cross.speed_m_s * cross.direction)),
        name=f"{scene.name}, sphere moving at {cross.speed_m_s:g} m/s",
    )
