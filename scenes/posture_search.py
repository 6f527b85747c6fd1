"""The one posture search of the offline design scripts: seeded restarts of a local optimiser, the best
accepted optimum kept (inverse kinematics with a human-like posture).

Three programmes run it, differing only in its parameters (:func:`search`): how a restart's seed
posture is drawn, the local optimiser, which optimum is accepted, how many restarts.

- The default scene's start (scenes/_default_start.py) and the showcases' grid postures
  (scenes/_showcase_design.py): :func:`soft_posture`, L-BFGS-B on :func:`posture_cost` (soft terms:
  the tool point where wanted, the grasp axis vertical, the upper arm down, the forearm and the hand
  forward, a margin from every joint limit, every link above the table) from seeds uniform in
  0.8 × the limits; the default start accepts only optima clear of its obstacle.
- The survey's six starts (scenes/survey/starts.py): SLSQP on a constrained programme
  (scenes/survey/posture.py), each seed first brought to the start position, from seeds in the
  middle 90 % of each range; more restarts while none is feasible.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from scipy.optimize import OptimizeResult, minimize

import robots

MARGIN_RAD = 0.4  # rad, the distance from every joint limit posture_cost wants
MIN_LINK_HEIGHT_M = 0.08  # m, every segment end point above the table (z = 0)
SOFT_DRAW_FRACTION = 0.8  # soft_posture's seeds: uniform in this fraction of the limits


class Search(NamedTuple):
    """What :func:`search` found."""

    best: OptimizeResult | None  # the accepted optimum of least cost (the first of equals); None: none accepted
    restarts: int  # local searches run
    accepted: int  # optima accepted


def search(local: Callable[[np.ndarray], OptimizeResult], draw: Callable[[np.random.Generator], np.ndarray], *,
           restarts: int, seed: int, accept: Callable[[OptimizeResult], bool] | None = None,
           max_restarts: int | None = None) -> Search:
    """``restarts`` local searches, ``local(draw(rng))`` with ``rng = numpy.random.default_rng(seed)``;
    the optimum of least ``fun`` among those ``accept`` takes (every one where it is None) is kept. Where
    none is accepted after ``restarts``, more run, up to ``max_restarts`` in all."""
    if restarts < 1:
        raise ValueError(f"restarts must be at least 1, got {restarts}")
    limit = restarts if max_restarts is None else max(restarts, max_restarts)
    rng = np.random.default_rng(seed)
    best, tried, accepted = None, 0, 0
    while tried < restarts or (best is None and tried < limit):
        tried += 1
        res = local(draw(rng))
        if accept is None or accept(res):
            accepted += 1
            if best is None or res.fun < best.fun:
                best = res
    return Search(best, tried, accepted)


def draw_within_limits(robot: robots.Robot, fraction: float) -> Callable[[np.random.Generator], np.ndarray]:
    """Seed postures uniform in ``fraction`` × each joint's limits."""
    lo, hi = fraction * robot.lower_rad, fraction * robot.upper_rad
    return lambda rng: rng.uniform(lo, hi)


def draw_middle_of_ranges(robot: robots.Robot, fraction: float) -> Callable[[np.random.Generator], np.ndarray]:
    """Seed postures uniform in the middle ``fraction`` of each joint's range (for ranges symmetric about 0,
    as CoRA's are, ``fraction`` × a uniform draw within the limits)."""
    lo, hi = robot.lower_rad, robot.upper_rad
    mid = 0.5 * (lo + hi)
    return lambda rng: mid + fraction * (rng.uniform(lo, hi) - mid)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def posture_cost(q: np.ndarray, robot: robots.Robot, tool_m: np.ndarray) -> float:
    """The soft programme's cost: the tool point at ``tool_m`` (world, m; the dominant term), held the way
    a person holds the right arm over a table (the grasp axis vertical, the upper arm down, the forearm and
    the hand forward), at least :data:`MARGIN_RAD` from every joint limit, every link above the table."""
    names = [s.name for s in robot.segments]
    p, axis = robot.tool_pose(q)
    P = robot.segment_points(q)

    def direction(segment: str) -> np.ndarray:
        k = names.index(segment)
        return _unit(P[2 * k + 1] - P[2 * k])

    cost = 100.0 * float(np.sum((p - tool_m) ** 2))  # tool point where wanted (dominant)
    cost += 1.0 * (1.0 - axis[2])  # grasp axis vertical
    cost += 0.3 * (1.0 + direction("upper_arm_roll_link")[2])  # upper arm down
    cost += 0.3 * (1.0 - direction("forearm_roll_link")[0])  # forearm forward
    cost += 0.1 * (1.0 - direction("hand_link")[0])  # hand forward
    margin = np.minimum(q - robot.lower_rad, robot.upper_rad - q)
    cost += 5.0 * float(np.sum(np.clip(MARGIN_RAD + 0.1 - margin, 0.0, None) ** 2))
    lowest = float(P[2:, 2].min())  # the trunk segment starts on the table
    cost += 50.0 * max(0.0, MIN_LINK_HEIGHT_M - lowest) ** 2
    return cost


def soft_posture(robot: robots.Robot, tool_m: np.ndarray, *, restarts: int, seed: int,
                 accept: Callable[[OptimizeResult], bool] | None = None) -> Search:
    """:func:`search` on :func:`posture_cost` for the tool point ``tool_m``: L-BFGS-B within the joint
    limits, from seeds uniform in :data:`SOFT_DRAW_FRACTION` × the limits."""
    tool_m = np.asarray(tool_m, dtype=float)
    bounds = list(zip(robot.lower_rad, robot.upper_rad))

    def local(x0: np.ndarray) -> OptimizeResult:
        return minimize(posture_cost, x0, args=(robot, tool_m), method="L-BFGS-B", bounds=bounds)

    return search(local, draw_within_limits(robot, SOFT_DRAW_FRACTION), restarts=restarts, seed=seed, accept=accept)
