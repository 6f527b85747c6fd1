"""Euler integration of the complete behaviour (eq. 26) into a trajectory record and a verdict.

θ̈ = F (eq. 25) is integrated with Euler steps of Δt = 25 ms. The paper says
only "Euler"; this is the semi-implicit (symplectic) form, θ̇ ← θ̇ + Δt F, then
θ ← θ + Δt θ̇, which keeps the stiff joint-limit and stabilization terms
stable at Δt = 25 ms where the explicit form needs smaller steps **[R]**.
After every step the clamp (the low-level safety net) keeps θ within its
limits and counts each time it acts.

Two paths give the same trajectory (a test holds them to 1e-9 rad): the
reference path steps in Python with pinocchio's kinematics
(:meth:`robots.Robot.kinematics`, :func:`_run_reference`); the default compiled
path runs the loop in numba with :func:`robots.chain.chain_kinematics`
(:func:`_run_compiled`). Both call the same :func:`_step`:
:func:`forcelets.compose.compose`, then :func:`_advance`.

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

Intermediate goals (beyond the paper; forcelets/goals.py): a Task may carry goals of the tool
point before its target. The loop then starts with the first as the reaching target, switches to
the next when the tool comes within ``Task.goal_switch_radius_m`` of it, and judges *reached* only
once the last is done; the Trajectory records the goals and the switch times.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

import robots
from forcelets._jit import njit
from forcelets.compose import (
    PAPER,
    S_D,
    S_GAMMA,
    S_SPEED,
    SCALARS,
    Gains,
    RecordRow,
    RobotArrays,
    Scratch,
    SwitchCodes,
    Switches,
    TaskArrays,
    compose,
)
from forcelets.goals import DEFAULT_SWITCH_RADIUS_M, G_INDEX, GoalArrays, distance_to_final, switch_goal
from forcelets.joint_limits import LIMITS_CLIP, clamp
from forcelets.motion import KIND_WAYPOINTS, Motion, MotionArrays, motion_arrays, place
from robots.chain import ChainArrays, ChainScratch, UnsupportedChain, chain_kinematics, robot_chain
from robots.distance import obstacle_arrays
from robots.records import record_eq, record_hash

__all__ = ["Criteria", "PAPER", "Task", "Trajectory", "Verdict", "integrate", "OUTCOMES"]

# loop status codes
CONTINUE, REACHED, DIVERGED, CHECK_COLLISION, TIMEOUT, STUCK, JOINT_LIMIT, PAUSE, CYCLE = range(9)
OUTCOMES = ("reached", "collision", "joint_limit", "timeout", "stuck", "cycle", "diverged")
_STATUS_OUTCOME = {REACHED: "reached", DIVERGED: "diverged", TIMEOUT: "timeout", STUCK: "stuck",
                   JOINT_LIMIT: "joint_limit", CYCLE: "cycle"}
# counters (int64) and progress memory (float64)
C_CLAMP, C_NO_PROGRESS, C_LIMIT_PENDING, C_CHECKED = range(4)
P_REF_D, P_REF_GAMMA, P_MAX_SPEED = range(3)


@dataclass(frozen=True, eq=False)
class Task:
    """What the movement is for: a target point (m, world), an object axis, obstacles, and the
    intermediate goals of the tool point before the target ((G, 3) m, world; forcelets/goals.py),
    each done when the tool comes within ``goal_switch_radius_m`` of it.

    Compares and hashes by value (robots/records.py).
    """

    target_position: np.ndarray
    target_axis: np.ndarray = (0.0, 0.0, 1.0)
    obstacles: tuple = ()
    intermediate_goals: np.ndarray = ()
    goal_switch_radius_m: float = DEFAULT_SWITCH_RADIUS_M
    obstacle_motions: tuple = ()  # one forcelets.motion.Motion or None per obstacle, or () (none moves)
    target_motion: Motion | None = None  # waypoints of the target (its target_position is the first)

    __eq__ = record_eq
    __hash__ = record_hash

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
        goals = np.array(self.intermediate_goals, dtype=float)
        if goals.size == 0:
            goals = np.zeros((0, 3))
        if goals.ndim != 2 or goals.shape[1] != 3 or not np.all(np.isfinite(goals)):
            raise ValueError(f"intermediate goals must be a list of points of 3 finite numbers, "
                             f"got {self.intermediate_goals!r}")
        object.__setattr__(self, "intermediate_goals", goals)
        r = self.goal_switch_radius_m
        if not (isinstance(r, (int, float)) and math.isfinite(r) and r > 0):
            raise ValueError(f"goal switch radius must be a positive number of metres, got {r!r}")
        object.__setattr__(self, "goal_switch_radius_m", float(r))
        motions = tuple(self.obstacle_motions)
        if motions and len(motions) != len(self.obstacles):
            raise ValueError(f"obstacle motions must be one per obstacle ({len(self.obstacles)}), got {len(motions)}")
        if any(m is not None and not isinstance(m, Motion) for m in motions):
            raise ValueError("obstacle motions must be forcelets.motion.Motion or None")
        object.__setattr__(self, "obstacle_motions", motions if any(m is not None for m in motions) else ())
        if self.target_motion is not None and (not isinstance(self.target_motion, Motion)
                                               or self.target_motion.kind != KIND_WAYPOINTS):
            raise ValueError("the target moves by waypoints only (a forcelets.motion.Motion of waypoints)")

    @property
    def moving(self) -> bool:
        """Something in the task moves (an obstacle or the target)."""
        return bool(self.obstacle_motions) or self.target_motion is not None

    def motion_arrays(self, dt_s: float, velocity_seen: bool = True) -> MotionArrays:
        """The motions as the loop reads them (forcelets/motion.py)."""
        return motion_arrays(self.obstacles, self.obstacle_motions, self.target_motion, dt_s, velocity_seen)

    def obstacle_centers(self, t_s) -> np.ndarray:
        """Every obstacle's centre at times ``t_s`` ((N,) s): (N, M, 3) m."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        out = np.empty((t.size, len(self.obstacles), 3))
        motions = self.obstacle_motions or (None,) * len(self.obstacles)
        for k, (obs, mo) in enumerate(zip(self.obstacles, motions)):
            out[:, k] = obs.center if mo is None else mo.center_at(obs.center, t)
        return out

    def target_positions(self, t_s) -> np.ndarray:
        """The target's position at times ``t_s`` ((N,) s): (N, 3) m."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        if self.target_motion is None:
            return np.tile(self.target_position, (t.size, 1))
        return self.target_motion.position(self.target_position, t)

    def arrays(self) -> TaskArrays:
        """The task as the arrays compiled code reads."""
        return TaskArrays(self.target_position, self.target_axis, obstacle_arrays(self.obstacles))

    def goal_arrays(self) -> GoalArrays:
        """The goal sequence as the loop reads it (a fresh state: no goal done yet)."""
        return GoalArrays.new(self.intermediate_goals, self.target_position, self.goal_switch_radius_m)

    def with_goals(self, goals, switch_radius_m: float | None = None) -> Task:
        """A copy with these intermediate goals ((G, 3) m) instead."""
        radius = self.goal_switch_radius_m if switch_radius_m is None else switch_radius_m
        return Task(self.target_position, self.target_axis, self.obstacles, goals, radius, self.obstacle_motions,
                    self.target_motion)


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
    goals: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))  # (G, 3) m, the intermediate goals
    goal_switch_t: tuple[float, ...] = ()  # s, when each intermediate goal was done (as many as were)
    plan: object = None  # what the planner did (forcelets.detour.Plan), when one ran
    obstacle_positions: np.ndarray | None = None  # (N, M, 3) m, each obstacle's centre per step, when any moves
    target_positions: np.ndarray | None = None  # (N, 3) m, the target per step, when anything moves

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
        if self.obstacle_positions is not None:  # a scene that moves: where each obstacle and the target were
            for k in range(self.obstacle_positions.shape[1]):
                for i, axis in enumerate("xyz"):
                    cols[f"obstacle{k + 1}_{axis}"] = self.obstacle_positions[:, k, i]
        if self.target_positions is not None:
            for i, axis in enumerate("xyz"):
                cols[f"target_{axis}"] = self.target_positions[:, i]
        return cols


class Record(NamedTuple):
    """The trajectory record being written: row i is the state at t = i Δt (see :class:`Trajectory`)."""

    q: np.ndarray  # (N, n) rad
    dq: np.ndarray  # (N, n) rad/s
    p_tool: np.ndarray  # (N, 3) m
    scalars: np.ndarray  # (N, len(SCALARS))
    margin_upper: np.ndarray  # (N, n) rad
    margin_lower: np.ndarray  # (N, n) rad
    clearance: np.ndarray  # (N, S) m

    @classmethod
    def new(cls, rows: int, n: int, n_segments: int) -> Record:
        return cls(np.zeros((rows, n)), np.zeros((rows, n)), np.zeros((rows, 3)), np.zeros((rows, len(SCALARS))),
                   np.zeros((rows, n)), np.zeros((rows, n)), np.full((rows, n_segments), np.inf))


class Run(NamedTuple):
    """Everything a movement's loop reads and writes; both loops (compiled, reference) take it whole."""

    dt: float  # s, the Euler step
    i_max: int  # the last step (the time limit)
    kin: robots.KinematicState  # θ, θ̇ (integrated in place) and their kinematics
    arm: RobotArrays
    task: TaskArrays
    gains: Gains
    sw: SwitchCodes
    crit: Criteria
    ddq: np.ndarray  # (n,) θ̈ of the current state
    scratch: Scratch
    record: Record
    counters: np.ndarray  # (4,) int64, see C_*
    progress: np.ndarray  # (3,) float, see P_*
    goals: GoalArrays  # the intermediate goals; the loop writes task.target_position at a switch
    motion: MotionArrays  # the moving obstacles and target (forcelets/motion.py); moving == 0: none


