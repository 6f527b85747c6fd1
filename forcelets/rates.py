"""How hard a movement drives the arm: each joint's largest velocity, acceleration and jerk as a ratio
to the robot's rate limits (``robots.RateLimits``, docs/ROBOTS.md § Rate limits), with its joint and
time, and the movement's chatter (docs/EQUATIONS.md § Rate limits and chatter; how much of each the
survey's movements have: docs/MEASUREMENTS.md § rate-limits-before).

Off the hot path: once per ended movement, numpy over a whole record, the jerk compiled (every movement's
verdict asks it: docs/MEASUREMENTS.md § step-reference-counts). The velocities are the recorded θ̇ₖ, the
accelerations the 25 ms steps' θ̈ₖ = (θ̇ₖ₊₁ − θ̇ₖ) / Δt (the semi-implicit Euler step, eq. 26), the jerk
the movement's at the controller's rate: exact from forcelets/resample.py's quintics.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from forcelets._jit import njit
from forcelets.resample import Peak
from robots.model import RateLimits

__all__ = [
    "CHATTER_RAD_S2",
    "NOT_MEASURED",
    "RateFigures",
    "RateLimits",
    "chatter_steps",
    "finite_rows",
    "largest_jerk",
    "over_limits",
    "rate_figures",
    "step_accelerations",
]

CHATTER_RAD_S2 = 1.0  # rad/s², a sign flip of θ̈ is chatter where both sides exceed this (issue 28, point 1)


class RateFigures(NamedTuple):
    """Of one movement, the largest ratio of each quantity to its joint's limit (1 = at the limit), the
    joint (0-based; -1: not measured) and the time (s) where it is; and the chatter count."""

    velocity_ratio: float
    velocity_joint: int
    velocity_t_s: float
    acceleration_ratio: float
    acceleration_joint: int
    acceleration_t_s: float
    jerk_ratio: float
    jerk_joint: int
    jerk_t_s: float
    chatter_steps: int


NOT_MEASURED = RateFigures(0.0, -1, 0.0, 0.0, -1, 0.0, 0.0, -1, 0.0, 0)  # no limits, or fewer than two states


def over_limits(figures: RateFigures, tolerance: float) -> bool:
    """Some ratio exceeds 1 by more than ``tolerance`` (a share of the limit)."""
    top = 1.0 + tolerance
    return figures.velocity_ratio > top or figures.acceleration_ratio > top or figures.jerk_ratio > top


def step_accelerations(dq_rad_s: np.ndarray, dt_s: float) -> np.ndarray:
    """(N − 1, n) rad/s²: each step's θ̈ from the recorded velocities (N, n) rad/s."""
    dq = np.asarray(dq_rad_s, dtype=float)
    if dq.ndim != 2:
        raise ValueError(f"the velocities must be an (N, n) array, got shape {dq.shape}")
    if not (isinstance(dt_s, int | float) and math.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt_s!r}")
    return np.diff(dq, axis=0) / dt_s


def chatter_steps(ddq_rad_s2: np.ndarray, threshold_rad_s2: float = CHATTER_RAD_S2) -> int:
    """How many steps k of an (N, n) θ̈ have some joint whose θ̈ flips sign from step k to k + 1 with
    more than ``threshold_rad_s2`` on both sides (a step counts once however many joints flip)."""
    ddq = np.asarray(ddq_rad_s2, dtype=float)
    if ddq.ndim != 2:
        raise ValueError(f"the accelerations must be an (N, n) array, got shape {ddq.shape}")
    if ddq.shape[0] < 2:
        return 0
    a, b = ddq[:-1], ddq[1:]
    flips = (a * b < 0.0) & (np.abs(a) > threshold_rad_s2) & (np.abs(b) > threshold_rad_s2)
    return int(np.count_nonzero(flips.any(axis=1)))


