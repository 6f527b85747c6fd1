"""Live mode's engine (workbench/live.py), without a browser: its steps are the engine's, an edit
reaches the running movement at the next step, Reset, and the scrolling window."""

import dataclasses
import threading

import numpy as np
import pytest

import scenes
from forcelets.motion import Motion
from workbench.live import LiveEngine, reference_for


@pytest.fixture(scope="module")
def scene():
    return scenes.load_bundled("default")


def test_live_steps_are_the_batch_integration_bit_for_bit(scene):
    batch = scenes.simulate(scene.with_changes(duration_s=3.0))
    e = LiveEngine(scene, window_s=2.0)
    for _ in range(100):
        assert e.step()
    assert np.array_equal(e.kin.q, batch.q[100]) and e.t_s == pytest.approx(2.5)
    window = e.window()
    assert len(window) == 80 and np.array_equal(window.q, batch.q[20:100])  # the last 2 s, oldest first
    assert np.allclose(window.t, batch.t[20:100])


def test_an_edit_reaches_the_next_step_and_the_movement_goes_on_from_where_it_is(scene):
    e = LiveEngine(scene)
    for _ in range(200):
        e.step()
    q_before = e.kin.q.copy()
    moved = scene.with_changes(target_position=(0.55, 0.1, 0.25))
    e.set_scene(moved)
    assert not e.latencies_s and np.array_equal(e.task.target_position, scene.target_position)
    stepper = threading.Thread(target=e.step)  # as live mode does: on a thread of its own, with its own arm
    stepper.start()
    stepper.join()
    assert len(e.latencies_s) == 1 and np.array_equal(e.task.target_position, (0.55, 0.1, 0.25))
    assert np.abs(e.record.q[200] - q_before).max() == 0.0  # not restarted: the state it was in
    for _ in range(1200):
        e.step()
        if e.reached:
            break
    assert e.reached and np.linalg.norm(e.p_tool - (0.55, 0.1, 0.25)) <= 0.01
    e.reset()
    assert e.steps == 0 and e.t_s == 0.0 and np.array_equal(e.kin.q, scene.start)


def test_a_moving_obstacle_moves_on_the_live_clock(scene):
    moving = scene.with_changes(obstacle_motions=(Motion(velocity_m_s=[0.0, 0.2, 0.0]),))
    e = LiveEngine(moving, t_s=1.0)
    e.step()
    assert np.allclose(e.obstacle_centers()[0], np.array(scene.obstacles[0].center) + [0.0, 0.2, 0.0])


def test_the_reference_of_a_dragged_moving_obstacle_moves_by_the_drag(scene):
    center = np.array(scene.obstacles[0].center)
    drop = center + [0.05, -0.1, 0.02]
    # a resting obstacle: the reference is where it is dropped
    assert np.array_equal(reference_for(scene, 0, drop, 2.0), drop)
    # a velocity motion: at t = 2 s it is at centre + 2 v; dropped there, its centre at t = 0 is 2 v behind
    v = np.array([0.0, 0.1, 0.0])
    by_velocity = scene.with_changes(obstacle_motions=(Motion(velocity_m_s=v),))
    assert np.allclose(reference_for(by_velocity, 0, drop, 2.0), drop - 2.0 * v)
    # waypoints: the whole path shifts by (dropped − where the path has it now); after its end too
    rows = [[0.0, *center], [1.0, *(center + [0.0, 0.2, 0.0])]]
    by_waypoints = scene.with_changes(obstacle_motions=(Motion.waypoints(rows),))
    assert np.allclose(reference_for(by_waypoints, 0, drop, 0.5), drop - [0.0, 0.1, 0.0])
    assert np.allclose(reference_for(by_waypoints, 0, drop, 3.0), drop - [0.0, 0.2, 0.0])
    moved = by_waypoints.with_changes(obstacles=(dataclasses.replace(scene.obstacles[0],
                                                 center=reference_for(by_waypoints, 0, drop, 3.0)),))
    assert np.allclose(moved.obstacle_motions[0].points_m[-1], drop)  # it rests where it was dropped