@njit(inline="always")
def _advance(run, row, i):
    """Record state i, judge it, and (unless the run ends here) take one Euler step. Returns a status."""
    q = run.kin.q
    dq = run.kin.dq
    ddq = run.ddq
    crit = run.crit
    counters = run.counters
    progress = run.progress
    scalars = row.scalars
    n = q.shape[0]
    for j in range(n):
        run.record.q[i, j] = q[j]
        run.record.dq[i, j] = dq[j]
    for r in range(3):
        run.record.p_tool[i, r] = run.kin.p_world_tool[r]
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
        for k in range(row.clearance.shape[0]):
            if row.clearance[k] <= crit.referee_margin_m + run.arm.segment_slack_m[k]:
                return CHECK_COLLISION
    if counters[C_LIMIT_PENDING] != 0:
        return JOINT_LIMIT
    d = scalars[S_D]
    speed = scalars[S_SPEED]
    orientation_on = run.sw.orientation != 0
    goals = run.goals
    if goals.state[G_INDEX] >= goals.points_m.shape[0] and d <= crit.reach_tol_m and speed <= crit.speed_tol_m_s \
            and (not orientation_on or scalars[S_GAMMA] <= crit.gamma_tol_rad) and i >= run.motion.target_rest_step:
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
        if counters[C_NO_PROGRESS] * run.dt >= crit.progress_window_s and progress[P_MAX_SPEED] <= crit.cycle_speed_m_s \
                and i >= run.motion.rest_step:
            return STUCK
    if i >= run.i_max:
        return TIMEOUT
    if goals.state[G_INDEX] < goals.points_m.shape[0] and switch_goal(goals, run.task.target_position, d, i):
        progress[P_REF_D] = math.inf  # the next state's d (to the new goal) starts the progress memory
        progress[P_REF_GAMMA] = math.inf
        counters[C_NO_PROGRESS] = 0
    for j in range(n):
        dq[j] += run.dt * ddq[j]
        q[j] += run.dt * dq[j]
    events = clamp(q, dq, run.arm.lower_rad, run.arm.upper_rad)
    if events > 0:
        counters[C_CLAMP] += events
        if run.sw.joint_limits != LIMITS_CLIP:
            counters[C_LIMIT_PENDING] = 1
    return CONTINUE


