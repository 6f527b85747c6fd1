"""Intermediate goals: a sequence of tool-point targets before the final one (beyond the paper).

The paper (section IV) leaves as future work the remedy for the local method's own trap (the arm
reaches round the wrong side of an obstacle and is too short on that route): first move into a
globally different regime, represented as an intermediate goal, then switch the reaching
forcelet to the final target and run the same local dynamics. This module is that goal sequence;
``forcelets/planning/detour.py`` is the planner that finds one. docs/EQUATIONS.md § Intermediate goals.

- The goals are points for the **tool point** only (world frame, m). Only the reaching
  forcelet's target g (eq. 4–9) changes; every forcelet stays the paper's. An elbow goal would
  need a second reaching term on another point of the arm: a new forcelet, not a new target.
- **Orientation** keeps the final object axis throughout (a_obj of eq. 10–15 does not change);
  its temporal coupling (eq. 13–14) sees the distance d to the *current* goal, as the reaching
  forcelet does, so the grasp axis settles while the tool approaches each goal.
- **Switching**: goal k is done when the tool comes within ``switch_radius_m`` of it (the reaching
  forcelet's d ≤ r_switch, judged at the state where :func:`switch_goal` runs); from the next Euler
  step on, g is goal k + 1 (or the final target). The stuck/cycle progress memory restarts at a
  switch (the new d is judged from the new goal). The verdict ``reached`` is possible only once
  the last intermediate goal is done: success is still the final target, within the same time
  limit (the detour included), by the same criteria.
- With no goals (G = 0) nothing of this runs but one integer comparison per step, and every
  trajectory is bit-identical to the engine without this module (a test; docs/MEASUREMENTS.md
  § intermediate-goals-off).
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