def finite_rows(q_rad: np.ndarray, dq_rad_s: np.ndarray) -> int:
    """How many leading states of a record are finite (a diverged movement's are, up to where it diverged)."""
    finite = np.isfinite(q_rad).all(axis=1) & np.isfinite(dq_rad_s).all(axis=1)
    return len(finite) if finite.all() else int(np.argmin(finite))


def _largest(values: np.ndarray, limit: np.ndarray, dt_s: float) -> tuple[float, int, float]:
    """(ratio, joint, time) of the largest |value| / limit over rows at t = k dt."""
    ratio = np.abs(values) / limit[None, :]
    k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    return float(ratio[k, j]), int(j), float(k * dt_s)


@njit
def _jerk_extremes(q, dq, dt, best, best_s, best_k) -> None:
    """Per joint j, the largest |6 c₃ + 24 c₄ s + 60 c₅ s²| over the quintics of the states (q, dq) (N, n),
    N ≥ 2, Δt = ``dt``: into ``best`` (n,), its s in [0, 1] into ``best_s`` and its interval into
    ``best_k``. forcelets/resample.py's knots and quintics, one interval at a time, in the same arithmetic
    (the same values to the bit), without their (N, 6, n) temporaries: the verdict asks it of every
    movement (docs/MEASUREMENTS.md § step-reference-counts)."""
    n_rows, n = q.shape
    last = n_rows - 1
    for j in range(n):
        # the positions continued past both ends as resample.knots does: p_m = p[m + 2], m = −2 .. N + 1
        before_1 = q[0, j] - dt * dq[0, j]
        before_2 = before_1 - dt * dq[0, j]
        last_ddq = (dq[last, j] - dq[last - 1, j]) / dt
        dq_after_1 = dq[last, j] + dt * last_ddq
        after_1 = q[last, j] + dt * dq_after_1
        after_2 = after_1 + dt * (dq_after_1 + dt * last_ddq)
        top = 0.0
        top_s = 0.0
        top_k = 0
        v_prev = 0.0
        a_prev = 0.0
        for m in range(n_rows):  # knot m's velocity and acceleration, then the interval m − 1 .. m
            p0 = before_2 if m == 0 else (before_1 if m == 1 else q[m - 2, j])
            p1 = before_1 if m == 0 else q[m - 1, j]
            p2 = q[m, j]
            p3 = q[m + 1, j] if m + 1 <= last else after_1
            p4 = q[m + 2, j] if m + 2 <= last else (after_1 if m + 2 == last + 1 else after_2)
            v = (p0 - 8.0 * p1 + 8.0 * p3 - p4) / (12.0 * dt)
            a = (-p0 + 16.0 * p1 - 30.0 * p2 + 16.0 * p3 - p4) / (12.0 * dt * dt)
            if m > 0:
                dp = q[m, j] - q[m - 1, j]
                v0, v1 = dt * v_prev, dt * v
                a0, a1 = dt * dt * a_prev, dt * dt * a
                c3 = 10.0 * dp - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1
                c4 = -15.0 * dp + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1
                c5 = 6.0 * dp - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1
                vertex = -c4 / (5.0 * c5) if c5 != 0.0 else 0.0
                if not (0.0 < vertex < 1.0):  # outside: the start instead
                    vertex = 0.0
                value = abs(6.0 * c3)
                s = 0.0
                at_end = abs(6.0 * c3 + 1.0 * (24.0 * c4 + 1.0 * 60.0 * c5))
                if at_end > value:
                    value, s = at_end, 1.0
                at_vertex = abs(6.0 * c3 + vertex * (24.0 * c4 + vertex * 60.0 * c5))
                if at_vertex > value:
                    value, s = at_vertex, vertex
                if m == 1 or value > top:  # the first interval of the largest (numpy's argmax)
                    top, top_s, top_k = value, s, m - 1
            v_prev, a_prev = v, a
        best[j] = top
        best_s[j] = top_s
        best_k[j] = top_k


