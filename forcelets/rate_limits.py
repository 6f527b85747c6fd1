"""The rate stage after eq. 25's sum: θ̈ kept within the arm's joint velocity and acceleration limits.

Beyond the paper (docs/EQUATIONS.md § The rate stage, R17): θ̈ = F_safe + s F_rest, F_safe the obstacle
and joint-limit forcelets' shares (never scaled: stopping safely beats reaching), F_rest the rest
(reaching, orientation, the route, damping), and s ∈ [0, 1] the largest scale that keeps every joint
within ``rate_share`` of its acceleration limit and, after the Euler step, of its velocity limit. A
joint that F_safe alone takes past a limit stays where F_safe takes it: the rest may only pull it
back. Why the value: docs/MEASUREMENTS.md § rate-stage.
"""

from __future__ import annotations

from typing import NamedTuple

from forcelets._jit import njit


class RateGains(NamedTuple):
    """Gains of the rate stage (beyond the paper)."""

    rate_share: float = 0.95  # share of each joint's velocity and acceleration limit the stage keeps to (0 = off)


# the unit and slider range (min, max) of each gain of RateGains
GAIN_META: dict[str, tuple[str, float, float]] = {
    "rate_share": ("", 0.0, 1.0),
}


@njit
def rate_stage(ddq, safe, dq, velocity_limit, acceleration_limit, share, dt) -> float:
    """θ̈ (``ddq``, (n,), the sum of every share, in place) ← ``safe`` + s (θ̈ − ``safe``), s the
    largest in [0, 1] that keeps |θ̈_j| ≤ share · a_max,j and |θ̇_j + Δt θ̈_j| ≤ share · v_max,j for every
    joint j (``velocity_limit`` (n,) rad/s, ``acceleration_limit`` (n,) rad/s², inf: none), each
    interval widened to hold ``safe``'s own value. ``share`` ≤ 0: off. Returns s."""
    if share <= 0.0:
        return 1.0
    scale = 1.0
    for j in range(ddq.shape[0]):
        s_j = safe[j]
        r_j = ddq[j] - s_j
        if r_j == 0.0:
            continue
        hi = share * acceleration_limit[j]
        lo = -hi
        if dt > 0.0:
            v_hi = (share * velocity_limit[j] - dq[j]) / dt
            v_lo = (-share * velocity_limit[j] - dq[j]) / dt
            hi = min(hi, v_hi)
            lo = max(lo, v_lo)
            if lo > hi:  # past the velocity limit by more than a step's braking: brake at the acceleration limit
                if dq[j] > 0.0:
                    hi = lo
                else:
                    lo = hi
        hi = max(hi, s_j)
        lo = min(lo, s_j)
        bound = (hi - s_j) / r_j if r_j > 0.0 else (lo - s_j) / r_j
        if bound < scale:
            scale = bound
    if scale < 1.0:
        if scale < 0.0:
            scale = 0.0
        for j in range(ddq.shape[0]):
            ddq[j] = safe[j] + scale * (ddq[j] - safe[j])
    return scale
