"""Running the survey: one case in this process, a chunk of cases (one task), every case on an executor.

:func:`run_survey` maps :func:`simulate_chunk` over any ``concurrent.futures.Executor`` (a local
process pool by default, or ``distributed.Client(address).get_executor()``), chunks of case ids
per task (:func:`map_chunks`, which the MotionBenchMaker benchmark's runner shares, as it shares
:func:`scene_result`, one movement's record). Success is the engine's verdict "reached" (within
the time limit, no collision by the exact referee, the clamp never acted, nothing non-finite). A
start already in collision is reported as "collision" with ``start_in_collision`` true and counts in
the denominator.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed

import numpy as np

import robots
from scenes.planners import simulate_with
from scenes.survey import design
from scenes.survey.design import SurveyCase, case_record
from scenes.survey.moving import moving_case

__all__ = ["CHUNK_SIZE", "ERROR", "map_chunks", "run_survey", "scene_result", "simulate_case", "simulate_chunk"]

CHUNK_SIZE = 50
ERROR = "error"  # a case whose simulation raised (a bug, not a verdict); counts as a failure


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def scene_result(scene, planner: str = "attractor", pink_set=None, goal_seeds_rad=()) -> dict:
    """One scene's movement as the fields of a result record: the exact referee's check of the start
    (a start in collision: outcome "collision", ``start_in_collision`` true, no movement), else the
    movement by ``planner`` and its verdict (``sim_s`` the movement's own wall time; ``planner_ms``
    and ``goals`` where intermediate goals were planned; ``route`` ("found" or why not) and
    ``route_ms`` where a global route was planned, ``goal_seeds_rad`` seeding its goal search)."""
    out: dict = {}
    robot = scene.load_robot()  # cached per worker (scenes.scene.load_robot)
    start = robots.CollisionReferee(robot, scene.obstacles).check(np.array(scene.start))
    if start.in_collision:
        out.update(outcome="collision", time_s=0.0, reached=False, clamp_events=0,
                   min_clearance_m=_finite(start.clearance_m), collision_link=start.link,
                   start_in_collision=True, final_distance_m=None, steps=0)
    else:
        t_sim = time.perf_counter()
        seeds = {"goal_seeds_rad": goal_seeds_rad} if len(goal_seeds_rad) else {}
        traj = simulate_with(scene, planner, pink_set, **seeds)
        out["sim_s"] = round(time.perf_counter() - t_sim, 5)  # the movement alone (compute per step)
        v = traj.verdict
        out.update(path_m=round(float(np.linalg.norm(np.diff(traj.p_tool, axis=0), axis=1).sum()), 5),
                   peak_speed_m_s=round(float(traj.speed.max()), 5))
        if traj.plan is not None:
            out.update(planner_ms=round(1000.0 * traj.plan.compute_s, 3), goals=len(traj.goals))
        if traj.route is not None:
            out.update(route=traj.route.failure or "found", route_ms=round(1000.0 * traj.route.compute_s, 3))
        out.update(outcome=v.outcome, time_s=float(v.time_s), reached=bool(v.reached),
                   clamp_events=int(v.clamp_events), min_clearance_m=_finite(v.min_clearance_m),
                   collision_link=v.collision_link, start_in_collision=False,
                   final_distance_m=_finite(v.final_distance_m), steps=int(v.steps))
        if v.velocity_joint >= 0:  # the robot's rate limits measured (forcelets/rates.py); unrounded: judged
            out.update(velocity_ratio=float(v.velocity_ratio), acceleration_ratio=float(v.acceleration_ratio),
                       jerk_ratio=float(v.jerk_ratio), chatter_steps=int(v.chatter_steps))  # against 1 + 10⁻⁶
    return out


def simulate_case(key: str | int | SurveyCase, robot: str = design.DEFAULT_ROBOT,
                  intermediate_goals: bool | None = None, planner: str = "attractor", pink_set=None,
                  gains: dict | None = None, moving_obstacle_m_s: float | None = None,
                  global_route: bool | None = None) -> dict:
    """Simulate one case in this process and return its small result record (an id or index: on
    ``robot``'s design; a :class:`SurveyCase` carries its robot; ``intermediate_goals`` True or False
    turns the planner on or off, None leaves the robot's default (docs/ROBOTS.md ``defaults``); where
    it is on, its compute is in ``planner_ms``). ``planner``: "attractor" (the engine) or "pink"
    (the baseline, with the gain set ``pink_set``: scenes/planners.py); the record adds the path
    length of the tool (``path_m``) and its peak speed (``peak_speed_m_s``). ``gains``: the engine's
    gain overrides (flat names, as a scene's ``gains:``) for every case (a sweep's point). With
    ``moving_obstacle_m_s``: the obstacle crossing the start–target line at that speed
    (:func:`scenes.survey.moving.moving_case`). ``global_route`` True or False turns the global route
    (beyond the paper, forcelets/planning/route.py) on or off over the scene's switch; None leaves it."""
    rec = key if isinstance(key, SurveyCase) else case_record(key, robot)
    t0 = time.perf_counter()
    out = {"id": rec.id, "index": rec.index}
    try:
        scene = design.case(rec)  # looked up on the module, so that a test can substitute the scene
        if moving_obstacle_m_s is not None:
            scene = moving_case(rec, moving_obstacle_m_s)
        if gains:
            scene = scene.with_gains(**gains)
        if intermediate_goals is not None and intermediate_goals != scene.switches.intermediate_goals:
            scene = scene.with_changes(switches=dataclasses.replace(scene.switches,
                                                                    intermediate_goals=intermediate_goals))
        if global_route is not None and global_route != scene.switches.global_route:
            scene = scene.with_changes(switches=dataclasses.replace(scene.switches, global_route=global_route))
        out.update(scene_result(scene, planner, pink_set))
    except Exception as exc:  # a bug, not a verdict: reported as its own class
        out.update(outcome=ERROR, time_s=0.0, reached=False, clamp_events=0, min_clearance_m=None,
                   collision_link="", start_in_collision=False, final_distance_m=None, steps=0,
                   error=f"{type(exc).__name__}: {exc}")
    out["wall_s"] = round(time.perf_counter() - t0, 4)
    return out


