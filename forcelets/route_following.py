"""Route following (beyond the paper; issue 29): an attractor in joint space that moves along a global
route (forcelets/planning/route.py) ahead of the arm.

The attractor q_r(σ) sits at arc length σ (rad, joint space) along the route's polyline; the arm is
pulled to it by a second-order law, F_route = −α (θ − q_r) − β (θ̇ − σ̇ t̂) (t̂ the route's unit tangent
there). σ advances at σ̇, which relaxes (time constant τ) to v_route gated by the lag |θ − q_r|: full
speed below a_lag, none beyond b_lag, so the attractor waits for an arm that obstacles hold back. Near
the route's end (remaining length plus lag below b_blend) the route hands the movement over to the
paper's reaching and orientation forcelets, which finish it: their sum is scaled by 1 − w, the route's
by w. The
damping, obstacle and joint-limit forcelets act throughout. Along the route (w = 1) the obstacle
forcelet's reach b_delta is narrowed to ``obstacle_reach_route`` and its sum scaled by
``obstacle_share_route`` (both back to the forcelet's own as w falls): the route was planned clear of
the obstacles as they stand, and the forcelet at full reach and strength held the arm off it. The
joint-limit forcelet's safety offset c is at most ``limit_offset_rate`` times the route's end's margin to
the nearer limit, so that it lets the arm follow a route to a goal on a limit
(docs/MEASUREMENTS.md § global-route-following). With no route the task's route is None and every
function here takes it as an argument: numba compiles that variant with the code pruned, so the step is
the one without routes (docs/MEASUREMENTS.md § global-route-off-cost).
docs/EQUATIONS.md § Route following; the gains: docs/MEASUREMENTS.md § global-route-following.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from forcelets._jit import njit
from forcelets.common import sigmoid
from forcelets.obstacles import ObstacleGains
from robots._jit import NO_JIT

__all__ = [
    "GAIN_META",
    "RouteArrays",
    "RouteGains",
    "advance_route",
    "advance_route_inlined",
    "route_arrays",
    "limit_offsets",
    "route_following",
    "route_obstacle_gains",
    "route_weight",
]

# RouteArrays.state
R_SIGMA, R_SPEED, R_LAG, R_WEIGHT, R_SEGMENT = range(5)


class RouteGains(NamedTuple):
    """Gains of the route-following forcelet (beyond the paper; docs/MEASUREMENTS.md § global-route-following)."""

    alpha_route: float = 25.0  # 1/s², stiffness of the pull to the attractor
    beta_route: float = 10.0  # 1/s, damping of the velocity relative to the attractor's (2√α: critical)
    v_route: float = 0.3  # rad/s, the attractor's speed along the route at no lag
    tau_route: float = 0.5  # s, time constant of that speed (a smooth start and wait)
    a_lag: float = 0.02  # rad, lag below which the attractor advances at full speed
    b_lag: float = 0.15  # rad, lag at and beyond which it waits
    a_blend: float = 0.005  # rad, remaining route (plus lag) below which reaching and orientation act alone
    b_blend: float = 0.03  # rad, ... above which the route acts alone
    obstacle_share_route: float = 0.3  # share of F_obs kept while the route acts alone (w = 1); 1: all of it
    obstacle_reach_route: float = 0.02  # m, the obstacle forcelet's reach b_delta while the route acts alone
    limit_offset_rate: float = 1.0  # 1/s, the joint-limit forcelet's offset c at most this × the end's limit margin


# the unit and slider range (min, max) of each gain of RouteGains
GAIN_META: dict[str, tuple[str, float, float]] = {
    "alpha_route": ("1/s²", 0.0, 40.0),
    "beta_route": ("1/s", 0.0, 20.0),
    "v_route": ("rad/s", 0.05, 2.0),
    "tau_route": ("s", 0.05, 3.0),
    "a_lag": ("rad", 0.0, 0.5),
    "b_lag": ("rad", 0.01, 1.0),
    "a_blend": ("rad", 0.0, 0.5),
    "b_blend": ("rad", 0.01, 1.0),
    "obstacle_share_route": ("", 0.0, 1.0),
    "obstacle_reach_route": ("m", 0.005, 0.4),
    "limit_offset_rate": ("1/s", 0.0, 10.0),
}


class RouteArrays(NamedTuple):
    """A route as the step reads it; ``state`` is written by it. No route is None, not an empty one."""

    waypoints_rad: np.ndarray  # (K, n) the route's waypoints, K ≥ 2
    arc_rad: np.ndarray  # (K,) arc length at each waypoint (joint space), 0 first
    state: np.ndarray  # (5,) σ (rad), σ̇ (rad/s), the lag (rad), the route's weight w, the segment of σ
    limit_offset_rad_s: np.ndarray  # (n,) the joint-limit forcelet's offset c per joint, written by limit_offsets


def route_arrays(waypoints_rad) -> RouteArrays | None:
    """The arrays of a route ((K, n) rad), None for none (K = 0 or an empty sequence)."""
    w = np.array(waypoints_rad, dtype=float)
    if w.size == 0:
        return None
    if w.ndim != 2 or w.shape[0] < 2 or not np.all(np.isfinite(w)):
        raise ValueError(f"a route must be at least two finite configurations (K, n), got shape {w.shape}")
    arc = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(w, axis=0), axis=1))))
    n = w.shape[1]
    return RouteArrays(np.ascontiguousarray(w), arc, np.zeros(5), np.zeros(n))


@njit
def _locate(route, sigma):
    """The segment k of arc length σ (arc[k] ≤ σ ≤ arc[k+1]), from the one it was on."""
    arc = route.arc_rad
    k = int(route.state[R_SEGMENT])
    last = arc.shape[0] - 2
    while k < last and sigma > arc[k + 1]:
        k += 1
    return k


@njit(inline="always")
def _where(route):
    """Where the attractor is: σ (rad), its segment k, the share s along it, and the segment's length."""
    sigma = route.state[R_SIGMA]
    k = _locate(route, sigma)
    length = route.arc_rad[k + 1] - route.arc_rad[k]
    s = (sigma - route.arc_rad[k]) / length if length > 1e-12 else 1.0
    return sigma, k, s, length


