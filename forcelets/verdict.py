"""The verdict of a movement that has ended (docs/SURVEY.md, "Success of one movement"): its outcome
from the step's last status, and its exact minimum clearance, asked of the referee at the steps the
capsule model puts nearest (docs/MEASUREMENTS.md § verdict-triangle-bounds); its rate figures against
the robot's limits and its chatter (forcelets/rates.py), a reached movement over the limits "over_limits"
where the criteria judge them (``Criteria.rate_limits``).
"""

from __future__ import annotations

import math

import numpy as np

import robots
from forcelets.compose import S_D, S_GAMMA
from forcelets.rates import NOT_MEASURED, over_limits, rate_figures
from forcelets.trajectory import (
    C_NO_PROGRESS,
    COLLISION,
    DIVERGED,
    JOINT_LIMIT,
    P_MAX_SPEED,
    REACHED,
    STUCK,
    TIMEOUT,
    Criteria,
    Trajectory,
    Verdict,
)

__all__ = ["VERDICT_BOUND_TOLERANCE_M", "VERDICT_SKIP_MARGIN_M", "outcome", "verdict"]

_STATUS_OUTCOME = {
    REACHED: "reached",
    DIVERGED: "diverged",
    TIMEOUT: "timeout",
    STUCK: "stuck",
    JOINT_LIMIT: "joint_limit",
    COLLISION: "collision",
}


def outcome(status: int, counters: np.ndarray, progress: np.ndarray, crit: Criteria, dt_s: float) -> str:
    """The outcome of a run whose last step returned ``status`` (COLLISION: the referee found a
    contact): a time limit reached while the arm kept moving without progress for
    ``cycle_window_s`` is a cycle."""
    if (
        status == TIMEOUT
        and counters[C_NO_PROGRESS] * dt_s >= crit.cycle_window_s
        and progress[P_MAX_SPEED] > crit.cycle_speed_m_s
    ):
        return "cycle"
    return _STATUS_OUTCOME[status]


VERDICT_BOUND_TOLERANCE_M = 1e-6  # a bound this far above the best exact clearance ends the checks
# a step whose referee lower bound is this far above the best exact clearance is not checked: far above
# fcl's tolerance (~1e-6 m; 7e-6 m seen), so the minimum is the one over all 16
VERDICT_SKIP_MARGIN_M = 1e-4


def verdict(
    traj: Trajectory,
    outcome: str,
    status: int,
    clamp_events: int,
    collision_link: str,
    referee: robots.CollisionReferee,
    dt_s: float,
    obstacle_centers: np.ndarray | None = None,
    rate_limits: robots.RateLimits | None = None,
    crit: Criteria = Criteria(),
) -> Verdict:
    """The verdict of ``traj`` (rows 0..N−1, the last one where it ended) with ``outcome`` and the
    last ``status``; ``obstacle_centers`` (N, M, 3): where moving obstacles are at each step (None:
    at rest). ``rate_limits``: the robot's (None: the rates are not measured); where ``crit.rate_limits``
    is on, a reached movement over them by more than ``crit.rate_tolerance`` is "over_limits" (its
    ``reached`` stays true)."""
    last = len(traj) - 1
    min_clearance = math.inf
    if traj.clearance.shape[1] and referee.obstacles:
        if collision_link:
            if obstacle_centers is not None:
                referee.place_obstacles(obstacle_centers[last])
            min_clearance = referee.check(traj.q[last]).clearance_m
        else:
            # the capsule clearance (less each segment's slack) bounds the exact one from below:
            # of the 16 steps nearest to the closest approach, ask the referee in the order of that
            # bound and stop once the bound reaches the nearest exact clearance found, and ask it only
            # about the segments whose own bound is within it, so the minimum is the one over all 16
            # with fewer and smaller checks (docs/MEASUREMENTS.md § verdict-referee-early-stop and
            # docs/MEASUREMENTS.md § verdict-segment-restriction); a step its triangles' bounds put
            # beyond the nearest found (by VERDICT_SKIP_MARGIN_M) is not checked at all
            # (docs/MEASUREMENTS.md § verdict-triangle-bounds)
            nearest = traj.clearance.min(axis=1)
            candidates = np.argsort(nearest)[:16]
            segment_bound_m = traj.clearance[candidates] - referee.robot.segment_slack_m[None, :]
            bound_m = segment_bound_m.min(axis=1)
            for row in np.argsort(bound_m, kind="stable"):
                within_m = min_clearance + VERDICT_BOUND_TOLERANCE_M
                if bound_m[row] > within_m:
                    break
                k = candidates[row]
                if obstacle_centers is not None:
                    referee.place_obstacles(obstacle_centers[k])
                near = None if math.isinf(within_m) else np.flatnonzero(segment_bound_m[row] <= within_m).tolist()
                if near is not None and referee.clears(traj.q[k], min_clearance + VERDICT_SKIP_MARGIN_M, near):
                    continue
                min_clearance = min(min_clearance, referee.check(traj.q[k], segments=near).clearance_m)
    margins = np.minimum(traj.margin_upper, traj.margin_lower)
    rates = NOT_MEASURED if rate_limits is None else rate_figures(traj.t, traj.q, traj.dq, rate_limits)
    judged = bool(crit.rate_limits) and rate_limits is not None
    if judged and outcome == "reached" and over_limits(rates, crit.rate_tolerance):
        outcome = "over_limits"
    return Verdict(
        outcome=outcome,
        reached=bool(status == REACHED),
        time_s=float(traj.t[last]),
        clamp_events=clamp_events,
        collision_link=collision_link,
        min_clearance_m=float(min_clearance),
        min_joint_margin_rad=float(margins.min()) if margins.size else math.inf,
        final_distance_m=float(traj.scalars[last, S_D]),
        final_gamma_rad=float(traj.scalars[last, S_GAMMA]),
        steps=last,
        **rates._asdict(),
        rates_judged=judged,
    )
