"""The workbench's pure parts: scene edits, plot arrays, verdict text, the runner, the saver, the poser."""

from __future__ import annotations

import math
import re
import threading
import time
from pathlib import Path

import numpy as np
import polling
import pytest

import forcelets
import robots
import scenes
from workbench import edits, plots, verdict
from workbench.runner import Runner
from workbench.saver import Saver


def wait_for(predicate, timeout=10.0, interval=0.005):
    return polling.wait_for(predicate, timeout, interval)


@pytest.fixture(scope="module")
def scene():
    return scenes.load_bundled("default")


@pytest.fixture(scope="module")
def traj(scene):
    return scenes.simulate(scene.with_changes(duration_s=20.0))


# ---- rotations -------------------------------------------------------------------------------

@pytest.mark.parametrize("axis", [(0, 0, 1), (1, 0, 0), (0, -1, 0), (0.3, -0.4, 0.87), (0.99, 0.1, 0.0),
                                  (0, 0, -1)])
def test_axis_quaternion_round_trip(axis):
    from viser import transforms as vtf

    from robots.geometry import rotation_from_z

    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    q = edits.wxyz_from_axis(a)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12 and q[0] >= 0.0
    np.testing.assert_allclose(edits.axis_from_wxyz(q), a, atol=1e-12)
    np.testing.assert_allclose(edits.axis_from_wxyz(3.0 * q), a, atol=1e-12)  # any scale of q is one rotation
    R = vtf.SO3(q).as_matrix()
    np.testing.assert_allclose(R, rotation_from_z(a), atol=1e-12)  # the canonical frame, not just any with z = a
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


def test_sync_parts_are_a_flag_and_a_misspelt_part_fails():
    from workbench.sync import Sync

    with pytest.raises(AttributeError):
        Sync.TARGT  # noqa: B018 - a string key "targt" would have mirrored nothing, silently
    assert Sync.TARGET in Sync.TARGET | Sync.TARGET_GIZMO and Sync.GAINS not in Sync.TARGET | Sync.TARGET_GIZMO
    assert Sync.OBSTACLES_REBUILD in Sync.WHOLE_SCENE and Sync.OBSTACLES_REBUILD not in Sync.INPUTS
    assert len(list(Sync)) == 9  # the nine GUI parts (iterating a Flag gives its single-bit members)


# ---- scene edits -----------------------------------------------------------------------------

def test_move_target_changes_only_what_moved(scene):
    assert edits.move_target(scene, position=scene.target_position) is scene
    assert edits.move_target(scene, axis=np.array(scene.target_axis) * 3.0) is scene  # same direction
    moved = edits.move_target(scene, position=(0.5, -0.2, 0.3))
    assert moved is not scene and moved.target_position == (0.5, -0.2, 0.3)
    assert moved.target_axis == scene.target_axis
    assert moved.to_dict()["obstacles"] == scene.to_dict()["obstacles"]
    turned = edits.move_target(scene, axis=(0, 2.0, 0))
    np.testing.assert_allclose(turned.target_axis, (0, 1, 0))
    with pytest.raises(ValueError):
        edits.move_target(scene, axis=(0, 0, 0))
    with pytest.raises(ValueError):
        edits.move_target(scene, position=(0, math.nan, 0))


def test_obstacle_edits(scene):
    n = len(scene.obstacles)
    more = edits.add_obstacle(scene, "sphere")
    assert len(more.obstacles) == n + 1 and isinstance(more.obstacles[-1], robots.Sphere)
    box = edits.add_obstacle(more, "box")
    assert isinstance(box.obstacles[-1], robots.Box)
    with pytest.raises(ValueError):
        edits.add_obstacle(scene, "torus")
    fewer = edits.remove_obstacle(box, n)  # the sphere
    assert [o.kind for o in fewer.obstacles] == [o.kind for o in scene.obstacles] + ["box"]
    with pytest.raises(IndexError):
        edits.remove_obstacle(scene, 7)
    # a gizmo pose: position and the quaternion whose z is the new axis
    q = edits.wxyz_from_axis((1.0, 0.0, 0.0))
    moved = edits.move_obstacle(scene, 0, position=(0.4, -0.3, 0.2), wxyz=q)
    np.testing.assert_allclose(moved.obstacles[0].center, (0.4, -0.3, 0.2))
    np.testing.assert_allclose(moved.obstacles[0].axis, (1.0, 0.0, 0.0), atol=1e-12)
    assert edits.move_obstacle(scene, 0, position=scene.obstacles[0].center,
                               wxyz=edits.obstacle_wxyz(scene.obstacles[0])) is scene
    bigger = edits.resize_obstacle(scene, 0, radius=0.07, length=0.5)
    assert bigger.obstacles[0].radius == 0.07 and bigger.obstacles[0].length == 0.5
    assert scene.obstacles[0].radius == 0.04  # the old scene is untouched
    with pytest.raises(ValueError):
        edits.resize_obstacle(scene, 0, size=(1, 1, 1))  # a cylinder has no size
    with pytest.raises(ValueError):
        edits.resize_obstacle(scene, 0, radius=-0.1)


