"""Replanning the global route under a moving obstacle (beyond the paper; issue 29, point 4): the pure logic.

While a movement follows its route (forcelets/route_following.py), an obstacle that has moved since the
route was planned (by its ``motion``, or dragged in live mode) is watched: every ``check_steps`` steps
the capsules of the route's remaining states (the obstacle forcelet's model, as the route's own checker
forcelets/planning/route_check.py reads it) are measured against it; within ``margin_m`` a replanning
request is raised, from the arm's current state to the same goal configurations
(:func:`forcelets.planning.route.plan_route`, the old route's goals its seeds), with the obstacles where
they are then. The planner runs beside the movement (a thread, :class:`Replanner`'s ``submit``); the
follower keeps the old route meanwhile (the obstacle forcelet dodging), and switches to the new one when
it arrives, re-anchored at the arm's nearest point on it (:func:`reanchored`). Headless runs model the
planner's latency in simulated time (the route is adopted at the first check ``latency_s`` after the
request), so they stay deterministic; live mode adopts it when the thread is done. A failed replan keeps
the old route, and says so (:class:`Replan`). The headless loop: forcelets/planning/replan_run.py.
docs/EQUATIONS.md § Replanning; the margin and latency: docs/MEASUREMENTS.md § route-replanning.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from concurrent.futures import Future
from typing import NamedTuple

import numpy as np

import robots
from forcelets._jit import njit
from forcelets.planning.route import Route, RouteParams, interpolate_route, plan_route
from forcelets.route_following import R_SEGMENT, R_SIGMA, R_SPEED, RouteArrays, route_arrays
from forcelets.trajectory import Task
from robots._jit import entry_point
from robots.chain import ChainScratch, chain_kinematics, robot_chain
from robots.distance import clearance_lower_bound, segment_clearance

__all__ = [
    "ADOPTED",
    "ENDED_FIRST",
    "Replan",
    "ReplanParams",
    "Replanner",
    "RouteWatch",
    "describe_replans",
    "reanchored",
    "route_at",
    "route_clearance",
    "standing_task",
]

ADOPTED = "adopted"
ENDED_FIRST = "the movement ended first"


class ReplanParams(NamedTuple):
    """When a route is replanned and how (docs/MEASUREMENTS.md § route-replanning)."""

    enabled: bool = True  # False: the route planned at the start is followed to the end, whatever moves
    margin_m: float = 0.01  # a watched obstacle this close to the remaining route's capsules asks for a new route
    moved_m: float = 0.005  # an obstacle farther than this from where the route was planned with it is watched
    check_steps: int = 8  # steps between checks (0.2 s at Δt = 25 ms)
    latency_s: float = 0.5  # headless: simulated time from a request to the new route's adoption, at least
    check_cost_s: float = 1e-4  # headless: ... and at least the replan's validity checks times this (s a check)
    resolution_rad: float = 0.05  # the remaining route's states checked at most this far apart (joint space)
    max_replans: int = 8  # requests per movement at most
    route_checks: int = 30_000  # the replan's RRTConnect budget of validity checks (RouteParams.route_checks)

    def checked(self) -> ReplanParams:
        """These parameters, or a ValueError naming the one out of range."""
        if not (self.margin_m >= 0.0 and math.isfinite(self.margin_m)):
            raise ValueError(f"replan margin_m must be a finite distance >= 0 (m), got {self.margin_m!r}")
        if not (self.moved_m >= 0.0 and math.isfinite(self.moved_m)):
            raise ValueError(f"replan moved_m must be a finite distance >= 0 (m), got {self.moved_m!r}")
        if int(self.check_steps) < 1:
            raise ValueError(f"replan check_steps must be at least 1, got {self.check_steps!r}")
        if not (self.latency_s >= 0.0 and math.isfinite(self.latency_s)):
            raise ValueError(f"replan latency_s must be a finite time >= 0 (s), got {self.latency_s!r}")
        if not (self.check_cost_s >= 0.0 and math.isfinite(self.check_cost_s)):
            raise ValueError(f"replan check_cost_s must be a finite time >= 0 (s), got {self.check_cost_s!r}")
        if not self.resolution_rad > 0.0:
            raise ValueError(f"replan resolution_rad must be positive (rad), got {self.resolution_rad!r}")
        if int(self.route_checks) < 1:
            raise ValueError(f"replan route_checks must be at least 1, got {self.route_checks!r}")
        return self


class Replan(NamedTuple):
    """One replanning: when it was asked and why, when it ended and how, the route it planned."""

    t_request_s: float  # movement time of the request
    reason: str  # which obstacle came how close to the route, how far ahead
    q_start_rad: np.ndarray  # (n,) the arm's configuration it was planned from
    t_done_s: float  # movement time it was adopted or given up
    outcome: str  # ADOPTED, or why not (the planner's failure, ENDED_FIRST): the old route kept
    route: Route | None  # what the planner returned (None when it never returned)

    @property
    def adopted(self) -> bool:
        return self.outcome == ADOPTED

    def as_dict(self) -> dict:
        route = self.route
        found = route is not None and route.found
        return {
            "t_request_s": self.t_request_s,
            "reason": self.reason,
            "t_done_s": self.t_done_s,
            "outcome": self.outcome,
            "waypoints": len(route.waypoints_rad) if route is not None and found else 0,
            "length_rad": route.length_rad() if route is not None and found else None,
            "compute_s": route.compute_s if route is not None else None,
        }


def describe_replans(replans) -> str:
    """The replans in one line: how many, and each one's request time, outcome and adoption time."""
    if not replans:
        return "replans: none"
    items = [
        f"{r.t_request_s:.2f} s → {'adopted' if r.adopted else 'failed (' + r.outcome + ', old route kept)'} "
        f"at {r.t_done_s:.2f} s"
        for r in replans
    ]
    adopted = sum(r.adopted for r in replans)
    return f"replans: {len(replans)} ({adopted} adopted): " + "; ".join(items)


