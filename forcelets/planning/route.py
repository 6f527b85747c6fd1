"""The global route (beyond the paper; issue 29): a path in the robot's joint space from the start to one
of several free goal configurations of the task (forcelets/planning/goal_ik.py), by OMPL's RRTConnect
(extensions of at most ``range_rad``), shortened by OMPL's PathSimplifier (vertices cut, a rope shortcut,
vertices cut again). A state is judged by the project's collision model (forcelets/planning/route_check.py:
the capsules with a margin, the referee's lower bounds within it); a motion is checked at states
``resolution_rad`` apart, in one compiled pass up to the referee (:class:`_MotionValidator`). Deterministic
for a seed (OMPL's RNG and the goal search's); its compute and validity checks are measured; a failure says
why (:data:`NO_GOAL`, :data:`NO_ROUTE`, :data:`NO_ROUTE_CHECKS`). The search ends on a budget of validity
checks (the time limit only a safety), the simplifier's steps on their own counts, so that a seed gives
the same route on a loaded machine. The dynamics that follow it: forcelets/route_following.py.
docs/EQUATIONS.md § Global route; the parameters: docs/MEASUREMENTS.md § global-route-planner,
§ global-route-planner-reach-and-speed.
"""

from __future__ import annotations

import dataclasses
import time
from typing import NamedTuple

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

import robots
from forcelets.compose import Gains, Switches
from forcelets.integrate import integrate
from forcelets.planning.goal_ik import goal_configurations
from forcelets.planning.route_check import StateChecker
from forcelets.trajectory import Task, Trajectory

__all__ = [
    "NO_GOAL",
    "NO_ROUTE",
    "NO_ROUTE_CHECKS",
    "Route",
    "RouteParams",
    "follow_route",
    "interpolate_route",
    "plan_route",
]

NO_GOAL = "no collision-free goal configuration"
NO_ROUTE = "no route within the time limit"
NO_ROUTE_CHECKS = "no route within the validity-check budget"
START_NOT_FREE = "the start is not free"

ou.setLogLevel(ou.LogLevel.LOG_NONE)  # OMPL's console messages (its reseeding warning among them) off


class RouteParams(NamedTuple):
    """The planner's parameters (docs/MEASUREMENTS.md § global-route-planner)."""

    margin_m: float = 0.01  # capsule clearance above which a state is free without the referee
    referee_clear_m: float = 0.003  # the referee's clearance a state needs within that margin
    resolution_rad: float = 0.02  # joint-space distance between the checked states of a motion
    time_limit_s: float = 10.0  # RRTConnect's time at most (a safety: its budget of checks ends it first)
    route_checks: int = 60_000  # RRTConnect's validity checks at most: the same search whatever the load
    simplify_s: float = 1.0  # no longer read: the simplifier's steps end on their own counts (kept for callers)
    simplify_checks: int = 6_000  # no longer read (likewise)
    goal_count: int = 4  # free goal configurations sought
    goal_attempts: int = 100  # the goal search's solver starts at most
    seed: int = 1  # OMPL's RNG and the goal search's
    range_rad: float = 0.7  # RRTConnect's longest extension (joint space); 0: OMPL's own, a fifth of the space's extent


class Route(NamedTuple):
    """A route, or why there is none."""

    waypoints_rad: np.ndarray  # (K, n): the start, ..., a goal configuration; (0, n) when none was found
    failure: str  # "" when found, else NO_GOAL, NO_ROUTE, NO_ROUTE_CHECKS or START_NOT_FREE
    goals_rad: np.ndarray  # (G, n) the free goal configurations it planned to
    compute_s: float  # wall time, goal search included
    goal_search_s: float
    validity_checks: int  # states judged (goal search, planning, simplification)
    referee_checks: int  # of which the referee was asked

    @property
    def found(self) -> bool:
        return not self.failure

    def length_rad(self) -> float:
        """Joint-space length of the route (rad)."""
        return float(np.linalg.norm(np.diff(self.waypoints_rad, axis=0), axis=1).sum())


def interpolate_route(waypoints_rad, resolution_rad: float) -> np.ndarray:
    """The route's states at most ``resolution_rad`` apart (joint space), waypoints included."""
    w = np.asarray(waypoints_rad, dtype=float)
    out = [w[:1]]
    for a, b in zip(w[:-1], w[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(b - a) / resolution_rad)))
        s = np.arange(1, steps + 1)[:, None] / steps
        out.append(a + s * (b - a))
    return np.concatenate(out)


def _budget(checker: StateChecker, checks: int, time_s: float) -> ob.PlannerTerminationCondition:
    """Stop once the checker has judged ``checks`` states in all, or after ``time_s`` (a safety): a
    budget of checks makes the search the same on a loaded machine as on an idle one."""
    deadline = time.perf_counter() + time_s
    return ob.PlannerTerminationCondition(lambda: checker.checks >= checks or time.perf_counter() > deadline)


