"""The rate stage after eq. 25's sum: θ̈ kept within the arm's joint velocity, acceleration and jerk limits.

Beyond the paper (docs/EQUATIONS.md § The rate stage, R17). Per joint a window for this step's θ̈: the
acceleration limit, the velocity limit after the step with a braking look-ahead under the jerk bound,
and the jerk window θ̈_prev ± δ, δ = share · j_max · Δt / κ (κ = :data:`QUINTIC_JERK_FACTOR`, the largest
quintic jerk forcelets/rates.py can measure per unit of the steps' change of θ̈ over Δt). Every window
holds 0 or borders on the previous step's, so their intersection is never empty once the arm starts
within the limits. Priority: F_safe (the obstacle and joint-limit shares) first, scaled about the
window's point nearest zero only as far as the window forces it; then the whole sum from there, scaled
into what is left. Why the values: docs/MEASUREMENTS.md § rate-stage.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from forcelets._jit import njit

# κ: the quintic jerk of forcelets/resample.py (knots from 4th-order differences) on an interval is
# (w₀ Δθ̈_k + w₁ Δθ̈_k+1 + w₂ Δθ̈_k+2) / Δt, Δθ̈ the steps' changes of θ̈; Σ|w| is largest at the
# interval's ends: 2.25 + 3 + 1.75 = 7 (docs/EQUATIONS.md § The rate stage; a test holds it)
QUINTIC_JERK_FACTOR = 7.0


class RateGains(NamedTuple):
    """Gains of the rate stage (beyond the paper)."""

    rate_share: float = 0.95  # share of each joint's velocity, acceleration and jerk limit kept to (0 = off)
    jerk_smooth_rad_s3: float = (
        500.0  # rad/s³, the movement's own jerk bound where the arm's is higher (0 = the arm's alone)
    )


# the unit and slider range (min, max) of each gain of RateGains
GAIN_META: dict[str, tuple[str, float, float]] = {
    "rate_share": ("", 0.0, 1.0),
    "jerk_smooth_rad_s3": ("rad/s³", 0.0, 10000.0),
}


@njit(inline="always")
def _braking_bound(room, delta, dt) -> float:
    """The largest θ̈ ≥ 0 after which the velocity, ``room`` (rad/s) below its limit before the step,
    stays within it while θ̈ falls to zero by ``delta`` a step: a ≤ −δ + sqrt(δ² + 2δ room/Δt), in the
    form without cancellation; δ = inf: room/Δt. Room < 0 (past the limit): room/Δt, a brake."""
    x = room / dt
    if x <= 0.0 or math.isinf(x):
        return x
    if math.isinf(delta):
        return x
    return 2.0 * x / (1.0 + math.sqrt(1.0 + 2.0 * x / delta))


@njit(inline="always")
def rate_window(dq_j, ddq_prev_j, velocity_limit, acceleration_limit, jerk_limit, share, dt, jerk_smooth=0.0):
    """(lo, hi) rad/s² of a joint's θ̈ this step, at θ̇ ``dq_j`` after θ̈_prev ``ddq_prev_j``, its limits
    (rad/s, rad/s², rad/s³) given: |θ̈| ≤ share a_max; the velocity after the step with braking under the
    jerk bound (:func:`_braking_bound`) within share v_max; |θ̈ − θ̈_prev| ≤ δ. Where they do not meet (the
    arm started past a limit) the jerk and acceleration windows win, at their end nearest the velocity
    window. Scalars only: called per joint in the step, where an array argument costs its reference count
    (docs/MEASUREMENTS.md § step-reference-counts)."""
    a_hi = share * acceleration_limit
    a_lo = -a_hi
    if dt <= 0.0:  # no step follows: the acceleration limit alone
        return a_lo, a_hi
    j_max = jerk_limit
    if 0.0 < jerk_smooth < j_max:
        j_max = jerk_smooth
    delta = share * j_max * dt / QUINTIC_JERK_FACTOR
    v_max = share * velocity_limit
    v_hi = _braking_bound(v_max - dq_j, delta, dt)
    v_lo = -_braking_bound(v_max + dq_j, delta, dt)
    j_lo = ddq_prev_j - delta
    j_hi = ddq_prev_j + delta
    lo = max(a_lo, j_lo)
    hi = min(a_hi, j_hi)
    if lo > hi:  # θ̈_prev beyond the acceleration limit (a share changed): the jerk window alone
        lo, hi = j_lo, j_hi
    if v_lo > hi:
        return hi, hi
    if v_hi < lo:
        return lo, lo
    return max(lo, v_lo), min(hi, v_hi)


@njit(inline="always")
def _largest_scale(base, target, lo, hi) -> float:
    """The largest s in [0, 1] with base + s (target − base) within [lo, hi] on every joint that is not
    held at an end of its window by a target beyond it (:func:`_held`)."""
    s = 1.0
    for j in range(base.shape[0]):
        e = target[j] - base[j]
        if e > 0.0 and base[j] < hi[j]:
            s = min(s, (hi[j] - base[j]) / e)
        elif e < 0.0 and base[j] > lo[j]:
            s = min(s, (lo[j] - base[j]) / e)
    return max(s, 0.0)


@njit(inline="always")
def _held(base_j, target_j, lo_j, hi_j) -> bool:
    """A joint at an end of its window whose target lies beyond that end stays there."""
    return (target_j > base_j and base_j >= hi_j) or (target_j < base_j and base_j <= lo_j)


@njit
def rate_stage(
    ddq, safe, dq, ddq_prev, velocity_limit, acceleration_limit, jerk_limit, share, dt, lo, hi, kept, jerk_smooth=0.0
):
    """θ̈ (``ddq``, (n,), the sum of every share, in place) brought into each joint's window
    (:func:`rate_window`; ``velocity_limit`` rad/s, ``acceleration_limit`` rad/s², ``jerk_limit`` rad/s³,
    (n,) each, inf: none; ``ddq_prev`` the previous step's θ̈; ``dt`` the Euler step, s) with the safe
    shares ``safe`` first. Pass 1: a₁ = c + s₁ (safe − c), c the window's point nearest zero, s₁ the
    largest in [0, 1] that the window allows; what it gives F_safe the rest cannot take. Pass 2: θ̈ =
    a₁ + s₂ (θ̈ − a₁), s₂ likewise, toward the whole sum: the rest where it adds, and F_safe's remainder on
    the joints with room (the rest may pull a joint back from a₁, never push it past). A joint at an end
    of its window with its target beyond it stays at that end and does not bound s. ``lo``, ``hi``:
    (n,) work arrays, left holding the windows; ``kept``: (2, n), left holding per joint the share of
    ``safe`` kept in a₁ (in [0, 1]) and the s₂ applied (1, 1 where nothing was cut; 0 for a held joint). ``share`` ≤ 0: off.
    Returns 1.0 where F_safe was cut (some joint's safe share beyond its window, the window widened to
    hold zero), else 0.0."""
    n = ddq.shape[0]
    if share <= 0.0:
        for j in range(n):
            kept[0, j] = 1.0
            kept[1, j] = 1.0
        return 0.0
    cut = 0.0
    # pass 1: F_safe scaled about c; lo/hi hold the windows, kept[0] c for now
    for j in range(n):
        w_lo, w_hi = rate_window(
            dq[j], ddq_prev[j], velocity_limit[j], acceleration_limit[j], jerk_limit[j], share, dt, jerk_smooth
        )
        lo[j] = w_lo
        hi[j] = w_hi
        kept[0, j] = min(max(0.0, w_lo), w_hi)
        if safe[j] > max(w_hi, 0.0) or safe[j] < min(w_lo, 0.0):
            cut = 1.0
    c = kept[0]
    s1 = _largest_scale(c, safe, lo, hi)
    # a₁ into kept[1] (scratch), then θ̈ from it
    a1 = kept[1]
    for j in range(n):
        if _held(c[j], safe[j], lo[j], hi[j]):
            a1[j] = c[j]
        else:
            a1[j] = safe[j] if s1 == 1.0 else c[j] + s1 * (safe[j] - c[j])
    s2 = _largest_scale(a1, ddq, lo, hi)
    for j in range(n):
        a1_j = a1[j]
        safe_j = safe[j]
        if _held(a1_j, ddq[j], lo[j], hi[j]):
            s2_j = 0.0
            ddq[j] = a1_j
        else:
            s2_j = s2
            if s2 < 1.0:
                ddq[j] = a1_j + s2 * (ddq[j] - a1_j)
        kept[1, j] = s2_j
        kept[0, j] = 1.0 if a1_j == safe_j else (min(max(a1_j / safe_j, 0.0), 1.0) if safe_j != 0.0 else 0.0)
    return cut


@njit(inline="always")
def rate_stage_of(ddq, safe, dq, arm, scratch, share, dt, jerk_smooth=0.0) -> None:
    """:func:`rate_stage` on compose's arrays (``arm``: forcelets.compose.RobotArrays, ``scratch``: its
    Scratch: θ̈_prev, the windows, the kept shares), counting the steps (dt > 0) and those whose F_safe
    was cut in ``scratch.counters``."""
    cut = rate_stage(
        ddq,
        safe,
        dq,
        scratch.ddq_prev,
        arm.velocity_limit_rad_s,
        arm.acceleration_limit_rad_s2,
        arm.jerk_limit_rad_s3,
        share,
        dt,
        scratch.rate_window[0],
        scratch.rate_window[1],
        scratch.rate_kept,
        jerk_smooth,
    )
    if dt > 0.0:
        scratch.counters[0] += 1
        if cut > 0.0:
            scratch.counters[1] += 1


@njit
def kept_shares(parts, ddq, kept, i_obstacles, i_joint_limits, i_damping) -> None:
    """The breakdown's rows ``parts`` ((forcelets, n)) as the rate stage kept them (``kept``, its (2, n)):
    F_safe's (rows ``i_obstacles``, ``i_joint_limits``) by its kept share, the rest's by s₂, and the
    remainder of θ̈ ``ddq`` (the jerk window's hold of θ̈_prev; the route's share, which has no row) on
    row ``i_damping``."""
    for j in range(ddq.shape[0]):
        total = 0.0
        for i in range(parts.shape[0]):
            parts[i, j] *= kept[0, j] if i == i_obstacles or i == i_joint_limits else kept[1, j]
            total += parts[i, j]
        if kept[0, j] != 1.0 or kept[1, j] != 1.0:
            parts[i_damping, j] += ddq[j] - total
