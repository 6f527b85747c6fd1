"""How the start posture of ``scenes/bundled/default.yaml`` was found: a small inverse-kinematics search.

``python -m scenes._default_start`` repeats it and prints the joint angles. The goal: the tool
point at ``TOOL_M`` (in front of the right shoulder, 0.25 m above the table), held the way a
person holds the right arm over a table: the grasp axis vertical, the upper arm down, the forearm
forward, the hand pointing forward where it can; at least ``MARGIN_RAD`` from every joint limit;
every link above the table; and clear of the obstacle. The cost is a weighted sum of these
(soft) terms, minimised with L-BFGS-B from ``RESTARTS`` seeded random starts within the limits
(the shared posture search, :func:`scenes.posture_search.soft_posture`); the best optimum at least
``MIN_CLEARANCE_M`` from the obstacle is kept.
"""

from __future__ import annotations

import numpy as np

import robots
from scenes.io import load_bundled
from scenes.posture_search import MARGIN_RAD, MIN_LINK_HEIGHT_M, soft_posture

__all__ = ["MARGIN_RAD", "MIN_CLEARANCE_M", "MIN_LINK_HEIGHT_M", "RESTARTS", "SEED", "TOOL_M", "find_start", "main"]

TOOL_M = np.array([0.40, -0.20, 0.25])  # m, world
MIN_CLEARANCE_M = 0.05  # m, from the obstacle at the start (python-fcl referee)
RESTARTS = 40
SEED = 1


def find_start(robot: robots.Robot, obstacles=(), tool_m: np.ndarray = TOOL_M) -> np.ndarray:
    """The best posture of RESTARTS local searches that is clear of ``obstacles``."""
    referee = robots.CollisionReferee(robot, list(obstacles))
    found = soft_posture(robot, tool_m, restarts=RESTARTS, seed=SEED,
                         accept=lambda res: referee.check(res.x).clearance_m >= MIN_CLEARANCE_M)
    if found.best is None:
        raise RuntimeError("no posture clear of the obstacles found")
    return found.best.x


def main() -> None:
    scene = load_bundled("default")
    robot = scene.load_robot()
    q = find_start(robot, scene.obstacles)
    p, axis = robot.tool_pose(q)
    margin = np.minimum(q - robot.lower_rad, robot.upper_rad - q)
    print("start:", [round(float(x), 4) for x in q])
    print("tool point (m):", np.round(p, 4).tolist(), " grasp axis:", np.round(axis, 3).tolist())
    print("smallest joint margin (rad):", round(float(margin.min()), 3),
          " clearance (m):", round(robots.CollisionReferee(robot, scene.obstacles).check(q).clearance_m, 4))


if __name__ == "__main__":
    main()
