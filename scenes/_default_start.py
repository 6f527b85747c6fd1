"""How the start posture of ``scenes/bundled/default.yaml`` was found: a small inverse-kinematics search.

``python -m scenes._default_start`` repeats it and prints the joint angles. The goal: the tool
point at ``TOOL_M`` (in front of the right shoulder, 0.25 m above the table), held the way a
person holds the right arm over a table: the grasp axis vertical, the upper arm down, the forearm
forward, the hand pointing forward where it can; at least ``MARGIN_RAD`` from every joint limit;
every link above the table; and clear of the obstacle. The cost is a weighted sum of these
(soft) terms, minimised with L-BFGS-B from ``RESTARTS`` seeded random starts within the limits.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

import robots
from scenes.io import load_bundled

TOOL_M = np.array([0.40, -0.20, 0.25])  # m, world
MARGIN_RAD = 0.4  # rad, wanted distance from every joint limit
MIN_LINK_HEIGHT_M = 0.08  # m, every segment end point above the table (z = 0)
MIN_CLEARANCE_M = 0.05  # m, from the obstacle at the start (python-fcl referee)
RESTARTS = 40
SEED = 1


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def posture_cost(q: np.ndarray, robot: robots.Robot, tool_m: np.ndarray = TOOL_M) -> float:
    names = [s.name for s in robot.segments]
    p, axis = robot.tool_pose(q)
    P = robot.segment_points(q)

    def direction(segment: str) -> np.ndarray:
        k = names.index(segment)
        return _unit(P[2 * k + 1] - P[2 * k])

    cost = 100.0 * float(np.sum((p - tool_m) ** 2))  # tool point where wanted (dominant)
    cost += 1.0 * (1.0 - axis[2])  # grasp axis vertical
    cost += 0.3 * (1.0 + direction("upper_arm_roll_link")[2])  # upper arm down
    cost += 0.3 * (1.0 - direction("forearm_roll_link")[0])  # forearm forward
    cost += 0.1 * (1.0 - direction("hand_link")[0])  # hand forward
    margin = np.minimum(q - robot.lower_rad, robot.upper_rad - q)
    cost += 5.0 * float(np.sum(np.clip(MARGIN_RAD + 0.1 - margin, 0.0, None) ** 2))
    lowest = float(P[2:, 2].min())  # the trunk segment starts on the table
    cost += 50.0 * max(0.0, MIN_LINK_HEIGHT_M - lowest) ** 2
    return cost


def find_start(robot: robots.Robot, obstacles=(), tool_m: np.ndarray = TOOL_M) -> np.ndarray:
    """The best posture of RESTARTS local searches that is clear of ``obstacles``."""
    rng = np.random.default_rng(SEED)
    referee = robots.CollisionReferee(robot, list(obstacles))
    bounds = list(zip(robot.lower_rad, robot.upper_rad))
    best, best_cost = None, np.inf
    for _ in range(RESTARTS):
        x0 = rng.uniform(0.8 * robot.lower_rad, 0.8 * robot.upper_rad)
        res = minimize(posture_cost, x0, args=(robot, tool_m), method="L-BFGS-B", bounds=bounds)
        if res.fun < best_cost and referee.check(res.x).clearance_m >= MIN_CLEARANCE_M:
            best, best_cost = res.x, res.fun
    if best is None:
        raise RuntimeError("no posture clear of the obstacles found")
    return best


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
