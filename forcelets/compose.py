"""The complete behaviour (eq. 25): F = F_pos + F_γ + Σ_S F_obs^S + F_damp + F_lim.

:class:`Gains` holds every forcelet's gains (one named group per forcelet, each
field named uniquely so that a scene file can give them flat), :class:`Switches`
which forcelets act. :func:`compose` evaluates all enabled forcelets for one
kinematic state into θ̈ and writes the behavioural variables of that state into
one row of the trajectory record (:class:`RecordRow`). Its inputs are packed
into NamedTuples that compiled code takes whole: the state
(:class:`robots.KinematicState`), the robot's limits and segment radii
(:class:`RobotArrays`), the task (:class:`TaskArrays`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from forcelets import damping as _damping
from forcelets import joint_limits as _joint_limits
from forcelets import obstacles as _obstacles
from forcelets import orientation as _orientation
from forcelets import rate_limits as _rate_limits
from forcelets import reaching as _reaching
from forcelets import route_following as _route_following
from forcelets._jit import njit
from forcelets.common import sigmoid
from forcelets.damping import DAMPING_MODES, DampingGains, damping
from forcelets.joint_limits import LIMIT_MODES, JointLimitGains, joint_limits
from forcelets.obstacle_substeps import obstacle_substeps
from forcelets.obstacles import ObstacleGains, ObstaclePairs, keep_off_tool_task, obstacle_avoidance
from forcelets.orientation import OrientationGains, orientation
from forcelets.rate_limits import RateGains, kept_shares, rate_stage_of
from forcelets.reaching import ReachingGains, reaching
from forcelets.route_following import (
    RouteArrays,
    RouteGains,
    limit_offsets,
    route_following,
    route_obstacle_gains,
    route_weight,
)
from robots.distance import ObstacleArrays


class Gains(NamedTuple):
    """All gains, grouped by forcelet. ``Gains()`` are the defaults; ``PAPER`` the paper's values."""

    reaching: ReachingGains = ReachingGains()
    orientation: OrientationGains = OrientationGains()
    obstacles: ObstacleGains = ObstacleGains()
    damping: DampingGains = DampingGains()
    joint_limits: JointLimitGains = JointLimitGains()
    route_following: RouteGains = RouteGains()  # beyond the paper: acts only on a task with a route
    rate_limits: RateGains = RateGains()  # beyond the paper: the stage after the sum (forcelets/rate_limits.py)

    @staticmethod
    def names() -> dict[str, str]:
        """Every flat gain name → its group."""
        return {name: group for group, cls in GAIN_GROUPS.items() for name in cls._fields}

    def flat(self) -> dict[str, float]:
        return {name: float(value) for group in self for name, value in group._asdict().items()}

    def replace(self, **flat: float) -> Gains:
        """A copy with the named gains changed, e.g. ``gains.replace(alpha_phi=5.0)``."""
        groups = self.names()
        changes: dict[str, dict[str, float]] = {}
        for name, value in flat.items():
            if name not in groups:
                raise KeyError(f"unknown gain '{name}'")
            changes.setdefault(groups[name], {})[name] = float(value)
        return self._replace(**{g: getattr(self, g)._replace(**c) for g, c in changes.items()})


GAIN_GROUPS: dict[str, Any] = {  # each group's NamedTuple class
    "reaching": ReachingGains,
    "orientation": OrientationGains,
    "obstacles": ObstacleGains,
    "damping": DampingGains,
    "joint_limits": JointLimitGains,
    "route_following": RouteGains,
    "rate_limits": RateGains,
}
# every flat gain name → (unit, slider min, slider max), from each forcelet module's GAIN_META
GAIN_META: dict[str, tuple[str, float, float]] = {
    **_reaching.GAIN_META,
    **_orientation.GAIN_META,
    **_obstacles.GAIN_META,
    **_damping.GAIN_META,
    **_joint_limits.GAIN_META,
    **_route_following.GAIN_META,
    **_rate_limits.GAIN_META,
}

# The paper's values where the defaults differ (section V and the extensions off):
PAPER = Gains().replace(
    epsilon_s=0.01,
    alpha_lim_combined=0.2,
    c_lim=0.1,
    damping_pos_singular=0.0,
    b_speed=0.0,
    min_pull_m_s2=0.0,
    alpha_push=0.0,
    task_null_share=0.0,
    lookahead_steps=0.0,
    ahead_cut=0.0,
    ahead_rise=0.0,
    substeps_obs=1.0,
    onset_s=0.0,
    rate_share=0.0,
    jerk_smooth_rad_s3=0.0,
)


