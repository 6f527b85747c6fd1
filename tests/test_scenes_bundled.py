"""The bundled scenes (scenes/bundled/): all load; the default scene is the one described (the tool in front,
above the table, the upper arm down, the forearm forward, the obstacle in the tool's straight path), its
start what the posture search prefers."""

from __future__ import annotations

import numpy as np
import pytest

import robots
import scenes


def test_bundled_scenes_all_load():
    names = scenes.bundled_names()
    assert "default" in names
    for name in names:
        assert isinstance(scenes.load_bundled(name), scenes.Scene)
    with pytest.raises(scenes.SceneError, match="no bundled scene 'nope'"):
        scenes.load_bundled("nope")
    with pytest.raises(scenes.SceneError):
        scenes.load_bundled("../bundled/default")


def test_default_scene_is_the_described_one(cora):
    scene = scenes.load_bundled("default")
    assert scene.robot == "cora" and scene.name == "default"
    (obstacle,) = scene.obstacles
    assert isinstance(obstacle, robots.Cylinder)
    assert (obstacle.radius, obstacle.length, obstacle.center[2]) == (0.04, 0.30, 0.15)  # on the table
    assert np.array_equal(obstacle.axis, [0, 0, 1])
    q = np.array(scene.start)
    p, axis = cora.tool_pose(q)
    assert 0.15 <= p[2] <= 0.35 and p[0] > 0.3  # in front, above the table
    assert axis[2] > 0.95  # grasp axis roughly vertical
    margin = np.minimum(q - cora.lower_rad, cora.upper_rad - q)
    assert margin.min() >= 0.4
    points = cora.segment_points(q)
    names = [s.name for s in cora.segments]
    k = names.index("upper_arm_roll_link")
    upper_arm = points[2 * k + 1] - points[2 * k]
    assert upper_arm[2] < -0.5 * np.linalg.norm(upper_arm)  # upper arm down
    k = names.index("forearm_roll_link")
    forearm = points[2 * k + 1] - points[2 * k]
    assert forearm[0] > 0.8 * np.linalg.norm(forearm)  # forearm forward
    assert robots.CollisionReferee(cora, scene.obstacles).check(q).clearance_m > 0.05
    # the obstacle is in the way: the straight path of the tool passes through it (with the hand's radius)
    g = np.array(scene.target_position)
    s = np.clip(np.dot(obstacle.center[:2] - p[:2], (g - p)[:2]) / np.dot((g - p)[:2], (g - p)[:2]), 0, 1)
    assert 0.2 < s < 0.8
    miss = np.linalg.norm(p[:2] + s * (g - p)[:2] - obstacle.center[:2])
    assert miss < obstacle.radius + 0.06


def test_default_start_search_cost_prefers_the_stored_posture(cora):
    from scenes import _default_start
    from scenes.posture_search import posture_cost

    stored = np.array(scenes.load_bundled("default").start)
    tool_m = _default_start.TOOL_M
    assert posture_cost(stored, cora, tool_m) < 0.5
    assert posture_cost(np.zeros(8), cora, tool_m) > 10 * posture_cost(stored, cora, tool_m)