def route_at(traj, t_s: float) -> Route | None:
    """The route a trajectory followed at movement time ``t_s``: the last one adopted by then, else the
    one planned at the start (``traj.route``)."""
    current = traj.route
    for r in getattr(traj, "replans", ()):
        if r.adopted and r.t_done_s <= t_s:
            current = r.route
    return current


@njit
def route_clearance(points, arc_rad, seg_radius, obstacles, reference_m, moved_m, sigma_rad, cutoff_m):
    """The least capsule clearance (m) of the route's states ahead of arc length ``sigma_rad`` (those with
    arc ≥ σ, and the one before) to the obstacles that stand farther than ``moved_m`` from
    ``reference_m`` (M, 3: where the route was planned with them). ``points`` (N, 2S, 3): each state's
    segment end points (world, m). A pair is computed exactly only when the broad-phase bound
    (:func:`robots.distance.clearance_lower_bound`) is within ``cutoff_m`` and below the best so far.
    Returns (clearance, obstacle, arc of that state); (inf, -1, 0) when nothing watched is within the cutoff."""
    best = np.inf
    best_m = -1
    best_arc = 0.0
    first = 0
    while first + 1 < arc_rad.shape[0] and arc_rad[first + 1] <= sigma_rad:
        first += 1
    for m in range(obstacles.kind.shape[0]):
        dx = obstacles.center[m, 0] - reference_m[m, 0]
        dy = obstacles.center[m, 1] - reference_m[m, 1]
        dz = obstacles.center[m, 2] - reference_m[m, 2]
        if dx * dx + dy * dy + dz * dz <= moved_m * moved_m:
            continue
        for i in range(first, points.shape[0]):
            for k in range(seg_radius.shape[0]):
                a = points[i, 2 * k]
                b = points[i, 2 * k + 1]
                lower = clearance_lower_bound(a, b, obstacles, m) - seg_radius[k]
                if lower > cutoff_m or lower >= best:
                    continue
                delta = segment_clearance(a, b, seg_radius[k], obstacles, m)
                if delta < best:
                    best = delta
                    best_m = m
                    best_arc = arc_rad[i]
    return best, best_m, best_arc


class RouteWatch:
    """A route's states (at most ``resolution_rad`` apart) with their capsules placed once, and the obstacles'
    centres it was planned with: :meth:`nearest` measures the remaining route against what has moved."""

    def __init__(self, robot: robots.Robot, waypoints_rad, reference_m, resolution_rad: float):
        states = interpolate_route(waypoints_rad, resolution_rad)
        self.arc_rad = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(states, axis=0), axis=1))))
        chain = robot_chain(robot)
        kin = robot.new_state()
        scratch = ChainScratch.new(robot.n_joints)
        self.points = np.empty((states.shape[0], *kin.points_world.shape))
        for i, q in enumerate(states):
            kin.q[:] = q
            chain_kinematics(chain, kin, scratch)
            self.points[i] = kin.points_world
        self.seg_radius = robot.segment_radii_m
        self.reference_m = np.array(reference_m, dtype=float).reshape(-1, 3)
        self._measure: Callable | None = None

    def nearest(self, obstacles, moved_m: float, sigma_rad: float, cutoff_m: float) -> tuple[float, int, float]:
        """(clearance m, obstacle index, arc of the state) of :func:`route_clearance` for ``obstacles``
        (:class:`robots.distance.ObstacleArrays`, where they are now)."""
        args = (
            self.points,
            self.arc_rad,
            self.seg_radius,
            obstacles,
            self.reference_m,
            float(moved_m),
            float(sigma_rad),
            float(cutoff_m),
        )
        if self._measure is None:  # compiled for these types once (robots._jit.entry_point)
            self._measure = entry_point(route_clearance, *args)
        clearance, index, arc = self._measure(*args)
        return float(clearance), int(index), float(arc)


