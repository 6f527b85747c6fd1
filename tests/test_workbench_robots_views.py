"""The workbench and its robots: each bundled robot's default scene, what an uploaded scene may name,
the camera's view of the arm, a robot loaded once across threads, a closing view's drawing thread."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

import robots
import scenes

# ---- the robots' default scenes ----------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(robots.BUNDLED))
def test_every_bundled_robot_has_a_default_scene_that_reaches(name):
    scene = scenes.load_bundled(scenes.io.default_scene_name(name))
    robot = robots.load(name)
    assert scene.robot == name and len(scene.obstacles) == 1
    if name != "cora":  # CoRA's start came from its own search (scenes/_default_start.py)
        np.testing.assert_allclose(scene.start, robot.start_posture_rad, atol=1e-6)
    traj = scenes.simulate(scene)
    assert traj.verdict.outcome == "reached", traj.verdict


def test_default_scene_name_refuses_an_unknown_robot():
    with pytest.raises(scenes.SceneError, match="no default scene for robot 'nope'"):
        scenes.io.default_scene_name("nope")


# ---- what an uploaded scene may name ----------------------------------------------------------

def _uploaded(robot: str, start=(0.0,) * 8) -> bytes:
    return scenes.io.dump_data({"robot": robot, "start": list(start),
                                "target": {"position": [0.6, 0.0, 0.2]}}).encode()


@pytest.fixture
def served(tmp_path):
    """A served scene's folder holding a robot of the user's own (CoRA's files, copied), and a
    secret robot file outside it."""
    import shutil

    folder = tmp_path / "served"
    (folder / "my_arm").mkdir(parents=True)
    for f in ("cora.urdf", "robot.yaml"):
        shutil.copy(robots.BUNDLED["cora"].parent / f, folder / "my_arm" / f)
    (tmp_path / "outside").mkdir()
    for f in ("cora.urdf", "robot.yaml"):
        shutil.copy(robots.BUNDLED["cora"].parent / f, tmp_path / "outside" / f)
    return folder


def test_an_upload_may_name_a_bundled_robot_or_a_robot_file_in_the_served_folder(served):
    assert scenes.io.loads_uploaded(_uploaded("cora"), robot_dir=None).robot == "cora"
    assert scenes.io.loads_uploaded(_uploaded("cora"), robot_dir=served).robot == "cora"
    for ref in ("my_arm/cora.urdf", "my_arm/robot.yaml", "./my_arm/cora.urdf"):
        scene = scenes.io.loads_uploaded(_uploaded(ref), robot_dir=served)
        assert scene.robot_ref == str((served / "my_arm" / Path(ref).name).resolve())
    (served / "inner_link.urdf").symlink_to(served / "my_arm" / "cora.urdf")  # a symlink within: fine
    assert scenes.io.loads_uploaded(_uploaded("inner_link.urdf"), robot_dir=served).robot == "inner_link.urdf"


@pytest.mark.parametrize("ref, why", [
    ("{outside}/cora.urdf", "is an absolute path"),
    ("/etc/passwd.yaml", "is an absolute path"),
    ("~/robot.urdf", "is an absolute path"),
    ("../outside/cora.urdf", "has a '..' or hidden part"),
    ("my_arm/../../outside/robot.yaml", "has a '..' or hidden part"),
    (".hidden/robot.urdf", "has a '..' or hidden part"),
    ("link_out.urdf", "leads out of that folder (a symlink)"),
    ("dir_out/cora.urdf", "leads out of that folder (a symlink)"),
])
def test_an_upload_cannot_name_another_path_on_the_server(served, ref, why, monkeypatch):
    outside = served.parent / "outside"
    (served / "link_out.urdf").symlink_to(outside / "cora.urdf")
    (served / "dir_out").symlink_to(outside, target_is_directory=True)
    ref = ref.format(outside=outside)
    opened = []
    monkeypatch.setattr(robots, "load", lambda *a, **k: opened.append(a) or pytest.fail("a robot was loaded"))
    with pytest.raises(scenes.SceneError) as info:
        scenes.io.loads_uploaded(_uploaded(ref), robot_dir=served)
    assert info.value.key == "robot" and why in str(info.value), str(info.value)
    assert "an uploaded scene may name a bundled robot (cora, panda, xarm7, ur5) or a robot file in the folder " \
           "of the served scene file" in str(info.value)
    assert not opened


def test_without_a_served_file_an_upload_names_no_robot_file(served):
    with pytest.raises(scenes.SceneError, match="not started with a scene file, so it names no robot files"):
        scenes.io.loads_uploaded(_uploaded("my_arm/cora.urdf"), robot_dir=None)


# ---- the camera ----------------------------------------------------------------------------------

def _in_view(view, points) -> bool:
    """Every point in front of the camera and within 35° of its line of sight."""
    eye, look = np.asarray(view.position), np.asarray(view.look_at)
    forward = (look - eye) / np.linalg.norm(look - eye)
    rays = np.asarray(points, dtype=float) - eye
    cos = rays @ forward / np.linalg.norm(rays, axis=1)
    return bool(np.all(cos > np.cos(np.radians(35.0))))


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_the_bundled_views_hold_the_arm_and_its_target(name):
    from workbench import stage

    robot, scene = robots.load(name), scenes.load_bundled(scenes.io.default_scene_name(name))
    links = [T[:3, 3] for T in robot.link_placements(np.asarray(scene.start)).values()]
    assert _in_view(stage.VIEWS[name], [*links, scene.target_position, (0, 0, 0)])


def test_a_robot_of_ones_own_gets_a_view_from_its_size():
    from types import SimpleNamespace

    from workbench import stage

    robot = robots.load("cora")
    arm = SimpleNamespace(robot_ref="/somewhere/my_arm.urdf", robot=robot, urdf=None)  # no visual model
    scene = scenes.load_bundled("default").with_changes(target_position=(0.9, 0.5, 0.3))
    view = stage.camera_view(arm, scene)
    links = [T[:3, 3] for T in robot.link_placements(np.zeros(robot.n_joints)).values()]
    assert _in_view(view, [*links, scene.target_position])
    assert stage.camera_view(SimpleNamespace(robot_ref="cora"), scene) == stage.VIEWS["cora"]


def test_a_robot_validated_in_one_thread_is_not_loaded_again_in_another(monkeypatch):
    """viser runs callbacks in a pool of threads: each gets its own copy of the arm (own pinocchio
    work data) without robots.load running again, and its kinematics are the loaded robot's."""
    first = scenes.load_robot("ur5")
    loads = []
    real = robots.load
    monkeypatch.setattr(robots, "load", lambda ref: loads.append(ref) or real(ref))
    got = {}
    worker = threading.Thread(target=lambda: got.setdefault("robot", scenes.load_robot("ur5")))
    worker.start()
    worker.join()
    other = got["robot"]
    assert loads == [] and other is not first and other._data is not first._data and other.model is first.model
    q = first.start_posture_rad + 0.1
    np.testing.assert_allclose(other.tool_pose(q)[0], real("ur5").tool_pose(q)[0], atol=1e-12)


def test_a_closing_view_waits_for_its_drawing_thread():
    """failure_view._finish (the phase, failure views' close): a timer that has not fired is cancelled, one
    that already runs is waited for (a drawing thread left inside matplotlib aborts the interpreter's exit)."""
    from workbench.failure_view import _finish, _restart

    ran = []
    pending = _restart(None, ran.append, "late")  # fires after SETTLE_S
    _finish(pending)
    running = threading.Timer(0.0, lambda: (time.sleep(0.3), ran.append("drawn")))
    running.start()
    time.sleep(0.05)
    _finish(running)
    assert not running.is_alive() and ran == ["drawn"]
    time.sleep(0.05)
    assert not pending.is_alive() and "late" not in ran
    _finish(None)
