"""A headless movement that follows its global route and replans it when an obstacle moves onto it (beyond
the paper; issue 29, point 4): :func:`follow_route_replanning`, the compiled loop run in chunks of
``check_steps`` with :class:`forcelets.planning.replan.Replanner`'s check between them and the planner in
a thread beside it. With replanning off, or nothing in the task moving, it is
:func:`forcelets.planning.route.follow_route` itself (the same trajectory, bit for bit). Otherwise the route at
the start is planned clear of the obstacles that stand, each moving one watched from the start
(:func:`forcelets.planning.replan.standing_task`; docs/MEASUREMENTS.md § route-moving-obstacle).
docs/EQUATIONS.md § Replanning; docs/MEASUREMENTS.md § route-replanning.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import robots
from forcelets.compose import Gains, Switches
from forcelets.integrate import integrate, start_run
from forcelets.planning.replan import Replanner, ReplanParams, standing_task
from forcelets.planning.route import RouteParams, follow_route, plan_route
from forcelets.stepper import Stepper
from forcelets.trajectory import PAUSE, Cancelled, Criteria, Task, Trajectory

__all__ = ["follow_route_replanning"]


def follow_route_replanning(
    robot: robots.Robot,
    task: Task,
    q0,
    gains: Gains = Gains(),
    switches: Switches = Switches(),
    params: RouteParams = RouteParams(),
    goal_seeds_rad=(),
    replan: ReplanParams = ReplanParams(),
    duration_s: float = 60.0,
    dt_s: float = 0.025,
    dq0=None,
    criteria: Criteria = Criteria(),
    path: str = "compiled",
    should_stop: Callable[[], bool] | None = None,
    chunk_steps: int = 200,
    obstacle_velocity_seen: bool = True,
) -> Trajectory:
    """The movement with a global route (:func:`forcelets.planning.route.follow_route`'s arguments), the
    route replanned by ``replan`` while it runs. The trajectory's ``route`` is the route planned at the
    start, its ``replans`` the :class:`forcelets.planning.replan.Replan` records (the route followed at
    a time: :func:`forcelets.planning.replan.route_at`)."""
    kwargs = dict(
        duration_s=duration_s,
        dt_s=dt_s,
        dq0=dq0,
        criteria=criteria,
        path=path,
        should_stop=should_stop,
        chunk_steps=chunk_steps,
        obstacle_velocity_seen=obstacle_velocity_seen,
    )
    if not replan.enabled or not task.moving:  # nothing can move onto the route: the route followed as planned
        return follow_route(robot, task, q0, gains, switches, params, goal_seeds_rad, **kwargs)
    replan = replan.checked()
    standing, reference_m = standing_task(task)  # the route at the start: clear of what stands
    route = plan_route(robot, standing, q0, params, goal_seeds_rad)
    if not route.found:
        traj = integrate(robot, task, q0, gains, switches, **kwargs)  # type: ignore[arg-type]
        traj.route = route
        return traj
    followed = dataclasses.replace(task, route_rad=route.waypoints_rad)
    run = start_run(robot, followed, q0, dq0, gains, switches, criteria, duration_s, dt_s, obstacle_velocity_seen)
    stepper = Stepper(robot, followed, run, path)
    every = int(replan.check_steps)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="route-replan") as pool:
        replanner = Replanner(robot, task, route, pool.submit, replan, params, reference_m=reference_m)
        i, next_poll = 0, chunk_steps
        try:
            while True:
                i, status = stepper.run_to(i, i + every)
                if status != PAUSE:
                    break
                arrays = replanner.check(i * dt_s, stepper.run)
                if arrays is not None:  # the new route, the attractor re-anchored where the arm is
                    stepper.run = stepper.run._replace(task=stepper.run.task._replace(route=arrays))
                if i >= next_poll:
                    next_poll += chunk_steps
                    if should_stop is not None and should_stop():
                        raise Cancelled()
        finally:
            replans = replanner.end(i * dt_s)
    traj = stepper.trajectory(i, status)
    traj.route = route
    traj.replans = replans
    return traj