@njit
def route_weight(q, route, g):
    """The lag |θ − q_r(σ)| (rad) and the route's weight w (the handover near its end) at θ = ``q``;
    both written into ``route.state``. Returns w; 0 for no route (None: pruned when compiled)."""
    if route is None:
        return 0.0
    st = route.state
    sigma, k, s, length = _where(route)
    w0 = route.waypoints_rad[k]
    w1 = route.waypoints_rad[k + 1]
    lag2 = 0.0
    for j in range(q.shape[0]):
        e = q[j] - (w0[j] + s * (w1[j] - w0[j]))
        lag2 += e * e
    lag = math.sqrt(lag2)
    remaining = route.arc_rad[route.arc_rad.shape[0] - 1] - sigma + lag
    w = sigmoid(remaining, g.a_blend, g.b_blend)
    st[R_LAG] = lag
    st[R_WEIGHT] = w
    return w


@njit
def route_following(q, dq, route, g, w, out):
    """F_route (n,) into ``out``: w (−α (θ − q_r) − β (θ̇ − σ̇ t̂)), the attractor where
    :func:`route_weight` found it; nothing for no route (None: pruned when compiled)."""
    if route is None:
        return
    st = route.state
    sigma, k, s, length = _where(route)
    w0 = route.waypoints_rad[k]
    w1 = route.waypoints_rad[k + 1]
    at_end = sigma >= route.arc_rad[route.arc_rad.shape[0] - 1]
    speed = 0.0 if at_end or length <= 1e-12 else st[R_SPEED] / length
    for j in range(q.shape[0]):
        q_r = w0[j] + s * (w1[j] - w0[j])
        dq_r = speed * (w1[j] - w0[j])
        out[j] = w * (-g.alpha_route * (q[j] - q_r) - g.beta_route * (dq[j] - dq_r))