def simulate_chunk(keys: Sequence[str | int], robot: str = design.DEFAULT_ROBOT,
                   intermediate_goals: bool | None = None, planner: str = "attractor", pink_set=None,
                   gains: dict | None = None, moving_obstacle_m_s: float | None = None,
                   global_route: bool | None = None) -> list[dict]:
    """One task of the runner: simulate a chunk of cases (given by id or index) on ``robot``."""
    return [simulate_case(k, robot, intermediate_goals, planner, pink_set, gains, moving_obstacle_m_s, global_route)
            for k in keys]


def map_chunks(task: Callable[..., list], chunks: Sequence[Sequence], args: tuple = (),
               executor: Executor | None = None, workers: int | None = None,
               progress: Callable[[int], object] | None = None) -> Iterator[list]:
    """``task(chunk, *args)`` for every chunk on ``executor`` (None: a local process pool of ``workers``
    spawned processes, default the CPU count, for the call), yielding each chunk's results as it
    finishes; ``progress(len(chunk))`` after each. An error, or the caller's interrupt, cancels the
    chunks not begun. The survey's runner, and the MotionBenchMaker benchmark's (scenes/mbm/run.py)."""
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1,
                                       mp_context=multiprocessing.get_context("spawn"))
    futures: dict = {}
    try:
        futures = {executor.submit(task, chunk, *args): len(chunk) for chunk in chunks}
        for future in as_completed(futures):
            yield future.result()
            if progress is not None:
                progress(futures[future])
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)


def run_survey(selection: Iterable[SurveyCase | str | int], executor: Executor | None = None, *,
               workers: int | None = None, chunk_size: int = CHUNK_SIZE,
               progress: Callable[[int], object] | None = None, robot: str | None = None,
               intermediate_goals: bool | None = None, planner: str = "attractor", pink_set=None,
               gains: dict | None = None, moving_obstacle_m_s: float | None = None,
               global_route: bool | None = None) -> list[dict]:
    """Simulate every case of ``selection`` and return their results in the selection's order.

    ``executor``: any ``concurrent.futures.Executor`` (e.g. ``distributed.Client(addr).get_executor()``);
    None makes a local process pool of ``workers`` processes (default: the CPU count) for the call.
    Each task is a chunk of ``chunk_size`` case ids. ``progress(n)`` is called with the number of
    cases each finished chunk held (e.g. a tqdm bar's ``update``). ``robot``: whose design (default:
    the robot of the selection's :class:`SurveyCase` records, else CoRA); one robot per call.
    ``planner``, ``pink_set``: which planner moves the cases; ``gains``: the engine's gain overrides;
    ``global_route``: the global route's switch over the cases' (:func:`simulate_case`).
    """
    selection = list(selection)
    robots_given = {c.robot for c in selection if isinstance(c, SurveyCase)}
    if robot is None:
        if len(robots_given) > 1:
            raise ValueError(f"a survey runs on one robot; the selection holds {sorted(robots_given)}")
        robot = robots_given.pop() if robots_given else design.DEFAULT_ROBOT
    elif robots_given - {robot}:
        raise ValueError(f"run_survey(robot={robot!r}) got cases of {sorted(robots_given - {robot})}")
    ids = [c.id if isinstance(c, SurveyCase) else case_record(c, robot).id for c in selection]
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
    chunks = [ids[i:i + chunk_size] for i in range(0, len(ids), chunk_size)]
    results: dict[str, dict] = {}
    for chunk_results in map_chunks(simulate_chunk, chunks, (robot, intermediate_goals, planner, pink_set, gains,
                                                             moving_obstacle_m_s, global_route), executor, workers, progress):
        for r in chunk_results:
            results[r["id"]] = r
    return [results[i] for i in ids]
