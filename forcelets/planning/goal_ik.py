"""Goal configurations of a task for the global route (forcelets/planning/route.py): joint values that put
the tool point on the target and the grasp axis along the object axis (either sign, as the orientation
forcelet reads it), within the joint limits and free of the obstacles. A damped least-squares
inverse kinematics (Gauss–Newton, clipped into the limits, compiled whole on the chain's kinematics) from seeded starts:
the seeds given first (a scene's goal configuration, clipped into the limits), then uniform draws within
the limits; the solutions kept 0.1 rad inside the limits, where the joint-limit forcelet lets the arm go
(a seed that solves the pose as it is, on a limit, only when nothing else is found). docs/EQUATIONS.md § Global route (the goal configurations).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

import robots
from forcelets._jit import njit
from forcelets.common import cholesky_solve_in_place
from robots._jit import entry_point
from robots.chain import ChainScratch, chain_kinematics, robot_chain

__all__ = ["GoalSearch", "goal_configurations", "solve_pose"]

POSITION_TOL_M = 1e-4  # a solution puts the tool point this close to the target
AXIS_TOL = 1e-3  # and |a_eef × a_obj| (sin γ) this small
MAX_ITERATIONS = 80  # damped Gauss–Newton steps from one start
DAMPING = 0.05  # λ of the damped least squares
MAX_STEP_RAD = 0.4  # the longest step (joint space)
LIMIT_MARGIN_RAD = (
    0.1  # a solution this far inside the limits at least (closer, the joint-limit forcelet holds the arm off)
)
LIMIT_BAND_RAD = 0.3  # within this of a bound (the limits less the margin) the solver pushes a joint back ...
LIMIT_PUSH = 0.3  # ... by this share of its depth in the band per step, in the task's null space ...
POLISH_ITERATIONS = 20  # ... but in the last steps, which solve the pose alone


class GoalSearch(NamedTuple):
    """What the search found: the free goal configurations (G, n), and how it went."""

    configurations_rad: np.ndarray
    solved: int  # solutions of the pose, free or not
    attempts: int  # starts of the solver


@njit
def _spd_solve(A, b, L, out):
    """``out`` = A⁻¹ b for a symmetric positive definite A (6 × 6 here) by its Cholesky factor ``L``
    (scratch; forcelets.common.cholesky_solve_in_place): no allocation, no LAPACK call. NaN where A is
    not positive definite."""
    m = A.shape[0]
    for i in range(m):
        out[i] = b[i]
        for j in range(i + 1):
            L[i, j] = A[i, j]
    if not cholesky_solve_in_place(L, out):
        for i in range(m):
            out[i] = math.nan


@njit
def _solve(chain, kin, scratch, target, axis, lower, upper, max_iterations):
    """Damped Gauss–Newton from ``kin.q`` (clipped into [lower, upper]) toward the tool point ``target`` and
    the grasp axis along ``axis`` (unit): True when it got there (``kin.q`` the solution). The residual is
    (p_tool − target, a_eef × axis); d(a × o)/dθ_j = ((J_ω)_j × a) × o."""
    q = kin.q
    n = q.shape[0]
    for j in range(n):
        q[j] = min(max(q[j], lower[j]), upper[j])
    r = np.empty(6)
    J = np.empty((6, n))
    A = np.empty((6, 6))
    h = np.empty(n)
    Jh = np.empty(6)
    y = np.empty(6)
    z = np.empty(6)
    L = np.zeros((6, 6))
    step = np.empty(n)
    for it in range(max_iterations):
        chain_kinematics(chain, kin, scratch)
        p = kin.p_world_tool
        a = kin.axis_world_grasp
        r[0], r[1], r[2] = p[0] - target[0], p[1] - target[1], p[2] - target[2]
        r[3] = a[1] * axis[2] - a[2] * axis[1]
        r[4] = a[2] * axis[0] - a[0] * axis[2]
        r[5] = a[0] * axis[1] - a[1] * axis[0]
        if math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2) <= POSITION_TOL_M and (
            math.sqrt(r[3] ** 2 + r[4] ** 2 + r[5] ** 2) <= AXIS_TOL
        ):
            return True
        Jw = kin.J_omega_tool
        for j in range(n):
            J[0, j], J[1, j], J[2, j] = kin.J_tool[0, j], kin.J_tool[1, j], kin.J_tool[2, j]
            d0 = Jw[1, j] * a[2] - Jw[2, j] * a[1]  # (J_ω)_j × a
            d1 = Jw[2, j] * a[0] - Jw[0, j] * a[2]
            d2 = Jw[0, j] * a[1] - Jw[1, j] * a[0]
            J[3, j] = d1 * axis[2] - d2 * axis[1]  # (...) × o
            J[4, j] = d2 * axis[0] - d0 * axis[2]
            J[5, j] = d0 * axis[1] - d1 * axis[0]
        for u in range(6):
            for v in range(6):
                acc = 0.0
                for j in range(n):
                    acc += J[u, j] * J[v, j]
                A[u, v] = acc + (DAMPING * DAMPING if u == v else 0.0)
        _spd_solve(A, r, L, y)
        length2 = 0.0
        for j in range(n):
            acc = 0.0
            for u in range(6):
                acc += J[u, j] * y[u]
            step[j] = acc
        if it < max_iterations - POLISH_ITERATIONS:
            # away from the limits in the task's null space: h pushes each joint within LIMIT_BAND_RAD of a
            # bound back by LIMIT_PUSH of its depth in the band; (I − J⁺J) h, J⁺ the damped pseudo-inverse
            any_near = False
            for j in range(n):
                h[j] = LIMIT_PUSH * (
                    max(0.0, lower[j] + LIMIT_BAND_RAD - q[j]) - max(0.0, q[j] - upper[j] + LIMIT_BAND_RAD)
                )
                any_near = any_near or h[j] != 0.0
            if any_near:
                for u in range(6):
                    acc = 0.0
                    for j in range(n):
                        acc += J[u, j] * h[j]
                    Jh[u] = acc
                _spd_solve(A, Jh, L, z)
                for j in range(n):
                    acc = 0.0
                    for u in range(6):
                        acc += J[u, j] * z[u]
                    step[j] -= h[j] - acc  # q − step: the null-space push is added
        for j in range(n):
            length2 += step[j] * step[j]
        scale = 1.0
        length = math.sqrt(length2)
        if length > MAX_STEP_RAD:
            scale = MAX_STEP_RAD / length
        for j in range(n):
            q[j] = min(max(q[j] - scale * step[j], lower[j]), upper[j])
    return False


class _Solver:
    """:func:`_solve` compiled for one robot's arrays (robots._jit.entry_point), its work arrays its own."""

    def __init__(self, robot: robots.Robot):
        self.robot = robot
        self.chain = robot_chain(robot)
        self.kin = robot.new_state()  # θ̇ = 0
        self.scratch = ChainScratch.new(robot.n_joints)
        self.lower = np.zeros(robot.n_joints)
        self.upper = np.zeros(robot.n_joints)
        self._args = (
            self.chain,
            self.kin,
            self.scratch,
            np.zeros(3),
            np.zeros(3),
            self.lower,
            self.upper,
            MAX_ITERATIONS,
        )
        self._compiled = entry_point(_solve, *self._args)

    def solve(self, target_m, axis, q0, limit_margin_rad: float) -> np.ndarray | None:
        target = np.asarray(target_m, dtype=float).reshape(3)
        a = np.asarray(axis, dtype=float).reshape(3)
        a = a / np.linalg.norm(a)
        self.lower[:] = self.robot.lower_rad + limit_margin_rad
        self.upper[:] = self.robot.upper_rad - limit_margin_rad
        self.kin.q[:] = np.asarray(q0, dtype=float).reshape(self.robot.n_joints)
        if self._compiled(self.chain, self.kin, self.scratch, target, a, self.lower, self.upper, MAX_ITERATIONS):
            return self.kin.q.copy()
        return None