@njit
def limit_offsets(route, lower, upper, c_lim, g):
    """The combined joint-limit forcelet's safety offset c (eq. 23) per joint along the route, into
    ``route.limit_offset_rad_s``: c_j = min(c_lim, k δ_K,j), δ_K,j the margin of the route's end (a goal
    configuration) to joint j's nearer limit and k = ``limit_offset_rate``. At rest the forcelet acts within
    δ < c; so it does not hold the arm off a goal that needs a joint on its limit (box), and still pushes
    a start on a limit off it (table_under_pick). Returns the offsets; None for no route (None: pruned
    when compiled, the forcelet's c_lim)."""
    if route is None:
        return None
    q_end = route.waypoints_rad[route.waypoints_rad.shape[0] - 1]
    out = route.limit_offset_rad_s
    for j in range(q_end.shape[0]):
        margin = min(upper[j] - q_end[j], q_end[j] - lower[j])
        out[j] = min(c_lim, g.limit_offset_rate * max(margin, 0.0))
    return out


@njit
def route_obstacle_gains(g_obs, g, w):
    """The obstacle forcelet's gains on a route of weight w: its reach b_delta narrowed to
    ``obstacle_reach_route`` while the route acts alone (w = 1), back to its own as the route hands over
    (w = 0): the route was planned clear of the obstacles as they stand."""
    reach = g_obs.b_delta + w * (min(g.obstacle_reach_route, g_obs.b_delta) - g_obs.b_delta)
    return ObstacleGains(
        g_obs.alpha_obs,
        g_obs.a_delta,
        reach,
        g_obs.a_psi,
        g_obs.b_psi,
        g_obs.a_m,
        g_obs.b_m,
        g_obs.kappa_up,
        g_obs.damping_obs,
        g_obs.alpha_push,
        g_obs.b_push,
        g_obs.b_speed,
        g_obs.task_null_share,
        g_obs.b_task_null,
        g_obs.damping_task_null,
        g_obs.ahead_cut,
        g_obs.b_ahead,
        g_obs.ahead_rise,
        g_obs.substeps_obs,
    )


@njit
def advance_route(route, g, dt):
    """One Euler step of the attractor: σ̇ relaxes to v_route gated by the lag, σ advances (to the end
    at most). Called after the arm's step (forcelets/stepper.py); the lag is the one compose found.
    Nothing for no route (None: pruned when compiled)."""
    if route is None:
        return
    st = route.state
    gate = 1.0 - sigmoid(st[R_LAG], g.a_lag, g.b_lag)
    st[R_SPEED] += dt * (g.v_route * gate - st[R_SPEED]) / max(g.tau_route, 1e-9)
    if st[R_SPEED] < 0.0:
        st[R_SPEED] = 0.0
    end = route.arc_rad[route.arc_rad.shape[0] - 1]
    st[R_SIGMA] = min(end, st[R_SIGMA] + dt * st[R_SPEED])
    st[R_SEGMENT] = _locate(route, st[R_SIGMA])


def advance_route_inlined(route, g, dt):
    """:func:`advance_route` where the compiled step inlines it: for no route (None) nothing at all, not
    even a call (a call of an empty function in the loop cost the step 0.45 µs: docs/MEASUREMENTS.md
    § global-route-off-cost). Compiled code only; interpreted, :func:`advance_route`."""
    advance_route(route, g, dt)


if not NO_JIT:
    from numba import types
    from numba.extending import overload

    @overload(advance_route_inlined, inline="always")
    def _follow_route_typed(route, g, dt):
        if isinstance(route, types.NoneType):
            return lambda route, g, dt: None
        return lambda route, g, dt: advance_route(route, g, dt)