@njit
def _move(motion, task, goals, t):
    """The obstacles and the target where they are at time t (forcelets/motion.py). A moving target
    is the reaching target once the intermediate goals are done, and always the final one."""
    if place(motion, task.obstacles, goals.final_target_m, t) and goals.state[G_INDEX] >= goals.points_m.shape[0]:
        for r in range(3):
            task.target_position[r] = goals.final_target_m[r]


@njit(inline="always")
def _step(run, i):
    """State i (its kinematics filled in ``run.kin``): compose θ̈ into its record row, then advance.

    ``_step`` and :func:`_advance` are inlined into the compiled loop, so that the whole ``run`` is
    not handed over as call arguments twice a step (measurably slower).
    """
    rec = run.record
    row = RecordRow(rec.scalars[i], rec.margin_upper[i], rec.margin_lower[i], rec.clearance[i])
    if run.motion.moving != 0:
        _move(run.motion, run.task, run.goals, i * run.dt)
    compose(run.kin, run.arm, run.task, run.gains, run.sw, run.ddq, row, run.scratch, run.dt)
    return _advance(run, row, i)


@njit
def _run_compiled(run, chain, chain_scratch, i, i_pause):
    """The compiled loop (:func:`robots.chain.chain_kinematics`), from step i until a status other
    than CONTINUE, or PAUSE at step ``i_pause``. Returns (step, status)."""
    while True:
        chain_kinematics(chain, run.kin, chain_scratch)
        status = _step(run, i)
        if status != CONTINUE:
            return i, status
        i += 1
        if i >= i_pause:
            return i, PAUSE


