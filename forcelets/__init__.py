"""The attractor dynamics: one module per constraint (a forcelet), their composition and the integrator.

>>> import numpy as np, robots, forcelets
>>> cora = robots.load("cora")
>>> task = forcelets.Task(target_position=[0.6, 0.0, 0.2], target_axis=[0, 0, 1])
>>> traj = forcelets.integrate(cora, task, q0=np.zeros(8))   # doctest: +SKIP
>>> traj.verdict.outcome, traj.gamma, traj.columns()          # doctest: +SKIP
"""

from forcelets.compose import GAIN_GROUPS, PAPER, SCALARS, Gains, Switches, gain_meta
from forcelets.damping import DAMPING_MODES, DampingGains
from forcelets.integrate import integrate
from forcelets.joint_limits import LIMIT_MODES, JointLimitGains
from forcelets.motion import Motion
from forcelets.obstacles import ObstacleGains
from forcelets.orientation import OrientationGains
from forcelets.reaching import ReachingGains
from forcelets.trajectory import OUTCOMES, Cancelled, Criteria, Task, Trajectory, Verdict

__all__ = [
    "Cancelled",
    "Criteria",
    "DAMPING_MODES",
    "DampingGains",
    "GAIN_GROUPS",
    "Gains",
    "JointLimitGains",
    "LIMIT_MODES",
    "Motion",
    "OUTCOMES",
    "ObstacleGains",
    "OrientationGains",
    "PAPER",
    "ReachingGains",
    "SCALARS",
    "Switches",
    "Task",
    "Trajectory",
    "Verdict",
    "gain_meta",
    "integrate",
]
