"""A scene (scenes/scene.py): the keys of a scene file read into a Scene with their defaults, its gain
overrides, equality, hashing and pickling; and its robot, cached per thread (scenes/robot_cache.py)."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
from scene_mappings import BASE, scene_dict

import forcelets
import robots
import scenes


def test_minimal_scene_takes_the_defaults():
    scene = scenes.from_dict(BASE)
    assert scene.robot == "cora"
    assert scene.start == (0.0,) * 8
    assert scene.target_position == (0.6, 0.0, 0.2)
    assert scene.obstacles == ()
    assert scene.switches == forcelets.Switches()
    assert dict(scene.gain_overrides) == {}
    assert scene.gains() == forcelets.Gains()
    assert (scene.duration_s, scene.dt_s) == (60.0, 0.025)
    assert scene.start_velocity is None


def test_every_key_is_read():
    data = scene_dict(
        name="demo", description="all keys", start_velocity=[0.1] * 8,
        obstacles=[{"shape": "cylinder", "center": [0.5, 0, 0.25], "axis": [0, 0, 2], "radius": 0.04, "length": 0.3},
                   {"shape": "sphere", "center": [0.4, 0.2, 0.3], "radius": 0.05},
                   {"shape": "box", "center": [0.3, -0.3, 0.1], "size": [0.1, 0.2, 0.3]}],
        forcelets={"reaching": True, "orientation": False, "coupling": False, "obstacles": True,
                   "damping": "permanent", "joint_limits": "clip"},
        gains={"alpha_phi": 5, "v_des": 0.2}, duration=20, dt=0.01)
    scene = scenes.from_dict(data)
    cyl, sph, box = scene.obstacles
    assert isinstance(cyl, robots.Cylinder) and isinstance(sph, robots.Sphere) and isinstance(box, robots.Box)
    assert np.allclose(cyl.axis, [0, 0, 1]) and cyl.radius == 0.04 and cyl.length == 0.3
    assert np.array_equal(box.axis, [0, 0, 1]) and np.array_equal(box.size, [0.1, 0.2, 0.3])
    assert scene.switches == forcelets.Switches(orientation=False, coupling=False, damping="permanent",
                                                joint_limits="clip")
    assert dict(scene.gain_overrides) == {"alpha_phi": 5.0, "v_des": 0.2}
    gains = scene.gains()
    assert gains.reaching.alpha_phi == 5.0 and gains.reaching.v_des == 0.2
    assert gains.reaching.alpha_v == forcelets.Gains().reaching.alpha_v
    assert (scene.duration_s, scene.dt_s, scene.name, scene.description) == (20.0, 0.01, "demo", "all keys")
    assert scene.start_velocity == (0.1,) * 8
    task = scene.task()
    assert isinstance(task, forcelets.Task)
    assert np.array_equal(task.target_position, [0.6, 0.0, 0.2]) and len(task.obstacles) == 3


def test_empty_sections_are_empty():
    scene = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n"
                         "obstacles:\nforcelets:\ngains:\n")
    assert scene.obstacles == () and dict(scene.gain_overrides) == {} and scene.switches == forcelets.Switches()


def test_gain_overrides_hold_only_what_was_given_and_are_read_only():
    scene = scenes.from_dict(scene_dict(gains={"alpha_phi": 5}))
    assert dict(scene.gain_overrides) == {"alpha_phi": 5.0}
    with pytest.raises(TypeError):
        scene.gain_overrides["v_des"] = 1.0  # type: ignore[index]
    more = scene.with_gains(v_des=0.3)
    assert dict(more.gain_overrides) == {"alpha_phi": 5.0, "v_des": 0.3}
    assert dict(more.with_gains(alpha_phi=None).gain_overrides) == {"v_des": 0.3}
    assert scenes.dumps(more).count("v_des") == 1 and "alpha_v" not in scenes.dumps(more)


def test_scene_and_error_pickle():
    scene = scenes.load_bundled("default").with_gains(v_des=0.2)
    again = pickle.loads(pickle.dumps(scene))
    assert again == scene and dict(again.gain_overrides) == {"v_des": 0.2}
    err = pickle.loads(pickle.dumps(scenes.SceneError("must be positive", "dt", "a.yaml")))
    assert (err.key, err.problem, err.source, str(err)) == ("dt", "must be positive", "a.yaml",
                                                            "a.yaml: dt: must be positive")


def test_equality_and_hash_follow_the_content():
    a = scenes.load_bundled("default")
    b = scenes.loads(scenes.dumps(a))
    assert a == b and hash(a) == hash(b)
    c = a.with_changes(dt_s=0.02)
    assert c != a


def test_equality_and_hash_load_no_robot(monkeypatch):
    """Scenes compare and hash by value: with the robot cache emptied and robots.load failing they still do,
    and differ where their data do (a switch of a robot with defaults too: the Panda's intermediate goals)."""
    from collections import OrderedDict

    from scenes import robot_cache

    a = scenes.load_bundled("default")
    b, c = scenes.loads(scenes.dumps(a)), a.with_changes(dt_s=0.02)
    panda = scenes.load_bundled("default-panda")
    assert panda.switches.intermediate_goals  # the Panda's default
    goals_off = panda.with_changes(switches=dataclasses.replace(panda.switches, intermediate_goals=False))
    goals_on = panda.with_changes(switches={"intermediate_goals": True})

    def no_loading(ref):
        raise AssertionError(f"robots.load({ref!r}) called")

    monkeypatch.setattr(robot_cache, "_robot_cache", OrderedDict())
    monkeypatch.setattr(robots, "load", no_loading)
    with pytest.raises(AssertionError, match="called"):  # nothing cached: any use of the robot would load it
        a.load_robot()
    assert a == b and hash(a) == hash(b) and a != c
    assert panda == goals_on and hash(panda) == hash(goals_on) and panda != goals_off and panda != a
    assert len({a, b, c, panda, goals_on, goals_off}) == 4
    assert {a: 1}[b] == 1


def test_robots_are_cached_per_thread():
    import threading

    scene = scenes.load_bundled("default")
    assert scene.load_robot() is scene.load_robot()
    other = []
    t = threading.Thread(target=lambda: other.append(scene.load_robot()))
    t.start()
    t.join()
    assert other[0] is not scene.load_robot()
    assert scenes.load_robot(scene.robot_ref) is scene.load_robot()  # the public name of the same cache
