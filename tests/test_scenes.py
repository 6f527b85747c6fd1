"""Scenes: the file format, validation, round trips, atomic saves, the default scene, simulate."""

from __future__ import annotations

import ast
import copy
import dataclasses
import json
import math
import os
import pickle
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import forcelets
import robots
import scenes
from scenes import io as scene_io

BASE = {
    "robot": "cora",
    "start": [0.0] * 8,
    "target": {"position": [0.6, 0.0, 0.2], "axis": [0, 0, 1]},
}


def scene_dict(**changes) -> dict:
    data = copy.deepcopy(BASE)
    data.update(changes)
    return data


def error_of(data, **kwargs) -> scenes.SceneError:
    with pytest.raises(scenes.SceneError) as info:
        scenes.from_dict(data, **kwargs)
    return info.value


# ---------------------------------------------------------------------------- the format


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


def test_yaml_12_numbers_and_words():
    """1e-3 is a number (PyYAML alone reads a string); off is the damping mode, not false."""
    scene = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [6e-1, 0, 2E-1]}\n"
                         "forcelets: {damping: off}\ndt: 1e-2\n")
    assert scene.dt_s == 0.01 and scene.target_position == (0.6, 0.0, 0.2)
    assert scene.switches.damping == "off"
    with pytest.raises(scenes.SceneError, match=r"forcelets\.reaching: must be true or false"):
        scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n"
                     "forcelets: {reaching: yes}\n")


def test_empty_sections_are_empty():
    scene = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n"
                         "obstacles:\nforcelets:\ngains:\n")
    assert scene.obstacles == () and dict(scene.gain_overrides) == {} and scene.switches == forcelets.Switches()


def test_yaml_anchors_are_fine_in_moderation():
    scene = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\n"
                         "target: {position: [0.6, 0, 0.2], axis: &up [0, 0, 1]}\n"
                         "obstacles:\n- {shape: cylinder, center: [0.5, 0, 0.15], axis: *up, radius: 0.04, length: 0.3}\n")
    assert np.array_equal(scene.obstacles[0].axis, [0, 0, 1])
    merged = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n"
                          "obstacles:\n- &s {shape: sphere, center: [0.5, 0, 0.2], radius: 0.05}\n"
                          "- {<<: *s, radius: 0.07}\n")  # a merge key, overridden: not a duplicate
    assert [o.radius for o in merged.obstacles] == [0.05, 0.07]


# ---------------------------------------------------------------------------- validation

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


# ---------------------------------------------------------------------------- YAML safety


def test_broken_yaml_gives_the_line():
    with pytest.raises(scenes.SceneError, match=r"invalid YAML at line 3"):
        scenes.loads("robot: cora\nstart: [0, 0\ntarget: {position: [0.6, 0, 0.2]}\n")


def test_broken_json_gives_the_line():
    with pytest.raises(scenes.SceneError, match=r"invalid JSON at line 2"):
        scenes.loads('{"robot": "cora",\n "start": [0,]}', "json")


def test_duplicate_keys_are_refused():
    with pytest.raises(scenes.SceneError, match=r"duplicate key 'robot'"):
        scenes.loads("robot: cora\nrobot: pr2\n")
    with pytest.raises(scenes.SceneError, match=r"duplicate key 'robot'"):
        scenes.loads('{"robot": "cora", "robot": "pr2"}', "json")


def test_python_tags_are_refused(tmp_path):
    marker = tmp_path / "pwned"
    with pytest.raises(scenes.SceneError, match="could not determine a constructor"):
        scenes.loads(f"robot: !!python/object/apply:os.system ['touch {marker}']\n")
    assert not marker.exists()


def test_alias_bomb_is_refused_fast():
    levels = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for k in range(1, 12):
        prev, cur = chr(ord("a") + k - 1), chr(ord("a") + k)
        levels.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    text = "\n".join(levels) + "\n"
    t0 = time.perf_counter()
    with pytest.raises(scenes.SceneError, match="alias bomb"):
        scenes.loads(text)
    assert time.perf_counter() - t0 < 1.0


