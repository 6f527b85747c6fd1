"""Live mode's engine (workbench/live.py), without a browser: its steps are the engine's, an edit
reaches the running movement at the next step, Reset, and the scrolling window."""

import numpy as np
import pytest

import scenes
from forcelets.motion import Motion
from workbench.live import LiveEngine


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
    e.step()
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
