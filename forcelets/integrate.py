"""A whole movement: :func:`integrate` packs it into a Run, runs the engine's step (forcelets/stepper.py)
in the compiled loop to its end and judges it (forcelets/verdict.py). docs/EQUATIONS.md § The complete
behaviour (eq. 25–26); the verdict: docs/SURVEY.md, "Success of one movement".

The value types of a movement live in forcelets/trajectory.py; their names are importable from here
and from ``forcelets``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

import robots
from forcelets.compose import PAPER, Gains, Switches
from forcelets.stepper import Stepper, new_run
from forcelets.trajectory import (
    OUTCOMES,
    PAUSE,
    Cancelled,
    Criteria,
    Record,
    Run,
    Task,
    Trajectory,
    Verdict,
    check_duration,
)

__all__ = [
    "Cancelled",
    "Criteria",
    "OUTCOMES",
    "PAPER",
    "Record",
    "Run",
    "Task",
    "Trajectory",
    "Verdict",
    "check_duration",
    "integrate",
]


def integrate(
    robot: robots.Robot,
    task: Task,
    q0,
    gains: Gains = Gains(),
    switches: Switches = Switches(),
    duration_s: float = 60.0,
    dt_s: float = 0.025,
    dq0=None,
    criteria: Criteria = Criteria(),
    path: str = "compiled",
    should_stop: Callable[[], bool] | None = None,
    chunk_steps: int = 200,
    obstacle_velocity_seen: bool = True,
) -> Trajectory:
    """Integrate one movement from (q0, dq0) and judge it.

    ``path``: "compiled" (default) or "reference" (pinocchio, Python loop; a chain numba cannot
    compile takes it too). ``should_stop``: polled every ``chunk_steps`` steps; when it returns True
    the run raises :class:`Cancelled`. ``obstacle_velocity_seen`` False: the obstacle forcelet is not
    told how moving obstacles move (a measurement's control, forcelets/motion.py).
    """
    run = start_run(robot, task, q0, dq0, gains, switches, criteria, duration_s, dt_s, obstacle_velocity_seen)
    stepper = Stepper(robot, task, run, path)
    i = 0
    while True:
        i, status = stepper.run_to(i, i + chunk_steps)
        if status != PAUSE:
            return stepper.trajectory(i, status)
        if should_stop is not None and should_stop():
            raise Cancelled()


def start_run(
    robot: robots.Robot,
    task: Task,
    q0,
    dq0,
    gains: Gains,
    switches: Switches,
    criteria: Criteria,
    duration_s: float,
    dt_s: float,
    obstacle_velocity_seen: bool = True,
):
    """The run of one movement from (q0, dq0; dq0 None: at rest), its start state and duration checked
    (a ValueError names what is wrong)."""
    n = robot.n_joints
    check_duration(duration_s, dt_s)
    q = np.array(q0, dtype=float).reshape(-1)
    dq = np.zeros(n) if dq0 is None else np.array(dq0, dtype=float).reshape(-1)
    if q.shape != (n,) or dq.shape != (n,):
        raise ValueError(f"start state needs {n} joint values")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq))):
        raise ValueError("start state must be finite")
    i_max = int(round(duration_s / dt_s))
    return new_run(robot, task, q, dq, gains, switches, criteria, dt_s, i_max, i_max + 1, obstacle_velocity_seen)
