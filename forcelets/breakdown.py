"""Each forcelet's share of one recorded state's θ̈ (eq. 25 taken apart), for drawing and explaining.

The trajectory records each forcelet's magnitude ‖F_i‖ per step, not its vector. :func:`breakdown`
runs :func:`forcelets.compose.compose` again for one state (θ, θ̇), which writes each forcelet's
share F_i (rad/s²) into its scratch, and takes only the obstacle forcelet further apart, segment by
segment: where it acts (the segment's point closest to its nearest obstacle) and that point's
acceleration J_q F_obs^S (m/s²). docs/EQUATIONS.md § The complete behaviour (eq. 25–26).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from forcelets.compose import (
    FORCELETS,
    I_DAMPING,
    I_JOINT_LIMITS,
    I_OBSTACLES,
    I_ORIENTATION,
    I_REACHING,
    S_D,
    RecordRow,
    RobotArrays,
    Scratch,
    SwitchCodes,
    TaskArrays,
    compose,
)
from forcelets.obstacles import keep_off_tool_task, obstacle_avoidance
from robots.distance import SHAPE_CAPSULE, closest_segment_obstacle

__all__ = [
    "FORCELETS",
    "Breakdown",
    "I_DAMPING",
    "I_JOINT_LIMITS",
    "I_OBSTACLES",
    "I_ORIENTATION",
    "I_REACHING",
    "breakdown",
    "goals_done_at_row",
    "previous_acceleration",
    "target_at_row",
]


class Breakdown(NamedTuple):
    """One state's θ̈ taken apart (world frame, SI units); rows of the (5, ·) arrays follow FORCELETS."""

    ddq_parts: np.ndarray  # (5, n) rad/s², each forcelet's F_i (zero when switched off)
    a_world_tool_parts: np.ndarray  # (5, 3) m/s², J_tool F_i
    p_world_tool: np.ndarray  # (3,) m
    axis_world_grasp: np.ndarray  # (3,) unit grasp axis
    p_world_segment_closest: np.ndarray  # (S, 3) m, each segment's axis point closest to its nearest obstacle
    p_world_obstacle_closest: np.ndarray  # (S, 3) m, that obstacle's core point closest to it
    a_world_segment_obstacle: np.ndarray  # (S, 3) m/s², J_q F_obs^S at that point (zero where it does not act)
    clearance_m: np.ndarray  # (S,) m, capsule model (inf without obstacles)
    p_world_segment_ends: np.ndarray  # (S, 2, 3) m, each segment's axis end points
    ddq_segment_obstacle: np.ndarray  # (S, n) rad/s², F_obs^S, each segment's part of the obstacle forcelet

    @property
    def ddq(self) -> np.ndarray:
        """θ̈, the sum of the parts (rad/s²)."""
        return self.ddq_parts.sum(axis=0)


def goals_done_at_row(goal_switch_t, dt_s: float, k: int) -> int:
    """How many intermediate goals were done when recorded state ``k`` was composed. The loop switches
    goals after recording the state that came close, so the switch at t_s takes effect from row
    round(t_s / dt) + 1 (as in ``workbench.goals_view.goal_stage_column``)."""
    return sum(1 for t_s in goal_switch_t if k >= int(round(t_s / dt_s)) + 1)


def target_at_row(goals: np.ndarray, goal_switch_t, target_position: np.ndarray, dt_s: float, k: int) -> np.ndarray:
    """The reaching target of recorded state ``k``: the intermediate goal then current, else the target."""
    index = goals_done_at_row(goal_switch_t, dt_s, k)
    goals = np.asarray(goals, dtype=float).reshape(-1, 3)
    return goals[index].copy() if index < goals.shape[0] else np.asarray(target_position, dtype=float).copy()


def previous_acceleration(dq_rad_s, k: int, dt_s: float):
    """The θ̈ of the step into a recorded state k ((N, n) velocities, the semi-implicit step θ̇ₖ = θ̇ₖ₋₁ +
    Δt θ̈ₖ₋₁): what the rate stage's jerk window saw there; None at k = 0 (the arm's start: at rest)."""
    if k <= 0:
        return None
    return (np.asarray(dq_rad_s[k], dtype=float) - np.asarray(dq_rad_s[k - 1], dtype=float)) / dt_s