def largest_jerk(t_s: np.ndarray, q_rad: np.ndarray, dq_rad_s: np.ndarray) -> Peak:
    """Per joint, the largest |dθ̈/dt| (rad/s³) of the movement at the controller's rate and its time
    (s): forcelets.resample.largest_jerk's value, from the same quintics, without the velocity and
    acceleration peaks it also finds (the verdict asks it of every movement: compiled,
    :func:`_jerk_extremes`). On an interval the jerk is (6 c₃ + 24 c₄ s + 60 c₅ s²) / Δt³, s in [0, 1]:
    its largest |value| is at an end or at the vertex s = −c₄ / 5c₅."""
    t = np.asarray(t_s, dtype=float)
    q = np.ascontiguousarray(q_rad, dtype=float)
    dq = np.ascontiguousarray(dq_rad_s, dtype=float)
    if q.ndim != 2 or t.ndim != 1 or q.shape[0] != t.size or dq.shape != q.shape or t.size < 1:
        raise ValueError(f"t, q and dq must be (N,), (N, n), (N, n), got {t.shape}, {q.shape}, {dq.shape}")
    if not (np.isfinite(q).all() and np.isfinite(dq).all()):
        raise ValueError("q and dq must be finite (a diverged movement cannot be resampled)")
    n = q.shape[1]
    if t.size < 2:  # one state: it stands
        return Peak(np.zeros(n), np.full(n, float(t[0])))
    dt = float(t[1] - t[0])
    if not dt > 0:
        raise ValueError("the states must be equally spaced in time, increasing")
    best, best_s, best_k = np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int64)
    _jerk_extremes(q, dq, dt, best, best_s, best_k)
    return Peak(best / dt**3, t[best_k] + best_s * dt)


def _checked(limits: RateLimits, n: int) -> tuple[np.ndarray, ...]:
    out = []
    for name, value in zip(RateLimits._fields, limits):
        lim = np.asarray(value, dtype=float)
        if lim.shape != (n,) or not np.all(lim > 0):  # NaN fails too
            raise ValueError(f"the rate limit {name} must be {n} positive numbers, got {value!r}")
        out.append(lim)
    return tuple(out)


def rate_figures(
    t_s: np.ndarray,
    q_rad: np.ndarray,
    dq_rad_s: np.ndarray,
    limits: RateLimits,
    threshold_rad_s2: float = CHATTER_RAD_S2,
) -> RateFigures:
    """The rate figures of a movement recorded at the times ``t_s`` (N,) s, equally spaced from 0:
    positions (N, n) rad and velocities (N, n) rad/s. A diverged record is measured up to its last
    finite state; with fewer than two the figures are :data:`NOT_MEASURED`.

    Velocity: the largest |θ̇ₖ|; acceleration: the largest |θ̈ₖ| of the steps (at t_k, the step's
    start); jerk: the largest |dθ̈/dt| of the movement at the controller's rate
    (:func:`largest_jerk`); chatter: :func:`chatter_steps`.
    """
    q, dq, t = np.asarray(q_rad, dtype=float), np.asarray(dq_rad_s, dtype=float), np.asarray(t_s, dtype=float)
    if q.ndim != 2 or dq.shape != q.shape or t.shape != (q.shape[0],):
        raise ValueError(f"t, q and dq must be (N,), (N, n), (N, n), got {t.shape}, {q.shape}, {dq.shape}")
    velocity_max, acceleration_max, jerk_max = _checked(limits, q.shape[1])
    rows = finite_rows(q, dq)
    if rows < 2:
        return NOT_MEASURED
    t, q, dq = t[:rows], q[:rows], dq[:rows]
    dt_s = float(t[1] - t[0])
    ddq = step_accelerations(dq, dt_s)
    jerk = largest_jerk(t, q, dq)
    jerk_ratio = jerk.value / jerk_max
    j = int(np.argmax(jerk_ratio))
    return RateFigures(
        *_largest(dq, velocity_max, dt_s),
        *_largest(ddq, acceleration_max, dt_s),
        float(jerk_ratio[j]),
        j,
        float(jerk.t_s[j]),
        chatter_steps(ddq, threshold_rad_s2),
    )
