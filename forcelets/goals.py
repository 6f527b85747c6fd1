"""Intermediate goals: a sequence of tool-point targets before the final one (beyond the paper).

The remedy the paper (section IV) leaves as future work for the local method's trap: goals of the
tool point before the target, the reaching forcelet switched from one to the next when the tool
comes within ``switch_radius_m`` (:func:`switch_goal`); ``forcelets/planning/detour.py`` is the planner
that finds them. The method: docs/EQUATIONS.md § Intermediate goals (the goal sequence, what
orientation keeps, the switching criterion, the verdict). The switch radius:
docs/MEASUREMENTS.md § intermediate-goals-planner. With no goals nothing of this runs but one
integer comparison per step and every trajectory is bit-identical (a test;
docs/MEASUREMENTS.md § intermediate-goals-off).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from forcelets._jit import njit

__all__ = ["DEFAULT_SWITCH_RADIUS_M", "GoalArrays", "G_INDEX", "switch_goal"]

DEFAULT_SWITCH_RADIUS_M = 0.04  # m, why: docs/MEASUREMENTS.md § intermediate-goals-planner
G_INDEX = 0  # state[G_INDEX]: the current goal (0..G-1 an intermediate one, G the final target)


class GoalArrays(NamedTuple):
    """The goal sequence as compiled code reads it. ``state`` is written by the loop."""

    points_m: np.ndarray  # (G, 3) the intermediate goals of the tool point, in order (world, m)
    final_target_m: np.ndarray  # (3,) the task's target
    switch_radius_m: float  # goal k is done at d ≤ this
    state: np.ndarray  # (1 + G,) int64: [G_INDEX] the current goal; [1 + k] the step goal k was done (-1: not yet)

    @classmethod
    def new(cls, points_m, final_target_m, switch_radius_m: float = DEFAULT_SWITCH_RADIUS_M) -> GoalArrays:
        points = np.array(points_m, dtype=float).reshape(-1, 3)
        state = np.full(1 + points.shape[0], -1, dtype=np.int64)
        state[G_INDEX] = 0
        return cls(points, np.array(final_target_m, dtype=float).reshape(3), float(switch_radius_m), state)

    @property
    def pending(self) -> bool:
        return int(self.state[G_INDEX]) < self.points_m.shape[0]


@njit(inline="always")
def switch_goal(goals, target, d, i):
    """At state i with distance d to the current goal: when it is an intermediate goal and d ≤ the
    switch radius, write the next goal into ``target`` (the reaching forcelet's g, (3,)) and return
    True (the caller restarts its progress memory)."""
    k = goals.state[G_INDEX]
    n_goals = goals.points_m.shape[0]
    if k >= n_goals or d > goals.switch_radius_m:
        return False
    goals.state[1 + k] = i
    goals.state[G_INDEX] = k + 1
    for r in range(3):
        target[r] = goals.points_m[k + 1, r] if k + 1 < n_goals else goals.final_target_m[r]
    return True


def distance_to_final(p_tool, goals: GoalArrays) -> float:
    """|g_final − p| (m), for a verdict that ended before the last switch."""
    return float(np.linalg.norm(goals.final_target_m - np.asarray(p_tool, dtype=float)))
