"""Running MotionBenchMaker problems: one in this process, a chunk (one task), a selection on workers.

:func:`run_benchmark` maps :func:`simulate_chunk` over the survey's executors
(:func:`scenes.survey.run.map_chunks`: a local process pool, or any ``concurrent.futures.Executor``);
each problem is moved by :func:`scenes.survey.run.scene_result`, the survey's own record of one
movement (the referee's start check, the movement, its verdict), or by the open-loop baseline
(``planner="ompl"``: :func:`open_loop_result`). A problem that must be excluded
(docs/MBM.md § Exclusions) is recorded as outcome ``excluded`` with its reason and counts in no
denominator; a problem whose reading or movement raised is ``error`` (a bug, counted as a failure).
With the global route on, and for the open-loop baseline, the request's goal configuration seeds the
route's goal search (docs/MEASUREMENTS.md § global-route-following). With ``moving_obstacle_m_s`` the
problem gains the crossing sphere (scenes/mbm/moving.py), the same for every planner. Every movement
adds its joint-space path length, its largest joint jerk and that jerk's share of the limit
(:func:`movement_measures`; docs/MBM.md § Report).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from pathlib import Path

import numpy as np

import robots
from forcelets.planning.open_loop import plan_open_loop
from forcelets.planning.route import Route
from forcelets.planning.timing import TimeLaw
from forcelets.resample import largest_jerk
from scenes.mbm.moving import crossing, with_moving_sphere
from scenes.mbm.problems import open_problems, parse_id
from scenes.mbm.treatment import EXCLUDED, goal_configuration, problem_scene
from scenes.scene import Scene
from scenes.survey.run import ERROR, map_chunks, scene_result

__all__ = ["CHUNK_SIZE", "EXCLUDED", "NO_ROUTE", "NO_TIME_LAW", "PLANNERS", "movement_measures", "open_loop_result",
           "run_benchmark", "simulate_chunk", "simulate_problem"]

CHUNK_SIZE = 10  # problems per task: 700 problems, 70 tasks (a movement with goals can take seconds)
PLANNERS = ("attractor", "ompl")  # the engine (alone, with goals or the route), the open-loop baseline
NO_ROUTE = "no_route"  # the open-loop baseline's outcome when OMPL found none (``reason``: the planner's)
NO_TIME_LAW = "no_time_law"  # ... when TOPP-RA found no time law (``reason``: why)


def movement_measures(traj, jerk_limit_rad_s3: np.ndarray | None) -> dict:
    """The movement's joint-space path length (``path_rad``), its largest joint jerk (``max_jerk_rad_s3``,
    of the movement at the controller's rate: forcelets/resample.py) and the largest share of a
    joint's jerk limit (``jerk_ratio``; None without limits)."""
    finite = np.isfinite(traj.q).all(axis=1) & np.isfinite(traj.dq).all(axis=1)
    rows = int(np.argmin(finite)) if not finite.all() else len(finite)
    q = traj.q[:rows]
    out: dict = {"path_rad": round(float(np.linalg.norm(np.diff(q, axis=0), axis=1).sum()), 5),
                 "max_jerk_rad_s3": None, "jerk_ratio": None}
    if rows >= 2:
        jerk = largest_jerk(traj.t[:rows], q, traj.dq[:rows]).value
        out["max_jerk_rad_s3"] = round(float(jerk.max()), 3)
        if jerk_limit_rad_s3 is not None:
            out["jerk_ratio"] = round(float(np.max(jerk / jerk_limit_rad_s3)), 4)
    return out


def _jerk_limits(robot: robots.Robot) -> np.ndarray | None:
    return None if robot.rate_limits is None else robot.rate_limits.jerk_rad_s3


def open_loop_result(scene: Scene, goal_seeds_rad=(), planned: tuple[Route, TimeLaw | None] | None = None) -> dict:
    """The open-loop baseline's record of ``scene`` (forcelets/planning/open_loop.py): its route planned
    (or ``planned``, the same route and law found before, e.g. for the moving sphere), timed and
    executed under the verdict; outcome :data:`NO_ROUTE` or :data:`NO_TIME_LAW` with the reason where
    it has nothing to execute. ``planning_ms`` is the route's and the time law's compute."""
    robot = scene.load_robot()
    start = np.array(scene.start)
    route, law = planned if planned is not None else plan_open_loop(robot, scene.task(), start, scene.dt_s,
                                                                    goal_seeds_rad=goal_seeds_rad)
    timing_ms = None if law is None else round(1000.0 * law.compute_s, 3)
    out: dict = {"route": route.failure or "found", "route_ms": round(1000.0 * route.compute_s, 3),
                 "planning_ms": round(1000.0 * route.compute_s + (timing_ms or 0.0), 3)}
    if law is None or not law.found:
        out.update(outcome=NO_ROUTE if law is None else NO_TIME_LAW, reason=route.failure if law is None else law.failure,
                   time_s=0.0, reached=False, clamp_events=0, min_clearance_m=None, collision_link="", steps=0)
        return out
    out["law_s"] = round(law.duration_s, 4)

    def measures(traj) -> dict:
        return movement_measures(traj, _jerk_limits(robot))

    out.update(scene_result(scene, "ompl", measure=measures, planned=(route, law)))
    if out.get("sim_s") is not None:  # compute per movement: the planning's and the execution's
        out["sim_s"] = round(out["sim_s"] + out["planning_ms"] / 1000.0, 5)
    return out