def _run_reference(run: Run, robot: robots.Robot, i: int, i_pause: int) -> tuple[int, int]:
    """The reference loop: :func:`_run_compiled` in Python, with pinocchio's kinematics
    (:meth:`robots.Robot.kinematics`)."""
    while True:
        robot.kinematics(run.kin.q, run.kin.dq, out=run.kin)
        status = _step(run, i)
        if status != CONTINUE:
            return i, status
        i += 1
        if i >= i_pause:
            return i, PAUSE


class Cancelled(Exception):
    """An integration was cancelled by its ``should_stop`` callback (a newer edit came)."""


def check_duration(duration_s: float, dt_s: float) -> None:
    """A movement's duration and step (s), refused with a message that names the bad one."""
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s!r}")
    if not (math.isfinite(dt_s) and 0 < dt_s <= duration_s):
        raise ValueError(f"dt must be positive and at most the duration, got {dt_s!r}")


def integrate(robot: robots.Robot, task: Task, q0, gains: Gains = Gains(), switches: Switches = Switches(),
              duration_s: float = 60.0, dt_s: float = 0.025, dq0=None, criteria: Criteria = Criteria(),
              path: str = "compiled", should_stop: Callable[[], bool] | None = None,
              chunk_steps: int = 200, obstacle_velocity_seen: bool = True) -> Trajectory:
    """Integrate one movement from (q0, dq0) and judge it; see the module docstring.

    ``path``: "compiled" (default) or "reference" (pinocchio, Python loop).
    ``should_stop``: polled every ``chunk_steps`` steps; when it returns True the run
    raises :class:`Cancelled`. ``obstacle_velocity_seen`` False: the obstacle forcelet is not told how
    moving obstacles move (a measurement's control, forcelets/motion.py).
    """
    n = robot.n_joints
    check_duration(duration_s, dt_s)
    q = np.array(q0, dtype=float).reshape(-1)
    dq = np.zeros(n) if dq0 is None else np.array(dq0, dtype=float).reshape(-1)
    if q.shape != (n,) or dq.shape != (n,):
        raise ValueError(f"start state needs {n} joint values")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
        raise ValueError("start state must be finite")
    i_max = int(round(duration_s / dt_s))
    n_seg = len(robot.segments)
    kin = robot.new_state()
    kin.q[:] = q
    kin.dq[:] = dq
    crit = Criteria(*map(float, criteria))
    goals = task.goal_arrays()
    task_arrays = task.arrays()
    if goals.points_m.shape[0]:  # the loop writes the current goal here: a copy, not the Task's array
        task_arrays = task_arrays._replace(target_position=goals.points_m[0].copy())
    elif task.target_motion is not None:  # the loop moves the target here: a copy, likewise
        task_arrays = task_arrays._replace(target_position=task.target_position.copy())
    motion = task.motion_arrays(dt_s, obstacle_velocity_seen)
    run = Run(float(dt_s), i_max, kin, RobotArrays.of(robot), task_arrays, gains, switches.codes(), crit,
              np.zeros(n), Scratch.new(n), Record.new(i_max + 1, n, n_seg), np.zeros(4, dtype=np.int64),
              np.zeros(3), goals, motion)
    run.counters[C_CHECKED] = -1
    referee = robots.CollisionReferee(robot, task.obstacles)
    chain: ChainArrays | None = None
    if path == "compiled":
        try:
            chain = robot_chain(robot)
        except UnsupportedChain:
            path = "reference"
    if path not in ("compiled", "reference"):
        raise ValueError(f"path must be 'compiled' or 'reference', got {path!r}")
    chain_scratch = ChainScratch.new(n)

    rec = run.record
    i = 0
    collision_link = ""
    while True:
        if chain is not None:
            i, status = _run_compiled(run, chain, chain_scratch, i, i + chunk_steps)
        else:
            i, status = _run_reference(run, robot, i, i + chunk_steps)
        if status == PAUSE:
            if should_stop is not None and should_stop():
                raise Cancelled()
            continue
        if status == CHECK_COLLISION:
            close = [k for k in range(n_seg) if rec.clearance[i, k] <= crit.referee_margin_m + run.arm.segment_slack_m[k]]
            if motion.moving:  # the obstacles where they are at step i
                referee.place_obstacles(task.obstacle_centers(i * dt_s)[0])
            report = referee.check(rec.q[i], segments=close)
            if report.in_collision:
                collision_link = report.link
                break
            run.counters[C_CHECKED] = i  # judged clear: re-enter at the same step without asking again
            continue
        break

    outcome, traj = _finished(run, robot, i, status, collision_link, crit, dt_s)
    t = traj.t
    traj.goals = goals.points_m
    if task.moving:
        traj.obstacle_positions = task.obstacle_centers(t)
        traj.target_positions = task.target_positions(t)
    traj.goal_switch_t = tuple(float(s) * dt_s for s in goals.state[1:] if s >= 0)
    traj.verdict = _verdict(traj, outcome, status, int(run.counters[C_CLAMP]), collision_link, referee, dt_s,
                            traj.obstacle_positions if task.moving else None)
    if goals.pending:  # ended before the last switch: the final distance is to the target, not to a goal
        traj.verdict = dataclasses.replace(traj.verdict, final_distance_m=distance_to_final(traj.p_tool[-1], goals))
    return traj


