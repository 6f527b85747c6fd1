"""Moving obstacles and a moving target (beyond the paper): their motions in time, and the arrays the
loop moves them by.

A :class:`Motion` is a constant velocity or piecewise-linear waypoints; :func:`motion_arrays`
packs a task's motions for the compiled loop, and :func:`place` puts the obstacles (their cores and
velocities) and the target where they are at a step's time, before the step is composed
(forcelets/integrate.py). The model (rigid translation, when *reached* and *stuck* are judged, the
velocity the obstacle forcelet reads): docs/EQUATIONS.md § Moving obstacles and targets. With
nothing moving (``MotionArrays.moving == 0``) nothing of this runs but one integer comparison per
step, and every trajectory is bit-identical (a test;
docs/MEASUREMENTS.md § moving-obstacles-static-identical).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from forcelets._jit import njit
from robots.distance import obstacle_arrays
from robots.records import record_eq, record_hash

__all__ = ["KIND_STATIC", "KIND_VELOCITY", "KIND_WAYPOINTS", "Motion", "MotionArrays", "motion_arrays", "place"]

KIND_STATIC, KIND_VELOCITY, KIND_WAYPOINTS = 0, 1, 2
NEVER = 2**62  # a step that never comes (a constant-velocity obstacle never rests)


@dataclass(frozen=True, eq=False)
class Motion:
    """A point's motion: constant velocity (``velocity_m_s``, 3 m/s) or waypoints (``times_s`` (K,) s,
    ascending from 0, ``points_m`` (K, 3) m). Exactly one form is given. Compares by value."""

    velocity_m_s: np.ndarray | None = None
    times_s: np.ndarray | None = None
    points_m: np.ndarray | None = None

    __eq__ = record_eq
    __hash__ = record_hash

    def __post_init__(self) -> None:
        if (self.velocity_m_s is None) == (self.times_s is None and self.points_m is None):
            raise ValueError("a motion is a velocity or waypoints (times and points), exactly one of them")
        if self.velocity_m_s is not None:
            v = np.array(self.velocity_m_s, dtype=float).reshape(-1)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ValueError(f"velocity must be 3 finite numbers (m/s), got {self.velocity_m_s!r}")
            object.__setattr__(self, "velocity_m_s", v)
            return
        t = np.array(self.times_s, dtype=float).reshape(-1)
        p = np.array(self.points_m, dtype=float)
        if t.size < 1 or p.shape != (t.size, 3):
            raise ValueError(
                f"waypoints need as many points (x, y, z) as times, got {t.size} times and points of shape {p.shape}"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p))):
            raise ValueError("waypoints must be finite numbers")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0.0):
            raise ValueError(f"waypoint times must ascend strictly from 0, got {t.tolist()!r}")
        object.__setattr__(self, "times_s", t)
        object.__setattr__(self, "points_m", p)

    @classmethod
    def waypoints(cls, rows) -> Motion:
        """From rows [t, x, y, z]."""
        rows = np.array(rows, dtype=float).reshape(-1, 4)
        return cls(times_s=rows[:, 0], points_m=rows[:, 1:])

    def waypoint_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(times (K,) s, points (K, 3) m) of a motion by waypoints."""
        if self.times_s is None or self.points_m is None:
            raise ValueError("a motion by velocity has no waypoints")
        return self.times_s, self.points_m

    @property
    def kind(self) -> int:
        return KIND_VELOCITY if self.velocity_m_s is not None else KIND_WAYPOINTS

    @property
    def rest_time_s(self) -> float:
        """From this time on the point stands still (inf for a nonzero velocity)."""
        if self.velocity_m_s is not None:
            return math.inf if np.any(self.velocity_m_s != 0.0) else 0.0
        return float(self.waypoint_arrays()[0][-1])

    def position(self, p0_m, t_s) -> np.ndarray:
        """Positions (…, 3) at times ``t_s`` (scalar or (N,)) of a point that is at ``p0_m`` at t = 0
        (for waypoints, p0 is their first point)."""
        t = np.asarray(t_s, dtype=float)
        if self.velocity_m_s is not None:
            return np.asarray(p0_m, dtype=float) + t[..., None] * self.velocity_m_s
        times, points = self.waypoint_arrays()
        return np.stack([np.interp(t, times, points[:, r]) for r in range(3)], axis=-1)

    def start_m(self, p0_m=None) -> np.ndarray:
        """The position at t = 0: the first waypoint, or ``p0_m`` for a velocity."""
        return np.asarray(p0_m, dtype=float) if self.velocity_m_s is not None else self.waypoint_arrays()[1][0].copy()

    def center_at(self, center_m, t_s) -> np.ndarray:
        """Where an obstacle whose scene centre is ``center_m`` is at times ``t_s`` (…, 3): that centre moved
        by the motion's displacement since t = 0."""
        return np.asarray(center_m, dtype=float) + self.position(center_m, t_s) - self.start_m(center_m)


