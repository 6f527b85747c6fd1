"""The open-loop baseline's time law (issue 29, point 6; not the attractor dynamics approach): a route in
joint space (forcelets/planning/route.py) made a movement in time by TOPP-RA (the ``toppra`` package:
time-optimal path parameterization by reachability analysis) at the arm's joint velocity and
acceleration limits (``robot.rate_limits``), from rest to rest.

Reconstruction choices (docs/MBM.md § The open-loop baseline; the values: docs/MEASUREMENTS.md
§ open-loop-baseline):

- the geometric path is a cubic spline (toppra's ``SplineInterpolator``, not-a-knot) through the
  route's states :data:`TimingParams.knot_spacing_rad` apart (the route's own checking resolution:
  the spline passes through every state the planner judged free, and bends only at its corners);
  its parameter is the joint-space arc length (rad);
- TOPP-RA on :data:`TimingParams.grid_per_knot` grid points per knot interval, its output the
  piecewise-constant path acceleration (``ParametrizeConstAccel``: the path followed exactly);
- TOPP-RA keeps the limits at its grid points only; between them the acceleration can exceed them
  (by 11–23 % on four MBM routes). The law is then slowed uniformly (t → k t: velocity / k,
  acceleration / k²) by the least k that keeps both within the limits at every 1 ms sample, and further
  where a step's sample still exceeds them (:data:`SLOW_ROUNDS` rounds, the last with :data:`SLOW_HEADROOM`);
- the law sampled at the engine's step Δt (positions, velocities, accelerations), the end held.

A pure function of the route: no file formats, no robot model.
"""

from __future__ import annotations

import logging
import math
import time
from typing import NamedTuple

import numpy as np

__all__ = ["TIMING_FAILED", "TimeLaw", "TimingParams", "time_route"]

TIMING_FAILED = "TOPP-RA found no time law"  # the reason, followed by toppra's own where it gives one
CHECK_DT_S = 0.001  # the samples the limits are checked at (and the slow-down found on)
SLOW_ROUNDS = 4  # slow-downs at most to bring the step's samples within the limits too
SLOW_HEADROOM = 1e-3  # the last slow-down's margin beyond the samples' excess

logging.getLogger("toppra").setLevel(logging.ERROR)  # its per-call INFO and DEBUG lines off


class TimingParams(NamedTuple):
    """The time law's parameters (docs/MEASUREMENTS.md § open-loop-baseline)."""

    knot_spacing_rad: float = 0.02  # joint-space distance between the spline's knots (the route's resolution)
    grid_per_knot: int = 2  # TOPP-RA's grid points per knot interval


class TimeLaw(NamedTuple):
    """A route in time, sampled every ``dt_s`` from t = 0 to the first sample at or past its end (the
    last sample is the route's last waypoint at rest), or why there is none."""

    t_s: np.ndarray  # (N,) s
    q_rad: np.ndarray  # (N, n)
    dq_rad_s: np.ndarray  # (N, n)
    ddq_rad_s2: np.ndarray  # (N, n)
    duration_s: float  # the law's own duration (TOPP-RA's, slowed by ``slow_down``); nan when none
    slow_down: float  # k ≥ 1: the TOPP-RA law's time stretched by k to keep the limits between its grid points
    compute_s: float  # wall time of the timing
    failure: str  # "" when found, else TIMING_FAILED and why

    @property
    def found(self) -> bool:
        return not self.failure


def _failed(n: int, reason: str, t0: float) -> TimeLaw:
    empty = np.zeros((0, n))
    return TimeLaw(np.zeros(0), empty, empty, empty, math.nan, math.nan, time.perf_counter() - t0, reason)


