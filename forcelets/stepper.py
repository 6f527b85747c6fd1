"""The engine's step, one for every caller: a movement (forcelets/integrate.py), live mode
(workbench/live.py), the pink baseline (forcelets/planning/pink.py). docs/EQUATIONS.md § The complete
behaviour (eq. 25–26); the judge's rules: docs/SURVEY.md, "Success of one movement".

Compiled parts (:func:`move`, :func:`compose_state`, :func:`judge`, :func:`euler_step`:
docs/MEASUREMENTS.md § stepper-one-step); :func:`run_compiled`, the step itself, the four on the Run's
parts bound once a call (§ step-reference-counts), for the compiled and the reference loop; and
:class:`Stepper`, a Run with its kinematics and its referee, asked in one place.
"""

from __future__ import annotations

import dataclasses

import numpy as np

import robots
from forcelets._jit import njit
from forcelets.compose import (
    Gains,
    RecordRow,
    RobotArrays,
    Scratch,
    Switches,
    compose,
)
from forcelets.goals import G_INDEX, distance_to_final
from forcelets.joint_limits import LIMITS_CLIP, clamp
from forcelets.judge import judge, judge_state, judged_parts
from forcelets.motion import place
from forcelets.route_following import advance_route, advance_route_inlined
from forcelets.trajectory import (
    C_CHECKED,
    C_CLAMP,
    C_LIMIT_PENDING,
    CHECK_COLLISION,
    COLLISION,
    CONTINUE,
    PAUSE,
    Criteria,
    Record,
    Run,
    Task,
    Trajectory,
)
from forcelets.verdict import outcome, verdict
from robots.chain import ChainArrays, ChainScratch, UnsupportedChain, chain_kinematics, robot_chain

__all__ = [
    "Stepper",
    "advance",
    "compose_state",
    "euler_step",
    "judge",
    "move",
    "new_run",
    "run_compiled",
    "run_reference",
]


@njit
def move(motion, task, goals, t):
    """The obstacles and the target where they are at time t (forcelets/motion.py). A moving target
    is the reaching target once the intermediate goals are done, and always the final one."""
    if place(motion, task.obstacles, goals.final_target_m, t) and goals.state[G_INDEX] >= goals.points_m.shape[0]:
        for r in range(3):
            task.target_position[r] = goals.final_target_m[r]


@njit
def compose_state(run, row, t_s):
    """Eq. 25 for the state in ``run.kin`` (its kinematics filled in) at time ``t_s`` (s): θ̈ into ``run.ddq``,
    its behavioural variables into ``row`` (not the forcelets' shares: forcelets/breakdown.py asks compose
    for those)."""
    compose(run.kin, run.arm, run.task, run.gains, run.sw, run.ddq, row, run.scratch, run.dt, None, t_s)


@njit(inline="always")
def euler_step(q, dq, ddq, lower_rad, upper_rad, limits_mode, counters, dt):
    """The semi-implicit Euler step θ̇ ← θ̇ + Δt θ̈, θ ← θ + Δt θ̇, then the clamp (counted; outside
    clip mode the next judgement ends the movement: JOINT_LIMIT). Takes arrays, not the Run: an
    inlined function taking the Run costs the step its fields' reference counts."""
    for j in range(q.shape[0]):
        dq[j] += dt * ddq[j]
        q[j] += dt * dq[j]
    events = clamp(q, dq, lower_rad, upper_rad)
    if events > 0:
        counters[C_CLAMP] += events
        if limits_mode != LIMITS_CLIP:
            counters[C_LIMIT_PENDING] = 1


@njit(inline="always")
def keep_ddq(ddq, ddq_prev):
    """The θ̈ the Euler step applied, kept for the rate stage's jerk window (R17) of the next step."""
    for j in range(ddq.shape[0]):
        ddq_prev[j] = ddq[j]


@njit
def advance(run):
    """:func:`euler_step` of the Run (a call from Python), and the route's attractor's."""
    euler_step(
        run.kin.q, run.kin.dq, run.ddq, run.arm.lower_rad, run.arm.upper_rad, run.sw.joint_limits, run.counters, run.dt
    )
    advance_route(run.task.route, run.gains.route_following, run.dt)  # nothing without a route
    keep_ddq(run.ddq, run.scratch.ddq_prev)


