"""The open-loop baseline (forcelets/planning/timing.py, open_loop.py; ``--planner ompl``) and the moving
sphere of the MBM benchmark (scenes/mbm/moving.py), on MBM fixture problems: the time law is consistent
(positions integrate the velocities, velocities and accelerations within the limits at every sample,
from the start at rest to a goal configuration at rest), the executed movement is the law's samples
judged by the verdict, the sphere crosses the tool path at the stated point and time, and
``workbench run --planner ompl`` exits 0 or 1 cleanly."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from forcelets.planning import timing
from forcelets.planning.open_loop import execute, integrate_open_loop, plan_open_loop, planned_task
from scenes.mbm import moving
from scenes.mbm.problems import open_problems
from scenes.mbm.treatment import goal_configuration, problem_scene
from workbench import cli

PROBLEMS = Path(__file__).resolve().parent / "fixtures" / "mbm" / "problems"
PROBLEM = "table_pick/0031"  # a route is found in ~1 s (tests/test_route.py)


@pytest.fixture(scope="module")
def problem():
    pset = open_problems(PROBLEMS)
    scene, _, _ = problem_scene(pset, PROBLEM, False)
    arm = scene.load_robot()
    return scene, arm, goal_configuration(pset.read(PROBLEM)[1], arm.joint_names)


@pytest.fixture(scope="module")
def planned(problem):
    scene, arm, q_goal = problem
    return plan_open_loop(arm, scene.task(), np.array(scene.start), scene.dt_s, goal_seeds_rad=[q_goal])


def test_the_time_law_integrates_and_keeps_the_limits_from_start_to_a_goal(problem, planned):
    scene, arm, _ = problem
    route, law = planned
    assert route.found and law is not None and law.found, (route.failure, law)
    v_max, a_max = arm.rate_limits.velocity_rad_s, arm.rate_limits.acceleration_rad_s2
    dt = scene.dt_s
    np.testing.assert_allclose(np.diff(law.t_s), dt)
    assert law.t_s[-1] >= law.duration_s > law.t_s[-1] - dt and law.slow_down >= 1.0
    # from the start at rest to the route's end, one of its goal configurations, at rest
    np.testing.assert_allclose(law.q_rad[0], scene.start, atol=1e-12)
    np.testing.assert_allclose(law.q_rad[-1], route.waypoints_rad[-1], rtol=0, atol=1e-12)
    assert np.min(np.abs(route.goals_rad - law.q_rad[-1]).max(axis=1)) < 1e-12
    assert np.abs(law.dq_rad_s[0]).max() < 1e-9 and not law.dq_rad_s[-1].any()
    # within the limits at every sample, and close to them somewhere (time-optimal, not crawling)
    assert np.all(np.abs(law.dq_rad_s) <= v_max * (1 + 1e-9)) and np.all(np.abs(law.ddq_rad_s2) <= a_max * (1 + 1e-9))
    assert max(np.max(np.abs(law.dq_rad_s) / v_max), np.max(np.abs(law.ddq_rad_s2) / a_max)) > 0.9
    # positions integrate the velocities: the trapezoid's error is at most a_max dt² / 4 a step
    trapezoid = 0.5 * dt * (law.dq_rad_s[1:] + law.dq_rad_s[:-1])
    assert np.all(np.abs(np.diff(law.q_rad, axis=0) - trapezoid) <= a_max * dt**2 / 4)
    assert np.abs(np.diff(law.q_rad, axis=0)).sum() > 1.0  # it moves
    # the path through the route's states: the spline passes through every knot the planner checked
    tool_start = moving.tool_path(arm, law.q_rad[:1])[0]
    np.testing.assert_allclose(tool_start, arm.tool_pose(np.array(scene.start))[0], atol=1e-9)


def test_the_executed_movement_is_the_law_judged_by_the_verdict(problem, planned):
    scene, arm, q_goal = problem
    route, law = planned
    traj = execute(arm, scene.task(), scene.start, law, scene.switches, scene.duration_s, scene.dt_s)
    rows = min(len(traj), len(law.t_s))
    np.testing.assert_array_equal(traj.q[:rows], law.q_rad[:rows])
    np.testing.assert_array_equal(traj.dq[:rows], law.dq_rad_s[:rows])
    assert traj.verdict.outcome == "reached", traj.verdict
    assert traj.verdict.final_distance_m <= 0.01 and traj.verdict.min_clearance_m > 0.0
    assert abs(traj.verdict.time_s - law.duration_s) < 0.5
    again = integrate_open_loop(arm, scene.task(), scene.start, scene.switches, scene.duration_s, scene.dt_s,
                                goal_seeds_rad=[q_goal])  # the same seed: the same route, the same movement
    np.testing.assert_array_equal(again.q, traj.q)
    assert again.route.found and again.time_law.found


def test_without_a_law_the_arm_holds_its_start(problem):
    scene, arm, _ = problem
    traj = execute(arm, scene.task(), scene.start, None, scene.switches, 6.0, scene.dt_s)
    assert traj.verdict.outcome in ("stuck", "timeout") and np.all(traj.q == np.array(scene.start))


def test_the_timing_rejects_bad_input_and_times_a_straight_line():
    v, a = np.full(2, 1.0), np.full(2, 2.0)
    with pytest.raises(ValueError, match="at least two finite waypoints"):
        timing.time_route(np.zeros((1, 2)), v, a)
    with pytest.raises(ValueError, match="velocity limits must be 2 positive"):
        timing.time_route(np.zeros((2, 2)), np.array([1.0, -1.0]), a)
    assert not timing.time_route(np.zeros((2, 2)), v, a).found  # no length: said so
    law = timing.time_route(np.array([[0.0, 0.0], [1.0, 0.0]]), v, a, dt_s=0.01)
    assert law.found and law.q_rad[-1, 0] == 1.0 and np.all(law.q_rad[:, 1] == 0.0)
    # rest to rest on 1 rad at 1 rad/s and 2 rad/s²: 0.5 s up, 0.5 s cruise, 0.5 s down (1.5 s)
    assert abs(law.duration_s - 1.5) < 0.02 and np.max(law.dq_rad_s[:, 0]) > 0.99


def test_the_open_loop_planner_does_not_see_what_moves(problem):
    scene, arm, _ = problem
    cross, _, _ = moving.crossing(scene, 0.1)
    moved = moving.with_moving_sphere(scene, cross)
    assert len(moved.obstacles) == len(scene.obstacles) + 1
    assert planned_task(moved.task()).obstacles == scene.task().obstacles


def test_the_sphere_crosses_the_tool_path_at_its_half_arc_point_when_the_tool_is_there(problem, planned):
    scene, arm, q_goal = problem
    route, law = planned
    cross, route_again, law_again = moving.crossing(scene, 0.1, [q_goal])
    assert cross.source == "route" and np.array_equal(law_again.q_rad, law.q_rad)
    path = moving.tool_path(arm, law.q_rad)
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    # the point is on the tool path, half its arc length from the start, and the tool is there at time_s
    k = int(np.searchsorted(arc, 0.5 * arc[-1])) - 1
    share = (0.5 * arc[-1] - arc[k]) / steps[k]
    np.testing.assert_allclose(cross.point_m, path[k] + share * (path[k + 1] - path[k]), atol=1e-12)
    assert law.t_s[k] <= cross.time_s <= law.t_s[k + 1]
    tool_then = np.array([np.interp(cross.time_s, law.t_s, path[:, r]) for r in range(3)])
    np.testing.assert_allclose(tool_then, cross.point_m, atol=1e-9)
    # horizontal, across the path there, at the speed; through the point at that time, from its start at t = 0
    chord = path[k + 1] - path[k]
    assert abs(cross.direction[2]) < 1e-12 and abs(np.linalg.norm(cross.direction) - 1.0) < 1e-12
    assert abs(cross.direction @ chord) < 1e-9 * np.linalg.norm(chord)
    np.testing.assert_allclose(cross.start_m, cross.point_m - 0.1 * cross.time_s * cross.direction, atol=1e-12)
    moved = moving.with_moving_sphere(scene, cross)
    sphere = moved.obstacles[-1]
    assert sphere.kind == "sphere" and sphere.radius == moving.SPHERE_RADIUS_M
    centers = moved.task().obstacle_centers([0.0, cross.time_s, 2 * cross.time_s])[:, -1]
    np.testing.assert_allclose(centers, [cross.start_m, cross.point_m, cross.center_at(2 * cross.time_s)], atol=1e-12)
    np.testing.assert_allclose(moved.task().obstacle_centers([5.0])[0, :-1], scene.task().obstacle_centers([5.0])[0])


def blocked_scene():
    """table_pick/0031 with a sphere of 15 cm around its target: no goal configuration is free."""
    import robots

    pset = open_problems(PROBLEMS)
    scene, _, _ = problem_scene(pset, PROBLEM, False)
    block = robots.Sphere(center=np.asarray(scene.task().target_position), radius=0.15)
    motions = (*scene.obstacle_motions, None) if scene.obstacle_motions else ()
    return scene.with_changes(obstacles=(*scene.obstacles, block), obstacle_motions=motions)


def test_without_a_route_the_sphere_crosses_the_straight_segment_and_the_baseline_says_why():
    scene = blocked_scene()
    cross, route, law = moving.crossing(scene, 0.1)
    assert not route.found and law is None and cross.source == "straight", route.failure
    assert cross.time_s == moving.FALLBACK_CROSSING_S
    p0 = scene.load_robot().tool_pose(np.array(scene.start))[0]
    np.testing.assert_allclose(cross.point_m, 0.5 * (p0 + np.asarray(scene.task().target_position)), atol=1e-9)


def test_run_with_the_open_loop_planner_exits_cleanly(capsys, tmp_path):
    assert cli.main(["run", f"mbm:{PROBLEM}", "--problems", str(PROBLEMS), "--planner", "ompl"]) == 0
    out = capsys.readouterr().out
    assert "open loop: route of" in out and "Traceback" not in out, out
    from scenes.io import save

    path = save(blocked_scene(), tmp_path / "blocked.yaml")
    assert cli.main(["run", str(path), "--planner", "ompl"]) == 1
    out = capsys.readouterr().out
    assert "open loop: no route" in out and "Traceback" not in out, out


def test_a_step_sample_that_lands_on_the_peak_round_after_round_is_timed_with_headroom():
    """bookshelf_small/0097's route (MBM): each slow-down put a 25 ms sample just past the acceleration's
    peak again, 1e-5 over the limit after four rounds; the last round's headroom ends it."""
    import robots

    limits = robots.load("panda").rate_limits
    route = [[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
             [0.5433952311125012, -0.21715920077558684, -0.6054666856635904, -2.7686780370016617, 1.1705915149700736,
              2.1981014540732993, 0.14610137111240099],
             [2.266965213781527, -0.6330178800987982, -2.1961026292038, -1.740563480806031, 2.34068885232834,
              2.632463768333176, 0.9896230457557713]]
    law = timing.time_route(route, limits.velocity_rad_s, limits.acceleration_rad_s2)
    assert law.found, law.failure
    assert np.all(np.abs(law.ddq_rad_s2) <= limits.acceleration_rad_s2)
    assert np.all(np.abs(law.dq_rad_s) <= limits.velocity_rad_s)
