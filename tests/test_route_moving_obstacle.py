"""A moving obstacle under the global route (issue 29, bar 5's sphere; docs/MEASUREMENTS.md
§ route-moving-obstacle): the route at the start is planned clear of what stands (an MBM fixture whose
target has a sphere on it at t = 0 that moves off it: no goal configuration is free then; the route
planned clear of the clutter alone is the still problem's); along the route the obstacle forcelet narrows only the static
clutter, a moving obstacle keeps the forcelet's own reach and strength."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from forcelet_calls import obstacle_beside, unit

import forcelets
from forcelets.motion import Motion
from forcelets.obstacles import ObstaclePairs, obstacle_avoidance
from forcelets.planning import replan as rp
from forcelets.planning.route import NO_GOAL, plan_route
from forcelets.route_following import RouteGains, route_obstacle_gains
from robots.distance import obstacle_arrays
from robots.geometry import Sphere
from scenes.mbm.problems import open_problems
from scenes.mbm.treatment import goal_configuration, problem_scene

FIXTURES = Path(__file__).parent / "fixtures" / "mbm" / "problems"
BLOCKED = "bookshelf_small/0001"  # a sphere on its target at t = 0 that moves off it


def forcelet_on(cora, kin, obstacle, v_obstacle, g, **moving):
    arrays = obstacle_arrays([obstacle])
    arrays.velocity[0] = v_obstacle
    out = np.zeros(8)
    total = obstacle_avoidance(kin.points_world, kin.J_points, kin.dq, cora.segment_radii_m, arrays, g, out,
                               np.full(len(cora.segments), np.inf), ObstaclePairs.new(8, len(cora.segments)),
                               **moving)
    return out, total


def test_along_the_route_a_moving_obstacle_keeps_the_forcelets_reach_and_strength(cora, q_start):
    own = forcelets.ObstacleGains()
    route = RouteGains()
    narrowed = route_obstacle_gains(own, route, 1.0)  # w = 1: the route acts alone
    delta = 0.05  # beyond the route's reach (2 cm), within the forcelet's own (8 cm)
    assert route.obstacle_reach_route < delta < own.b_delta
    obs, _, J_q, d_hat = obstacle_beside(cora, q_start, "sphere", delta)
    dq = np.linalg.pinv(J_q) @ (0.2 * d_hat)  # the hand heads straight at it
    kin = cora.kinematics(q_start, dq)
    side = 0.1 * unit(np.cross(d_hat, [0.0, 0.0, 1.0]))  # the sphere's motion, across the approach
    share = route.obstacle_share_route
    moving = dict(reach_moving_m=own.b_delta, weight_moving=1.0 / share)  # what compose passes at w = 1
    F_static, total_static = forcelet_on(cora, kin, obs, np.zeros(3), narrowed, **moving)
    assert total_static == 0.0 and np.all(F_static == 0.0)  # static clutter: the narrowed reach
    F_own, total_own = forcelet_on(cora, kin, obs, side, own)  # the forcelet off the route
    assert total_own > 1.0
    F_route, total_route = forcelet_on(cora, kin, obs, side, narrowed, **moving)
    np.testing.assert_allclose(share * F_route, F_own, rtol=1e-12, atol=1e-12)  # whole after the share
    F_before, total_before = forcelet_on(cora, kin, obs, side, narrowed)  # without the per-pair choice
    assert total_before == 0.0 and np.all(F_before == 0.0)


def test_off_the_route_the_moving_pair_is_the_forcelets_own_bit_for_bit(cora, q_start):
    g = forcelets.ObstacleGains()
    obs, _, J_q, d_hat = obstacle_beside(cora, q_start, "sphere", 0.03)
    kin = cora.kinematics(q_start, np.linalg.pinv(J_q) @ (0.2 * d_hat))
    v = np.array([0.05, -0.02, 0.0])
    F, total = forcelet_on(cora, kin, obs, v, g)
    F_same, total_same = forcelet_on(cora, kin, obs, v, g, reach_moving_m=-1.0, weight_moving=1.0)
    assert total == total_same and np.array_equal(F, F_same)


@pytest.fixture(scope="module")
def blocked():
    problems = open_problems(FIXTURES)
    scene, exclusion, _ = problem_scene(problems, BLOCKED, True, True)
    assert exclusion is None
    seeds = [goal_configuration(problems.read(BLOCKED)[1], scene.load_robot().joint_names)]
    sphere = Sphere(center=scene.task().target_position.copy(), radius=0.05)  # every goal in it at t = 0
    moving = scene.with_changes(obstacles=(*scene.obstacles, sphere),
                                obstacle_motions=(None,) * len(scene.obstacles) + (Motion(np.array([0.0, 0.1, 0.0])),))
    return scene, moving, seeds


def test_the_route_at_the_start_is_planned_clear_of_what_stands(blocked):
    still, moving, seeds = blocked
    robot = still.load_robot()
    at_rest = plan_route(robot, moving.task(), moving.start, goal_seeds_rad=seeds)
    assert at_rest.failure == NO_GOAL  # the sphere where it is at t = 0 on the goal: the movement had no route
    standing, reference_m = rp.standing_task(moving.task())
    assert len(standing.obstacles) == len(moving.obstacles) - 1 and standing.obstacle_motions == ()
    assert np.all(np.isinf(reference_m[-1])) and np.array_equal(reference_m[:-1],
                                                                [o.center for o in still.obstacles])
    route = plan_route(robot, standing, moving.start, goal_seeds_rad=seeds)
    same = plan_route(robot, still.task(), still.start, goal_seeds_rad=seeds)
    assert route.found and np.array_equal(route.waypoints_rad, same.waypoints_rad)  # the still problem's


def test_the_movement_follows_that_route_and_watches_the_sphere_from_the_start(blocked):
    import scenes

    _, moving, seeds = blocked
    traj = scenes.simulate(moving, goal_seeds_rad=seeds)
    assert traj.route.found, traj.route.failure
    assert traj.replans and traj.replans[0].t_request_s <= 1.0  # watched at once, not after it moved 5 mm