def test_gain_and_switch_edits(scene):
    assert edits.set_gain(scene, "v_des", scene.gains().flat()["v_des"]) is scene
    faster = edits.set_gain(scene, "v_des", 0.3)
    assert faster.gains().flat()["v_des"] == 0.3 and faster.gain_overrides == {"v_des": 0.3}
    paper = edits.set_all_gains(faster, forcelets.PAPER)
    assert paper.gains().flat() == forcelets.PAPER.flat()
    back = edits.set_all_gains(paper, forcelets.Gains())
    assert dict(back.gain_overrides) == {}
    off = edits.set_switch(scene, "obstacles", False)
    assert off.switches.obstacles is False and scene.switches.obstacles is True
    assert edits.set_switch(scene, "damping", scene.switches.damping) is scene
    assert edits.set_switch(scene, "joint_limits", "clip").switches.joint_limits == "clip"
    with pytest.raises(ValueError):
        edits.set_switch(scene, "damping", "sometimes")
    with pytest.raises(ValueError):
        edits.set_switch(scene, "gravity", True)
    with pytest.raises(ValueError):
        edits.set_duration(scene, 0.0)
    assert edits.set_duration(scene, 12.0).duration_s == 12.0


# ---- plots -----------------------------------------------------------------------------------

def test_plot_data_shapes_and_columns(traj):
    data = plots.plot_data(traj)
    assert set(data) == set(plots.PLOT_KEYS)
    n = len(traj)
    for plot in plots.PLOTS:
        arrays = data[plot.key]
        assert len(arrays) == len(plot.series) + 1
        assert len({a.shape for a in arrays}) == 1
        assert arrays[0].shape[0] == min(n, plots.MAX_POINTS)
        assert np.all(np.diff(arrays[0]) > 0)
        assert arrays[0][0] == traj.t[0] and arrays[0][-1] == traj.t[-1]
        assert len(plot.uplot_series()) == len(arrays) + 1  # + the playhead
    idx = plots.downsample_index(n)
    np.testing.assert_array_equal(data["goal"][1], traj.d[idx])
    np.testing.assert_array_equal(data["goal"][2], traj.gamma[idx])
    margins = np.minimum(traj.margin_upper, traj.margin_lower).min(axis=1)
    np.testing.assert_array_equal(data["joint_margin"][1], margins[idx])
    np.testing.assert_array_equal(data["clearance"][1], traj.clearance.min(axis=1)[idx])
    assert plots.has_obstacle_data(data)
    mags = data["magnitudes"]
    np.testing.assert_array_equal(mags[3], traj.mag_obstacles[idx])


def test_plot_data_without_obstacles(scene):
    traj = scenes.simulate(scene.with_changes(obstacles=(), duration_s=3.0))
    data = plots.plot_data(traj)
    assert not plots.has_obstacle_data(data)
    assert np.all(np.isnan(data["clearance"][1]))
    for arrays in data.values():  # never an infinity: uPlot cannot scale it
        assert not np.any(np.isinf(np.concatenate(arrays)))


def test_playhead_is_a_vertical_line_at_the_time():
    t = np.linspace(0.0, 2.0, 5)  # 0, .5, 1, 1.5, 2
    y = t ** 2
    out = plots.with_playhead((t, y), 0.75)
    assert len(out) == 3 and all(a.shape == (7,) for a in out)
    np.testing.assert_allclose(out[0], [0, 0.5, 0.75, 0.75, 1.0, 1.5, 2.0])
    assert np.all(np.diff(out[0]) >= 0)
    np.testing.assert_allclose(out[1][2:4], np.interp(0.75, t, y))  # the line is not broken
    marker = out[2]
    assert marker[2] == 0.0 and marker[3] == 1.0
    assert np.isnan(np.delete(marker, [2, 3])).all()
    # clipped to the data; at the ends too
    assert plots.with_playhead((t, y), 99.0)[0][-1] == 2.0
    assert plots.with_playhead((t, y), -1.0)[0][0] == 0.0
    # all-NaN series stay NaN
    assert np.isnan(plots.with_playhead((t, np.full(5, np.nan)), 1.0)[1]).all()


