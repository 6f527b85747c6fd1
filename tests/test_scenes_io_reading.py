"""Reading scene files (scenes/io.py): YAML 1.2 numbers and words, anchors; and reading safely, since a
scene may come from a browser upload: broken YAML or JSON gives the line, duplicate keys, Python tags,
alias bombs, deep nesting, large files and bad bytes are refused with a SceneError."""

from __future__ import annotations

import time

import numpy as np
import pytest
import yaml

import scenes


def test_yaml_12_numbers_and_words():
    """1e-3 is a number (PyYAML alone reads a string); off is the damping mode, not false."""
    scene = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [6e-1, 0, 2E-1]}\n"
                         "forcelets: {damping: off}\ndt: 1e-2\n")
    assert scene.dt_s == 0.01 and scene.target_position == (0.6, 0.0, 0.2)
    assert scene.switches.damping == "off"
    with pytest.raises(scenes.SceneError, match=r"forcelets\.reaching: must be true or false"):
        scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n"
                     "forcelets: {reaching: yes}\n")


def test_yaml_anchors_are_fine_in_moderation():
    scene = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\n"
                         "target: {position: [0.6, 0, 0.2], axis: &up [0, 0, 1]}\n"
                         "obstacles:\n- {shape: cylinder, center: [0.5, 0, 0.15], axis: *up, radius: 0.04, length: 0.3}\n")
    assert np.array_equal(scene.obstacles[0].axis, [0, 0, 1])
    merged = scenes.loads("robot: cora\nstart: [0, 0, 0, 0, 0, 0, 0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n"
                          "obstacles:\n- &s {shape: sphere, center: [0.5, 0, 0.2], radius: 0.05}\n"
                          "- {<<: *s, radius: 0.07}\n")  # a merge key, overridden: not a duplicate
    assert [o.radius for o in merged.obstacles] == [0.05, 0.07]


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
