"""How a MotionBenchMaker problem becomes the engine's task, and which problems are excluded
(docs/MBM.md § Treatment, § Exclusions).

The task is the goal's tool pose: ``scenes.from_moveit`` turns the goal configuration into its tool
point and grasp axis, so a goal on or beyond a Panda joint limit (MBM's Panda model has other limits
than ours) is used only for its pose and is not by itself unreachable; a goal our referee finds in
contact is likewise kept (another configuration may reach its pose clear). A start exactly on a
limit is taken as written (the Scene, the joint-limit forcelet and the clamp accept
``lower <= q <= upper``). Excluded, and named in the results with the reason, is only a problem
whose start our exact referee finds in collision with the scene: no movement can begin there.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

import robots
from scenes.mbm.problems import DURATION_S, ROBOT_DESCRIPTION, ProblemSet
from scenes.moveit import from_moveit
from scenes.scene import Scene

__all__ = ["EXCLUDED", "Exclusion", "differences", "goal_configuration", "limit_report",
           "problem_scene"]

EXCLUDED = "excluded"  # the outcome of an excluded problem (in no denominator)
ON_LIMIT_RAD = 1e-6  # a joint value within this of a limit counts as on it (MBM writes the limits rounded)


class Exclusion(NamedTuple):
    reason: str
    link: str = ""
    clearance_m: float | None = None


def problem_scene(problems: ProblemSet, pid: str, intermediate_goals: bool,
                  global_route: bool = False) -> tuple[Scene, Exclusion | None, dict]:
    """Problem ``pid`` as the engine's Scene (the 60 s time limit, intermediate goals on or off, the
    global route on or off: forcelets/planning/route.py), why it is excluded (None: it is run), and what
    our Panda model reads differently in it (:func:`differences`)."""
    scene_msg, request_msg = problems.read(pid)
    scene = from_moveit(scene_msg, request_msg, robot=ROBOT_DESCRIPTION)
    scene = scene.with_changes(name=f"mbm:{pid}", duration_s=DURATION_S,
                               switches=dataclasses.replace(scene.switches, intermediate_goals=intermediate_goals,
                                                            global_route=global_route))
    arm = scene.load_robot()
    referee = robots.CollisionReferee(arm, scene.obstacles)
    start = referee.check(np.array(scene.start))
    exclusion = None
    if start.in_collision:
        exclusion = Exclusion(f"start in collision by our referee ({start.link}, clearance "
                              f"{start.clearance_m:.4f} m)", start.link, float(start.clearance_m))
    return scene, exclusion, differences(scene, goal_configuration(request_msg, arm.joint_names), referee)


def differences(scene: Scene, q_goal: np.ndarray, referee: robots.CollisionReferee) -> dict:
    """Where our Panda reads the problem otherwise than MBM: the joints (1-based, as panda_jointN) of
    the start and of the goal configuration on a limit (within :data:`ON_LIMIT_RAD`) or beyond one,
    and whether our referee finds the goal configuration in contact (MBM's own model is spheres)."""
    arm = scene.load_robot()
    start_on, start_beyond = limit_report(np.array(scene.start), arm.lower_rad, arm.upper_rad)
    goal_on, goal_beyond = limit_report(q_goal, arm.lower_rad, arm.upper_rad)
    goal = referee.check(q_goal)
    return {"start_on_limit": start_on, "start_beyond_limit": start_beyond, "goal_on_limit": goal_on,
            "goal_beyond_limit": goal_beyond, "goal_in_contact": bool(goal.in_collision),
            "goal_contact_link": goal.link if goal.in_collision else ""}


def goal_configuration(request_msg: dict, joint_names: tuple[str, ...]) -> np.ndarray:
    """The goal's joint values (``goal_constraints[0].joint_constraints``) in the robot's joint order."""
    given = {c["joint_name"]: float(c["position"]) for c in request_msg["goal_constraints"][0]["joint_constraints"]}
    return np.array([given[name] for name in joint_names])


def limit_report(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> tuple[list[int], list[int]]:
    """The joints (1-based: panda_joint1 is 1) of ``q`` on a limit (within :data:`ON_LIMIT_RAD`) and beyond one."""
    margin = np.minimum(q - lower, upper - q)
    on = [int(j) + 1 for j in np.flatnonzero(np.abs(margin) <= ON_LIMIT_RAD)]
    beyond = [int(j) + 1 for j in np.flatnonzero(margin < -ON_LIMIT_RAD)]
    return on, beyond
