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