def reanchored(waypoints_rad, q, speed_rad_s: float) -> RouteArrays:
    """The route's arrays with the attractor at the arm's nearest point on it (σ the arc length there,
    the first such point on a tie) and moving at ``speed_rad_s``: the follower goes on from where the
    arm is."""
    arrays = route_arrays(waypoints_rad)
    if arrays is None:
        raise ValueError("a route to re-anchor must have at least two waypoints")
    w = arrays.waypoints_rad
    a, d = w[:-1], np.diff(w, axis=0)
    length2 = np.einsum("ij,ij->i", d, d)
    s = np.clip(np.einsum("ij,ij->i", np.asarray(q, dtype=float) - a, d) / np.maximum(length2, 1e-24), 0.0, 1.0)
    gaps = np.linalg.norm(a + s[:, None] * d - q, axis=1)
    k = int(np.argmin(gaps))
    arrays.state[R_SIGMA] = arrays.arc_rad[k] + s[k] * math.sqrt(length2[k])
    arrays.state[R_SPEED] = max(0.0, float(speed_rad_s))
    arrays.state[R_SEGMENT] = k
    return arrays


def standing_task(task: Task) -> tuple[Task, np.ndarray]:
    """What the route at the start is planned clear of: the task with only the obstacles that have no motion
    (a moving one is somewhere else by the time the arm comes; where it stands at t = 0 can block every
    goal configuration or every way to them), and the watch's reference centres for that route: each
    standing obstacle's centre, inf for a moving one (the route never saw it: watched from the start)."""
    motions = task.obstacle_motions or (None,) * len(task.obstacles)
    standing = tuple(o for o, m in zip(task.obstacles, motions) if m is None)
    reference = np.array(
        [o.center if m is None else np.full(3, np.inf) for o, m in zip(task.obstacles, motions)], dtype=float
    ).reshape(-1, 3)
    return dataclasses.replace(task, obstacles=standing, obstacle_motions=()), reference


def _replan_task(task: Task, centers_m: np.ndarray) -> Task:
    """The task as the planner sees it at a request: the obstacles where they are, at rest; no route."""
    obstacles = tuple(dataclasses.replace(o, center=c) for o, c in zip(task.obstacles, centers_m))
    return Task(task.target_position, task.target_axis, obstacles)


class _Pending(NamedTuple):
    t_request_s: float
    reason: str
    q_start_rad: np.ndarray
    reference_m: np.ndarray
    future: Future


