"""Replanning the global route (forcelets/planning/replan.py, replan_run.py): a sphere whose motion carries it
onto the Panda's route mid-movement raises a request from the arm's state, a route is planned around it
and adopted, and the movement reaches without a contact, where the same scene with replanning off does
not; two runs give the same record; an obstacle that never comes near the route, or nothing moving,
changes nothing bit for bit; a failed replan keeps the old route and says so."""

from __future__ import annotations

import dataclasses
import functools
import time

import numpy as np
import pytest

import robots
import scenes
from forcelets.motion import Motion
from forcelets.planning import replan as rp
from forcelets.planning.route import NO_ROUTE_CHECKS, follow_route, plan_route
from forcelets.route_following import R_SEGMENT, R_SIGMA, R_SPEED
from robots.distance import obstacle_arrays

ASIDE_M = np.array([0.0, 0.4, 0.0])  # where the sphere waits, beside it
PARK_T_S = 8.0  # the sphere parks where the tool is this long into the movement with nothing in the way


@functools.cache
def park_point_m() -> np.ndarray:
    """The tool's point PARK_T_S into the Panda's default task with the route on and no obstacle: on the
    route's way, whatever route the planner finds."""
    base = scenes.load_bundled("default-panda")
    still = scenes.simulate(base.with_changes(
        obstacles=(), obstacle_motions=(), switches=dataclasses.replace(base.switches, global_route=True)))
    assert still.verdict.time_s > PARK_T_S + 2.0, still.verdict  # the tool meets the sphere well before the end
    return still.p_tool[int(round(PARK_T_S / 0.025))].copy()


def crossing_scene(park_m=None, radius_m: float = 0.06, obstacle_share_route: float | None = None) -> scenes.Scene:
    """The Panda's default task with the route on and no cylinder; a sphere waits 0.4 m to the side for
    1 s, then moves onto the route by t = 4 s and rests there. The route-following gains are the
    engine's, unless ``obstacle_share_route`` is given (1: the obstacle forcelet whole along the route)."""
    base = scenes.load_bundled("default-panda")
    park_m = park_point_m() if park_m is None else park_m
    start = np.asarray(park_m) + ASIDE_M
    motion = Motion.waypoints([[0.0, *start], [1.0, *start], [4.0, *park_m]])
    return base.with_changes(
        obstacles=(robots.Sphere(center=start, radius=radius_m),),
        obstacle_motions=(motion,),
        switches=dataclasses.replace(base.switches, global_route=True),
    ).with_gains(obstacle_share_route=obstacle_share_route)


@pytest.fixture(scope="module")
def replanned():
    return scenes.simulate(crossing_scene())


def test_a_sphere_moving_onto_the_route_is_replanned_around_and_the_movement_reaches(replanned):
    traj = replanned
    params = rp.ReplanParams()
    assert traj.verdict.outcome == "reached", traj.verdict
    assert traj.verdict.min_clearance_m > 0.0
    assert traj.replans and traj.replans[0].adopted, rp.describe_replans(traj.replans)
    dt = float(traj.t[1] - traj.t[0])
    for r in traj.replans:
        # from the start (the route at the start is planned clear of what stands: the sphere waits on it,
        # watched at once) and while it comes (it starts at 1 s, rests at 4 s)
        assert 0.0 < r.t_request_s < 4.0 + 1.0
        row = int(round(r.t_request_s / dt))
        assert np.array_equal(r.q_start_rad, traj.q[row])  # planned from the arm's state at the request
        if r.adopted:
            assert r.t_done_s == pytest.approx(r.t_request_s + params.latency_s, abs=params.check_steps * dt)
            assert np.array_equal(r.route.waypoints_rad[0], r.q_start_rad)
            assert any(np.allclose(r.route.waypoints_rad[-1], g) for g in traj.route.goals_rad)  # the same goals
    last = traj.replans[-1]
    assert rp.route_at(traj, 0.0) is traj.route and rp.route_at(traj, traj.t[-1]) is last.route
    assert "adopted" in rp.describe_replans(traj.replans)


def test_with_the_obstacle_forcelet_whole_along_the_route_it_reaches_too():
    traj = scenes.simulate(crossing_scene(obstacle_share_route=1.0))
    assert traj.verdict.outcome == "reached" and traj.verdict.min_clearance_m > 0.0, traj.verdict
    assert any(r.adopted for r in traj.replans)


def test_without_replanning_the_same_scene_fails(replanned):
    traj = scenes.simulate(crossing_scene(), replan=rp.ReplanParams(enabled=False))
    assert traj.verdict.outcome != "reached", traj.verdict
    assert traj.replans == ()
    scene = crossing_scene()
    robot = scene.load_robot()
    # off: the route at the start planned with the sphere where it waits; on: clear of what stands
    assert np.array_equal(traj.route.waypoints_rad, plan_route(robot, scene.task(), scene.start).waypoints_rad)
    standing, _ = rp.standing_task(scene.task())
    assert np.array_equal(replanned.route.waypoints_rad, plan_route(robot, standing, scene.start).waypoints_rad)


def test_two_runs_give_the_same_record(replanned):
    again = scenes.simulate(crossing_scene())
    assert np.array_equal(again.q, replanned.q) and np.array_equal(again.scalars, replanned.scalars)
    assert [(r.t_request_s, r.t_done_s, r.outcome, r.reason) for r in again.replans] == [
        (r.t_request_s, r.t_done_s, r.outcome, r.reason) for r in replanned.replans
    ]
    for a, b in zip(again.replans, replanned.replans):
        assert np.array_equal(a.route.waypoints_rad, b.route.waypoints_rad)


