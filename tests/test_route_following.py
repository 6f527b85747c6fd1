"""The route-following forcelet (forcelets/route_following.py) and the switch: the attractor's advance
gated by the lag; a movement with a route goes through the route's waypoint in joint space (not the
direct way) and the reaching forcelet finishes it; a route off changes nothing; the scene switch and
`workbench run --global-route` on an MBM fixture."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import forcelets
import robots
import scenes
from forcelets.route_following import R_LAG, R_SIGMA, R_SPEED, RouteGains, advance_route, route_arrays

PROBLEMS = Path(__file__).resolve().parent / "fixtures" / "mbm" / "problems"


def test_the_attractor_advances_at_full_speed_without_lag_and_waits_beyond_b_lag():
    g = RouteGains()
    route = route_arrays([[0.0, 0.0], [6.0, 0.0]])
    for _ in range(200):
        advance_route(route, g, 0.025)
    assert route.state[R_SPEED] == pytest.approx(g.v_route, rel=1e-3)
    assert route.state[R_SIGMA] == pytest.approx(200 * 0.025 * g.v_route, rel=0.2)
    route.state[R_LAG] = g.b_lag
    for _ in range(200):
        advance_route(route, g, 0.025)
    assert route.state[R_SPEED] < 1e-3 * g.v_route  # waits for the arm
    sigma = route.state[R_SIGMA]
    route.state[R_LAG] = 0.0
    for _ in range(800):
        advance_route(route, g, 0.025)
    assert route.state[R_SIGMA] == 6.0 > sigma  # stops at the end


def test_a_route_must_be_two_finite_configurations():
    with pytest.raises(ValueError, match="at least two finite configurations"):
        forcelets.Task(target_position=[0.3, 0.0, 0.5], route_rad=[[0.0, 0.1]])
    assert forcelets.Task(target_position=[0.3, 0.0, 0.5]).route_rad.shape == (0, 0)


def test_a_movement_follows_its_route_in_joint_space_and_reaching_finishes_it(panda):
    q0 = panda.start_posture_rad.copy()
    q_goal = q0 + np.array([0.9, 0.3, 0.0, 0.3, 0.0, -0.3, 0.0])
    q_via = 0.5 * (q0 + q_goal) + np.array([0.0, -0.4, 0.6, 0.0, 0.5, 0.0, 0.0])
    target, axis = panda.tool_pose(q_goal)
    task = forcelets.Task(target_position=target, target_axis=axis, route_rad=np.array([q0, q_via, q_goal]))
    traj = forcelets.integrate(panda, task, q0, duration_s=30.0)
    assert traj.verdict.outcome == "reached", traj.verdict
    assert np.min(np.linalg.norm(traj.q - q_via, axis=1)) < 0.25  # it went by the waypoint
    direct = forcelets.integrate(panda, dataclasses.replace(task, route_rad=()), q0, duration_s=30.0)
    assert np.min(np.linalg.norm(direct.q - q_via, axis=1)) > 0.4  # which the direct movement does not
    jerk = np.abs(np.diff(traj.dq, n=2, axis=0)).max() / 0.025**2  # rad/s³: no jump in θ̈ beyond a bound
    assert jerk < 400.0


def test_no_route_is_the_movement_without_one(panda):
    q0 = panda.start_posture_rad.copy()
    target, axis = panda.tool_pose(q0 + 0.3)
    task = forcelets.Task(target_position=target, target_axis=axis)
    a = forcelets.integrate(panda, task, q0, duration_s=5.0)
    b = forcelets.integrate(panda, dataclasses.replace(task, route_rad=np.zeros((0, 7))), q0, duration_s=5.0)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.scalars, b.scalars)


def test_the_switch_is_named_only_when_on_and_read_from_a_scene():
    assert "global_route" not in forcelets.Switches().as_dict()
    assert forcelets.Switches(global_route=True).as_dict()["global_route"] is True
    scene = scenes.load_bundled("default")
    on = scene.with_changes(switches=dataclasses.replace(scene.switches, global_route=True))
    data = on.to_dict()
    assert data["forcelets"]["global_route"] is True
    assert scenes.from_dict(data).switches.global_route


def test_workbench_run_global_route_on_an_mbm_problem(tmp_path, capsys):
    from scenes.moveit import from_moveit
    from workbench.cli import main

    problem = PROBLEMS / "table_pick_panda"
    scene = from_moveit(problem / "scene0031.yaml", problem / "request0031.yaml", robot="panda")
    path = tmp_path / "tp31.yaml"
    scenes.save(scene.with_changes(duration_s=20.0), path)
    code = main(["run", str(path), "--global-route", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code in (0, 1)
    route = out["global_route"]
    assert route["found"] and route["waypoints"] >= 2 and route["compute_ms"] > 0
    assert route["validity_checks"] > route["referee_checks"] > 0


def test_along_the_route_the_obstacle_forcelet_keeps_its_gains_but_a_narrower_reach():
    from forcelets.obstacles import ObstacleGains
    from forcelets.route_following import route_obstacle_gains

    # every gain away from its default, so that one the narrowing forgets (its positional constructor
    # falling back to a default) is caught
    g_obs = ObstacleGains(*(1.37 * value + 0.011 for value in ObstacleGains()))
    g = RouteGains(obstacle_reach_route=0.02)
    alone, handed_over, half = (route_obstacle_gains(g_obs, g, w) for w in (1.0, 0.0, 0.5))
    assert alone.b_delta == pytest.approx(0.02) and handed_over.b_delta == g_obs.b_delta
    assert half.b_delta == pytest.approx(0.5 * (0.02 + g_obs.b_delta))
    for field in ObstacleGains._fields:  # every other gain is the forcelet's own
        if field != "b_delta":
            assert getattr(alone, field) == getattr(g_obs, field), field
    wide = route_obstacle_gains(g_obs, RouteGains(obstacle_reach_route=0.5), 1.0)
    assert wide.b_delta == g_obs.b_delta  # never wider than the forcelet's own


def test_the_limit_offset_is_bounded_by_the_route_ends_margin():
    from forcelets.route_following import limit_offsets

    lower, upper = np.array([-1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0])
    route = route_arrays([[0.0, -1.0, 0.0], [0.0, 0.98, 0.5]])  # starts on joint 2's lower limit
    c = limit_offsets(route, lower, upper, 0.1, RouteGains(limit_offset_rate=1.0))
    assert np.allclose(c, [0.1, 0.02, 0.1])  # the end's margin, not the start's


def _free_space_route_to_a_goal_on_joint_2s_limit(panda, margin_rad):
    q0 = panda.start_posture_rad.copy()
    q_goal = np.array([0.2198, 1.7628 - margin_rad, 0.494, -1.0968, -1.1089, 2.6031, -0.0627])  # MBM box 0002's
    target, axis = panda.tool_pose(q_goal)
    task = forcelets.Task(target_position=target, target_axis=axis, route_rad=np.array([q0, q_goal]))
    return task, q0


def test_a_route_to_a_goal_on_a_joint_limit_is_followed_to_it(panda):
    task, q0 = _free_space_route_to_a_goal_on_joint_2s_limit(panda, 0.002)
    traj = forcelets.integrate(panda, task, q0, duration_s=40.0)
    assert traj.verdict.outcome == "reached", traj.verdict
    assert traj.verdict.clamp_events == 0
    # the forcelet's own offset c (0.1 rad/s) holds the arm centimetres off that goal
    held = forcelets.Gains().replace(limit_offset_rate=1e3)
    off = forcelets.integrate(panda, task, q0, held, duration_s=40.0)
    assert off.verdict.outcome != "reached" and off.verdict.final_distance_m > 0.02, off.verdict


def test_the_obstacle_forcelet_acts_while_the_route_acts_alone(panda):
    q0 = panda.start_posture_rad.copy()
    q_goal = q0 + np.array([0.9, 0.3, 0.0, 0.3, 0.0, -0.3, 0.0])
    target, axis = panda.tool_pose(q_goal)
    ball = robots.Sphere(center=panda.tool_pose(0.5 * (q0 + q_goal))[0], radius=0.02)  # on the route's way
    task = forcelets.Task(target_position=target, target_axis=axis, obstacles=(ball,), route_rad=np.array([q0, q_goal]))
    on = forcelets.integrate(panda, task, q0, duration_s=20.0)
    off = forcelets.integrate(panda, task, q0, switches=forcelets.Switches(obstacles=False), duration_s=20.0)
    rows = min(len(on), len(off))
    differ = np.flatnonzero(np.any(on.q[:rows] != off.q[:rows], axis=1))
    assert differ.size, "the obstacle forcelet changed nothing"
    # it acted while the route was far from its end (the route acts alone there: w = 1)
    assert np.linalg.norm(off.q[differ[0]] - q_goal) > 0.3