class _MotionValidator(ob.MotionValidator):
    """OMPL's check of a motion by :meth:`StateChecker.motion_free` (its states at the route's resolution)."""

    def __init__(self, info, checker: StateChecker, n: int, resolution_rad: float):
        super().__init__(info)
        self.checker = checker
        self.resolution_rad = resolution_rad
        self.q_a = np.zeros(n)
        self.q_b = np.zeros(n)

    def checkMotion(self, s1, s2) -> bool:
        q_a, q_b = self.q_a, self.q_b
        for j in range(q_a.shape[0]):
            q_a[j] = s1[j]
            q_b[j] = s2[j]
        return self.checker.motion_free(q_a, q_b, self.resolution_rad)


def _state(space, q) -> ob.State:
    s = space.allocState()
    for j, x in enumerate(q):
        s[j] = float(x)
    return s


def plan_route(
    robot: robots.Robot,
    task: Task,
    q_start,
    params: RouteParams = RouteParams(),
    goal_seeds_rad=(),
) -> Route:
    """A route for ``task`` (its target point and object axis, its obstacles at t = 0) from ``q_start``
    (rad). ``goal_seeds_rad``: goal configurations to start the goal search from (a scene's goal, e.g.
    an MBM problem's), before the seeded draws."""
    t0 = time.perf_counter()
    n = robot.n_joints
    q0 = np.asarray(q_start, dtype=float).reshape(n)
    checker = StateChecker(robot, task.obstacles, params.margin_m, params.referee_clear_m)
    empty = np.zeros((0, n))

    def failed(reason: str, goals: np.ndarray, goal_s: float) -> Route:
        return Route(empty, reason, goals, time.perf_counter() - t0, goal_s, checker.checks, checker.referee_checks)

    if not checker.free(q0):
        return failed(START_NOT_FREE, empty, 0.0)
    search = goal_configurations(
        robot,
        task.target_position,
        task.target_axis,
        checker.free,
        count=params.goal_count,
        attempts=params.goal_attempts,
        seed=params.seed,
        seeds_rad=goal_seeds_rad,
    )
    goals = search.configurations_rad
    goal_s = time.perf_counter() - t0
    if goals.shape[0] == 0:
        return failed(NO_GOAL, goals, goal_s)

    space = ob.RealVectorStateSpace(n)
    bounds = ob.RealVectorBounds(n)
    for j in range(n):
        bounds.setLow(j, float(robot.lower_rad[j]))
        bounds.setHigh(j, float(robot.upper_rad[j]))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    q = np.zeros(n)

    def free(state) -> bool:
        for j in range(n):
            q[j] = state[j]
        return checker.free(q)

    setup.setStateValidityChecker(free)
    info = setup.getSpaceInformation()
    info.setStateValidityCheckingResolution(params.resolution_rad / space.getMaximumExtent())
    validator = _MotionValidator(info, checker, n, params.resolution_rad)
    info.setMotionValidator(validator)
    setup.setStartState(_state(space, q0))
    goal = ob.GoalStates(info)
    for g in goals:
        goal.addState(_state(space, g))
    setup.setGoal(goal)
    ou.RNG.setSeed(max(1, int(params.seed)))  # OMPL's RNGs made from here on are seeded by it
    planner = og.RRTConnect(info)
    if params.range_rad > 0.0:
        planner.setRange(params.range_rad)
    setup.setPlanner(planner)
    budget = checker.checks + params.route_checks
    solved = setup.solve(_budget(checker, budget, params.time_limit_s))
    if not solved or not setup.haveExactSolutionPath():
        return failed(NO_ROUTE_CHECKS if checker.checks >= budget else NO_ROUTE, goals, goal_s)
    # OMPL's PathSimplifier: vertices cut, a rope shortcut, vertices cut again (its full simplify, B-spline
    # smoothing included, takes 2-3 times the checks for a route 4 % shorter: § global-route-planner)
    simplifier = og.PathSimplifier(info, goal)
    path = setup.getSolutionPath()
    simplifier.reduceVertices(path)
    simplifier.ropeShortcutPath(path)
    simplifier.reduceVertices(path)
    waypoints = np.array([[path.getState(k)[j] for j in range(n)] for k in range(path.getStateCount())])
    return Route(waypoints, "", goals, time.perf_counter() - t0, goal_s, checker.checks, checker.referee_checks)


def follow_route(
    robot: robots.Robot,
    task: Task,
    q0,
    gains: Gains = Gains(),
    switches: Switches = Switches(),
    params: RouteParams = RouteParams(),
    goal_seeds_rad=(),
    **kwargs,
) -> Trajectory:
    """The movement with a global route (``forcelets: {global_route: true}``): :func:`plan_route` from
    q0, then :func:`forcelets.integrate` of the task carrying the route, which the route-following
    forcelet follows (forcelets/route_following.py). When no route is found the movement is the
    engine's alone. Keyword arguments go through to integrate; the trajectory's ``route`` is the
    :class:`Route` (its ``compute_s`` the planning's; the movement's own compute is the caller's to time)."""
    route = plan_route(robot, task, q0, params, goal_seeds_rad)
    followed = dataclasses.replace(task, route_rad=route.waypoints_rad) if route.found else task
    traj = integrate(robot, followed, q0, gains, switches, **kwargs)
    traj.route = route
    return traj