def solve_pose(
    robot: robots.Robot, target_m, axis, q0, limit_margin_rad: float = LIMIT_MARGIN_RAD, solver: _Solver | None = None
) -> np.ndarray | None:
    """A configuration from q0 whose tool point is at ``target_m`` and grasp axis along ``axis``
    (at least ``limit_margin_rad`` inside the limits), or None when the solver does not get there."""
    return (solver or _Solver(robot)).solve(target_m, axis, q0, limit_margin_rad)


def goal_configurations(
    robot: robots.Robot,
    target_m,
    axis,
    free: Callable[[np.ndarray], bool],
    *,
    count: int,
    attempts: int,
    seed: int,
    seeds_rad=(),
    distinct_rad: float = 0.2,
) -> GoalSearch:
    """Up to ``count`` configurations of the pose that ``free`` accepts, each at least ``distinct_rad``
    (joint-space distance) from the others, from ``attempts`` solver starts at most: ``seeds_rad`` first,
    then draws within the limits by numpy's generator of ``seed``. Deterministic."""
    rng = np.random.default_rng(seed)
    solver = _Solver(robot)
    found: list[np.ndarray] = []
    solved = 0
    tried = 0
    starts = [np.asarray(s, dtype=float).reshape(robot.n_joints) for s in seeds_rad]
    while tried < attempts and len(found) < count:
        q0 = starts[tried] if tried < len(starts) else rng.uniform(robot.lower_rad, robot.upper_rad)
        tried += 1
        q = solver.solve(target_m, axis, q0, LIMIT_MARGIN_RAD)
        if q is None:
            continue
        solved += 1
        if any(np.linalg.norm(q - other) < distinct_rad for other in found):
            continue
        if free(q):
            found.append(q)
    if not found:  # the seeds as they are (a scene's goal on or near a limit): better than none
        for q0 in starts:
            q = solver.solve(target_m, axis, q0, 0.0) if robot.within_limits(q0) else None
            if q is not None and free(q):  # q0 itself where it solves the pose as it is
                found.append(q)
                break
    configurations = np.array(found).reshape(-1, robot.n_joints)
    return GoalSearch(configurations, solved, tried)