def gain_meta(name: str) -> tuple[str, float, float]:
    """(unit, slider min, slider max) of a flat gain name."""
    return GAIN_META[name]


@dataclass(frozen=True)
class Switches:
    """Which forcelets act. damping: state | permanent | off; joint_limits: combined | simple | clip.

    ``intermediate_goals`` (beyond the paper, off by default): the movement may go through
    intermediate goals of the tool point, given by the scene or found by the planner
    (forcelets/goals.py, forcelets/planning/detour.py). It is read where a movement is set up, never in the
    step, so it is not among the :class:`SwitchCodes`; :meth:`as_dict` names it only when on, so
    that every record written with it off is what it was before it existed.

    ``global_route`` (beyond the paper, off by default), likewise read where a movement is set up: a
    route in joint space is planned (forcelets/planning/route.py) and the task carries it, which the
    route-following forcelet follows (forcelets/route_following.py); named by :meth:`as_dict` only when on.
    """

    reaching: bool = True
    orientation: bool = True
    coupling: bool = True
    obstacles: bool = True
    damping: str = "state"
    joint_limits: str = "combined"
    intermediate_goals: bool = False
    global_route: bool = False

    def __post_init__(self) -> None:
        if self.damping not in DAMPING_MODES:
            raise ValueError(f"damping must be one of {', '.join(DAMPING_MODES)}, got {self.damping!r}")
        if self.joint_limits not in LIMIT_MODES:
            raise ValueError(f"joint_limits must be one of {', '.join(LIMIT_MODES)}, got {self.joint_limits!r}")

    def codes(self) -> SwitchCodes:
        return SwitchCodes(
            int(self.reaching),
            int(self.orientation),
            int(self.coupling),
            int(self.obstacles),
            DAMPING_MODES[self.damping],
            LIMIT_MODES[self.joint_limits],
        )

    def as_dict(self) -> dict:
        out = dataclasses.asdict(self)
        if not self.intermediate_goals:
            del out["intermediate_goals"]
        if not self.global_route:
            del out["global_route"]
        return out


class SwitchCodes(NamedTuple):
    reaching: int
    orientation: int
    coupling: int
    obstacles: int
    damping: int
    joint_limits: int


# Scalar columns of the record, one row per time step (the state's behavioural variables).
SCALARS = (
    "d",
    "phi",
    "speed",
    "gamma",
    "rho",
    "w_gamma",
    "iota_tr_d",
    "iota_tr_gamma",
    "damping_weight",
    "mag_reaching",
    "mag_orientation",
    "mag_obstacles",
    "mag_damping",
    "mag_joint_limits",
)
(
    S_D,
    S_PHI,
    S_SPEED,
    S_GAMMA,
    S_RHO,
    S_W_GAMMA,
    S_IOTA_D,
    S_IOTA_GAMMA,
    S_DAMP_W,
    S_MAG_POS,
    S_MAG_ORI,
    S_MAG_OBS,
    S_MAG_DAMP,
    S_MAG_LIM,
) = range(len(SCALARS))


# the forcelets in the order of eq. 25: the rows of compose's ``parts``
FORCELETS = ("reaching", "orientation", "obstacles", "damping", "joint_limits")
I_REACHING, I_ORIENTATION, I_OBSTACLES, I_DAMPING, I_JOINT_LIMITS = range(len(FORCELETS))


class RobotArrays(NamedTuple):
    """The robot's constant arrays that a step reads."""

    lower_rad: np.ndarray  # (n,) joint limits
    upper_rad: np.ndarray  # (n,)
    segment_radius_m: np.ndarray  # (S,) capsule radii
    segment_slack_m: np.ndarray  # (S,) how far each URDF cylinder can stick out of its capsule
    velocity_limit_rad_s: np.ndarray  # (n,) the arm's joint velocity limits (inf: none), the rate stage's
    acceleration_limit_rad_s2: np.ndarray  # (n,) and its acceleration limits
    jerk_limit_rad_s3: np.ndarray  # (n,) and its jerk limits (at the controller's rate, forcelets/rates.py)

    @classmethod
    def of(cls, robot) -> RobotArrays:
        limits, n = robot.rate_limits, robot.n_joints  # no limits: inf for every joint
        rates = [np.full(n, np.inf) for _ in range(3)] if limits is None else [np.asarray(v, float) for v in limits]
        return cls._make([robot.lower_rad, robot.upper_rad, robot.segment_radii_m, robot.segment_slack_m, *rates])


