"""The workbench's runner (the newest run wins), saver (debounced writes) and poser (the arm drawn at
a posture)."""

from __future__ import annotations

import threading
import time

import numpy as np
import polling
import pytest

import forcelets
import robots
import scenes
from workbench.runner import Runner
from workbench.saver import Saver


def wait_for(predicate, timeout=10.0, interval=0.005):
    return polling.wait_for(predicate, timeout, interval)


@pytest.fixture(scope="module")
def scene():
    return scenes.load_bundled("default")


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