def test_recursive_alias_is_refused():
    with pytest.raises(scenes.SceneError, match="recursive alias"):
        scenes.loads("robot: cora\nstart: &s [0, *s]\n")


def test_deep_nesting_is_refused():
    with pytest.raises(scenes.SceneError, match="nested too deeply|invalid JSON"):
        scenes.loads("[" * 100_000 + "]" * 100_000, "json")
    with pytest.raises(scenes.SceneError):
        scenes.loads("a: " + "[" * 20_000 + "]" * 20_000)


def test_large_files_are_refused_before_parsing(tmp_path, monkeypatch):
    path = tmp_path / "big.yaml"
    path.write_text("robot: cora\n" + "#" * (scenes.MAX_FILE_BYTES + 10) + "\n")

    def no_parsing(*args, **kwargs):
        raise AssertionError("the parser was called")

    monkeypatch.setattr(yaml, "load", no_parsing)
    with pytest.raises(scenes.SceneError, match=f"larger than {scenes.MAX_FILE_BYTES} bytes") as info:
        scenes.load(path)
    assert str(info.value).startswith(str(path))
    with pytest.raises(scenes.SceneError, match="larger than"):
        scenes.loads("#" * (scenes.MAX_FILE_BYTES + 1))


def test_missing_file_and_folder_are_scene_errors(tmp_path):
    with pytest.raises(scenes.SceneError, match="no such scene file"):
        scenes.load(tmp_path / "nope.yaml")
    with pytest.raises(scenes.SceneError, match="is a folder"):
        scenes.load(tmp_path)


def test_bytes_with_bom_are_read_and_bad_bytes_are_refused():
    text = "robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n"
    assert scenes.loads(("\ufeff" + text).encode()).robot == "cora"
    with pytest.raises(scenes.SceneError, match="not UTF-8"):
        scenes.loads(b"robot: \xff\xfe")


# ---------------------------------------------------------------------------- round trips

vectors = lambda n, lo, hi: st.lists(st.floats(lo, hi, allow_nan=False), min_size=n, max_size=n)  # noqa: E731
texts = st.text(st.characters(blacklist_categories=("Cs",)), max_size=40)


@st.composite
def random_scenes(draw) -> scenes.Scene:
    nonzero = vectors(3, -5.0, 5.0).filter(lambda v: math.sqrt(sum(x * x for x in v)) > 1e-3)
    positive = st.floats(1e-6, 10.0)
    obstacles = []
    for _ in range(draw(st.integers(0, 3))):
        shape = draw(st.sampled_from(["cylinder", "sphere", "box"]))
        center = draw(vectors(3, -99.0, 99.0))
        if shape == "cylinder":
            obstacles.append({"shape": shape, "center": center, "axis": draw(nonzero), "radius": draw(positive),
                              "length": draw(positive)})
        elif shape == "sphere":
            obstacles.append({"shape": shape, "center": center, "radius": draw(positive)})
        else:
            obstacles.append({"shape": shape, "center": center, "size": draw(st.lists(positive, min_size=3,
                                                                                          max_size=3)),
                              "axis": draw(nonzero)})
    names = sorted(forcelets.Gains.names())
    gains = draw(st.dictionaries(st.sampled_from(names), st.floats(-1e3, 1e3, allow_nan=False), max_size=5))
    duration = draw(st.floats(0.1, 3600.0))
    data = {
        "name": draw(texts), "description": draw(texts), "robot": "cora",
        "start": draw(vectors(8, -1.5, 1.5)),
        "target": {"position": draw(vectors(3, -99.0, 99.0)), "axis": draw(nonzero)},
        "obstacles": obstacles,
        "forcelets": {"reaching": draw(st.booleans()), "coupling": draw(st.booleans()),
                      "damping": draw(st.sampled_from(list(forcelets.DAMPING_MODES))),
                      "joint_limits": draw(st.sampled_from(list(forcelets.LIMIT_MODES)))},
        "gains": gains, "duration": duration,
        "dt": draw(st.floats(max(1.001 * duration / scenes.MAX_STEPS, 1e-4), duration)),
    }
    if draw(st.booleans()):
        data["start_velocity"] = draw(vectors(8, -3.0, 3.0))
    return scenes.from_dict(data)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene=random_scenes(), fmt=st.sampled_from(["yaml", "json"]))
