"""Whether a configuration is free, for the global route (forcelets/planning/route.py): the capsule model
first (the obstacle forcelet's segments and cores, robots/distance.py), compiled; the exact referee
(robots.CollisionReferee) only for the segments the capsules bring within a margin. A state is free
when every capsule is farther than the margin, or the referee finds those segments farther than its
own smaller clearance. A motion (:meth:`StateChecker.motion_free`) is its states ``resolution_rad``
apart, the end first, then halving (the middle, the quarters, ...), the capsules of the states run in
one compiled call up to the first that needs the referee. docs/EQUATIONS.md § Global route (the
validity of a state); the margins and the motion's order: docs/MEASUREMENTS.md § global-route-planner.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

import robots
from forcelets._jit import njit
from robots._jit import entry_point
from robots.chain import ChainScratch, _place_joint, robot_chain
from robots.distance import clearance_lower_bound, obstacle_arrays, segment_clearance

__all__ = ["StateChecker", "capsule_clearances", "halving_order", "next_close_state", "segment_points"]


@njit
def segment_points(chain, q, chain_scratch, points_out):
    """The segments' end points (world, m) at ``q`` into ``points_out`` (2S, 3): the joints placed as
    :func:`robots.chain.chain_kinematics` and :func:`robots.chain.link_poses` place them, the points on
    their joints; none of the Jacobians chain_kinematics also computes (a state check needs none)."""
    R, o, M = chain_scratch.R, chain_scratch.o, chain_scratch.M
    for i in range(q.shape[0]):
        _place_joint(i, chain.parent[i], chain.placement_R, chain.placement_p, chain.axis, q, R, o, M)
    for k in range(chain.point_joint.shape[0]):
        i = chain.point_joint[k]
        off = chain.point_offset[k]
        for r in range(3):
            points_out[k, r] = o[i, r] + R[i, r, 0] * off[0] + R[i, r, 1] * off[1] + R[i, r, 2] * off[2]


@njit
def capsule_clearances(chain, kin, chain_scratch, seg_radius, obstacles, cutoff_m, clearance_out):
    """The segments' end points at ``kin.q`` (:func:`segment_points`, into ``kin.points_world``), then every
    segment's clearance to its nearest obstacle (capsule model, m) into ``clearance_out`` (S,), where it is
    at most ``cutoff_m`` (S,); elsewhere a lower bound above the cutoff. A pair is computed exactly only when
    the obstacle forcelet's broad-phase bound (:func:`robots.distance.clearance_lower_bound`) is within the
    cutoff. Returns the number of segments within their cutoff."""
    points = kin.points_world
    segment_points(chain, kin.q, chain_scratch, points)
    close = 0
    for k in range(seg_radius.shape[0]):
        a = points[2 * k]
        b = points[2 * k + 1]
        best = np.inf
        for m in range(obstacles.kind.shape[0]):
            lower = clearance_lower_bound(a, b, obstacles, m) - seg_radius[k]
            if lower > cutoff_m[k]:
                if lower < best:
                    best = lower
                continue
            delta = segment_clearance(a, b, seg_radius[k], obstacles, m)
            if delta < best:
                best = delta
        clearance_out[k] = best
        if best <= cutoff_m[k]:
            close += 1
    return close


@njit
def next_close_state(chain, kin, chain_scratch, seg_radius, obstacles, cutoff_m, clearance_out, q_a, q_b, order, start):
    """The states q_a + (j/n)(q_b − q_a), j = ``order[start]``, ``order[start + 1]``, ... (n = len(order)), through
    :func:`capsule_clearances` until one has a capsule within its cutoff: its position in ``order`` (``kin.q``
    and ``clearance_out`` are its), or len(order) when none has."""
    n = order.shape[0]
    for p in range(start, n):
        s = order[p] / n
        for j in range(q_a.shape[0]):
            kin.q[j] = q_a[j] + s * (q_b[j] - q_a[j])
        if capsule_clearances(chain, kin, chain_scratch, seg_radius, obstacles, cutoff_m, clearance_out):
            return p
    return n


def halving_order(n: int) -> np.ndarray:
    """1..n in the order a motion of n steps is checked: n (its end), then the odd multiples of the largest
    power of two below n, then of the next smaller, ... (the middle, the quarters, ...; each once)."""
    order = [n]
    step = 1 << max(0, (n - 1).bit_length() - 1)
    while step >= 1:
        order.extend(range(step, n, 2 * step))
        step //= 2
    return np.array(order, dtype=np.int64)


class StateChecker:
    """Is configuration q (rad) free of the obstacles? :meth:`free`, counted (``checks``, ``referee_checks``).

    ``margin_m``: a capsule farther than this (plus how far its URDF element can stick out of it) is
    free without asking the referee; ``referee_clear_m``: the referee's clearance a state needs for
    the segments within the margin. A checker is not to be shared between threads (its referee).
    """

    def __init__(self, robot: robots.Robot, obstacles, margin_m: float, referee_clear_m: float):
        if not (margin_m >= referee_clear_m >= 0.0):
            raise ValueError(f"margins must be 0 <= referee_clear_m <= margin_m, got {referee_clear_m}, {margin_m}")
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.margin_m = float(margin_m)
        self.referee_clear_m = float(referee_clear_m)
        self.chain = robot_chain(robot)
        self.kin = robot.new_state()
        self.chain_scratch = ChainScratch.new(robot.n_joints)
        self.arrays = obstacle_arrays(self.obstacles)
        self.radius_m = robot.segment_radii_m
        self.threshold_m = self.margin_m + robot.segment_slack_m
        self.clearance_m = np.zeros(len(robot.segments))
        self.referee = robots.CollisionReferee(robot, self.obstacles)
        self._args = (
            self.chain,
            self.kin,
            self.chain_scratch,
            self.radius_m,
            self.arrays,
            self.threshold_m,
            self.clearance_m,
        )
        # compiled for these arguments once: the dispatcher's type resolution of the NamedTuples costs more
        # than the call (robots._jit.entry_point)
        self._clearances = entry_point(capsule_clearances, *self._args)
        self.lower_rad = robot.lower_rad
        self.upper_rad = robot.upper_rad
        self.checks = 0
        self.referee_checks = 0
        self._orders: dict[int, np.ndarray] = {}
        self._motion: Callable[..., int] | None = (
            None  # next_close_state compiled for these arguments, at the first motion
        )

    def free(self, q) -> bool:
        """True when q is within the joint limits and clear of every obstacle (as the class says)."""
        self.checks += 1
        kin = self.kin
        kin.q[:] = q
        if np.any(kin.q < self.lower_rad) or np.any(kin.q > self.upper_rad):
            return False
        if not self.obstacles:
            return True
        if not self._clearances(*self._args):
            return True
        return self._referee_free()

    def _referee_free(self) -> bool:
        """The referee's word on ``kin.q``, for the segments the capsules found within the margin: free when
        its lower bounds show them farther than ``referee_clear_m`` (:meth:`robots.CollisionReferee.clears`,
        sound; it misses only states within ~0.3 mm above the clearance, at a tenth of an exact check's cost)."""
        close = np.flatnonzero(self.clearance_m <= self.threshold_m)
        self.referee_checks += 1
        return self.referee.clears(self.kin.q, self.referee_clear_m, segments=close.tolist())

    def motion_free(self, q_a, q_b, resolution_rad: float) -> bool:
        """True when every state of the straight motion q_a → q_b (rad; q_a taken as free, both within the
        limits) at most ``resolution_rad`` apart is free, by :meth:`free`'s rule; each state judged counts
        as a check. The capsules of a run of states in one compiled call (:func:`next_close_state`), the
        referee for a state they bring within the margin; the first state not free ends it."""
        q_a = np.asarray(q_a, dtype=float)
        q_b = np.asarray(q_b, dtype=float)
        n = max(1, int(math.ceil(float(np.linalg.norm(q_b - q_a)) / resolution_rad)))
        order = self._orders.get(n)
        if order is None:
            order = self._orders[n] = halving_order(n)
        if not self.obstacles:
            self.checks += n
            return True
        args = (*self._args, q_a, q_b, order, 0)
        motion = self._motion
        if motion is None:
            motion = self._motion = entry_point(next_close_state, *args)
        start = 0
        while True:
            p = motion(*args[:-1], start)
            self.checks += min(p + 1, n) - start
            if p >= n:
                return True
            if not self._referee_free():
                return False
            start = p + 1

    def clearance_m_of(self, q) -> float:
        """The referee's clearance (m) of the whole robot at q (a test's and a report's question)."""
        return float(self.referee.check(np.asarray(q, dtype=float)).clearance_m)
