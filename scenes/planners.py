"""Which planner moves a scene: the attractor engine (:func:`scenes.simulate`), the pink baseline
(:func:`forcelets.planning.pink.integrate_pink`, the optional extra ``baselines``) or the open-loop
baseline "ompl" (:func:`forcelets.planning.open_loop.integrate_open_loop`: OMPL's route timed by TOPP-RA,
executed as it is; docs/MBM.md § The open-loop baseline).

>>> import scenes
>>> from scenes.planners import simulate_with
>>> traj = simulate_with(scenes.load_bundled("default"), "pink")   # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any

import forcelets
from scenes.scene import Scene
from scenes.simulation import simulate

__all__ = ["PLANNERS", "pink_gains", "planner_gains", "simulate_with"]

PLANNERS = ("attractor", "pink", "ompl")


def pink_gains(name_or_gains=None):
    """The pink gain set named (``natural``, ``speed-matched``; None: natural), or the one given."""
    from forcelets.planning.pink import GAIN_SETS, NATURAL, PinkGains

    if name_or_gains is None:
        return NATURAL
    if isinstance(name_or_gains, PinkGains):
        return name_or_gains
    if isinstance(name_or_gains, dict):
        return PinkGains(**name_or_gains)
    try:
        return GAIN_SETS[name_or_gains]
    except KeyError:
        raise ValueError(f"unknown pink gain set {name_or_gains!r}; known: {', '.join(GAIN_SETS)}") from None


def planner_gains(scene: Scene, planner: str, pink_set=None) -> dict:
    """The gains a planner runs a scene with, flat (for survey.json)."""
    if planner == "pink":
        return pink_gains(pink_set).flat()
    if planner == "ompl":  # no gains: the route's and the time law's parameters
        from forcelets.planning.route import RouteParams
        from forcelets.planning.timing import TimingParams

        return {**RouteParams()._asdict(), **TimingParams()._asdict()}
    return scene.gains().flat()


def simulate_with(scene: Scene, planner: str = "attractor", pink_set=None, **kwargs: Any) -> forcelets.Trajectory:
    """The scene's movement by ``planner``: "attractor" is :func:`scenes.simulate` (keyword arguments
    go through); "pink" plans it with the pink baseline from rest at the scene's start, with the gain
    set ``pink_set`` (a name of ``forcelets.planning.pink.GAIN_SETS``, a ``PinkGains``, or None:
    natural), the scene's Δt and time limit, judged by the engine's verdict; "ompl" plans the route from
    the scene's start (``goal_seeds_rad`` seeding its goal search, as with the global route), times it
    and executes it (``planned``: a route and time law found before, executed instead), judged likewise. ``should_stop`` goes through to each."""
    if planner == "attractor":
        return simulate(scene, **kwargs)
    if planner == "ompl":
        from forcelets.planning.open_loop import integrate_open_loop

        unknown = set(kwargs) - {"should_stop", "criteria", "goal_seeds_rad", "planned"}
        if unknown:
            raise ValueError(f"the ompl planner takes no {', '.join(sorted(unknown))}")
        return integrate_open_loop(scene.load_robot(), scene.task(), scene.start, scene.switches,
                                   duration_s=scene.duration_s, dt_s=scene.dt_s, **kwargs)
    if planner != "pink":
        raise ValueError(f"unknown planner {planner!r}; known: {', '.join(PLANNERS)}")
    from forcelets.planning.pink import integrate_pink

    unknown = set(kwargs) - {"should_stop", "chunk_steps", "criteria"}
    if unknown:
        raise ValueError(f"the pink planner takes no {', '.join(sorted(unknown))}")
    task = scene.task()
    if len(task.intermediate_goals):
        task = task.with_goals(())
    return integrate_pink(scene.load_robot(), task, scene.start, pink_gains(pink_set), duration_s=scene.duration_s,
                          dt_s=scene.dt_s, **kwargs)