class TaskArrays(NamedTuple):
    """A task as arrays (world frame): the target point (m), the unit object axis, the obstacles, and
    the global route in joint space (None by default, none: forcelets/route_following.py; numba compiles the
    step without it then, docs/MEASUREMENTS.md § global-route-off-cost)."""

    target_position: np.ndarray  # (3,)
    target_axis: np.ndarray  # (3,)
    obstacles: ObstacleArrays
    route: RouteArrays | None = None


class RecordRow(NamedTuple):
    """What :func:`compose` writes for one state: its row of the trajectory record."""

    scalars: np.ndarray  # (len(SCALARS),), see SCALARS
    margin_upper: np.ndarray  # (n,) rad, δ⁺
    margin_lower: np.ndarray  # (n,) rad, δ⁻
    clearance: np.ndarray  # (S,) m, each segment to its nearest obstacle (capsule model)

    @classmethod
    def new(cls, n: int, n_segments: int) -> RecordRow:
        return cls(np.zeros(len(SCALARS)), np.zeros(n), np.zeros(n), np.zeros(n_segments))


class Scratch(NamedTuple):
    """Preallocated work arrays of :func:`compose` (no allocation in the step)."""

    f_part: np.ndarray  # (n,)
    work_n: np.ndarray  # (n,)
    work3: np.ndarray  # (3,)
    task_T: np.ndarray  # (5, n)
    task_G: np.ndarray  # (5, 5)
    task_y: np.ndarray  # (5,)
    pairs: ObstaclePairs  # the obstacle forcelet's pairs within reach, for its sub-steps
    f_safe: np.ndarray  # (n,) the obstacle and joint-limit shares: what the rate stage keeps first
    ddq_prev: np.ndarray  # (n,) rad/s², the θ̈ the last Euler step applied (0 at the start: at rest), the jerk window's
    rate_window: np.ndarray  # (2, n) rad/s², the rate stage's window of θ̈ per joint (lo, hi)
    rate_kept: np.ndarray  # (2, n) the share of F_safe and of the rest the stage kept, per joint
    counters: np.ndarray  # (2,) int64: steps composed with dt > 0, steps whose F_safe the rate stage cut

    @classmethod
    def new(cls, n: int, pair_capacity: int = 64) -> Scratch:
        """Work arrays for n joints; ``pair_capacity``: segments × obstacles of the task (every pair may be
        within the obstacle forcelet's reach)."""
        return cls._make(
            [
                np.zeros(n),
                np.zeros(n),
                np.zeros(3),
                np.zeros((5, n)),
                np.zeros((5, 5)),
                np.zeros(5),
                ObstaclePairs.new(n, pair_capacity),
                *(np.zeros(n) for _ in range(2)),
                *(np.zeros((2, n)) for _ in range(2)),
                np.zeros(2, dtype=np.int64),
            ]
        )

    @classmethod
    def of(cls, robot, task: TaskArrays) -> Scratch:
        """Work arrays for ``robot`` (:class:`robots.Robot`) and ``task``."""
        return cls.new(robot.n_joints, max(64, len(robot.segments) * task.obstacles.kind.shape[0]))


@njit
def _add_norm(total, part) -> float:
    s = 0.0
    for j in range(total.shape[0]):
        total[j] += part[j]
        s += part[j] * part[j]
    return np.sqrt(s)


@njit
def _scale(part, factor) -> None:
    for j in range(part.shape[0]):
        part[j] *= factor


@njit(inline="always")
def _share(parts, index, part, on):
    """Row ``index`` of ``parts``: the forcelet's share ``part``, or zero when it is switched off."""
    for j in range(part.shape[0]):
        parts[index, j] = part[j] if on else 0.0


