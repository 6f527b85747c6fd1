"""Writing scene files (scenes/io.py, the parts by scenes/codec.py): load → save → load gives an equal scene,
floats bit for bit, in YAML and JSON, a relative robot path kept pointing at its URDF; saves are atomic."""

from __future__ import annotations

import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scene_mappings import scene_dict

import forcelets
import robots
import scenes

vectors = lambda n, lo, hi: st.lists(st.floats(lo, hi, allow_nan=False), min_size=n, max_size=n)  # noqa: E731


def _unit(v: list[float]) -> list[float]:
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


# unit quaternions [x, y, z, w] (within the reader's 1e-6 of norm 1), the identity and half turns among them
quaternions = st.one_of(
    vectors(4, -2.0, 2.0).filter(lambda v: math.sqrt(sum(x * x for x in v)) > 1e-2).map(_unit),
    st.sampled_from([[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.5, -0.5, 0.5, 0.5]]))
texts = st.text(st.characters(blacklist_categories=("Cs",)), max_size=40)


@st.composite
def random_scenes(draw) -> scenes.Scene:
    nonzero = vectors(3, -5.0, 5.0).filter(lambda v: math.sqrt(sum(x * x for x in v)) > 1e-3)
    positive = st.floats(1e-6, 10.0)
    obstacles = []
    for _ in range(draw(st.integers(0, 3))):
        shape = draw(st.sampled_from(["cylinder", "sphere", "box"]))
        center = draw(vectors(3, -99.0, 99.0))
        if shape == "sphere":
            obstacles.append({"shape": shape, "center": center, "radius": draw(positive)})
            continue
        pose = {"orientation": draw(quaternions)} if draw(st.booleans()) else {"axis": draw(nonzero)}
        if shape == "cylinder":
            obstacles.append({"shape": shape, "center": center, **pose, "radius": draw(positive),
                              "length": draw(positive)})
        else:
            obstacles.append({"shape": shape, "center": center, "size": draw(st.lists(positive, min_size=3,
                                                                                          max_size=3)), **pose})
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
            {"shape": "sphere", "center": rng.uniform(-1, 1, 3).tolist(), "radius": float(rng.uniform(0.01, 0.1))},
            {"shape": "box", "center": rng.uniform(-1, 1, 3).tolist(), "size": rng.uniform(0.01, 1, 3).tolist(),
             "orientation": _unit(rng.normal(size=4).tolist())}],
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
        assert np.array_equal(getattr(a, "rotation", 0), getattr(b, "rotation", 0))
    assert "orientation" in text and second.obstacles[3].orientation is not None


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


@pytest.mark.parametrize("text", ["\x85", "a\u2028b", "tab\there", "line\r\nbreak", "  padded  "])
def test_descriptions_with_line_break_characters_round_trip(text):
    scene = scenes.load_bundled("default").with_changes(description=text)
    assert scenes.loads(scenes.dumps(scene)).description == text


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