def test_text_round_trip_is_exact(scene, fmt):
    text = scenes.dumps(scene, fmt)
    again = scenes.loads(text, fmt)
    assert again == scene
    assert again.to_dict() == scene.to_dict()
    # floats bit for bit (== would let -0.0 and 0.0 pass)
    assert json.dumps(again.to_dict(), sort_keys=True) == json.dumps(scene.to_dict(), sort_keys=True)
    assert scenes.dumps(again, fmt) == text
    assert dict(again.gain_overrides) == dict(scene.gain_overrides)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_file_round_trip(tmp_path, suffix, rng):
    data = scene_dict(
        name="round trip", obstacles=[
            {"shape": "cylinder", "center": rng.uniform(-1, 1, 3).tolist(), "axis": rng.normal(size=3).tolist(),
             "radius": float(rng.uniform(0.01, 0.1)), "length": float(rng.uniform(0.1, 0.5))},
            {"shape": "box", "center": rng.uniform(-1, 1, 3).tolist(), "size": rng.uniform(0.01, 1, 3).tolist(),
             "axis": rng.normal(size=3).tolist()},
            {"shape": "sphere", "center": rng.uniform(-1, 1, 3).tolist(), "radius": float(rng.uniform(0.01, 0.1))}],
        gains={"alpha_phi": float(rng.uniform(0, 40)), "rho_des": float(rng.uniform(-2, 0))},
        start=rng.uniform(-1.5, 1.5, 8).tolist(), dt=float(rng.uniform(0.001, 0.05)))
    first = scenes.from_dict(data)
    path = tmp_path / f"scene{suffix}"
    assert scenes.save(first, path) == path
    text = path.read_text()
    if suffix == ".json":
        json.loads(text)  # real JSON
    else:
        assert text.lstrip().startswith("name:")
    second = scenes.load(path)
    assert second == first
    scenes.save(second, path)
    assert path.read_text() == text
    assert scenes.load(path) == first
    for a, b in zip(first.obstacles, second.obstacles):
        assert np.array_equal(a.center, b.center)
        assert np.array_equal(getattr(a, "axis", 0), getattr(b, "axis", 0))


def test_obstacle_axes_are_stable_unit_vectors(rng):
    for _ in range(200):
        axis = rng.normal(size=3) * rng.choice([1e-3, 1.0, 10.0])
        u = scenes.scene.unit_axis(axis)
        assert float(np.linalg.norm(u)) == 1.0
        cyl = robots.Cylinder([0, 0, 0], u, 0.1, 0.1)
        assert tuple(cyl.axis) == u  # normalising again changes nothing
        assert np.allclose(u, axis / np.linalg.norm(axis), atol=1e-15)


def test_yaml_files_read_as_json_and_vice_versa(tmp_path):
    scene = scenes.load_bundled("default")
    path = tmp_path / "scene.yml"
    path.write_text(scenes.dumps(scene, "json"))  # JSON is YAML
    assert scenes.load(path) == scene