def test_a_sphere_that_never_comes_near_the_route_changes_nothing():
    far = crossing_scene(park_m=park_point_m() + np.array([0.0, 0.9, 0.3]))
    watched = scenes.simulate(far)
    plain = scenes.simulate(far, replan=rp.ReplanParams(enabled=False))
    assert watched.replans == ()
    assert np.array_equal(watched.q, plain.q) and np.array_equal(watched.scalars, plain.scalars)
    assert watched.verdict == plain.verdict


def test_with_nothing_moving_the_route_is_followed_as_planned():
    scene = crossing_scene()
    still = scene.with_changes(obstacle_motions=(None,))
    robot = still.load_robot()
    traj = scenes.simulate(still)
    direct = follow_route(robot, still.task(), still.start, still.gains(), still.switches,
                          duration_s=still.duration_s, dt_s=still.dt_s)
    assert np.array_equal(traj.q, direct.q) and traj.replans == ()


def test_a_failed_replan_keeps_the_old_route_and_says_so():
    traj = scenes.simulate(crossing_scene(), replan=rp.ReplanParams(route_checks=1, max_replans=2))
    assert len(traj.replans) == 2
    for r in traj.replans:
        assert not r.adopted and r.outcome == NO_ROUTE_CHECKS
    assert rp.route_at(traj, traj.t[-1]) is traj.route
    line = rp.describe_replans(traj.replans)
    assert "2 (0 adopted)" in line and "old route kept" in line


def test_the_watch_measures_only_what_moved_and_only_ahead(panda):
    q0 = panda.start_posture_rad.copy()
    waypoints = np.array([q0, q0 + np.array([0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])])
    tool_end, _ = panda.tool_pose(waypoints[-1])
    sphere = robots.Sphere(center=tool_end + np.array([0.0, 0.0, 0.3]), radius=0.05)
    watch = rp.RouteWatch(panda, waypoints, [sphere.center], 0.05)
    obstacles = obstacle_arrays((sphere,))
    assert watch.nearest(obstacles, 0.005, 0.0, 1.0)[1] == -1  # where it was planned with: not watched
    moved = obstacle_arrays((dataclasses.replace(sphere, center=tool_end),))
    clearance, index, arc = watch.nearest(moved, 0.005, 0.0, 1.0)
    assert index == 0 and clearance < 0.0 and arc > 0.5  # the hand in it near the route's end
    assert watch.nearest(moved, 0.005, 0.0, -1.0)[1] == -1  # beyond the cutoff: nothing
    start_end = obstacle_arrays((dataclasses.replace(sphere, center=panda.tool_pose(q0)[0]),))
    assert watch.nearest(start_end, 0.005, 0.0, 1.0)[2] < 0.3  # the hand in it near the route's start
    assert watch.nearest(start_end, 0.005, 0.8, 1.0)[2] >= 0.75  # only what is ahead of σ


def test_a_new_route_is_anchored_at_the_arms_nearest_point():
    waypoints = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    arrays = rp.reanchored(waypoints, np.array([1.2, 0.5]), 0.2)
    assert arrays.state[R_SIGMA] == pytest.approx(1.5) and arrays.state[R_SEGMENT] == 1
    assert arrays.state[R_SPEED] == 0.2
    assert rp.reanchored(waypoints, np.array([-1.0, 0.3]), -1.0).state[R_SIGMA] == 0.0


def test_bad_replan_parameters_are_named():
    with pytest.raises(ValueError, match="margin_m"):
        rp.ReplanParams(margin_m=-0.1).checked()
    with pytest.raises(ValueError, match="check_steps"):
        rp.ReplanParams(check_steps=0).checked()
    with pytest.raises(ValueError, match="latency_s"):
        rp.ReplanParams(latency_s=float("nan")).checked()


def test_live_mode_replans_a_dragged_obstacle_in_the_background_and_never_waits(replanned):
    from workbench.live import LiveEngine

    # the sphere at rest beside the route; the obstacle forcelet whole along it: the arm dodges while the thread plans
    scene = crossing_scene(obstacle_share_route=1.0).with_changes(obstacle_motions=(None,))
    engine = LiveEngine(scene, route=replanned.route)
    live_route = engine.live_route
    assert live_route is not None and engine.run.task.route is not None
    for _ in range(16):
        assert engine.step()
    assert live_route.replanner.requests == 0  # nothing moved
    engine.drag_obstacle(scene, 0, park_point_m(), held=False)  # dropped onto the route
    steps_while_planning = 0
    deadline = time.monotonic() + 60.0
    while live_route.version == 0 and time.monotonic() < deadline:
        assert engine.step(), engine.contact
        time.sleep(scene.dt_s)  # in real time, as live mode steps
        steps_while_planning += live_route.replanner.pending is not None
    engine.close()
    assert live_route.version == 1, live_route.describe()
    assert steps_while_planning > 0  # the movement went on while the thread planned
    adopted = live_route.replanner.replans[-1]
    assert adopted.adopted and adopted.t_done_s >= adopted.t_request_s
    assert np.array_equal(engine.run.task.route.waypoints_rad, adopted.route.waypoints_rad)
    assert "1 adopted" in live_route.describe()


def test_the_workbench_lists_the_replans_and_draws_the_route_followed_at_the_playhead():
    from workbench.app import App

    app = App(scene=crossing_scene(), port=0, light=True, autoplay=False)
    try:
        assert app.wait_results(1, 120.0), "no first result"
        traj = app.shown.traj
        assert traj.replans and "replans: " in app.controls.verdict_md.content
        app.playback.seek(0.0)
        assert app.stage.route_drawn is traj.route and app.stage.route_line.visible
        app.playback.seek(float(traj.t[-1]))
        assert app.stage.route_drawn is rp.route_at(traj, float(traj.t[-1])) is traj.replans[-1].route
    finally:
        app.close()
