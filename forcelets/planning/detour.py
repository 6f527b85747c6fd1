"""The planner of intermediate goals (beyond the paper): roll the movement out as it is; when it is
not reached, roll out candidate goal sequences around the obstacle it came closest to, in a fixed
order, and take the first that is reached (:func:`plan_movement`, :class:`Plan`). Deterministic; its
compute is measured and returned. The method: docs/EQUATIONS.md § Intermediate goals; the candidates
and their order: docs/MEASUREMENTS.md § intermediate-goals-planner.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from forcelets.compose import Gains, Switches
from forcelets.integrate import integrate
from forcelets.trajectory import Task, Trajectory
from robots.geometry import Box, Cylinder, Sphere

__all__ = [
    "CATALOGUE",
    "Plan",
    "PlannerParams",
    "candidate_catalogue",
    "candidate_sequences",
    "compute_summary",
    "plan_movement",
]


class PlannerParams(NamedTuple):
    """The planner's parameters (chosen on the survey's even cases; docs/MEASUREMENTS.md
    § intermediate-goals-planner)."""

    switch_radius_m: float = 0.04  # a goal is done at d ≤ this (forcelets/goals.py)
    above_m: tuple = (0.08, 0.16)  # m above the obstacle's top
    side_m: tuple = (0.12, 0.20)  # m beyond the obstacle's side, across the start–target line
    max_rollouts: int = 8  # candidate rollouts at most (the direct one not counted)
    # tried in turn: the greedy cover of the even half's rescues, then the next best there
    order: tuple = (
        "side_behind_other",
        "front_same",
        "behind_same",
        "up0",
        "side_same1",
        "side_other0",
        "behind_other",
        "high_other",
    )


class Plan(NamedTuple):
    """What the planner did for one movement."""

    goals: np.ndarray  # (G, 3) m, the intermediate goals of the movement returned (G = 0: none)
    source: str  # "direct" (no goal needed), "planner" (found), "none" (none found), "scene" (user's)
    compute_s: float  # wall time of all its rollouts, the direct one included
    rollouts: int  # movements integrated


def _half_extents(obstacle) -> np.ndarray:
    """Half-extents (3,) of the obstacle's world-axis-aligned bounding box."""
    if isinstance(obstacle, Sphere):
        return np.full(3, float(obstacle.radius))
    if isinstance(obstacle, Cylinder):
        a = np.abs(np.asarray(obstacle.axis, dtype=float))
        return 0.5 * obstacle.length * a + obstacle.radius * np.sqrt(np.clip(1.0 - a * a, 0.0, 1.0))
    if isinstance(obstacle, Box):
        return np.abs(obstacle.rotation) @ (0.5 * np.asarray(obstacle.size, dtype=float))
    raise TypeError(f"unsupported obstacle type {type(obstacle).__name__}")


