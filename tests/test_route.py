"""The global route (forcelets/planning/route.py, goal_ik.py, route_check.py) on MBM fixture problems: a
route found, every waypoint and every state between them (at a quarter of the checking resolution) free
by the exact referee, the goal configuration on the task's pose; the same seed gives the same route; a
blocked goal and a time too short fail with their named reason."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import robots
from forcelets.planning import route as route_mod
from forcelets.planning.goal_ik import solve_pose
from forcelets.planning.route_check import StateChecker
from scenes.mbm.problems import open_problems
from scenes.mbm.treatment import goal_configuration, problem_scene

PROBLEMS = Path(__file__).resolve().parent / "fixtures" / "mbm" / "problems"
PROBLEM = "table_pick/0031"  # its MBM goal lies beyond joint 4's limit: the IK's goals are used


@pytest.fixture(scope="module")
def problem():
    pset = open_problems(PROBLEMS)
    scene, _, _ = problem_scene(pset, PROBLEM, False)
    arm = scene.load_robot()
    q_goal = goal_configuration(pset.read(PROBLEM)[1], arm.joint_names)
    return scene, arm, q_goal


@pytest.fixture(scope="module")
def planned(problem):
    scene, arm, q_goal = problem
    return route_mod.plan_route(arm, scene.task(), np.array(scene.start), goal_seeds_rad=[q_goal])


def test_a_route_is_found_and_every_state_on_it_is_free_by_the_referee(problem, planned):
    scene, arm, _ = problem
    r = planned
    assert r.found, r.failure
    assert np.array_equal(r.waypoints_rad[0], np.array(scene.start))
    assert any(np.array_equal(r.waypoints_rad[-1], g) for g in r.goals_rad)
    p_tool, axis = arm.tool_pose(r.waypoints_rad[-1])
    assert np.linalg.norm(p_tool - np.array(scene.target_position)) < 1e-3
    assert abs(abs(axis @ scene.task().target_axis) - 1.0) < 1e-5
    referee = robots.CollisionReferee(arm, scene.obstacles)
    states = route_mod.interpolate_route(r.waypoints_rad, route_mod.RouteParams().resolution_rad / 4)
    assert len(states) > 4 * (len(r.waypoints_rad) - 1)
    for q in states:
        assert arm.within_limits(q)
        report = referee.check(q)
        assert not report.in_collision, (q, report)
    assert r.validity_checks > r.referee_checks > 0
    assert r.compute_s >= r.goal_search_s > 0.0


def test_the_same_seed_gives_the_same_route(problem, planned):
    scene, arm, q_goal = problem
    again = route_mod.plan_route(arm, scene.task(), np.array(scene.start), goal_seeds_rad=[q_goal])
    assert again.found
    assert np.array_equal(again.waypoints_rad, planned.waypoints_rad)
    assert np.array_equal(again.goals_rad, planned.goals_rad)
    assert again.validity_checks == planned.validity_checks


def test_a_blocked_goal_fails_with_no_collision_free_goal_configuration(problem):
    scene, arm, q_goal = problem
    blocked = scene.task()
    blocked = dataclasses.replace(
        blocked, obstacles=(*blocked.obstacles, robots.Sphere(center=blocked.target_position, radius=0.08))
    )
    params = route_mod.RouteParams(goal_attempts=10)
    r = route_mod.plan_route(arm, blocked, np.array(scene.start), params, goal_seeds_rad=[q_goal])
    assert r.failure == route_mod.NO_GOAL == "no collision-free goal configuration"
    assert r.waypoints_rad.shape == (0, arm.n_joints) and r.goals_rad.shape[0] == 0


def test_too_little_time_or_too_few_checks_fail_with_their_reason(problem):
    scene, arm, q_goal = problem
    params = route_mod.RouteParams(time_limit_s=1e-4, goal_count=1)
    r = route_mod.plan_route(arm, scene.task(), np.array(scene.start), params, goal_seeds_rad=[q_goal])
    assert r.failure == route_mod.NO_ROUTE == "no route within the time limit"
    assert r.goals_rad.shape[0] == 1
    params = route_mod.RouteParams(route_checks=50, goal_count=1)
    r = route_mod.plan_route(arm, scene.task(), np.array(scene.start), params, goal_seeds_rad=[q_goal])
    assert r.failure == route_mod.NO_ROUTE_CHECKS == "no route within the validity-check budget"


def test_the_goal_inverse_kinematics_puts_the_tool_on_the_pose(panda):
    q_start = panda.start_posture_rad
    p_tool, axis = panda.tool_pose(q_start)
    q = solve_pose(panda, p_tool + np.array([0.05, -0.03, 0.02]), axis, q_start)
    assert q is not None
    p, a = panda.tool_pose(q)
    assert np.linalg.norm(p - p_tool - np.array([0.05, -0.03, 0.02])) < 1e-4
    assert np.linalg.norm(np.cross(a, axis)) < 1e-3
    assert solve_pose(panda, np.array([3.0, 0.0, 0.5]), axis, q_start) is None  # beyond its reach


def test_the_state_checker_agrees_with_the_referee_at_its_clearance(problem):
    scene, arm, _ = problem
    checker = StateChecker(arm, scene.obstacles, 0.01, 0.003)
    referee = robots.CollisionReferee(arm, scene.obstacles)
    rng = np.random.default_rng(5)
    for q in rng.uniform(arm.lower_rad, arm.upper_rad, (150, arm.n_joints)):
        clearance = referee.check(q).clearance_m
        free = checker.free(q)
        assert not free or clearance > 0.003, clearance  # sound: never free within the clearance
        if clearance > 0.004:  # the referee's lower bounds miss only states within ~0.3 mm above it
            assert free, clearance
    with pytest.raises(ValueError, match="margins"):
        StateChecker(arm, scene.obstacles, 0.001, 0.003)


def test_a_motion_is_free_as_its_states_are(problem):
    """StateChecker.motion_free (the capsules of a run of states in one compiled call) answers as free() on
    each state at the resolution would, the end first, then halving; each state judged is a check."""
    from forcelets.planning.route_check import halving_order

    for n in (1, 2, 5, 8, 13):
        order = halving_order(n)
        assert order[0] == n and sorted(order.tolist()) == list(range(1, n + 1))
    scene, arm, _ = problem
    checker = StateChecker(arm, scene.obstacles, 0.01, 0.003)
    rng = np.random.default_rng(3)
    answers = set()
    while len(answers) < 2 or checker.checks < 2000:
        q_a = rng.uniform(arm.lower_rad, arm.upper_rad)
        if not checker.free(q_a):
            continue
        q_b = np.clip(q_a + rng.normal(0.0, 0.4, arm.n_joints), arm.lower_rad, arm.upper_rad)
        n = max(1, int(np.ceil(np.linalg.norm(q_b - q_a) / 0.02)))
        each = all(checker.free(q_a + (j / n) * (q_b - q_a)) for j in range(1, n + 1))
        before = checker.checks
        assert checker.motion_free(q_a, q_b, 0.02) == each
        assert 1 <= checker.checks - before <= n
        answers.add(each)
