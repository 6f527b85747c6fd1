"""Euler integration of the complete behaviour (eq. 26) into a trajectory record and a verdict.

θ̈ = F (eq. 25) is integrated with Euler steps of Δt = 25 ms. The paper says
only "Euler"; this is the semi-implicit (symplectic) form, θ̇ ← θ̇ + Δt F, then
θ ← θ + Δt θ̇, which keeps the stiff joint-limit and stabilization terms
stable at Δt = 25 ms where the explicit form needs smaller steps **[R]**.
After every step the clamp (the low-level safety net) keeps θ within its
limits and counts each time it acts.

Two paths give the same trajectory (a test holds them to 1e-9 rad): the
reference path steps in Python with pinocchio's kinematics
(:meth:`robots.Robot.kinematics`); the default compiled path runs the loop in
numba with :func:`robots.chain.chain_kinematics`. Both call the same
:func:`forcelets.compose.compose` and :func:`_advance`.

The verdict (docs/SURVEY.md, "Success of one movement"): *reached* when the tool point is within
``reach_tol_m`` of the target, γ ≤ ``gamma_tol_rad`` (when orientation is on) and
the tool speed ≤ ``speed_tol_m_s``; a *collision* when the python-fcl referee finds
the URDF collision geometry touching an obstacle (it is asked only when the
capsule model's clearance drops to ``referee_margin_m`` plus how far the
segment's cylinder can stick out of its capsule, so that no contact is missed); *joint_limit* when the clamp acts in the simple or combined
mode; *diverged* on a non-finite value or |θ̇| > ``max_joint_speed_rad_s``;
*stuck* when neither d nor γ made progress (``progress_m``, ``progress_rad``) for
``progress_window_s`` while the tool rested (the run stops there: at rest it
stays at rest); a *cycle* when the time limit came and the arm had kept moving
(faster than ``cycle_speed_m_s``) without progress for ``cycle_window_s`` (a
moving arm is never stopped early, since stopping it lost movements that would
have reached: docs/MEASUREMENTS.md § verdict-progress); *timeout* at the time limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

import robots
from forcelets._jit import njit
from forcelets.compose import PAPER, S_D, S_GAMMA, S_SPEED, SCALARS, Gains, Scratch, Switches, compose
from forcelets.joint_limits import LIMITS_CLIP, clamp
from forcelets.obstacles import obstacle_arrays
from robots.chain import CompiledKinematics, UnsupportedChain, chain_kinematics

__all__ = ["Criteria", "PAPER", "Task", "Trajectory", "Verdict", "integrate", "OUTCOMES"]

# loop status codes
CONTINUE, REACHED, DIVERGED, CHECK_COLLISION, TIMEOUT, STUCK, JOINT_LIMIT, PAUSE, CYCLE = range(9)
OUTCOMES = ("reached", "collision", "joint_limit", "timeout", "stuck", "cycle", "diverged")
_STATUS_OUTCOME = {REACHED: "reached", DIVERGED: "diverged", TIMEOUT: "timeout", STUCK: "stuck",
                   JOINT_LIMIT: "joint_limit", CYCLE: "cycle"}
# counters (int64) and progress memory (float64)
C_CLAMP, C_NO_PROGRESS, C_LIMIT_PENDING, C_CHECKED = range(4)
P_REF_D, P_REF_GAMMA, P_MAX_SPEED = range(3)


@dataclass(frozen=True)
class Task:
    """What the movement is for: a target point (m, world), an object axis, obstacles."""

    target_position: np.ndarray
    target_axis: np.ndarray = (0.0, 0.0, 1.0)
    obstacles: tuple = ()

    def __post_init__(self) -> None:
        p = np.asarray(self.target_position, dtype=float).reshape(-1)
        a = np.asarray(self.target_axis, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"target position must be 3 finite numbers, got {self.target_position!r}")
        if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-9:
            raise ValueError(f"target axis must be a non-zero 3-vector, got {self.target_axis!r}")
        object.__setattr__(self, "target_position", p)
        object.__setattr__(self, "target_axis", a / np.linalg.norm(a))
        object.__setattr__(self, "obstacles", tuple(self.obstacles))


class Criteria(NamedTuple):
    """Thresholds of the verdict (docs/SURVEY.md, "Success of one movement")."""

    reach_tol_m: float = 0.01
    gamma_tol_rad: float = 0.05
    speed_tol_m_s: float = 0.01
    progress_window_s: float = 5.0  # resting without progress for this long: stuck (the run stops)
    progress_m: float = 1e-3  # progress = d shrinks by this much below its best ...
    progress_rad: float = 5e-3  # ... or γ by this much
    cycle_speed_m_s: float = 0.02  # faster than this somewhere in the window: moving, not resting
    cycle_window_s: float = 20.0  # a timeout without progress for this long while moving: a cycle
    max_joint_speed_rad_s: float = 50.0
    referee_margin_m: float = 1e-4


@dataclass(frozen=True)
class Verdict:
    outcome: str  # one of OUTCOMES
    reached: bool  # the goal was reached (with every constraint met only if outcome == "reached")
    time_s: float  # time of reaching, or of the failure, or the time limit
    clamp_events: int
    collision_link: str = ""
    min_clearance_m: float = math.inf  # exact (referee) clearance near the closest approach
    min_joint_margin_rad: float = math.inf
    final_distance_m: float = math.nan
    final_gamma_rad: float = math.nan
    steps: int = 0

    @property
    def success(self) -> bool:
        return self.outcome == "reached"

    def as_dict(self) -> dict:
        return {"outcome": self.outcome, "reached": self.reached, "time_s": self.time_s,
                "clamp_events": self.clamp_events, "collision_link": self.collision_link,
                "min_clearance_m": self.min_clearance_m, "min_joint_margin_rad": self.min_joint_margin_rad,
                "final_distance_m": self.final_distance_m, "final_gamma_rad": self.final_gamma_rad,
                "steps": self.steps}


@dataclass
class Trajectory:
    """The record of one movement: row i is the state at t = i Δt and its behavioural variables."""

    t: np.ndarray  # (N,) s
    q: np.ndarray  # (N, n) rad
    dq: np.ndarray  # (N, n) rad/s
    p_tool: np.ndarray  # (N, 3) m
    scalars: np.ndarray  # (N, len(SCALARS)), see forcelets.compose.SCALARS
    margin_upper: np.ndarray  # (N, n) rad, δ⁺
    margin_lower: np.ndarray  # (N, n) rad, δ⁻
    clearance: np.ndarray  # (N, S) m, each segment to its nearest obstacle (capsule model)
    verdict: Verdict
    segment_names: tuple[str, ...] = ()
    joint_names: tuple[str, ...] = ()

    def __getattr__(self, name: str):
        if name in SCALARS:
            return self.scalars[:, SCALARS.index(name)]
        raise AttributeError(name)

    def __len__(self) -> int:
        return self.t.shape[0]

    def columns(self) -> dict[str, np.ndarray]:
        """Every recorded quantity as a named column (for CSV/NPZ files and plots)."""
        cols = {"t": self.t}
        for i in range(self.q.shape[1]):
            cols[f"q{i + 1}"] = self.q[:, i]
        for i in range(self.dq.shape[1]):
            cols[f"dq{i + 1}"] = self.dq[:, i]
        for i, axis in enumerate("xyz"):
            cols[f"tool_{axis}"] = self.p_tool[:, i]
        for k, name in enumerate(SCALARS):
            cols[name] = self.scalars[:, k]
        for i in range(self.q.shape[1]):
            cols[f"margin_upper{i + 1}"] = self.margin_upper[:, i]
            cols[f"margin_lower{i + 1}"] = self.margin_lower[:, i]
        for k in range(self.clearance.shape[1]):
            name = self.segment_names[k] if k < len(self.segment_names) else str(k)
            cols[f"clearance_{name}"] = self.clearance[:, k]
        return cols


@njit
def _advance(i, i_max, dt, q, dq, ddq, p_tool, lower, upper, scalars, clearance, slack, sw, crit,
             orientation_on, counters, progress, rec_q, rec_dq, rec_p):
    """Record state i, judge it, and (unless the run ends here) take one Euler step. Returns a status."""
    n = q.shape[0]
    for j in range(n):
        rec_q[i, j] = q[j]
        rec_dq[i, j] = dq[j]
    for r in range(3):
        rec_p[i, r] = p_tool[r]
    finite = True
    fastest = 0.0
    for j in range(n):
        if not (math.isfinite(q[j]) and math.isfinite(dq[j]) and math.isfinite(ddq[j])):
            finite = False
        fastest = max(fastest, abs(dq[j]))
    if not finite or fastest > crit.max_joint_speed_rad_s:
        return DIVERGED
    for j in range(scalars.shape[0]):
        if not math.isfinite(scalars[j]):
            return DIVERGED
    if counters[C_CHECKED] < i:
        for k in range(clearance.shape[0]):
            if clearance[k] <= crit.referee_margin_m + slack[k]:
                return CHECK_COLLISION
    if counters[C_LIMIT_PENDING] != 0:
        return JOINT_LIMIT
    d = scalars[S_D]
    speed = scalars[S_SPEED]
    if d <= crit.reach_tol_m and speed <= crit.speed_tol_m_s and (
            not orientation_on or scalars[S_GAMMA] <= crit.gamma_tol_rad):
        return REACHED
    gamma = scalars[S_GAMMA] if orientation_on else 0.0
    if i == 0 or d < progress[P_REF_D] - crit.progress_m or gamma < progress[P_REF_GAMMA] - crit.progress_rad:
        progress[P_REF_D] = d
        progress[P_REF_GAMMA] = gamma
        progress[P_MAX_SPEED] = speed
        counters[C_NO_PROGRESS] = 0
    else:
        counters[C_NO_PROGRESS] += 1
        progress[P_MAX_SPEED] = max(progress[P_MAX_SPEED], speed)
        if counters[C_NO_PROGRESS] * dt >= crit.progress_window_s and progress[P_MAX_SPEED] <= crit.cycle_speed_m_s:
            return STUCK
    if i >= i_max:
        return TIMEOUT
    for j in range(n):
        dq[j] += dt * ddq[j]
        q[j] += dt * dq[j]
    events = clamp(q, dq, lower, upper)
    if events > 0:
        counters[C_CLAMP] += events
        if sw.joint_limits != LIMITS_CLIP:
            counters[C_LIMIT_PENDING] = 1
    return CONTINUE


@njit
def _run_compiled(i, i_max, i_pause, dt, q, dq, lower, upper, seg_radius, seg_slack, target, axis_obj,
                  obs_kind, obs_p0, obs_p1, obs_radius, obs_center, obs_R, obs_half, gains, sw, crit,
                  counters, progress, chain, kin, kscratch, scratch, ddq,
                  rec_q, rec_dq, rec_p, rec_scalars, rec_mu, rec_ml, rec_clear):
    """The compiled loop: kinematics, compose, advance, from step i until a status other than CONTINUE."""
    (parent, placement_R, placement_p, axis, support, point_joint, point_offset, tool_joint, tool_R,
     tool_p, grasp) = chain
    (p_tool, v_tool, J_tool, dJdq_tool, axis_grasp, omega_tool, J_omega, dJdq_omega,
     points, J_points, dJdq_points) = kin
    R, o, z, w, odot, wpar, M = kscratch
    while True:
        chain_kinematics(parent, placement_R, placement_p, axis, support, point_joint, point_offset,
                         tool_joint, tool_R, tool_p, grasp, q, dq, R, o, z, w, odot, wpar, M,
                         p_tool, v_tool, J_tool, dJdq_tool, axis_grasp, omega_tool, J_omega, dJdq_omega,
                         points, J_points, dJdq_points)
        compose(q, dq, p_tool, v_tool, J_tool, dJdq_tool, axis_grasp, omega_tool, J_omega, dJdq_omega,
                points, J_points, lower, upper, seg_radius, target, axis_obj, obs_kind, obs_p0, obs_p1,
                obs_radius, obs_center, obs_R, obs_half, gains, sw, ddq, rec_scalars[i], rec_mu[i],
                rec_ml[i], rec_clear[i], scratch, dt)
        status = _advance(i, i_max, dt, q, dq, ddq, p_tool, lower, upper, rec_scalars[i], rec_clear[i],
                          seg_slack, sw, crit, sw.orientation != 0, counters, progress, rec_q, rec_dq, rec_p)
        if status != CONTINUE:
            return i, status
        i += 1
        if i >= i_pause:
            return i, PAUSE


class Cancelled(Exception):
    """An integration was cancelled by its ``should_stop`` callback (a newer edit came)."""


def integrate(robot: robots.Robot, task: Task, q0, gains: Gains = Gains(), switches: Switches = Switches(),
              duration_s: float = 60.0, dt_s: float = 0.025, dq0=None, criteria: Criteria = Criteria(),
              path: str = "compiled", should_stop: Callable[[], bool] | None = None,
              chunk_steps: int = 200) -> Trajectory:
    """Integrate one movement from (q0, dq0) and judge it; see the module docstring.

    ``path``: "compiled" (default) or "reference" (pinocchio, Python loop).
    ``should_stop``: polled every ``chunk_steps`` steps; when it returns True the run
    raises :class:`Cancelled`.
    """
    n = robot.n_joints
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s!r}")
    if not (math.isfinite(dt_s) and 0 < dt_s <= duration_s):
        raise ValueError(f"dt must be positive and at most the duration, got {dt_s!r}")
    q = np.array(q0, dtype=float).reshape(-1)
    dq = np.zeros(n) if dq0 is None else np.array(dq0, dtype=float).reshape(-1)
    if q.shape != (n,) or dq.shape != (n,):
        raise ValueError(f"start state needs {n} joint values")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
        raise ValueError("start state must be finite")
    i_max = int(round(duration_s / dt_s))
    rows = i_max + 1
    n_seg = len(robot.segments)
    rec_q = np.zeros((rows, n))
    rec_dq = np.zeros((rows, n))
    rec_p = np.zeros((rows, 3))
    rec_scalars = np.zeros((rows, len(SCALARS)))
    rec_mu = np.zeros((rows, n))
    rec_ml = np.zeros((rows, n))
    rec_clear = np.full((rows, n_seg), np.inf)
    counters = np.zeros(4, dtype=np.int64)
    counters[C_CHECKED] = -1
    progress = np.zeros(3)
    obs = obstacle_arrays(task.obstacles)
    seg_radius = robot.segment_radii_m
    seg_slack = robot.segment_slack_m
    lower, upper = robot.lower_rad, robot.upper_rad
    sw = switches.codes()
    crit = Criteria(*map(float, criteria))
    scratch = Scratch.new(n)
    ddq = np.zeros(n)
    referee = robots.CollisionReferee(robot, task.obstacles)
    state = robot.new_state()
    if path == "compiled":
        try:
            compiled = CompiledKinematics(robot)
        except UnsupportedChain:
            path = "reference"
    if path not in ("compiled", "reference"):
        raise ValueError(f"path must be 'compiled' or 'reference', got {path!r}")

    i = 0
    collision_link = ""
    status = CONTINUE
    while True:
        if path == "compiled":
            a = compiled.arrays
            chain = (a.parent, a.placement_R, a.placement_p, a.axis, a.support, a.point_joint,
                     a.point_offset, a.tool_joint, a.tool_R, a.tool_p, a.grasp_axis_in_tool)
            kin = (state.p_world_tool, state.v_world_tool, state.J_tool, state.dJdq_tool,
                   state.axis_world_grasp, state.omega_world_tool, state.J_omega_tool,
                   state.dJdq_omega_tool, state.points_world, state.J_points, state.dJdq_points)
            i, status = _run_compiled(i, i_max, i + chunk_steps, dt_s, q, dq, lower, upper, seg_radius, seg_slack,
                                      task.target_position, task.target_axis, *obs, gains, sw, crit,
                                      counters, progress, chain, kin, compiled._scratch, scratch, ddq,
                                      rec_q, rec_dq, rec_p, rec_scalars, rec_mu, rec_ml, rec_clear)
        else:
            i_pause = i + chunk_steps
            while True:
                st = robot.kinematics(q, dq, out=state)
                compose(q, dq, st.p_world_tool, st.v_world_tool, st.J_tool, st.dJdq_tool, st.axis_world_grasp,
                        st.omega_world_tool, st.J_omega_tool, st.dJdq_omega_tool, st.points_world, st.J_points,
                        lower, upper, seg_radius, task.target_position, task.target_axis, *obs, gains, sw,
                        ddq, rec_scalars[i], rec_mu[i], rec_ml[i], rec_clear[i], scratch, dt_s)
                status = _advance(i, i_max, dt_s, q, dq, ddq, st.p_world_tool, lower, upper, rec_scalars[i],
                                  rec_clear[i], seg_slack, sw, crit, switches.orientation, counters, progress,
                                  rec_q, rec_dq, rec_p)
                if status != CONTINUE:
                    break
                i += 1
                if i >= i_pause:
                    status = PAUSE
                    break
        if status == PAUSE:
            if should_stop is not None and should_stop():
                raise Cancelled()
            continue
        if status == CHECK_COLLISION:
            close = [k for k in range(n_seg) if rec_clear[i, k] <= crit.referee_margin_m + seg_slack[k]]
            report = referee.check(rec_q[i], segments=close)
            if report.in_collision:
                collision_link = report.link
                break
            counters[C_CHECKED] = i  # judged clear: re-enter at the same step without asking again
            continue
        break

    rows = i + 1
    outcome = "collision" if collision_link else _STATUS_OUTCOME[status]
    if status == TIMEOUT and counters[C_NO_PROGRESS] * dt_s >= crit.cycle_window_s \
            and progress[P_MAX_SPEED] > crit.cycle_speed_m_s:
        outcome = "cycle"
    t = np.arange(rows) * dt_s
    traj = Trajectory(t, rec_q[:rows], rec_dq[:rows], rec_p[:rows], rec_scalars[:rows], rec_mu[:rows],
                      rec_ml[:rows], rec_clear[:rows], None, tuple(s.name for s in robot.segments),
                      robot.joint_names)
    traj.verdict = _verdict(traj, outcome, status, int(counters[C_CLAMP]), collision_link, referee, dt_s)
    return traj


def _verdict(traj: Trajectory, outcome: str, status: int, clamp_events: int, collision_link: str,
             referee: robots.CollisionReferee, dt_s: float) -> Verdict:
    last = len(traj) - 1
    min_clearance = math.inf
    if traj.clearance.shape[1] and referee.obstacles:
        if collision_link:
            min_clearance = referee.check(traj.q[last]).clearance_m
        else:
            # the capsule clearance bounds the exact one from below: ask the referee at the
            # steps nearest to the closest approach
            nearest = traj.clearance.min(axis=1)
            order = np.argsort(nearest)[:16]
            min_clearance = min(referee.check(traj.q[k]).clearance_m for k in order)
    margins = np.minimum(traj.margin_upper, traj.margin_lower)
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
    )
