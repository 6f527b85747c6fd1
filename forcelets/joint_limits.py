"""Joint limits (eq. 19–24): clip, simple or combined; and the clamp, the safety net of every mode.

:func:`joint_limits` (the forcelet of the ``simple`` and ``combined`` modes) and :func:`clamp`,
which every mode runs after each Euler step, counting each joint it acts on. The math:
docs/EQUATIONS.md § Joint limits.

Reconstruction choices (docs/EQUATIONS.md, the list at its end):
- R9 eq. 19's "1 −" and signs (simple);
- R10 the lower limit of eq. 22–24 mirrored (combined);
- R11 δ floored at max(``delta_floor_rad``, α_lim Δt) (docs/MEASUREMENTS.md § joint-limit-delta-floor).
Extension, off in ``PAPER``: the lookahead ``lookahead_steps``, ν on θ̇ + k Δt ΣF_others
(docs/MEASUREMENTS.md § joint-limit-lookahead; margin-weighted inverses instead, dropped:
docs/MEASUREMENTS.md § joint-limit-weighted-least-norm).
Why the values: c, the paper's (docs/MEASUREMENTS.md § joint-limit-safety-offset); the combined
α_lim 1.5 against the paper's 0.2 in ``PAPER`` (docs/MEASUREMENTS.md § joint-limit-gain).
"""

from __future__ import annotations

from typing import NamedTuple

from forcelets._jit import njit
from forcelets.common import sigmoid

LIMITS_CLIP = 0
LIMITS_SIMPLE = 1
LIMITS_COMBINED = 2
LIMIT_MODES = {"clip": LIMITS_CLIP, "simple": LIMITS_SIMPLE, "combined": LIMITS_COMBINED}


class JointLimitGains(NamedTuple):
    alpha_lim_simple: float = 10.0  # rad/s², simple forcelet magnitude (eq. 21)
    alpha_lim_combined: float = 1.5  # 1/s (rad/s² per rad/s per rad), combined (eq. 22); paper 0.2
    a_lim: float = 0.0  # rad, simple: full strength below (eq. 20)
    b_lim: float = 0.2  # rad, simple: no effect beyond (eq. 20)
    c_lim: float = 0.1  # rad/s, safety offset c of ν (eq. 23), the paper's value
    delta_floor_rad: float = 1e-3  # rad, guard of δ → 0 in eq. 22 (and at least α_lim Δt)
    lookahead_steps: float = 0.5  # extension: combined ν on θ̇ + this · Δt · ΣF_others (0 = the paper's θ̇)


# the unit and slider range (min, max) of each gain of JointLimitGains
GAIN_META: dict[str, tuple[str, float, float]] = {
    "alpha_lim_simple": ("rad/s²", 0.0, 50.0),
    "alpha_lim_combined": ("1/s", 0.0, 10.0),
    "a_lim": ("rad", 0.0, 0.5),
    "b_lim": ("rad", 0.01, 1.0),
    "c_lim": ("rad/s", 0.0, 1.0),
    "delta_floor_rad": ("rad", 1e-6, 0.1),
    "lookahead_steps": ("", 0.0, 1.0),
}


@njit
def joint_limits(q, dq, lower, upper, mode, g, out, margin_upper, margin_lower, dt=0.0, offset_rad_s=None) -> None:
    """Eq. 19–24 into ``out`` (n,); writes δ⁺ and δ⁻ (rad) into the margin arrays.

    ``dt``: the Euler step (s), for the floor of δ in the combined mode. ``offset_rad_s`` (n,): each
    joint's safety offset c of eq. 23 instead of ``c_lim`` (a global route's: forcelets/route_following.py).
    """
    floor = max(g.delta_floor_rad, g.alpha_lim_combined * dt, 1e-12)
    for i in range(q.shape[0]):
        dp = upper[i] - q[i]
        dm = q[i] - lower[i]
        margin_upper[i] = dp
        margin_lower[i] = dm
        f = 0.0
        if mode == LIMITS_SIMPLE:
            f = -g.alpha_lim_simple * (1.0 - sigmoid(dp, g.a_lim, g.b_lim))
            f += g.alpha_lim_simple * (1.0 - sigmoid(dm, g.a_lim, g.b_lim))
        elif mode == LIMITS_COMBINED:
            c = g.c_lim if offset_rad_s is None else offset_rad_s[i]
            nu = dq[i] + c
            w = 1.0 - sigmoid(dp, 0.5 * nu, nu)
            if w > 0.0:
                f -= g.alpha_lim_combined * w * nu / max(dp, floor)
            nu = -dq[i] + c
            w = 1.0 - sigmoid(dm, 0.5 * nu, nu)
            if w > 0.0:
                f += g.alpha_lim_combined * w * nu / max(dm, floor)
        out[i] = f


@njit
def clamp(q, dq, lower, upper) -> int:
    """The low-level safety net: keep θ in [θ⁻, θ⁺], zero the velocity into a limit.

    Returns how many joints it acted on (each counts as one clamp event).
    """
    events = 0
    for i in range(q.shape[0]):
        if q[i] > upper[i]:
            q[i] = upper[i]
            if dq[i] > 0.0:
                dq[i] = 0.0
            events += 1
        elif q[i] < lower[i]:
            q[i] = lower[i]
            if dq[i] < 0.0:
                dq[i] = 0.0
            events += 1
    return events