def test_downsample_keeps_ends():
    idx = plots.downsample_index(2401, 600)
    assert idx[0] == 0 and idx[-1] == 2400 and len(idx) <= 600 and np.all(np.diff(idx) > 0)
    np.testing.assert_array_equal(plots.downsample_index(10, 600), np.arange(10))


# ---- verdict text ----------------------------------------------------------------------------

def _verdict(outcome, **kw):
    base = dict(outcome=outcome, reached=outcome == "reached", time_s=3.25, clamp_events=2,
                min_clearance_m=0.0123, min_joint_margin_rad=0.2, final_distance_m=0.009, final_gamma_rad=0.01)
    base.update(kw)
    return forcelets.Verdict(**base)


@pytest.mark.parametrize("outcome, expected", [
    ("reached", "reached in 3.25 s"),
    ("joint_limit", "joint limit at 3.25 s"),
    ("timeout", "timeout (3.25 s)"),
    ("stuck", "stuck at 3.25 s"),
    ("diverged", "diverged at 3.25 s"),
    ("cycle", "cycling at 3.25 s"),
])
def test_headline(outcome, expected):
    assert verdict.headline(_verdict(outcome)).startswith(expected)


def test_collision_headline_names_the_link():
    v = _verdict("collision", collision_link="hand_link", min_clearance_m=-0.002)
    assert verdict.headline(v) == "collision at 3.25 s (hand_link)"
    md = verdict.markdown(v, elapsed_ms=12.0, scene_name="default")
    assert "collision at 3.25 s (hand_link)" in md
    assert "-2.0 mm" in md and "clamp events: **2**" in md and "integrated in 12 ms" in md


@pytest.mark.parametrize("text", ["<b id=x>cora</b>", "a `b` c", "`x`", "``", "line\n\n<div>block</div>\n# h",
                                  "*em* [link](http://e.org) &amp; \\*"])
def test_literal_is_one_code_span_that_holds_the_text(text):
    md = verdict.literal(text)
    fence = re.match("`+", md).group()
    assert md == f"{fence} {' '.join(text.splitlines())} {fence}" and "\n" not in md
    assert fence not in md[len(fence):-len(fence)] and "`" * (len(fence) + 1) not in md


def test_key_numbers_without_obstacles():
    nums = verdict.key_numbers(_verdict("reached", min_clearance_m=math.inf))
    assert nums["min clearance"] == "no obstacles"
    assert nums["final distance"] == "9.0 mm" and nums["final γ"] == "0.010 rad"


# ---- the runner ------------------------------------------------------------------------------

def test_runner_newest_wins_and_older_runs_are_cancelled():
    started = threading.Event()
    release = threading.Event()
    done = []

    def work(job, should_stop):
        if job == "slow":
            started.set()
            while not should_stop():  # like integrate's poll every chunk of steps
                time.sleep(0.001)
            raise forcelets.Cancelled()
        return job.upper()

    runner = Runner(work, lambda gen, job, result, elapsed: done.append((gen, result)))
    try:
        runner.submit("slow")
        assert started.wait(5)
        runner.submit("a")  # queued, then superseded before it runs
        g = runner.submit("b")
        assert runner.wait_delivered(g, 5)
        assert runner.wait_idle(5)
        assert done == [(g, "B")]  # neither the slow run nor "a" delivered
        assert runner.cancelled == 1
    finally:
        release.set()
        runner.close()


def test_runner_reports_errors_of_the_newest_only():
    errors = []

    def work(job, should_stop):
        raise ValueError(job)

    runner = Runner(work, lambda *a: None, lambda gen, job, exc: errors.append(str(exc)))
    try:
        runner.submit("bad")
        assert runner.wait_idle(5)
        assert errors == ["bad"]
        runner.submit("worse")
        assert runner.wait_idle(5)
        assert errors == ["bad", "worse"]
    finally:
        runner.close()


