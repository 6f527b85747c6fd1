"""The values of one movement: what it is for (:class:`Task`), how it is judged (:class:`Criteria`,
:class:`Verdict`), what it did (:class:`Trajectory`), and what its loop reads and writes (:class:`Run`,
:class:`Record`, the status codes and counters of a step). docs/SURVEY.md, "Success of one movement";
docs/EQUATIONS.md § The complete behaviour (eq. 25–26).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

import robots
from forcelets.compose import SCALARS, Gains, RobotArrays, Scratch, SwitchCodes, TaskArrays
from forcelets.goals import DEFAULT_SWITCH_RADIUS_M, GoalArrays
from forcelets.motion import KIND_WAYPOINTS, Motion, MotionArrays, motion_arrays
from forcelets.route_following import route_arrays
from robots.distance import obstacle_arrays
from robots.records import record_eq, record_hash

__all__ = [
    "Cancelled",
    "Criteria",
    "OUTCOMES",
    "RATE_FIELDS",
    "Record",
    "Run",
    "Task",
    "Trajectory",
    "Verdict",
    "check_duration",
]

# what a step returns (forcelets/stepper.py): go on, or why the loop stopped. COLLISION: the referee
# found a contact (asked by Python when the step returned CHECK_COLLISION)
CONTINUE, REACHED, DIVERGED, CHECK_COLLISION, TIMEOUT, STUCK, JOINT_LIMIT, PAUSE, CYCLE, COLLISION = range(10)
OUTCOMES = ("reached", "collision", "joint_limit", "timeout", "stuck", "cycle", "diverged", "over_limits")
# Run.counters (int64) and Run.progress (float64)
# the Verdict's rate figures, as forcelets.rates.RateFigures names them
RATE_FIELDS = (
    "velocity_ratio",
    "velocity_joint",
    "velocity_t_s",
    "acceleration_ratio",
    "acceleration_joint",
    "acceleration_t_s",
    "jerk_ratio",
    "jerk_joint",
    "jerk_t_s",
    "chatter_steps",
)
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
    target_axis: np.ndarray = (0.0, 0.0, 1.0)  # type: ignore[assignment]  # an array after __post_init__
    obstacles: tuple = ()
    intermediate_goals: np.ndarray = ()  # type: ignore[assignment]  # an (G, 3) array after __post_init__
    goal_switch_radius_m: float = DEFAULT_SWITCH_RADIUS_M
    obstacle_motions: tuple = ()  # one forcelets.motion.Motion or None per obstacle, or () (none moves)
    target_motion: Motion | None = None  # waypoints of the target (its target_position is the first)
    route_rad: np.ndarray = ()  # type: ignore[assignment]  # (K, n) rad, a global route to follow (forcelets/route_following.py)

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
            raise ValueError(
                f"intermediate goals must be a list of points of 3 finite numbers, got {self.intermediate_goals!r}"
            )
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
        if self.target_motion is not None and (
            not isinstance(self.target_motion, Motion) or self.target_motion.kind != KIND_WAYPOINTS
        ):
            raise ValueError("the target moves by waypoints only (a forcelets.motion.Motion of waypoints)")
        route = np.array(self.route_rad, dtype=float)
        route_arrays(route)  # checked: at least two finite configurations, or none
        object.__setattr__(self, "route_rad", route.reshape(0, 0) if route.size == 0 else route)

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
        return TaskArrays(
            self.target_position, self.target_axis, obstacle_arrays(self.obstacles), route_arrays(self.route_rad)
        )

    def goal_arrays(self) -> GoalArrays:
        """The goal sequence as the loop reads it (a fresh state: no goal done yet)."""
        return GoalArrays.new(self.intermediate_goals, self.target_position, self.goal_switch_radius_m)

    def with_goals(self, goals, switch_radius_m: float | None = None) -> Task:
        """A copy with these intermediate goals ((G, 3) m) instead."""
        radius = self.goal_switch_radius_m if switch_radius_m is None else switch_radius_m
        return Task(
            self.target_position,
            self.target_axis,
            self.obstacles,
            goals,
            radius,
            self.obstacle_motions,
            self.target_motion,
            self.route_rad,
        )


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
    # the arm's rate limits judged (forcelets/rates.py): a reached movement whose velocity or acceleration
    # (the 25 ms steps') or jerk (at 1 kHz) exceeds the robot's limit by more than rate_tolerance (a share
    # of the limit) is "over_limits". A float flag, 1.0 on, 0.0 off (compiled code reads the criteria as
    # floats); on since the engine keeps movements within the limits (issue 28, point 3: the rate stage,
    # forcelets/rate_limits.py); 0.0 judges as before it
    rate_limits: float = 1.0
    rate_tolerance: float = 1e-6

    def as_dict(self) -> dict:
        """The criteria as a mapping for results files: the rate limits' only where they are judged (a
        file written with them off reads as one from before them)."""
        out = self._asdict()
        if not self.rate_limits:
            del out["rate_limits"], out["rate_tolerance"]
        return out


@dataclass(frozen=True)
class Verdict:
    outcome: str  # one of OUTCOMES
    reached: bool  # the goal was reached (with every constraint met only if outcome == "reached"; also over_limits)
    time_s: float  # time of reaching, or of the failure, or the time limit
    clamp_events: int
    collision_link: str = ""
    min_clearance_m: float = math.inf  # exact (referee) clearance near the closest approach
    min_joint_margin_rad: float = math.inf
    final_distance_m: float = math.nan
    final_gamma_rad: float = math.nan
    steps: int = 0
    # the largest ratio of each joint rate to the robot's limit (1 = at it), its joint (0-based; -1: not
    # measured, a robot without limits) and time (s): velocity and acceleration of the 25 ms steps, jerk
    # at the controller's rate; the chatter count; whether the criteria judged them (forcelets/rates.py)
    velocity_ratio: float = 0.0
    velocity_joint: int = -1
    velocity_t_s: float = 0.0
    acceleration_ratio: float = 0.0
    acceleration_joint: int = -1
    acceleration_t_s: float = 0.0
    jerk_ratio: float = 0.0
    jerk_joint: int = -1
    jerk_t_s: float = 0.0
    chatter_steps: int = 0
    rates_judged: bool = False

    @property
    def success(self) -> bool:
        return self.outcome == "reached"

    def largest_rate(self) -> tuple[str, float, int, float]:
        """The rate figure nearest to (or furthest over) its limit: (quantity, ratio, joint, time s),
        quantity "velocity", "acceleration" or "jerk"; the first of equal ones."""
        return max(
            (
                ("velocity", self.velocity_ratio, self.velocity_joint, self.velocity_t_s),
                ("acceleration", self.acceleration_ratio, self.acceleration_joint, self.acceleration_t_s),
                ("jerk", self.jerk_ratio, self.jerk_joint, self.jerk_t_s),
            ),
            key=lambda figure: figure[1],
        )

    def rate_dict(self) -> dict:
        """The rate figures (forcelets.rates.RateFigures' fields)."""
        return {k: getattr(self, k) for k in RATE_FIELDS}

    def as_dict(self, rates: bool | None = None) -> dict:
        """The verdict as a mapping; with the rate figures where ``rates`` (None: where they were judged,
        so that a results file written with the rate limits off reads as one from before them)."""
        with_rates = self.rates_judged if rates is None else rates
        return {
            "outcome": self.outcome,
            "reached": self.reached,
            "time_s": self.time_s,
            "clamp_events": self.clamp_events,
            "collision_link": self.collision_link,
            "min_clearance_m": self.min_clearance_m,
            "min_joint_margin_rad": self.min_joint_margin_rad,
            "final_distance_m": self.final_distance_m,
            "final_gamma_rad": self.final_gamma_rad,
            "steps": self.steps,
            **(self.rate_dict() if with_rates else {}),
        }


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
    plan: object = None  # what the planner did (forcelets.planning.detour.Plan), when one ran
    route: object = None  # the global route followed (forcelets.planning.route.Route), when one was planned
    replans: tuple = ()  # the route's replans (forcelets.planning.replan.Replan), when an obstacle moved onto it
    time_law: object = None  # the open-loop baseline's time law (forcelets.planning.timing.TimeLaw), when it ran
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
        return cls(
            np.zeros((rows, n)),
            np.zeros((rows, n)),
            np.zeros((rows, 3)),
            np.zeros((rows, len(SCALARS))),
            np.zeros((rows, n)),
            np.zeros((rows, n)),
            np.full((rows, n_segments), np.inf),
        )


class Run(NamedTuple):
    """Everything a movement's step reads and writes (forcelets/stepper.py takes it whole). Record row
    k holds state i: k = i in a movement, k = i mod the window's rows in live mode."""

    dt: float  # s, the Euler step
    i_max: int  # the last step (the time limit; live mode: none, a step it never reaches)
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


class Cancelled(Exception):
    """An integration was cancelled by its ``should_stop`` callback (a newer edit came)."""


def check_duration(duration_s: float, dt_s: float) -> None:
    """A movement's duration and step (s), refused with a message that names the bad one."""
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s!r}")
    if not (math.isfinite(dt_s) and 0 < dt_s <= duration_s):
        raise ValueError(f"dt must be positive and at most the duration, got {dt_s!r}")