def _frame(p_start, target) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    e3 = np.array([0.0, 0.0, 1.0])
    e1 = np.asarray(target, dtype=float) - np.asarray(p_start, dtype=float)
    e1[2] = 0.0
    if np.linalg.norm(e1) < 1e-6:
        e1 = np.array([1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(e3, e1), e3


CATALOGUE = (
    "up0",
    "up1",
    "side_other0",
    "side_same0",
    "side_other1",
    "side_same1",
    "behind_other",
    "behind_same",
    "front_other",
    "front_same",
    "side_behind_other",
    "side_behind_same",
    "side_up_other",
    "side_up_same",
    "up_behind",
    "high_other",
    "high_same",
    "over_target0",
    "over_target1",
    "up_over_target",
    "beyond_target",
)


def candidate_catalogue(
    p_start, target, obstacle, p_end=None, params: PlannerParams = PlannerParams()
) -> dict[str, np.ndarray]:
    """Every candidate goal sequence ((G, 3) arrays) around one obstacle, by name (see CATALOGUE).

    In the obstacle's frame (e1 horizontal from the tool's start to the target, e3 up, e2 = e3 ×
    e1), with its half-extents plus clearances: ``up`` above its top, ``side`` beside it,
    ``behind``/``front`` beside it and past / before it along e1, ``high`` beside it at its top's
    height, two-goal sequences (``side_behind``, ``side_up``, ``up_behind``), and points over the
    target or past it (``over_target``, ``up_over_target``, ``beyond_target``). ``other`` is the
    side of the start–target line opposite to where the direct movement ended (``p_end``; + e2
    when None), ``same`` that side.
    """
    c = np.asarray(obstacle.center, dtype=float)
    e1, e2, e3 = _frame(p_start, target)
    half = _half_extents(obstacle)
    top = float(half[2])
    lateral = float(np.abs(e2) @ half)
    along = float(np.abs(e1) @ half)
    other = 1.0
    if p_end is not None and float((np.asarray(p_end) - c) @ e2) > 0.0:
        other = -1.0  # the direct movement ended on the + side
    h0, h1 = params.above_m
    s0, s1 = params.side_m
    out: dict[str, np.ndarray] = {"up0": np.array([c + (top + h0) * e3]), "up1": np.array([c + (top + h1) * e3])}
    for name, sign in (("other", other), ("same", -other)):
        side0 = c + sign * (lateral + s0) * e2
        out[f"side_{name}0"] = np.array([side0])
        out[f"side_{name}1"] = np.array([c + sign * (lateral + s1) * e2])
        out[f"behind_{name}"] = np.array([side0 + (along + s0) * e1])
        out[f"front_{name}"] = np.array([side0 - (along + s0) * e1])
        out[f"side_behind_{name}"] = np.array([side0, side0 + (along + s0) * e1])
        out[f"side_up_{name}"] = np.array([side0, c + 0.5 * (top + h0) * e3 + (lateral + s0) * e1])
        out[f"high_{name}"] = np.array([side0 + top * e3])
    out["up_behind"] = np.array([c + (top + h0) * e3, c + (top + h0) * e3 + (along + s0) * e1])
    g = np.asarray(target, dtype=float)
    out["over_target0"] = np.array([g + h0 * e3])
    out["over_target1"] = np.array([g + h1 * e3])
    out["up_over_target"] = np.array([c + (top + h0) * e3, g + h0 * e3])
    out["beyond_target"] = np.array([g + s0 * e1 + h0 * e3])
    return out


def candidate_sequences(
    p_start, target, obstacle, p_end=None, params: PlannerParams = PlannerParams()
) -> list[np.ndarray]:
    """The candidate goal sequences in the order they are tried (``params.order`` of
    :func:`candidate_catalogue`)."""
    catalogue = candidate_catalogue(p_start, target, obstacle, p_end, params)
    return [catalogue[name] for name in params.order]


def _nearest_obstacle(task: Task, traj: Trajectory):
    if len(task.obstacles) == 1 or traj.clearance.shape[1] == 0:
        return task.obstacles[0]
    # the obstacle the capsules came closest to: recompute per obstacle is not recorded, so take
    # the one nearest to the straight line from the start to the target
    p0 = traj.p_tool[0]
    g = task.target_position
    seg = g - p0
    best, best_d = task.obstacles[0], np.inf
    for o in task.obstacles:
        u = float(np.clip((np.asarray(o.center) - p0) @ seg / max(float(seg @ seg), 1e-12), 0.0, 1.0))
        dist = float(np.linalg.norm(p0 + u * seg - o.center))
        if dist < best_d:
            best, best_d = o, dist
    return best


def plan_movement(
    robot,
    task: Task,
    q0,
    gains: Gains = Gains(),
    switches: Switches = Switches(),
    params: PlannerParams = PlannerParams(),
    **integrate_kwargs,
) -> Trajectory:
    """The movement with intermediate goals where it needs them (see the module docstring).

    ``task.intermediate_goals`` given (a user's): they are used as they are, no search. Keyword
    arguments go through to :func:`forcelets.integrate` (duration_s, dt_s, dq0, criteria, path,
    should_stop, chunk_steps). Returns the trajectory of the movement chosen, with ``.plan`` set.
    """
    t0 = time.perf_counter()
    if task.intermediate_goals.shape[0]:
        traj = integrate(robot, task, q0, gains, switches, **integrate_kwargs)
        traj.plan = Plan(task.intermediate_goals, "scene", time.perf_counter() - t0, 1)
        return traj
    direct = integrate(robot, task, q0, gains, switches, **integrate_kwargs)
    rollouts = 1
    if direct.verdict.outcome == "reached" or not task.obstacles or direct.verdict.steps == 0:
        direct.plan = Plan(np.zeros((0, 3)), "direct", time.perf_counter() - t0, rollouts)
        return direct
    obstacle = _nearest_obstacle(task, direct)
    for goals in candidate_sequences(direct.p_tool[0], task.target_position, obstacle, direct.p_tool[-1], params)[
        : params.max_rollouts
    ]:
        traj = integrate(robot, task.with_goals(goals, params.switch_radius_m), q0, gains, switches, **integrate_kwargs)
        rollouts += 1
        if traj.verdict.outcome == "reached":
            traj.plan = Plan(goals, "planner", time.perf_counter() - t0, rollouts)
            return traj
    direct.plan = Plan(np.zeros((0, 3)), "none", time.perf_counter() - t0, rollouts)
    return direct


def compute_summary(compute_ms) -> dict:
    """Median, 95th percentile and maximum (ms) of the planner's compute over movements."""
    ms = np.asarray(list(compute_ms), dtype=float)
    if ms.size == 0:
        return {"movements": 0}
    return {
        "movements": int(ms.size),
        "median_ms": float(np.median(ms)),
        "p95_ms": float(np.percentile(ms, 95)),
        "max_ms": float(ms.max()),
        "total_s": float(ms.sum() / 1000.0),
    }