@njit
def run_compiled(run, chain, chain_scratch, i, i_pause):
    """The engine's step, the one every caller takes, in a compiled loop from step i until a status other
    than CONTINUE, or PAUSE at step ``i_pause``: the kinematics (:func:`robots.chain.chain_kinematics`;
    ``chain`` None: already filled in ``run.kin``, for one step of the reference loop), :func:`move`,
    eq. 25 (:func:`forcelets.compose.compose`), the judge (:func:`forcelets.judge.judge_state`) and on
    CONTINUE :func:`euler_step`. Returns (step, status).

    The Run's parts are bound once a call: an inlined function binding them, or a call taking them from the
    Run, costs each of their arrays a reference count every step (docs/MEASUREMENTS.md
    § step-reference-counts)."""
    kin, arm, task, gains, sw = run.kin, run.arm, run.task, run.gains, run.sw
    ddq, scratch, record, counters = run.ddq, run.scratch, run.record, run.counters
    goals, motion, dt = run.goals, run.motion, run.dt
    q, dq, ddq_prev = kin.q, kin.dq, scratch.ddq_prev
    scalars, margin_upper, margin_lower, clearance = (
        record.scalars,
        record.margin_upper,
        record.margin_lower,
        record.clearance,
    )
    lower, upper = arm.lower_rad, arm.upper_rad
    judged = judged_parts(run)
    while True:
        if chain is not None:  # None: a constant of the compiled variant, the branch pruned
            chain_kinematics(chain, kin, chain_scratch)
        row = RecordRow(scalars[i], margin_upper[i], margin_lower[i], clearance[i])
        if motion.moving != 0:
            move(motion, task, goals, i * dt)
        compose(kin, arm, task, gains, sw, ddq, row, scratch, dt, None, i * dt)
        status = judge_state(judged, row, i, i)
        if status != CONTINUE:
            return i, status
        euler_step(q, dq, ddq, lower, upper, sw.joint_limits, counters, dt)
        advance_route_inlined(task.route, gains.route_following, dt)
        keep_ddq(ddq, ddq_prev)
        i += 1
        if i >= i_pause:
            return i, PAUSE


def run_reference(run: Run, robot: robots.Robot, i: int, i_pause: int) -> tuple[int, int]:
    """The reference loop: pinocchio's kinematics (:meth:`robots.Robot.kinematics`) from Python, then one
    step of :func:`run_compiled` (the same step, without the compiled chain)."""
    while True:
        robot.kinematics(run.kin.q, run.kin.dq, out=run.kin)
        i, status = run_compiled(run, None, None, i, i + 1)
        if status != PAUSE:
            return i, status
        if i >= i_pause:
            return i, PAUSE


def new_run(
    robot: robots.Robot,
    task: Task,
    q,
    dq,
    gains: Gains,
    switches: Switches,
    criteria: Criteria,
    dt_s: float,
    i_max: int,
    rows: int,
    obstacle_velocity_seen: bool = True,
) -> Run:
    """A fresh Run of ``task`` from (q, dq) with a record of ``rows`` rows (no goal done, no step judged)."""
    n = robot.n_joints
    kin = robot.new_state()
    kin.q[:] = q
    kin.dq[:] = dq
    goals = task.goal_arrays()
    task_arrays = task.arrays()
    if goals.points_m.shape[0]:  # the step writes the current goal here: a copy, not the Task's array
        task_arrays = task_arrays._replace(target_position=goals.points_m[0].copy())
    elif task.target_motion is not None:  # the step moves the target here: a copy, likewise
        task_arrays = task_arrays._replace(target_position=task.target_position.copy())
    run = Run(
        float(dt_s),
        int(i_max),
        kin,
        RobotArrays.of(robot),
        task_arrays,
        gains,
        switches.codes(),
        Criteria(*map(float, criteria)),
        np.zeros(n),
        Scratch.of(robot, task_arrays),
        Record.new(rows, n, len(robot.segments)),
        np.zeros(4, dtype=np.int64),
        np.zeros(3),
        goals,
        task.motion_arrays(dt_s, obstacle_velocity_seen),
    )
    run.counters[C_CHECKED] = -1
    return run