def simulate_problem(pid: str, source: str | Path, intermediate_goals: bool, global_route: bool = False,
                     planner: str = "attractor", moving_obstacle_m_s: float | None = None) -> dict:
    """Problem ``pid`` of the problems at ``source`` (a tar.bz2 or a directory), moved by the engine
    with intermediate goals on or off and the global route on or off, or by the open-loop baseline
    (``planner="ompl"``), with the crossing sphere at ``moving_obstacle_m_s`` (m/s) or without: its
    result record (the survey's fields, ``scenario``, :func:`movement_measures`'; ``excluded`` problems
    carry ``reason``; with the sphere ``sphere_t_s``, when it crosses, and ``sphere_source``)."""
    t0 = time.perf_counter()
    out: dict = {"id": pid, "scenario": parse_id(pid)[0]}
    try:
        if planner not in PLANNERS:
            raise ValueError(f"unknown planner {planner!r}; known: {', '.join(PLANNERS)}")
        problems = open_problems(source)
        open_loop = planner == "ompl"
        scene, exclusion, notes = problem_scene(problems, pid, intermediate_goals and not open_loop,
                                                global_route and not open_loop)
        out.update(notes)
        seeds = [goal_configuration(problems.read(pid)[1], scene.load_robot().joint_names)]
        planned = None
        if exclusion is None and moving_obstacle_m_s is not None:
            cross, route, law = crossing(scene, moving_obstacle_m_s, seeds)
            scene = with_moving_sphere(scene, cross)
            out.update(sphere_t_s=round(cross.time_s, 4), sphere_source=cross.source)
            planned = (route, law)  # the open-loop baseline plans the same route: found once
        if exclusion is not None:
            out.update(outcome=EXCLUDED, reason=exclusion.reason, time_s=0.0, reached=False, clamp_events=0,
                       min_clearance_m=exclusion.clearance_m, collision_link=exclusion.link, steps=0)
        elif open_loop:
            out.update(open_loop_result(scene, seeds, planned))
        else:
            measure = functools.partial(movement_measures, jerk_limit_rad_s3=_jerk_limits(scene.load_robot()))
            # with the route, the request's goal configuration: one seed of the route's goal search
            out.update(scene_result(scene, goal_seeds_rad=seeds if global_route else (), measure=measure))
    except Exception as exc:  # a bug, not a verdict: reported as its own class
        out.update(outcome=ERROR, time_s=0.0, reached=False, clamp_events=0, min_clearance_m=None,
                   collision_link="", steps=0, error=f"{type(exc).__name__}: {exc}")
    out["wall_s"] = round(time.perf_counter() - t0, 4)
    return out


def simulate_chunk(ids: Sequence[str], source: str | Path, intermediate_goals: bool, global_route: bool = False,
                   planner: str = "attractor", moving_obstacle_m_s: float | None = None) -> list[dict]:
    """One task of the runner: a chunk of problems."""
    return [simulate_problem(pid, source, intermediate_goals, global_route, planner, moving_obstacle_m_s)
            for pid in ids]


def run_benchmark(ids: Sequence[str], source: str | Path, *, intermediate_goals: bool, global_route: bool = False,
                  planner: str = "attractor", moving_obstacle_m_s: float | None = None,
                  executor: Executor | None = None, workers: int | None = None, chunk_size: int = CHUNK_SIZE,
                  progress: Callable[[int], object] | None = None) -> list[dict]:
    """Every problem of ``ids`` (from :func:`scenes.mbm.problems.select`), results in their order."""
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r}; known: {', '.join(PLANNERS)}")
    ids = list(ids)
    source = str(Path(source).expanduser().resolve())
    chunks = [ids[i:i + chunk_size] for i in range(0, len(ids), chunk_size)]
    results: dict[str, dict] = {}
    args = (source, intermediate_goals, global_route, planner, moving_obstacle_m_s)
    for chunk_results in map_chunks(simulate_chunk, chunks, args, executor, workers, progress):
        for r in chunk_results:
            results[r["id"]] = r
    return [results[i] for i in ids]
