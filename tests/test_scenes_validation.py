"""Validating a scene (scenes/validate.py's checks, applied by scenes/scene.py): every bad value, in a file
or in a change, raises SceneError naming the file's key path and the problem."""

from __future__ import annotations

import numpy as np
import pytest
from scene_mappings import BASE, scene_dict

import scenes


def error_of(data, **kwargs) -> scenes.SceneError:
    with pytest.raises(scenes.SceneError) as info:
        scenes.from_dict(data, **kwargs)
    return info.value


VALIDATION_CASES = [
    # (change to the base mapping, the key path the message must name, a fragment of the problem)
    (lambda d: d.pop("robot"), "robot", "required key missing"),
    (lambda d: d.pop("start"), "start", "required key missing"),
    (lambda d: d.pop("target"), "target", "required key missing"),
    (lambda d: d["target"].pop("position"), "target.position", "required key missing"),
    (lambda d: d.update(colour="red"), "colour", "unknown key"),
    (lambda d: d.update(gain={"v_des": 1}), "gain", "did you mean 'gains'?"),
    (lambda d: d["target"].update(pos=[0, 0, 0]), "target.pos", "unknown key"),
    (lambda d: d.update(forcelets={"damp": "off"}), "forcelets.damp", "did you mean 'damping'?"),
    (lambda d: d.update(obstacles=[{"shape": "sphere", "center": [1, 0, 0], "radius": 0.1, "length": 1}]),
     "obstacles[0].length", "unknown key"),
    (lambda d: d.update(obstacles=[{"shape": "sphere", "center": [1, 0, 0]}]), "obstacles[0].radius",
     "required key missing"),
    (lambda d: d.update(obstacles=[{"center": [1, 0, 0], "radius": 0.1}]), "obstacles[0].shape",
     "required key missing"),
    (lambda d: d.update(obstacles=[{"shape": "cone", "center": [1, 0, 0]}]), "obstacles[0].shape",
     "must be one of cylinder, sphere, box"),
    (lambda d: d.update(obstacles=["sphere"]), "obstacles[0]", "must be a mapping"),
    (lambda d: d.update(robot="hal9000"), "robot", "unknown robot 'hal9000'"),
    (lambda d: d.update(robot=7), "robot", "must be a robot name or a URDF path"),
    (lambda d: d.update(start=[0.0] * 7), "start", "must be a list of 8 joint angles"),
    (lambda d: d.update(start="zeros"), "start", "must be a list"),
    (lambda d: d["start"].__setitem__(4, 1.7), "start[4]", "outside the limits of joint 'elbow'"),
    (lambda d: d["start"].__setitem__(0, True), "start[0]", "must be a number, got true"),
    (lambda d: d["start"].__setitem__(1, float("nan")), "start[1]", "must be a finite number, got nan"),
    (lambda d: d["target"].update(position=[0.6, 0.0]), "target.position", "must be a list of 3 numbers"),
    (lambda d: d["target"].update(position=[0.6, "0", 0.2]), "target.position[1]", "must be a number"),
    (lambda d: d["target"].update(position=[0.6, float("inf"), 0.2]), "target.position[1]", "finite"),
    (lambda d: d["target"].update(position=[1e308, 0, 0.2]), "target.position[0]", "must be within"),
    (lambda d: d["target"].update(axis=[0, 0, 0]), "target.axis", "non-zero"),
    (lambda d: d.update(obstacles=[{"shape": "cylinder", "center": [1, 0, 0], "axis": [0, 0, 0], "radius": 0.1,
                                     "length": 1}]), "obstacles[0].axis", "non-zero"),
    (lambda d: d.update(obstacles=[{"shape": "sphere", "center": [1, 0, 0], "radius": 0.1},
                                   {"shape": "cylinder", "center": [1, 0, 0], "radius": -0.1, "length": 1}]),
     "obstacles[1].radius", "must be a positive number, got -0.1"),
    (lambda d: d.update(obstacles=[{"shape": "cylinder", "center": [1, 0, 0], "radius": 0.1, "length": 0}]),
     "obstacles[0].length", "must be a positive number, got 0"),
    (lambda d: d.update(obstacles=[{"shape": "box", "center": [1, 0, 0], "size": [0.1, -1, 0.1]}]),
     "obstacles[0].size[1]", "must be a positive number"),
    (lambda d: d.update(obstacles=[{"shape": "sphere", "center": [1, 0, 0], "radius": 1e9}]),
     "obstacles[0].radius", "must be at most"),
    (lambda d: d.update(obstacles=[{"shape": "sphere", "center": [1, 0, False], "radius": 0.1}]),
     "obstacles[0].center[2]", "must be a number, got false"),
    (lambda d: d.update(obstacles={"shape": "sphere"}), "obstacles", "must be a list of obstacles"),
    (lambda d: d.update(forcelets={"reaching": 1}), "forcelets.reaching", "must be true or false, got 1"),
    (lambda d: d.update(forcelets={"damping": "sometimes"}), "forcelets.damping",
     "must be one of off, state, permanent"),
    (lambda d: d.update(forcelets={"joint_limits": "soft"}), "forcelets.joint_limits",
     "must be one of clip, simple, combined"),
    (lambda d: d.update(forcelets=[]), "forcelets", "must be a mapping"),
    (lambda d: d.update(gains={"alpha_ph": 1.0}), "gains.alpha_ph", "did you mean 'alpha_phi'?"),
    (lambda d: d.update(gains={"v_des": True}), "gains.v_des", "must be a number, got true"),
    (lambda d: d.update(gains={"v_des": float("nan")}), "gains.v_des", "finite"),
    (lambda d: d.update(dt=0), "dt", "must be a positive number, got 0"),
    (lambda d: d.update(dt=-0.01), "dt", "must be a positive number"),
    (lambda d: d.update(dt=2.0, duration=1.0), "dt", "must not exceed the duration"),
    (lambda d: d.update(dt=1e-7), "dt", "steps"),
    (lambda d: d.update(duration=3601), "duration", "must be at most 3600 s"),
    (lambda d: d.update(duration=0), "duration", "must be a positive number"),
    (lambda d: d.update(duration="long"), "duration", "must be a number"),
    (lambda d: d.update(start_velocity=[0.0] * 3), "start_velocity", "8 joint rates"),
    (lambda d: d.update(name=3), "name", "must be a string"),
    (lambda d: d.update(description=None), "description", "must be a string, got null"),
]