def breakdown(
    robot,
    task: TaskArrays,
    gains,
    sw: SwitchCodes,
    q,
    dq,
    dt_s: float,
    kin=None,
    t_s: float = math.inf,
    ddq_prev=None,
) -> Breakdown:
    """Each forcelet's part of θ̈ at (θ, θ̇) for ``task`` (its ``target_position`` the reaching
    target of that state: :func:`target_at_row`); ``robot``: :class:`robots.Robot` (pinocchio
    kinematics), ``sw``: :class:`forcelets.compose.SwitchCodes`; ``kin``: a state to fill (reused);
    ``t_s``: the state's time (the onset; inf: after it); ``ddq_prev``: the θ̈ of the step before (the rate
    stage's jerk window; None: 0, the arm at rest). The parts are the step's (the obstacle share the
    mean of its sub-steps, the rest as the rate stage scaled it); the parts by segment are eq. 16 at θ̇,
    one evaluation, without the sub-steps."""
    kin = robot.kinematics(np.asarray(q, dtype=float), np.asarray(dq, dtype=float), out=kin)
    arm = RobotArrays.of(robot)
    n = kin.q.shape[0]
    n_seg = arm.segment_radius_m.shape[0]
    scratch = Scratch.of(robot, task)
    if ddq_prev is not None:
        scratch.ddq_prev[:] = np.asarray(ddq_prev, dtype=float)
    parts = np.zeros((len(FORCELETS), n))
    row = RecordRow.new(n, n_seg)
    compose(kin, arm, task, gains, sw, np.zeros(n), row, scratch, dt_s, parts, t_s)
    d = row.scalars[S_D]

    # the obstacle forcelet segment by segment: the move into the tool task's null space near the
    # target (forcelets.obstacles.keep_off_tool_task) is linear, so it applies to each part alone
    points = np.zeros((n_seg, 3))
    near = np.zeros((n_seg, 3))
    a_seg = np.zeros((n_seg, 3))
    ddq_seg = np.zeros((n_seg, n))
    obstacles = task.obstacles
    f, one = np.zeros(n), np.zeros(1)
    for k in range(n_seg):
        ends = np.ascontiguousarray(kin.points_world[2 * k : 2 * k + 2])
        J_ends = np.ascontiguousarray(kin.J_points[2 * k : 2 * k + 2])
        total = obstacle_avoidance(
            ends,
            J_ends,
            kin.dq,
            arm.segment_radius_m[k : k + 1].copy(),
            obstacles,
            gains.obstacles,
            f,
            one,
            scratch.pairs,
        )
        s_best, p_best, o_best, best = 0.5, 0.5 * (ends[0] + ends[1]), 0.5 * (ends[0] + ends[1]), np.inf
        for m in range(obstacles.kind.shape[0]):
            s, ox, oy, oz = closest_segment_obstacle(ends[0], ends[1], obstacles, m)
            p = ends[0] + s * (ends[1] - ends[0])
            o = np.array([ox, oy, oz])
            r_o = obstacles.radius[m] if obstacles.kind[m] == SHAPE_CAPSULE else 0.0
            gap = float(np.linalg.norm(o - p)) - r_o
            if gap < best:
                s_best, p_best, o_best, best = s, p, o, gap
        points[k] = p_best
        near[k] = o_best
        if not sw.obstacles or total <= 0.0:
            continue
        keep_off_tool_task(
            f,
            d,
            kin.J_tool,
            kin.J_omega_tool,
            task.target_axis,
            gains.obstacles,
            scratch.task_T,
            scratch.task_G,
            scratch.task_y,
        )
        ddq_seg[k] = f
        J_point = (1.0 - s_best) * J_ends[0] + s_best * J_ends[1]
        a_seg[k] = J_point @ f
    return Breakdown(
        parts,
        parts @ kin.J_tool.T,
        kin.p_world_tool.copy(),
        kin.axis_world_grasp.copy(),
        points,
        near,
        a_seg,
        row.clearance.copy(),
        kin.points_world.reshape(n_seg, 2, 3).copy(),
        ddq_seg,
    )