class Replanner:
    """The replanning of one movement's route. :meth:`check` is called every ``params.check_steps`` steps
    with the movement's time and its Run; it adopts a new route when one is due, or raises a request when
    a watched obstacle is within the margin of the remaining route, and returns the RouteArrays to follow
    when the route changed (else None). ``submit(function, *args)`` runs the planner beside the movement
    and returns a Future (an executor's submit). ``simulated``: the headless model, the route adopted at
    the first check ``latency_s`` after its request (waiting for the thread there if it is not done,
    which costs wall time only); False (live mode): adopted at the first check after the thread is done.
    After a failed replan no request is raised until an obstacle has moved again (``moved_m``)."""

    def __init__(
        self,
        robot: robots.Robot,
        task: Task,
        route: Route,
        submit: Callable[..., Future],
        params: ReplanParams = ReplanParams(),
        route_params: RouteParams = RouteParams(),
        simulated: bool = True,
        reference_m=None,
    ):
        if not route.found:
            raise ValueError(f"replanning needs a route to start from, got none ({route.failure})")
        self.robot = robot
        self.task = task
        self.params = params.checked()
        self.route_params = route_params._replace(route_checks=int(params.route_checks))
        self.submit = submit
        self.simulated = simulated
        self.route = route  # the one followed now
        self.goals_rad = route.goals_rad  # every replan's goal configurations: the first route's, only they
        centers = np.array([o.center for o in task.obstacles], dtype=float).reshape(-1, 3)
        self.watch = RouteWatch(
            robot, route.waypoints_rad, centers if reference_m is None else reference_m, params.resolution_rad
        )
        self.replans: list[Replan] = []
        self.pending: _Pending | None = None
        self.requests = 0
        # the obstacles' centres at a failed replan: no request again until they have moved
        self.failed_at_m: np.ndarray | None = None

    def check(self, t_s: float, run) -> RouteArrays | None:
        """See the class. ``run``: the movement's :class:`forcelets.trajectory.Run` (its obstacles where
        they are, its route's attractor)."""
        p = self.params
        if self.pending is not None:
            return self._finish(t_s, run) if self._due(t_s) else None
        if self.requests >= p.max_replans or run.task.route is None:
            return None
        centers_now = run.task.obstacles.center
        if self.failed_at_m is not None:
            if self.failed_at_m.shape == centers_now.shape and np.all(
                np.linalg.norm(centers_now - self.failed_at_m, axis=1) <= p.moved_m
            ):
                return None
            self.failed_at_m = None
        sigma = float(run.task.route.state[R_SIGMA])
        clearance, index, arc = self.watch.nearest(run.task.obstacles, p.moved_m, sigma, p.margin_m)
        if index < 0 or clearance > p.margin_m:
            return None
        centers = centers_now.copy()
        q = run.kin.q.copy()
        reason = f"obstacle {index + 1} {clearance:.3f} m from the route {max(0.0, arc - sigma):.2f} rad ahead"
        seeds = self.goals_rad  # only these are tried (those no longer free dropped; none: no free goal)
        route_params = self.route_params._replace(goal_count=len(seeds), goal_attempts=len(seeds))
        future = self.submit(plan_route, self.robot, _replan_task(self.task, centers), q, route_params, seeds)
        self.pending = _Pending(float(t_s), reason, q, centers, future)
        self.requests += 1
        return None

    def _due(self, t_s: float) -> bool:
        """Is the pending route to be taken at ``t_s``? Live: when the thread is done. Headless: from
        t_request + max(latency_s, the replan's validity checks × check_cost_s) on (the thread waited for
        once the first bound has passed: its count of checks is the same on every run)."""
        pending = self.pending
        assert pending is not None
        if not self.simulated:
            return pending.future.done()
        p = self.params
        if t_s < pending.t_request_s + p.latency_s - 1e-9:
            return False
        try:
            checks = pending.future.result().validity_checks
        except Exception:  # noqa: BLE001 - the failure is _finish's to record
            return True
        return t_s >= pending.t_request_s + max(p.latency_s, checks * p.check_cost_s) - 1e-9

    def _finish(self, t_s: float, run) -> RouteArrays | None:
        pending, self.pending = self.pending, None
        assert pending is not None
        try:
            route = pending.future.result()
        except Exception as exc:  # noqa: BLE001 - a planner's error is a failed replan, said in the record
            self.failed_at_m = pending.reference_m
            self.replans.append(
                Replan(
                    pending.t_request_s,
                    pending.reason,
                    pending.q_start_rad,
                    float(t_s),
                    f"the planner failed: {exc}",
                    None,
                )
            )
            return None
        if not route.found:
            self.failed_at_m = pending.reference_m
            self.replans.append(
                Replan(pending.t_request_s, pending.reason, pending.q_start_rad, float(t_s), route.failure, route)
            )
            return None
        self.replans.append(
            Replan(pending.t_request_s, pending.reason, pending.q_start_rad, float(t_s), ADOPTED, route)
        )
        self.route = route
        self.watch = RouteWatch(self.robot, route.waypoints_rad, pending.reference_m, self.params.resolution_rad)
        speed = float(run.task.route.state[R_SPEED]) if run.task.route is not None else 0.0
        return reanchored(route.waypoints_rad, run.kin.q, speed)

    def end(self, t_s: float) -> tuple[Replan, ...]:
        """The movement ended at ``t_s``: a request still pending is recorded as never adopted (its
        thread waited for, so that none outlives the movement). Returns every replan."""
        if self.pending is not None:
            pending, self.pending = self.pending, None
            try:
                route = pending.future.result()
            except Exception:  # noqa: BLE001 - never adopted either way
                route = None
            self.replans.append(
                Replan(pending.t_request_s, pending.reason, pending.q_start_rad, float(t_s), ENDED_FIRST, route)
            )
        return tuple(self.replans)