class Stepper:
    """A :class:`forcelets.trajectory.Run` with its robot's kinematics (the compiled chain, or
    pinocchio's: ``path`` "reference" or a chain numba cannot compile) and its referee.

    :meth:`run_to` runs the compiled loop (a movement); :meth:`step` takes one step from Python,
    and :meth:`kinematics`, :meth:`compose`, :meth:`judge`, :meth:`advance` are its parts for a
    caller that changes what happens between them (live mode holds dragged obstacles, pink sets
    θ̈ from its velocity). ``task`` is the :class:`forcelets.trajectory.Task` whose motions place the
    referee's obstacles; ``held`` (obstacle index → (3,) m, world): obstacles held by hand, at rest,
    for the forcelets and the referee.
    """

    def __init__(self, robot: robots.Robot, task: Task, run: Run, path: str = "compiled"):
        if path not in ("compiled", "reference"):
            raise ValueError(f"path must be 'compiled' or 'reference', got {path!r}")
        self.robot = robot
        self.task = task
        self.run = run
        self.referee = robots.CollisionReferee(robot, task.obstacles)
        self.chain: ChainArrays | None = None
        if path == "compiled":
            try:
                self.chain = robot_chain(robot)
            except UnsupportedChain:
                pass
        self.chain_scratch = ChainScratch.new(robot.n_joints)
        self.collision_link = ""
        self.held: dict[int, np.ndarray] = {}

    # ---- a movement: the compiled loop ------------------------------------------------------------

    def run_to(self, i: int, i_pause: int) -> tuple[int, int]:
        """Steps from i until the movement ends or PAUSE at ``i_pause``; the referee asked in between.
        Returns (step, status), COLLISION when the referee found a contact (``collision_link``)."""
        run = self.run
        while True:
            if self.chain is not None:
                i, status = run_compiled(run, self.chain, self.chain_scratch, i, i_pause)
            else:
                i, status = run_reference(run, self.robot, i, i_pause)
            if status != CHECK_COLLISION:
                return i, status
            if self.contact(i, i):
                return i, COLLISION
            run.counters[C_CHECKED] = i  # judged clear: re-enter at the same step without asking again

    # ---- one step from Python ---------------------------------------------------------------------

    def row(self, k: int) -> RecordRow:
        rec = self.run.record
        return RecordRow(rec.scalars[k], rec.margin_upper[k], rec.margin_lower[k], rec.clearance[k])

    def kinematics(self) -> None:
        """The kinematics of the state in ``run.kin``."""
        kin = self.run.kin
        if self.chain is not None:
            chain_kinematics(self.chain, kin, self.chain_scratch)
        else:
            self.robot.kinematics(kin.q, kin.dq, out=kin)

    def compose(self, i: int, row: RecordRow) -> None:
        """State i's obstacles and target placed (the held ones where the hand is), its kinematics,
        θ̈ composed into ``row``."""
        run = self.run
        if run.motion.moving:
            move(run.motion, run.task, run.goals, i * run.dt)
        if self.held:
            self._hold()
        self.kinematics()
        compose_state(run, row, i * run.dt)

    def judge(self, i: int, row: RecordRow, k: int | None = None) -> int:
        """:func:`judge` (record row ``k``, default i), the referee asked when it says CHECK_COLLISION:
        COLLISION on a contact (``collision_link``), else the judgement of the state judged clear."""
        k = i if k is None else k
        run = self.run
        status = judge(run, row, i, k)
        while status == CHECK_COLLISION:
            if self.contact(i, k):
                return COLLISION
            run.counters[C_CHECKED] = i
            status = judge(run, row, i, k)
        return status

    def advance(self) -> None:
        """:func:`euler_step`."""
        advance(self.run)

    def step(self, i: int, k: int | None = None) -> int:
        """One step of state i from Python (record row ``k``, default i); returns its status."""
        row = self.row(i if k is None else k)
        self.compose(i, row)
        status = self.judge(i, row, k)
        if status == CONTINUE:
            self.advance()
        return status

    # ---- the referee ------------------------------------------------------------------------------

    def contact(self, i: int, k: int) -> bool:
        """Ask the referee about state i (record row k) for the segments within contact range, with
        the obstacles where they are; True (and ``collision_link``) on a contact."""
        run = self.run
        rec = run.record
        slack = run.arm.segment_slack_m
        close = [
            s for s in range(rec.clearance.shape[1]) if rec.clearance[k, s] <= run.crit.referee_margin_m + slack[s]
        ]
        if self.held:
            self.referee.place_obstacles(run.task.obstacles.center.copy())
        elif run.motion.moving:  # the obstacles where they are at step i
            self.referee.place_obstacles(self.task.obstacle_centers(i * run.dt)[0])
        report = self.referee.check(rec.q[k], segments=close)
        if report.in_collision:
            self.collision_link = report.link
            return True
        return False

    def _hold(self) -> None:
        obs = self.run.task.obstacles
        for index, p in self.held.items():
            if index >= obs.center.shape[0]:
                continue
            shift = p - obs.center[index]
            obs.p0[index] += shift
            obs.p1[index] += shift
            obs.center[index] = p
            obs.velocity[index] = 0.0

    # ---- the end ----------------------------------------------------------------------------------

    def trajectory(self, i: int, status: int) -> Trajectory:
        """The movement that ended at step i with ``status``: rows 0..i and its verdict."""
        run, robot, task = self.run, self.robot, self.task
        dt_s = run.dt
        rows = i + 1
        rec = run.record
        goals = run.goals
        traj = Trajectory(
            np.arange(rows) * dt_s,
            rec.q[:rows],
            rec.dq[:rows],
            rec.p_tool[:rows],
            rec.scalars[:rows],
            rec.margin_upper[:rows],
            rec.margin_lower[:rows],
            rec.clearance[:rows],
            None,  # type: ignore[arg-type]  # the verdict, judged below from the trajectory itself
            tuple(s.name for s in robot.segments),
            robot.joint_names,
        )
        traj.goals = goals.points_m
        if task.moving:
            traj.obstacle_positions = task.obstacle_centers(traj.t)
            traj.target_positions = task.target_positions(traj.t)
        traj.goal_switch_t = tuple(float(s) * dt_s for s in goals.state[1:] if s >= 0)
        traj.verdict = verdict(
            traj,
            outcome(status, run.counters, run.progress, run.crit, dt_s),
            status,
            int(run.counters[C_CLAMP]),
            self.collision_link,
            self.referee,
            dt_s,
            traj.obstacle_positions if task.moving else None,
            robot.rate_limits,
            run.crit,
        )
        if goals.pending:  # ended before the last switch: the final distance is to the target, not to a goal
            traj.verdict = dataclasses.replace(traj.verdict, final_distance_m=distance_to_final(traj.p_tool[-1], goals))
        return traj
