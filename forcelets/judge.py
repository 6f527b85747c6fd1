"""The judge of a state: record it, then CONTINUE or why the movement ends there (docs/SURVEY.md,
"Success of one movement"): a part of the engine's step (forcelets/stepper.py), on what it reads of a Run
(:class:`Judged`), so that the compiled loop binds those once a call and not the Run's every array once
a step (docs/MEASUREMENTS.md § step-reference-counts).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from forcelets._jit import njit
from forcelets.compose import S_D, S_GAMMA, S_SPEED
from forcelets.goals import G_INDEX, GoalArrays, switch_goal
from forcelets.trajectory import (
    C_CHECKED,
    C_LIMIT_PENDING,
    C_NO_PROGRESS,
    CHECK_COLLISION,
    CONTINUE,
    DIVERGED,
    JOINT_LIMIT,
    P_MAX_SPEED,
    P_REF_D,
    P_REF_GAMMA,
    REACHED,
    STUCK,
    TIMEOUT,
    Criteria,
    Record,
)

__all__ = ["Judged", "judge", "judge_state", "judged_parts"]


@njit(inline="always")
def judge(run, row, i, k):
    """Record state i (composed into ``row``) in record row k and judge it. Returns CONTINUE (take
    the Euler step) or why the movement ends here: DIVERGED (a non-finite value, or a joint faster
    than the criteria allow), CHECK_COLLISION (a capsule within contact range: ask the referee, then
    judge again), JOINT_LIMIT (the clamp acted, not in clip mode), REACHED, STUCK, TIMEOUT. Keeps the
    progress memory and switches to the next intermediate goal. :func:`judge_state` on the Run's parts."""
    return judge_state(judged_parts(run), row, i, k)


class Judged(NamedTuple):
    """What :func:`judge_state` reads of a Run: its arrays and numbers, not the Run whole, so that the
    compiled loop binds them once a call and not the Run's every array once a step (docs/MEASUREMENTS.md
    § step-reference-counts)."""

    q: np.ndarray  # (n,) rad, the state's θ
    dq: np.ndarray  # (n,) rad/s, its θ̇
    p_tool: np.ndarray  # (3,) m, its tool point (world)
    ddq: np.ndarray  # (n,) rad/s², its θ̈
    record: Record
    crit: Criteria
    counters: np.ndarray  # the Run's, C_*
    progress: np.ndarray  # the Run's, P_*
    segment_slack_m: np.ndarray  # (S,) the arm's
    orientation_on: int  # the orientation forcelet's switch
    goals: GoalArrays
    target_position: np.ndarray  # (3,) the reaching target (the next goal's, written at a switch)
    rest_step: int  # the motion's: the steps before which a movement is not judged stuck
    target_rest_step: int  # and before which it is not judged reached
    dt: float  # s
    i_max: int  # the last step


@njit(inline="always")
def judged_parts(run) -> Judged:
    """The :class:`Judged` parts of ``run``."""
    return Judged(
        run.kin.q,
        run.kin.dq,
        run.kin.p_world_tool,
        run.ddq,
        run.record,
        run.crit,
        run.counters,
        run.progress,
        run.arm.segment_slack_m,
        run.sw.orientation,
        run.goals,
        run.task.target_position,
        run.motion.rest_step,
        run.motion.target_rest_step,
        run.dt,
        run.i_max,
    )


@njit
def judge_state(parts, row, i, k):
    """:func:`judge` on ``parts`` (:class:`Judged`)."""
    q, dq, p_tool, ddq, record, crit = parts.q, parts.dq, parts.p_tool, parts.ddq, parts.record, parts.crit
    counters, progress, segment_slack_m, goals = parts.counters, parts.progress, parts.segment_slack_m, parts.goals
    rest_step, target_rest_step, dt, i_max = parts.rest_step, parts.target_rest_step, parts.dt, parts.i_max
    orientation_on, target_position = parts.orientation_on, parts.target_position
    scalars = row.scalars
    n = q.shape[0]
    for j in range(n):
        record.q[k, j] = q[j]
        record.dq[k, j] = dq[j]
    for r in range(3):
        record.p_tool[k, r] = p_tool[r]
    finite = True
    fastest = 0.0
    for j in range(n):
        if not (math.isfinite(q[j]) and math.isfinite(dq[j]) and math.isfinite(ddq[j])):
            finite = False
        fastest = max(fastest, abs(dq[j]))
    if not finite or fastest > crit.max_joint_speed_rad_s:
        return DIVERGED
    for j in range(scalars.shape[0]):
        if not math.isfinite(scalars[j]):
            return DIVERGED
    if counters[C_CHECKED] < i:
        for s in range(row.clearance.shape[0]):
            if row.clearance[s] <= crit.referee_margin_m + segment_slack_m[s]:
                return CHECK_COLLISION
    if counters[C_LIMIT_PENDING] != 0:
        return JOINT_LIMIT
    d = scalars[S_D]
    speed = scalars[S_SPEED]
    orientation_on = orientation_on != 0
    if (
        goals.state[G_INDEX] >= goals.points_m.shape[0]
        and d <= crit.reach_tol_m
        and speed <= crit.speed_tol_m_s
        and (not orientation_on or scalars[S_GAMMA] <= crit.gamma_tol_rad)
        and i >= target_rest_step
    ):
        return REACHED
    gamma = scalars[S_GAMMA] if orientation_on else 0.0
    if i == 0 or d < progress[P_REF_D] - crit.progress_m or gamma < progress[P_REF_GAMMA] - crit.progress_rad:
        progress[P_REF_D] = d
        progress[P_REF_GAMMA] = gamma
        progress[P_MAX_SPEED] = speed
        counters[C_NO_PROGRESS] = 0
    else:
        counters[C_NO_PROGRESS] += 1
        progress[P_MAX_SPEED] = max(progress[P_MAX_SPEED], speed)
        if (
            counters[C_NO_PROGRESS] * dt >= crit.progress_window_s
            and progress[P_MAX_SPEED] <= crit.cycle_speed_m_s
            and i >= rest_step
        ):
            return STUCK
    if i >= i_max:
        return TIMEOUT
    if goals.state[G_INDEX] < goals.points_m.shape[0] and switch_goal(goals, target_position, d, i):
        progress[P_REF_D] = math.inf  # the next state's d (to the new goal) starts the progress memory
        progress[P_REF_GAMMA] = math.inf
        counters[C_NO_PROGRESS] = 0
    return CONTINUE