class MotionArrays(NamedTuple):
    """The motions of a task as the loop reads them (world, m, s). M obstacles, K waypoints at most."""

    moving: int  # 0: nothing moves (the loop skips all of this)
    kind: np.ndarray  # (M,) int64, KIND_*
    velocity: np.ndarray  # (M, 3) m/s, the constant velocities
    times: np.ndarray  # (M, K) s, waypoint times (padded with the last)
    offsets: np.ndarray  # (M, K, 3) m, waypoint positions less the first
    waypoint_count: np.ndarray  # (M,) int64, waypoints per obstacle
    base_p0: np.ndarray  # (M, 3) each obstacle's core at t = 0
    base_p1: np.ndarray  # (M, 3)
    base_center: np.ndarray  # (M, 3)
    target_times: np.ndarray  # (KT,) s; KT = 0: the target stands still
    target_points: np.ndarray  # (KT, 3) m
    target_rest_step: int  # reached is judged from this step on
    rest_step: int  # from this step on nothing moves (stuck is judged from then on)
    velocity_seen: float  # 1: the obstacle forcelet reads the obstacles' velocities; 0: not (a measurement's control)


def _steps_until(t_s: float, dt_s: float) -> int:
    if math.isinf(t_s):
        return NEVER
    return int(math.ceil(t_s / dt_s - 1e-9))


def motion_arrays(
    obstacles, motions, target_motion: Motion | None, dt_s: float, velocity_seen: bool = True
) -> MotionArrays:
    """Pack a task's motions (one :class:`Motion` or None per obstacle, or an empty tuple; the target's).
    ``velocity_seen`` False: the obstacle forcelet is told every obstacle is at rest (it still sees
    where they are), the control of docs/MEASUREMENTS.md § moving-obstacle-relative-velocity."""
    m = len(obstacles)
    motions = tuple(motions) if motions else (None,) * m
    base = obstacle_arrays(obstacles)
    k_max = max([1] + [mo.times_s.size for mo in motions if mo is not None and mo.times_s is not None])
    kind = np.zeros(m, dtype=np.int64)
    velocity = np.zeros((m, 3))
    times = np.zeros((m, k_max))
    offsets = np.zeros((m, k_max, 3))
    count = np.zeros(m, dtype=np.int64)
    rest = 0
    for i, mo in enumerate(motions):
        if mo is None:
            continue
        kind[i] = mo.kind
        rest = max(rest, _steps_until(mo.rest_time_s, dt_s))
        if mo.kind == KIND_VELOCITY:
            velocity[i] = mo.velocity_m_s
        else:
            k = mo.times_s.size
            count[i] = k
            times[i, :k] = mo.times_s
            times[i, k:] = mo.times_s[-1]
            offsets[i, :k] = mo.points_m - mo.points_m[0]
            offsets[i, k:] = offsets[i, k - 1]
    if target_motion is not None:
        if target_motion.kind != KIND_WAYPOINTS:
            raise ValueError("the target moves by waypoints only")
        target_times, target_points = (a.copy() for a in target_motion.waypoint_arrays())
        target_rest = _steps_until(target_motion.rest_time_s, dt_s)
    else:
        target_times, target_points, target_rest = np.zeros(0), np.zeros((0, 3)), 0
    rest = max(rest, target_rest)
    moving = int(bool(np.any(kind != KIND_STATIC)) or target_times.size > 0)
    return MotionArrays(
        moving,
        kind,
        velocity,
        times,
        offsets,
        count,
        base.p0.copy(),
        base.p1.copy(),
        base.center.copy(),
        target_times,
        target_points,
        target_rest,
        rest,
        1.0 if velocity_seen else 0.0,
    )


@njit(inline="always")
def _interp(times, values, k, t, r):
    """Coordinate r of the piecewise linear values (rows 0..k-1) at time t, holding the ends."""
    if t <= times[0]:
        return values[0, r]
    if t >= times[k - 1]:
        return values[k - 1, r]
    j = 1
    while times[j] < t:
        j += 1
    w = (t - times[j - 1]) / (times[j] - times[j - 1])
    return values[j - 1, r] + w * (values[j, r] - values[j - 1, r])


@njit
def place(motion, obstacles, target, t):
    """Place the moving obstacles (:class:`robots.distance.ObstacleArrays`, in place: their cores and
    their velocities at time ``t``); write the target's position at time ``t`` (s) into
    ``target`` (3,) when it moves. Returns True when the target was written."""
    for i in range(motion.kind.shape[0]):
        kind = motion.kind[i]
        if kind == KIND_STATIC:
            continue
        for r in range(3):
            if kind == KIND_VELOCITY:
                off = t * motion.velocity[i, r]
                vel = motion.velocity[i, r]
            else:
                k = motion.waypoint_count[i]
                ts = motion.times[i]
                off = _interp(ts, motion.offsets[i], k, t, r)
                vel = 0.0
                if ts[0] <= t < ts[k - 1]:
                    j = 1
                    while ts[j] <= t:
                        j += 1
                    vel = (motion.offsets[i, j, r] - motion.offsets[i, j - 1, r]) / (ts[j] - ts[j - 1])
            obstacles.p0[i, r] = motion.base_p0[i, r] + off
            obstacles.p1[i, r] = motion.base_p1[i, r] + off
            obstacles.center[i, r] = motion.base_center[i, r] + off
            obstacles.velocity[i, r] = vel * motion.velocity_seen
    kt = motion.target_times.shape[0]
    if kt == 0:
        return False
    for r in range(3):
        target[r] = _interp(motion.target_times, motion.target_points, kt, t, r)
    return True