def _finished(run: Run, robot: robots.Robot, i: int, status: int, collision_link: str, crit: Criteria,
              dt_s: float) -> tuple[str, Trajectory]:
    """The outcome of a run that ended at step ``i`` and its trajectory (rows 0..i; no verdict yet)."""
    rows = i + 1
    rec = run.record
    outcome = "collision" if collision_link else _STATUS_OUTCOME[status]
    if status == TIMEOUT and run.counters[C_NO_PROGRESS] * dt_s >= crit.cycle_window_s \
            and run.progress[P_MAX_SPEED] > crit.cycle_speed_m_s:
        outcome = "cycle"
    traj = Trajectory(np.arange(rows) * dt_s, rec.q[:rows], rec.dq[:rows], rec.p_tool[:rows], rec.scalars[:rows],
                      rec.margin_upper[:rows], rec.margin_lower[:rows], rec.clearance[:rows], None,
                      tuple(s.name for s in robot.segments), robot.joint_names)
    return outcome, traj


VERDICT_BOUND_TOLERANCE_M = 1e-6  # a bound this far above the best exact clearance ends the checks
# a step whose referee lower bound is this far above the best exact clearance is not checked: far above
# fcl's tolerance (~1e-6 m; 7e-6 m seen), so the minimum is the one over all 16
VERDICT_SKIP_MARGIN_M = 1e-4


def _verdict(traj: Trajectory, outcome: str, status: int, clamp_events: int, collision_link: str,
             referee: robots.CollisionReferee, dt_s: float, obstacle_centers: np.ndarray | None = None) -> Verdict:
    """``obstacle_centers`` (N, M, 3): where moving obstacles are at each step (None: at rest)."""
    last = len(traj) - 1
    min_clearance = math.inf
    if traj.clearance.shape[1] and referee.obstacles:
        if collision_link:
            if obstacle_centers is not None:
                referee.place_obstacles(obstacle_centers[last])
            min_clearance = referee.check(traj.q[last]).clearance_m
        else:
            # the capsule clearance (less each segment's slack) bounds the exact one from below:
            # of the 16 steps nearest to the closest approach, ask the referee in the order of that
            # bound and stop once the bound reaches the nearest exact clearance found, and ask it only
            # about the segments whose own bound is within it, so the minimum is the one over all 16
            # with fewer and smaller checks (docs/MEASUREMENTS.md § verdict-referee-early-stop and
            # docs/MEASUREMENTS.md § verdict-segment-restriction); a step its triangles' bounds put
            # beyond the nearest found (by VERDICT_SKIP_MARGIN_M) is not checked at all
            # (docs/MEASUREMENTS.md § verdict-triangle-bounds)
            nearest = traj.clearance.min(axis=1)
            candidates = np.argsort(nearest)[:16]
            segment_bound_m = traj.clearance[candidates] - referee.robot.segment_slack_m[None, :]
            bound_m = segment_bound_m.min(axis=1)
            for row in np.argsort(bound_m, kind="stable"):
                within_m = min_clearance + VERDICT_BOUND_TOLERANCE_M
                if bound_m[row] > within_m:
                    break
                k = candidates[row]
                if obstacle_centers is not None:
                    referee.place_obstacles(obstacle_centers[k])
                near = None if math.isinf(within_m) else np.flatnonzero(segment_bound_m[row] <= within_m).tolist()
                if near is not None and referee.clears(traj.q[k], min_clearance + VERDICT_SKIP_MARGIN_M, near):
                    continue
                min_clearance = min(min_clearance, referee.check(traj.q[k], segments=near).clearance_m)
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