@pytest.mark.parametrize("change,key,fragment", VALIDATION_CASES,
                         ids=[f"{i}-{c[1]}" for i, c in enumerate(VALIDATION_CASES)])
def test_validation_names_the_key(change, key, fragment):
    data = scene_dict()
    change(data)
    err = error_of(data)
    assert err.key == key
    assert str(err).startswith(f"{key}: ")
    assert fragment in str(err)


def test_the_whole_file_must_be_a_mapping():
    assert "empty" in str(error_of(None))
    assert "must be a mapping" in str(error_of([BASE]))


def test_keys_must_be_strings():
    data = scene_dict()
    data[1] = "x"
    assert "keys must be strings" in str(error_of(data))


def test_the_limits_message_names_joint_and_limits(cora):
    data = scene_dict()
    data["start"][2] = -2.0
    err = error_of(data)
    assert cora.joint_names[2] in str(err) and "-1.5708" in str(err)


def test_unknown_robot_wraps_robot_error():
    err = error_of(scene_dict(robot="nosuch.urdf"))
    assert err.key == "robot" and "robot file not found" in str(err)
    assert isinstance(err, ValueError)


def test_changes_are_validated_too():
    scene = scenes.from_dict(BASE)
    with pytest.raises(scenes.SceneError, match=r"^dt: "):
        scene.with_changes(dt_s=-1.0)
    with pytest.raises(scenes.SceneError, match=r"^obstacles\[0\]\.radius: "):
        scene.with_changes(obstacles=[{"shape": "sphere", "center": [0, 0, 0], "radius": -1}])
    with pytest.raises(scenes.SceneError, match=r"^gains\.nope: unknown gain"):
        scene.with_gains(nope=1.0)
    moved = scene.with_changes(target_position=np.array([0.5, 0.1, 0.3]))
    assert moved.target_position == (0.5, 0.1, 0.3) and scene.target_position == (0.6, 0.0, 0.2)