@njit
def compose(kin, arm, task, gains, sw, ddq, row, scratch, dt=0.0, parts=None, t_s=np.inf):
    """Eq. 25: θ̈ = Σ of the enabled forcelets, into ``ddq`` (n,).

    ``kin``: the state and its kinematics (:class:`robots.KinematicState`); ``arm``:
    :class:`RobotArrays`; ``task``: :class:`TaskArrays`; ``sw``: :class:`SwitchCodes`.
    Writes the state's behavioural variables into ``row.scalars`` (see ``SCALARS``),
    with ``parts`` ((len(FORCELETS), n), the breakdown's) each forcelet's share of θ̈ there; without it
    (the integration step) the code that keeps them is not compiled in (docs/MEASUREMENTS.md
    § stepper-one-step),
    the joint-limit margins δ⁺, δ⁻ and every segment's clearance (capsule model).
    The magnitude of each forcelet's contribution is ‖F_x‖ in rad/s²; for the
    obstacle forcelet it is Σ f_obs (m/s²), so that it reads as the paper's f_obs.
    ``dt``: the Euler step (s) that will follow: the joint-limit guard uses it, and
    the combined limit forcelet is evaluated on θ̇ + ``lookahead_steps`` · dt · ΣF of
    the forcelets before it (forcelets/joint_limits.py; dt = 0: on θ̇). Near the
    target F_obs is kept off the tool's task (:func:`forcelets.obstacles.keep_off_tool_task`).
    ``t_s``: the state's time since the movement began (s): reaching and orientation fade in over
    ``onset_s`` (R16). With dt > 0 the obstacle forcelet takes ``substeps_obs`` sub-steps of the Euler step
    on the shares before it, its kinematics frozen (R15), and its share is their mean; last the rate stage
    brings θ̈ into each joint's window of velocity, acceleration and jerk (about ``scratch.ddq_prev``), the
    obstacle and joint-limit shares first (R17, docs/EQUATIONS.md § The rate stage).
    """
    q = kin.q
    dq = kin.dq
    J_tool = kin.J_tool
    J_omega = kin.J_omega_tool
    axis_obj = task.target_axis
    scalars = row.scalars
    f = scratch.f_part
    for j in range(ddq.shape[0]):
        ddq[j] = 0.0
    # a global route (beyond the paper): its weight w hands over to reaching and orientation near its end;
    # with none (None) route_on is a constant of the compiled variant and the route's code is pruned
    route = task.route
    route_on = route is not None
    w_route = route_weight(q, route, gains.route_following) if route_on else 0.0
    # R16: the goal-directed forcelets ramp in from the start (σ of eq. 5 over onset_s)
    onset = sigmoid(t_s, 0.0, gains.reaching.onset_s) if gains.reaching.onset_s > 0.0 else 1.0
    d, phi, speed, iota_d = reaching(
        kin.p_world_tool,
        kin.v_world_tool,
        J_tool,
        kin.dJdq_tool,
        task.target_position,
        gains.reaching,
        f,
        scratch.work3,
    )
    scalars[S_D] = d
    scalars[S_PHI] = phi
    scalars[S_SPEED] = speed
    scalars[S_IOTA_D] = iota_d
    if route_on:
        _scale(f, 1.0 - w_route)
    if onset < 1.0:
        _scale(f, onset)
    scalars[S_MAG_POS] = _add_norm(ddq, f) if sw.reaching else 0.0
    if parts is not None:
        _share(parts, I_REACHING, f, sw.reaching != 0)

    gamma, rho, w_gamma, iota_g = orientation(
        kin.axis_world_grasp,
        kin.omega_world_tool,
        J_omega,
        kin.dJdq_omega_tool,
        axis_obj,
        d,
        gains.reaching.v_des,
        sw.coupling != 0,
        gains.orientation,
        f,
    )
    scalars[S_GAMMA] = gamma
    scalars[S_RHO] = rho
    scalars[S_W_GAMMA] = w_gamma
    scalars[S_IOTA_GAMMA] = iota_g
    if route_on:
        _scale(f, 1.0 - w_route)
    if onset < 1.0:
        _scale(f, onset)
    scalars[S_MAG_ORI] = _add_norm(ddq, f) if sw.orientation else 0.0
    if parts is not None:
        _share(parts, I_ORIENTATION, f, sw.orientation != 0)

    if route_on:  # not among the breakdown's shares
        route_following(q, dq, route, gains.route_following, w_route, f)
        _add_norm(ddq, f)

    g_obs = route_obstacle_gains(gains.obstacles, gains.route_following, w_route) if route_on else gains.obstacles
    route_share = 1.0 - w_route * (1.0 - gains.route_following.obstacle_share_route) if route_on else 1.0
    # along the route a moving obstacle keeps the forcelet's own reach and, after the share, its whole strength
    reach_moving = gains.obstacles.b_delta if route_on else -1.0
    weight_moving = 1.0 / route_share if route_share > 0.0 else 0.0
    pairs = scratch.pairs
    # R15's sub-steps evaluate the pairs themselves: the forcelet's pass at θ̇ only finds them
    substepping = sw.obstacles != 0 and dt > 0.0 and int(g_obs.substeps_obs) > 1
    obs_total = obstacle_avoidance(
        kin.points_world,
        kin.J_points,
        dq,
        arm.segment_radius_m,
        task.obstacles,
        g_obs,
        f,
        row.clearance,
        pairs,
        reach_moving_m=reach_moving,
        weight_moving=weight_moving,
        forces=not substepping,
    )
    safe = scratch.f_safe
    if sw.obstacles:
        T, G, y = scratch.task_T, scratch.task_G, scratch.task_y  # the keep-off's scratch
        n_sub = int(g_obs.substeps_obs) if substepping and pairs.n_pairs[0] > 0 else 1
        if n_sub > 1:  # R15: the forcelet's share the mean over sub-steps (forcelets/obstacles.py)
            obs_total = obstacle_substeps(
                J_tool, J_omega, axis_obj, d, dq, ddq, pairs, f, scratch.work_n, T, G, y, g_obs, dt, n_sub, route_share
            )
        elif obs_total > 0.0:
            keep_off_tool_task(f, d, J_tool, J_omega, axis_obj, g_obs, T, G, y)
        if route_on:
            _scale(f, route_share)
        _add_norm(ddq, f)
        scalars[S_MAG_OBS] = obs_total
        for j in range(dq.shape[0]):
            safe[j] = f[j]
    else:
        scalars[S_MAG_OBS] = 0.0
        for j in range(dq.shape[0]):
            safe[j] = 0.0
    if parts is not None:
        _share(parts, I_OBSTACLES, f, sw.obstacles != 0)

    # ι_st of a switched-off goal counts as stabilized, so damping can still act
    iota_st_d = 1.0 - iota_d if sw.reaching else 1.0
    iota_st_g = 1.0 - iota_g if sw.orientation else 1.0
    scalars[S_DAMP_W] = damping(dq, sw.damping, iota_st_d, iota_st_g, gains.damping, f)
    scalars[S_MAG_DAMP] = _add_norm(ddq, f)
    if parts is not None:
        _share(parts, I_DAMPING, f, True)

    # the combined forcelet's ν is taken at θ̇ + lookahead Δt ΣF_others (forcelets/joint_limits.py)
    dq_lim = scratch.work_n
    ahead = gains.joint_limits.lookahead_steps * dt
    for j in range(dq.shape[0]):
        dq_lim[j] = dq[j] + ahead * ddq[j]
    # along a route its end's limit margins bound the safety offset c (None without: c_lim; route_following.py)
    c_route = limit_offsets(route, arm.lower_rad, arm.upper_rad, gains.joint_limits.c_lim, gains.route_following)
    joint_limits(
        q,
        dq_lim,
        arm.lower_rad,
        arm.upper_rad,
        sw.joint_limits,
        gains.joint_limits,
        f,
        row.margin_upper,
        row.margin_lower,
        dt,
        c_route,
    )
    scalars[S_MAG_LIM] = _add_norm(ddq, f)
    if parts is not None:
        _share(parts, I_JOINT_LIMITS, f, True)
    # R17: θ̈ into each joint's window of velocity, acceleration and jerk, F_safe first
    for j in range(dq.shape[0]):
        safe[j] += f[j]
    rate_stage_of(ddq, safe, dq, arm, scratch, gains.rate_limits.rate_share, dt, gains.rate_limits.jerk_smooth_rad_s3)
    if parts is not None:  # the shares as the stage kept them; what it holds of θ̈_prev counted with damping
        kept_shares(parts, ddq, scratch.rate_kept, I_OBSTACLES, I_JOINT_LIMITS, I_DAMPING)
