"""The open-loop baseline (``--planner ompl``; issue 29, point 6; not the attractor dynamics approach):
the global route (forcelets/planning/route.py: OMPL's RRTConnect, simplified) timed by TOPP-RA
(forcelets/planning/timing.py) and executed as it is, judged state by state by the engine's own judge
and exact referee (forcelets/stepper.py: reached, collision, joint limits, clearance, time).

It plans once, before it moves, on the obstacles that stand still: an obstacle with a motion is not
known to it (it planned before that moved), the referee judges the arm against it where it is. Each
step's state is the time law's sample (positions and velocities written into the run, its
acceleration the step's θ̈, the clamp acting as on the Euler step); after the law's end the arm holds
the route's last configuration at rest until the verdict ends the movement. With no route, or no
time law, the arm holds its start. docs/MBM.md § The open-loop baseline.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

import robots
from forcelets.compose import Gains, Switches
from forcelets.joint_limits import LIMITS_CLIP, clamp
from forcelets.planning.route import Route, RouteParams, plan_route
from forcelets.planning.timing import TimeLaw, TimingParams, time_route
from forcelets.stepper import Stepper, new_run
from forcelets.trajectory import (
    C_CLAMP,
    C_LIMIT_PENDING,
    CONTINUE,
    Cancelled,
    Criteria,
    Task,
    Trajectory,
    check_duration,
)

__all__ = ["execute", "integrate_open_loop", "plan_open_loop", "planned_task"]


def planned_task(task: Task) -> Task:
    """What the open-loop planner knows of ``task``: its target and the obstacles that stand still (no
    intermediate goals, no route, nothing moving)."""
    motions = task.obstacle_motions or (None,) * len(task.obstacles)
    still = tuple(o for o, m in zip(task.obstacles, motions) if m is None)
    return Task(task.target_position, task.target_axis, still)


def plan_open_loop(
    robot: robots.Robot,
    task: Task,
    q0,
    dt_s: float = 0.025,
    route_params: RouteParams = RouteParams(),
    timing: TimingParams = TimingParams(),
    goal_seeds_rad=(),
) -> tuple[Route, TimeLaw | None]:
    """The route from ``q0`` (on :func:`planned_task`'s obstacles) and its time law at the robot's rate
    limits sampled every ``dt_s`` (None when no route was found)."""
    if robot.rate_limits is None:
        raise ValueError(f"the open-loop baseline needs the robot's rate_limits ({robot.name} gives none)")
    route = plan_route(robot, planned_task(task), q0, route_params, goal_seeds_rad)
    if not route.found:
        return route, None
    law = time_route(
        route.waypoints_rad, robot.rate_limits.velocity_rad_s, robot.rate_limits.acceleration_rad_s2, dt_s, timing
    )
    return route, law


def execute(
    robot: robots.Robot,
    task: Task,
    q0,
    law: TimeLaw | None,
    switches: Switches = Switches(),
    duration_s: float = 60.0,
    dt_s: float = 0.025,
    criteria: Criteria = Criteria(),
    should_stop: Callable[[], bool] | None = None,
    chunk_steps: int = 200,
) -> Trajectory:
    """``law`` (its samples every ``dt_s``; None or not found: the start held) executed from rest at
    ``q0`` and judged (module docstring); ``switches`` decide what the verdict judges (the grasp axis
    with orientation on) and the joint limits' mode (the clamp), as for the engine's own movements."""
    n = robot.n_joints
    check_duration(duration_s, dt_s)
    q = np.array(q0, dtype=float).reshape(-1)
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise ValueError(f"start state needs {n} finite joint values")
    if law is not None and law.found:
        if law.t_s.shape[0] > 1 and abs(float(law.t_s[1] - law.t_s[0]) - dt_s) > 1e-12:
            raise ValueError(f"the time law is sampled every {law.t_s[1] - law.t_s[0]} s, not the step's {dt_s} s")
        if np.max(np.abs(law.q_rad[0] - q)) > 1e-9:
            raise ValueError("the time law does not start at the start state")
        q_law, dq_law, ddq_law = law.q_rad, law.dq_rad_s, law.ddq_rad_s2
    else:
        q_law, dq_law, ddq_law = q[None, :], np.zeros((1, n)), np.zeros((1, n))
    if len(task.intermediate_goals) or task.route_rad.size:
        task = dataclasses.replace(task, intermediate_goals=np.zeros((0, 3)), route_rad=np.zeros((0, 0)))
    i_max = int(round(duration_s / dt_s))
    sw = dataclasses.replace(switches, intermediate_goals=False, global_route=False)
    run = new_run(robot, task, q, np.zeros(n), Gains(), sw, criteria, dt_s, i_max, i_max + 1)
    stepper = Stepper(robot, task, run)
    last = q_law.shape[0] - 1
    kin, arm, counters = run.kin, run.arm, run.counters
    i = 0
    while True:
        if should_stop is not None and i % chunk_steps == 0 and i and should_stop():
            raise Cancelled()
        row = stepper.row(i)
        stepper.compose(i, row)  # the obstacles where they are, the kinematics, the record's variables
        run.ddq[:] = ddq_law[min(i, last)]  # θ̈ is the law's, not the forcelets'
        status = stepper.judge(i, row)
        if status != CONTINUE:
            return stepper.trajectory(i, status)
        k = min(i + 1, last)  # the next state: the law's next sample (held at its end)
        kin.q[:] = q_law[k]
        kin.dq[:] = dq_law[k]
        events = clamp(kin.q, kin.dq, arm.lower_rad, arm.upper_rad)
        if events > 0:  # as the Euler step's clamp: counted, and outside clip mode the movement ends
            counters[C_CLAMP] += events
            if run.sw.joint_limits != LIMITS_CLIP:
                counters[C_LIMIT_PENDING] = 1
        i += 1


def integrate_open_loop(
    robot: robots.Robot,
    task: Task,
    q0,
    switches: Switches = Switches(),
    duration_s: float = 60.0,
    dt_s: float = 0.025,
    criteria: Criteria = Criteria(),
    route_params: RouteParams = RouteParams(),
    timing: TimingParams = TimingParams(),
    goal_seeds_rad=(),
    should_stop: Callable[[], bool] | None = None,
    planned: tuple[Route, TimeLaw | None] | None = None,
) -> Trajectory:
    """The open-loop movement of ``task`` from rest at ``q0``: :func:`plan_open_loop` (or ``planned``,
    its result for this task found before), then :func:`execute`. The trajectory's ``route`` is the
    :class:`Route` (why none, where none) and its ``time_law`` the :class:`TimeLaw` (None without a route)."""
    route, law = (
        planned if planned is not None else plan_open_loop(robot, task, q0, dt_s, route_params, timing, goal_seeds_rad)
    )
    traj = execute(robot, task, q0, law, switches, duration_s, dt_s, criteria, should_stop)
    traj.route = route
    traj.time_law = law
    return traj
