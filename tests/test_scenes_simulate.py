"""Running a scene (scenes/simulation.py): the default scene is reached; simulate passes the scene's robot,
task, start, gains, switches and time, and its own arguments, to the engine."""

from __future__ import annotations

import numpy as np
import pytest

import forcelets
import scenes


def test_default_scene_is_reached():
    traj = scenes.simulate(scenes.load_bundled("default"))
    v = traj.verdict
    assert v.outcome == "reached", v
    assert v.clamp_events == 0 and v.min_clearance_m > 0
    assert np.array_equal(traj.q[0], scenes.load_bundled("default").start)


def test_simulate_uses_the_scene(monkeypatch):
    scene = scenes.load_bundled("default").with_changes(duration_s=1.0, dt_s=0.02).with_gains(v_des=0.05)
    seen = {}

    def fake_integrate(robot, task, q0, gains, switches, duration_s, dt_s, **kwargs):
        seen.update(robot=robot, task=task, q0=q0, gains=gains, switches=switches, duration_s=duration_s,
                    dt_s=dt_s, **kwargs)
        return "trajectory"

    monkeypatch.setattr(forcelets, "integrate", fake_integrate)
    stop = lambda: False  # noqa: E731
    assert scenes.simulate(scene, should_stop=stop, path="reference") == "trajectory"
    assert seen["robot"].name and seen["robot"].n_joints == 8
    assert seen["q0"] == scene.start and seen["duration_s"] == 1.0 and seen["dt_s"] == 0.02
    assert seen["gains"].reaching.v_des == 0.05 and seen["switches"] == scene.switches
    assert seen["should_stop"] is stop and seen["path"] == "reference" and seen["dq0"] is None
    assert np.array_equal(seen["task"].target_position, scene.target_position)


def test_simulate_passes_should_stop_and_path_through():
    scene = scenes.load_bundled("default").with_changes(duration_s=1.0)
    with pytest.raises(forcelets.Cancelled):
        scenes.simulate(scene, should_stop=lambda: True, chunk_steps=5)
    compiled = scenes.simulate(scene, path="compiled")
    reference = scenes.simulate(scene, path="reference")
    assert len(compiled) == len(reference) == 41
    assert np.allclose(compiled.q, reference.q, atol=1e-9)


def test_simulate_starts_with_the_start_velocity():
    scene = scenes.load_bundled("default").with_changes(duration_s=0.5, start_velocity=[0.0, 0.0, 0.0, 0.0, 0.2,
                                                                                          0.0, 0.0, 0.0])
    traj = scenes.simulate(scene)
    assert traj.dq[0, 4] == 0.2
