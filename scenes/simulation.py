"""Running a scene: :func:`simulate` (its robot comes from :func:`scenes.scene.load_robot`, cached)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import forcelets
from forcelets.planning.detour import PlannerParams, plan_movement
from scenes.scene import Scene

if TYPE_CHECKING:  # imported where it is used: the planner (OMPL) only with the route on
    from forcelets.planning.replan import ReplanParams

__all__ = ["simulate"]


def simulate(scene: Scene, planner: PlannerParams = PlannerParams(), goal_seeds_rad=(),
             replan: ReplanParams | None = None, **kwargs: Any) -> forcelets.Trajectory:
    """Integrate the scene's movement: ``forcelets.integrate`` with the scene's robot, task, start,
    gains, switches, duration and dt. Keyword arguments go through to it (``should_stop``,
    ``path``, ``criteria``, ``chunk_steps``); a ``should_stop`` that fires raises
    :class:`forcelets.Cancelled`.

    With ``forcelets: {intermediate_goals: true}`` the movement goes through the scene's own
    intermediate goals, or, when it has none, through those the planner finds
    (:func:`forcelets.planning.detour.plan_movement` with ``planner``); the trajectory's ``plan`` says
    which, and what the planner spent. With ``forcelets: {global_route: true}`` (over intermediate goals)
    a route in joint space is planned and followed (:func:`forcelets.planning.route.follow_route`); the
    trajectory's ``route`` is the planner's; ``goal_seeds_rad`` (goal configurations, rad, e.g. an MBM
    request's) seed its goal search and are unused with the switch off. When an obstacle moves onto the
    route, it is replanned while the movement goes on (``replan``, default ReplanParams(); the
    trajectory's ``replans``: :func:`forcelets.planning.replan_run.follow_route_replanning`); nothing moving, or ``replan.enabled``
    False, the route planned at the start is followed."""
    robot = scene.load_robot()
    if scene.switches.global_route:  # beyond the paper: a route planned in joint space, followed (over goals)
        from forcelets.planning.replan import ReplanParams
        from forcelets.planning.replan_run import follow_route_replanning

        return follow_route_replanning(robot, scene.task(), scene.start, scene.gains(), scene.switches,
                                       goal_seeds_rad=goal_seeds_rad, replan=replan or ReplanParams(),
                                       duration_s=scene.duration_s, dt_s=scene.dt_s, dq0=scene.start_velocity,
                                       **kwargs)
    if scene.switches.intermediate_goals:
        return plan_movement(robot, scene.task(), scene.start, scene.gains(), scene.switches, planner,
                             duration_s=scene.duration_s, dt_s=scene.dt_s, dq0=scene.start_velocity, **kwargs)
    return forcelets.integrate(robot, scene.task(), scene.start, scene.gains(), scene.switches,
                               duration_s=scene.duration_s, dt_s=scene.dt_s, dq0=scene.start_velocity, **kwargs)