# ---- the saver -------------------------------------------------------------------------------

def test_saver_debounces_a_lone_edit_and_writes_a_burst_at_once(tmp_path):
    writes = []
    path = tmp_path / "scene.yaml"
    saver = Saver(path, lambda scene, p: writes.append(scene), debounce_s=2.0)
    try:
        saver.mark(1)
        assert saver.pending == 1
        saver.mark(2)  # a second edit: the newest goes to disk without waiting out the debounce
        assert wait_for(lambda: writes == [2], timeout=1.5)
        assert saver.pending == 0
        saver.mark(3)
        assert not saver.wait_saved(0.2)  # a lone edit waits (the debounce)
        assert saver.pending == 1
    finally:
        saver.close()
    assert writes == [2, 3]  # close writes what was pending


def test_saver_writes_real_scene_files(tmp_path, scene):
    path = tmp_path / "scene.yaml"
    saver = Saver(path, scenes.save, debounce_s=0.01)
    try:
        saver.mark(scene.with_gains(v_des=0.25))
        assert saver.wait_saved(5)
    finally:
        saver.close()
    assert scenes.load(path).gains().flat()["v_des"] == 0.25


# ---- the poser -------------------------------------------------------------------------------

def test_poser_matches_update_cfg():
    import viser
    import yourdfpy
    from viser.extras import ViserUrdf

    from workbench.poser import Poser

    robot = robots.load("cora")
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        urdf = yourdfpy.URDF.load(str(robot.urdf_path))
        view = ViserUrdf(server, urdf, root_node_name="/robot")
        poser = Poser(view, urdf, robot.joint_names)
        assert poser.fast
        rng = np.random.default_rng(3)
        q = rng.uniform(robot.lower_rad, robot.upper_rad, size=(4, robot.n_joints))
        quats = poser.quaternions(q)
        for k in range(len(q)):
            view.update_cfg(q[k])
            expected = [np.array(f.wxyz) for f, _ in poser._moving]
            positions = [np.array(f.position) for f, _ in poser._moving]
            poser.apply(quats[k])
            for (frame, _), e, p in zip(poser._moving, expected, positions):
                w = np.array(frame.wxyz)
                assert min(np.abs(w - e).max(), np.abs(w + e).max()) < 1e-9  # q and -q are one rotation
                np.testing.assert_allclose(frame.position, p, atol=1e-12)
    finally:
        server.stop()


def test_poser_holds_locked_joints_and_stays_fast_on_the_panda():
    """The Panda's finger joints (prismatic, one a mimic) are locked at 0.04 m: drawn there, and
    playback keeps the fast path (precomputed quaternions) with the same poses as update_cfg."""
    import viser
    import yourdfpy
    from viser.extras import ViserUrdf

    from workbench.poser import Poser

    robot = robots.load("panda")
    assert robot.locked_joints == {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        urdf = yourdfpy.URDF.load(str(robot.urdf_path), load_meshes=False)  # the frames, not the meshes
        view = ViserUrdf(server, urdf, root_node_name="/robot")
        poser = Poser(view, urdf, robot.joint_names, robot.locked_joints)
        assert poser.fast and len(poser._moving) == robot.n_joints == 7
        joints = urdf.joint_map
        for name in robot.locked_joints:  # each finger frame stands 0.04 m along its axis from its origin
            frame = poser.frame_of_link[joints[name].child]
            want = joints[name].origin[:3, 3] + joints[name].origin[:3, :3] @ (0.04 * np.asarray(joints[name].axis))
            np.testing.assert_allclose(frame.position, want, atol=1e-12)
        q = np.random.default_rng(5).uniform(robot.lower_rad, robot.upper_rad, size=(3, robot.n_joints))
        quats = poser.quaternions(q)
        for k in range(len(q)):
            cfg = poser.configuration(q[k])
            assert cfg[list(urdf.actuated_joint_names).index("panda_finger_joint1")] == 0.04
            view.update_cfg(cfg)
            expected = [np.array(f.wxyz) for f, _ in poser._moving]
            poser.apply(quats[k])
            for (frame, _), e in zip(poser._moving, expected):
                w = np.array(frame.wxyz)
                assert min(np.abs(w - e).max(), np.abs(w + e).max()) < 1e-9
    finally:
        server.stop()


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