def test_a_relative_robot_path_resolves_against_the_scene_file(tmp_path, monkeypatch):
    cora_dir = Path(robots.BUNDLED["cora"]).parent
    (tmp_path / "models").mkdir()
    for name in ("cora.urdf", "robot.yaml"):
        shutil.copy(cora_dir / name, tmp_path / "models" / name)
    text = scenes.dumps(scenes.load_bundled("default")).replace("robot: cora", "robot: models/cora.urdf")
    (tmp_path / "scenes").mkdir()
    path = tmp_path / "scene.yaml"
    path.write_text(text)
    monkeypatch.chdir(tmp_path / "scenes")  # not the scene's folder
    scene = scenes.load(path)
    assert scene.robot == "models/cora.urdf"
    assert Path(scene.robot_ref) == (tmp_path / "models" / "cora.urdf").resolve()
    assert scene.load_robot().n_joints == 8
    scenes.save(scene, path)  # same folder: written as given
    assert "robot: models/cora.urdf" in path.read_text()
    elsewhere = tmp_path / "scenes" / "copy.yaml"
    scenes.save(scene, elsewhere)  # another folder: rewritten to still point at the URDF
    assert "robot: ../models/cora.urdf" in elsewhere.read_text()
    assert scenes.load(elsewhere).robot_ref == scene.robot_ref


# ---------------------------------------------------------------------------- atomic save


def test_save_is_atomic_when_the_rename_fails(tmp_path, monkeypatch):
    path = tmp_path / "scene.yaml"
    scenes.save(scenes.load_bundled("default"), path)
    before = path.read_bytes()
    changed = scenes.load(path).with_changes(name="changed", dt_s=0.02)

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        scenes.save(changed, path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.yaml"]  # no temporary file left
    monkeypatch.undo()
    scenes.save(changed, path)
    assert scenes.load(path) == changed


def test_save_is_atomic_when_the_write_fails(tmp_path, monkeypatch):
    path = tmp_path / "scene.json"
    scenes.save(scenes.load_bundled("default"), path)
    before = path.read_bytes()

    def broken_fsync(fd):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError):
        scenes.save(scenes.load_bundled("default").with_changes(name="x"), path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["scene.json"]


def test_save_keeps_permissions(tmp_path):
    path = tmp_path / "scene.yaml"
    scenes.save(scenes.load_bundled("default"), path)
    assert path.stat().st_mode & 0o777 == 0o644
    path.chmod(0o600)
    scenes.save(scenes.load_bundled("default"), path)
    assert path.stat().st_mode & 0o777 == 0o600


# ---------------------------------------------------------------------------- bundled and default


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


# ---------------------------------------------------------------------------- simulate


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


def _scenes_import_graph() -> dict[str, set[str]]:
    """Module → the scenes modules it imports anywhere (top level, in functions, under TYPE_CHECKING)."""
    root = Path(scenes.__file__).resolve().parent.parent
    modules = {}
    for path in (root / "scenes").rglob("*.py"):
        rel = path.relative_to(root).with_suffix("")
        modules[".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)] = path
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                for alias in node.names:
                    sub = f"{node.module}.{alias.name}"
                    target = sub if sub in modules else node.module
                    if target in modules:
                        graph[module].add(target)
            elif isinstance(node, ast.Import):
                graph[module] |= {a.name for a in node.names if a.name in modules}
    return graph


def test_no_import_circle_inside_scenes():
    """Not one, not dodged by an import inside a function: every scenes module's imports of other
    scenes modules form a graph without cycles."""
    graph = _scenes_import_graph()
    assert {"scenes.scene", "scenes.simulation", "scenes.survey.design", "scenes.showcases.damping"} <= set(graph)
    state: dict[str, int] = {}  # 1 on the path, 2 done

    def visit(module: str, path: list[str]) -> None:
        state[module] = 1
        for target in sorted(graph[module]):
            assert state.get(target) != 1, "import circle: " + " -> ".join(path[path.index(target):] + [target])
            if target not in state:
                visit(target, path + [target])
        state[module] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])


def test_scene_io_module_all_is_exported():
    for name in scene_io.__all__:
        assert hasattr(scene_io, name)
    for name in scenes.__all__:
        assert hasattr(scenes, name)


@pytest.mark.parametrize("text", ["\x85", "a\u2028b", "tab\there", "line\r\nbreak", "  padded  "])
def test_descriptions_with_line_break_characters_round_trip(text):
    scene = scenes.load_bundled("default").with_changes(description=text)
    assert scenes.loads(scenes.dumps(scene)).description == text