def time_route(
    waypoints_rad,
    velocity_rad_s,
    acceleration_rad_s2,
    dt_s: float = 0.025,
    params: TimingParams = TimingParams(),
) -> TimeLaw:
    """The time law of the route through ``waypoints_rad`` ((K, n) rad, K ≥ 2) from rest to rest, each
    joint's |θ̇| ≤ ``velocity_rad_s`` and |θ̈| ≤ ``acceleration_rad_s2`` ((n,) each) at every sample,
    sampled every ``dt_s`` (module docstring)."""
    import toppra  # imported on first use (~1–4 s), before the timing's clock starts
    import toppra.algorithm
    import toppra.constraint

    from forcelets.planning.route import interpolate_route

    t0 = time.perf_counter()
    w = np.asarray(waypoints_rad, dtype=float)
    if w.ndim != 2 or w.shape[0] < 2 or not np.all(np.isfinite(w)):
        raise ValueError(f"a route to time needs at least two finite waypoints (K, n), got shape {w.shape}")
    n = w.shape[1]
    v_max = np.asarray(velocity_rad_s, dtype=float).reshape(-1)
    a_max = np.asarray(acceleration_rad_s2, dtype=float).reshape(-1)
    for name, lim in (("velocity", v_max), ("acceleration", a_max)):
        if lim.shape != (n,) or not np.all(np.isfinite(lim)) or np.any(lim <= 0.0):
            raise ValueError(f"the {name} limits must be {n} positive finite numbers, got {lim.tolist()!r}")
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"the sampling step must be a positive number of seconds, got {dt_s!r}")
    if not (params.knot_spacing_rad > 0.0 and params.grid_per_knot >= 1):
        raise ValueError(f"the knot spacing must be positive and the grid at least 1 per knot, got {params!r}")
    knots = interpolate_route(w, params.knot_spacing_rad)
    step = np.linalg.norm(np.diff(knots, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-12])  # repeated waypoints: one knot (the arc length must ascend)
    knots = knots[keep]
    if knots.shape[0] < 2:
        return _failed(n, f"{TIMING_FAILED}: the route has no length", t0)
    s_knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(knots, axis=0), axis=1))])
    if knots.shape[0] == 2:  # a cubic through two points needs a boundary rule of its own: a line
        path = toppra.SplineInterpolator(s_knots, knots, bc_type="natural")
    else:
        path = toppra.SplineInterpolator(s_knots, knots)
    grid = np.linspace(0.0, s_knots[-1], params.grid_per_knot * (knots.shape[0] - 1) + 1)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.stack([-v_max, v_max], axis=1)),
        toppra.constraint.JointAccelerationConstraint(np.stack([-a_max, a_max], axis=1)),
    ]
    try:
        law = toppra.algorithm.TOPPRA(
            constraints, path, gridpoints=grid, parametrizer="ParametrizeConstAccel"
        ).compute_trajectory(0.0, 0.0)
    except Exception as exc:  # toppra raises its own and numpy's errors on a path it cannot time
        return _failed(n, f"{TIMING_FAILED}: {type(exc).__name__}: {exc}", t0)
    if law is None:
        return _failed(n, f"{TIMING_FAILED}: the path is not parameterizable at these limits", t0)
    duration = float(law.duration)
    check = np.append(np.arange(0.0, duration, CHECK_DT_S), duration)
    v_share = float(np.max(np.abs(law(check, 1)) / v_max))
    a_share = float(np.max(np.abs(law(check, 2)) / a_max))
    slow = max(1.0, v_share, math.sqrt(a_share))
    # the step's samples themselves within the limits (a sample between two checks): slowed by their excess;
    # a sample can land on the peak again, just past it, round after round: the last round's slow-down has a
    # headroom of SLOW_HEADROOM (docs/MEASUREMENTS.md § open-loop-baseline)
    for round_ in range(SLOW_ROUNDS + 1):
        steps = int(math.ceil(duration * slow / dt_s - 1e-9))
        t = np.arange(steps + 1) * dt_s
        tau = np.minimum(t / slow, duration)  # the TOPP-RA law's own time; the end held at rest
        dq = law(tau, 1) / slow
        ddq = law(tau, 2) / slow**2
        over = max(float(np.max(np.abs(dq) / v_max)), math.sqrt(float(np.max(np.abs(ddq) / a_max))))
        if over <= 1.0:
            break
        slow *= over * (1.0 + SLOW_HEADROOM) if round_ == SLOW_ROUNDS - 1 else over
    else:
        return _failed(n, f"{TIMING_FAILED}: its samples exceed the limits after {SLOW_ROUNDS} slow-downs", t0)
    q = law(tau)
    q[-1] = knots[-1]  # the last sample: the route's end at rest (the law ends there up to rounding)
    dq[-1] = 0.0
    ddq[-1] = 0.0
    return TimeLaw(t, q, dq, ddq, duration * slow, slow, time.perf_counter() - t0, "")