def test_live_a_moving_obstacle_held_by_a_drag_stands_still_and_released_moves_on_from_there(scene):
    v = np.array([0.0, 0.2, 0.0])
    moving = scene.with_changes(obstacle_motions=(Motion(velocity_m_s=v),))
    e = LiveEngine(moving, t_s=1.0)
    e.step()
    held_at = np.array(scene.obstacles[0].center) + [0.1, 0.3, 0.05]
    dragged = e.drag_obstacle(moving, 0, held_at, held=True)
    for _ in range(4):  # held: where the hand is, at rest, for the forcelet and the referee
        e.step()
        assert np.array_equal(e.obstacle_centers()[0], held_at) and not e.task.obstacles.velocity.any()
    t_release = e.t_s
    released = e.drag_obstacle(dragged, 0, held_at, held=False)
    np.testing.assert_allclose(released.obstacles[0].center, held_at - t_release * v)  # the reference moved
    e.step()  # from the drop, on with its own motion
    np.testing.assert_allclose(e.obstacle_centers()[0], held_at, atol=1e-12)
    np.testing.assert_allclose(e.task.obstacles.velocity[0], v)
    for _ in range(4):
        e.step()
    np.testing.assert_allclose(e.obstacle_centers()[0], held_at + 4 * moving.dt_s * v, atol=1e-12)
    assert not e.held


@pytest.fixture(scope="module")
def panda_with_a_goal():
    """The Panda's default scene through one intermediate goal of its own (its switch on by the robot's default)."""
    scene = scenes.load_bundled("default-panda").with_changes(intermediate_goals=((0.45, -0.3, 0.4),))
    assert scene.switches.intermediate_goals
    batch = scenes.simulate(scene)
    assert batch.plan.source == "scene" and len(batch.goal_switch_t) == 1 and batch.verdict.outcome == "reached"
    return scene, batch


def _live_until_reached(e, steps):
    first_reached = None
    for n in range(steps):
        assert e.step()
        if e.reached and first_reached is None:
            first_reached = n
    return first_reached


@pytest.mark.parametrize("source", ["scene", "planned"])
def test_live_on_the_panda_follows_the_intermediate_goals_as_integrate_does(panda_with_a_goal, source):
    """The scene's own goals, or the same goals as the planner's (the scene without goals of its own):
    live mode's states are the movement's to the bit, it switches at the same step, and it judges
    "reached" at the state where the movement ended (then it goes on)."""
    scene, batch = panda_with_a_goal
    if source == "planned":
        e = LiveEngine(scene.with_changes(intermediate_goals=()), planned_goals=batch.goals, window_s=30.0)
    else:
        e = LiveEngine(scene, window_s=30.0)
    last = len(batch) - 1
    assert _live_until_reached(e, last + 2) == last
    window = e.window()
    assert np.array_equal(window.q[:last + 1], batch.q) and np.array_equal(window.scalars[:last + 1], batch.scalars)
    assert e.run.goals.state[1] == round(batch.goal_switch_t[0] / scene.dt_s)
    assert e.reached and e.steps == last + 2  # reaching does not stop live mode


def test_live_started_mid_movement_past_a_switch_goes_on_as_the_movement(panda_with_a_goal):
    """Started from a shown state after the goal was done (goals_done_at), the reaching target is the
    final one and the states are the movement's."""
    from workbench.live import goals_done_at

    scene, batch = panda_with_a_goal
    k = int(round(batch.goal_switch_t[0] / scene.dt_s)) + 5
    assert goals_done_at(batch, k) == 1 and goals_done_at(batch, k - 5) == 0
    e = LiveEngine(scene, batch.q[k], batch.dq[k], float(batch.t[k]), goals_done=goals_done_at(batch, k))
    assert np.array_equal(e.task.target_position, scene.target_position)
    for _ in range(40):
        assert e.step()
    assert np.array_equal(e.window().q, batch.q[k:k + 40]) and e.t_s == pytest.approx(batch.t[k + 40])


def test_live_stops_where_the_movement_diverges(scene):
    """The scene's criteria: with a joint speed limit the movement passes, live mode stops at the
    state the movement was judged diverged at, and stays stopped."""
    import forcelets

    fastest = float(np.abs(scenes.simulate(scene).dq).max())
    criteria = forcelets.Criteria(max_joint_speed_rad_s=0.5 * fastest)
    batch = scenes.simulate(scene, criteria=criteria)
    assert batch.verdict.outcome == "diverged"
    e = LiveEngine(scene, criteria=criteria)
    while e.step():
        assert e.steps <= batch.verdict.steps
    assert e.diverged and e.stopped and not e.contact and e.steps == batch.verdict.steps
    assert np.array_equal(e.record.q[e.steps], batch.q[-1])  # the state judged, recorded
    assert not e.step()
    e.reset()
    assert not e.stopped and e.step()
