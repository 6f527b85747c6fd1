"""The workbench app, driven server-side: no browser, a real viser server on a free port.

Setting a GUI handle's ``.value`` on the server fires its callbacks as a browser edit would
(docs/BROWSER_TESTING.md); waits poll with timeouts, never fixed sleeps.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
import time
import urllib.request
from types import SimpleNamespace

import numpy as np
import polling
import pytest

import forcelets
import robots
import scenes
from scenes import survey
from workbench import app as app_module
from workbench import edits, plots, stage
from workbench.app import App, Sync

TIMEOUT = 30.0


def wait_for(predicate, timeout=TIMEOUT, interval=0.005):
    return polling.wait_for(predicate, timeout, interval)


def snapshot(app):
    """A copy of every plot's arrays as drawn."""
    return {k: tuple(np.array(a) for a in h.data) for k, h in app.controls.plots.items()}


def same_plots(a, b):
    for key in a:
        if len(a[key]) != len(b[key]):
            return False
        for x, y in zip(a[key], b[key]):
            if x.shape != y.shape or not np.array_equal(x, y, equal_nan=True):
                return False
    return True


def strip_playhead(arrays):
    """A plot's arrays without the playhead's two rows and series."""
    marker = arrays[-1]
    rows = np.flatnonzero(~np.isnan(marker))
    return tuple(np.delete(a, rows) for a in arrays[:-1])


def rerun(app, action):
    """Do ``action`` (a GUI edit) and wait until its result is drawn; returns the generation."""
    before = app.runner.generation
    action()
    assert app.runner.generation > before, "the edit did not submit a re-run"
    assert app.wait_current(TIMEOUT)
    return app.runner.generation


@pytest.fixture
def app():
    a = App(port=0, light=True, autoplay=False)
    try:
        assert a.wait_results(1, TIMEOUT), "no first result"
        yield a
    finally:
        a.close()


def test_starts_on_the_default_scene_and_draws_it(app):
    assert app.port > 0 and app.url == f"http://127.0.0.1:{app.port}"
    assert app.scene.name == "default"
    shown = app.shown
    assert shown is not None and shown.generation == 1
    assert app.controls.verdict_md.content.startswith("### reached in")
    t = app.controls.plots["goal"].data[0]
    assert t.size > 100 and np.isfinite(t).all()
    expected = plots.plot_data(shown.traj)["goal"]
    for drawn, want in zip(strip_playhead(app.controls.plots["goal"].data), expected):
        np.testing.assert_array_equal(drawn, want)
    assert app.stage.path_line.points.shape[0] > 10  # the tool's path
    assert len(app.stage.obstacles) == len(app.scene.obstacles) == 1
    # the HTTP side serves the page
    with urllib.request.urlopen(app.url, timeout=10) as r:
        assert r.status == 200


def test_gain_slider_reruns_and_updates_plots_and_verdict(app):
    before_plots, before_verdict = snapshot(app), app.controls.verdict_md.content
    slider = app.controls.gain_sliders["v_des"]
    rerun(app, lambda: setattr(slider, "value", 0.3))
    assert app.scene.gains().flat()["v_des"] == 0.3
    assert app.shown.scene.gains().flat()["v_des"] == 0.3
    assert not same_plots(before_plots, snapshot(app))
    assert app.controls.verdict_md.content != before_verdict
    # what is drawn is the movement of the edited scene
    want = plots.plot_data(scenes.simulate(app.scene))["goal"]
    for drawn, w in zip(strip_playhead(app.controls.plots["goal"].data), want):
        np.testing.assert_allclose(drawn, w)


def test_every_gain_has_a_slider_with_units_and_meta_ranges(app):
    assert set(app.controls.gain_sliders) == set(forcelets.Gains.names())
    for name, slider in app.controls.gain_sliders.items():
        unit, lo, hi = forcelets.gain_meta(name)
        assert slider.min <= lo and slider.max >= hi
        if unit:
            assert unit in slider.label


def test_a_newer_edit_wins_over_an_older_one(app):
    slider = app.controls.gain_sliders["v_des"]
    for v in (0.05, 0.4, 0.2, 0.35, 0.12):  # faster than the runs finish
        slider.value = v
    assert app.wait_current(TIMEOUT)
    assert app.runner.wait_idle(TIMEOUT)
    assert app.scene.gains().flat()["v_des"] == 0.12
    assert app.shown.scene.gains().flat()["v_des"] == 0.12
    assert app.shown.generation == app.runner.generation
    assert app.runner.runs < app.runner.generation  # some were dropped or cancelled, not all run


def test_a_slow_older_run_is_cancelled_by_a_newer_edit(app, monkeypatch):
    real = scenes.simulate
    started = threading.Event()

    def simulate(scene, should_stop=None):
        if scene.gains().flat()["v_des"] == 0.05:  # this one runs until something stops it
            started.set()
            while not should_stop():
                time.sleep(0.001)
            raise forcelets.Cancelled()
        return real(scene, should_stop=should_stop)

    monkeypatch.setattr(scenes, "simulate", simulate)
    cancelled = app.runner.cancelled
    app.controls.gain_sliders["v_des"].value = 0.05
    assert started.wait(TIMEOUT)
    app.controls.gain_sliders["v_des"].value = 0.2
    assert app.wait_current(TIMEOUT)
    assert app.runner.cancelled == cancelled + 1
    assert app.shown.scene.gains().flat()["v_des"] == 0.2


def test_the_engine_stops_when_asked(app):
    with pytest.raises(forcelets.Cancelled):
        scenes.simulate(app.scene.with_changes(duration_s=60.0), should_stop=lambda: True)


def test_switches_and_modes(app):
    assert app.controls.damping_dropdown.options == tuple(forcelets.DAMPING_MODES)  # the modes forcelets has
    assert app.controls.limits_dropdown.options == tuple(forcelets.LIMIT_MODES)
    rerun(app, lambda: setattr(app.controls.switch_boxes["obstacles"], "value", False))
    assert app.scene.switches.obstacles is False
    assert np.all(app.shown.traj.mag_obstacles == 0.0)
    rerun(app, lambda: setattr(app.controls.damping_dropdown, "value", "off"))
    assert app.scene.switches.damping == "off"
    assert np.all(app.shown.traj.mag_damping == 0.0)
    rerun(app, lambda: setattr(app.controls.limits_dropdown, "value", "clip"))
    assert app.shown.scene.switches.joint_limits == "clip"


def test_presets_reset_and_paper(app):
    rerun(app, lambda: setattr(app.controls.gain_sliders["alpha_obs"], "value", 80.0))
    rerun(app, lambda: setattr(app.controls.presets, "value", "Paper values"))
    assert app.scene.gains().flat() == forcelets.PAPER.flat()
    assert app.controls.gain_sliders["epsilon_s"].value == forcelets.PAPER.flat()["epsilon_s"]
    assert app.controls.gain_sliders["alpha_obs"].value == forcelets.Gains().flat()["alpha_obs"]
    rerun(app, lambda: setattr(app.controls.presets, "value", "Defaults"))
    assert app.scene.gains().flat() == forcelets.Gains().flat()
    assert app.controls.gain_sliders["epsilon_s"].value == forcelets.Gains().flat()["epsilon_s"]


def test_dragging_the_target_gizmo(app):
    g = app.stage.target_gizmo
    g.position = (0.5, -0.25, 0.25)
    g.wxyz = tuple(edits.wxyz_from_axis((1.0, 0.0, 0.0)))
    rerun(app, lambda: app._on_target_gizmo(SimpleNamespace(client=None, phase="update")))
    assert app.scene.target_position == (0.5, -0.25, 0.25)
    np.testing.assert_allclose(app.scene.target_axis, (1, 0, 0), atol=1e-9)
    np.testing.assert_allclose(app.controls.target_pos.value, (0.5, -0.25, 0.25))  # the inputs follow
    np.testing.assert_allclose(app.controls.target_axis.value, (1, 0, 0), atol=1e-9)
    # and typing a position moves the gizmo
    rerun(app, lambda: setattr(app.controls.target_pos, "value", (0.6, 0.05, 0.2)))
    np.testing.assert_allclose(app.stage.target_gizmo.position, (0.6, 0.05, 0.2))


def test_add_move_resize_and_remove_obstacles(app):
    app.controls.add_kind.value = "sphere"
    rerun(app, lambda: setattr(app.controls.add_button, "value", True))
    assert [o.kind for o in app.scene.obstacles] == ["cylinder", "sphere"]
    assert len(app.stage.obstacles) == 2 and len(app.controls.obstacles) == 2
    # drag the sphere's gizmo
    g = app.stage.obstacles[1].gizmo
    g.position = (0.45, -0.35, 0.3)
    rerun(app, lambda: app._on_obstacle_gizmo(1, app._obstacle_version, SimpleNamespace(client=None,
                                                                                         phase="end")))
    np.testing.assert_allclose(app.scene.obstacles[1].center, (0.45, -0.35, 0.3))
    np.testing.assert_allclose(app.controls.obstacles[1].center.value, (0.45, -0.35, 0.3))
    # resize the cylinder
    rerun(app, lambda: setattr(app.controls.obstacles[0].radius, "value", 0.08))
    assert app.scene.obstacles[0].radius == 0.08
    assert app.stage.obstacles[0].shape.radius == 0.08
    rerun(app, lambda: setattr(app.controls.obstacles[0].length, "value", 0.5))
    assert app.scene.obstacles[0].length == 0.5 and app.stage.obstacles[0].shape.height == 0.5
    # remove the cylinder: the sphere is left, and a stale handle's callback does nothing
    old_version = app._obstacle_version
    rerun(app, lambda: setattr(app.controls.obstacles[0].remove, "value", True))
    assert [o.kind for o in app.scene.obstacles] == ["sphere"]
    assert len(app.stage.obstacles) == 1 and len(app.controls.obstacles) == 1
    generation = app.runner.generation
    app._on_obstacle_gizmo(0, old_version, SimpleNamespace(client=None, phase="update"))
    assert app.runner.generation == generation
    # a box
    app.controls.add_kind.value = "box"
    rerun(app, lambda: setattr(app.controls.add_button, "value", True))
    rerun(app, lambda: setattr(app.controls.obstacles[1].size[2], "value", 0.35))
    np.testing.assert_allclose(app.scene.obstacles[1].size[2], 0.35)
    np.testing.assert_allclose(app.stage.obstacles[1].shape.dimensions[2], 0.35)
    # without obstacles the clearance plot hides
    rerun(app, lambda: setattr(app.controls.obstacles[0].remove, "value", True))
    rerun(app, lambda: setattr(app.controls.obstacles[0].remove, "value", True))
    assert app.scene.obstacles == ()
    assert app.controls.plots["clearance"].visible is False


def test_a_bad_edit_leaves_the_scene(app):
    scene, generation = app.scene, app.runner.generation
    app.controls.target_axis.value = (0.0, 0.0, 0.0)
    assert app.scene is scene and app.runner.generation == generation
    assert app.controls.error_md.visible and "axis" in app.controls.error_md.content
    np.testing.assert_allclose(app.controls.target_axis.value, scene.target_axis)  # the input is put back


MALFORMED = [
    (b"robot: cora\nstart: [0, 0]\ntarget: {position: [0.6, 0, 0.2]}\n", "start"),
    (b"robot: cora\nstart: [0,0,0,0,0,0,0,0]\ntarget: {position: [0.6, 0, 0.2]}\n"
     b"obstacles: [{shape: sphere, center: [0.5, 0, 0.1], radius: -0.1}]\n", "obstacles[0].radius"),
    (b"robot: cora\nstart: [0,0,0,0,0,0,0,0]\ntarget: {position: [0.6, 0, 0.2]}\ngains: {v_dez: 1}\n",
     "gains.v_dez"),
    (b"robot: [cora\n", "YAML"),
    (b"\xff\xfe\x00garbage", "not UTF-8 text (byte 0)"),  # the scene reader's words, as `workbench run`
]


@pytest.mark.parametrize("content, key", MALFORMED)
def test_a_malformed_upload_shows_the_error_and_changes_nothing(app, content, key):
    scene, generation, edits_before = app.scene, app.runner.generation, app.edits
    before = snapshot(app)
    assert app.upload("broken.yaml", content) is None
    assert app.scene is scene
    assert app.runner.generation == generation and app.edits == edits_before
    assert app.controls.error_md.visible
    assert key in app.controls.error_md.content and "broken.yaml" in app.controls.error_md.content
    assert same_plots(before, snapshot(app))


def test_an_oversized_upload_is_refused(app):
    scene = app.scene
    big = b"# " + b"x" * (scenes.MAX_FILE_BYTES + 10)
    assert app.upload("big.yaml", big) is None
    assert app.scene is scene and f"larger than {scenes.MAX_FILE_BYTES} bytes" in app.controls.error_md.content


def test_an_upload_that_sends_more_than_it_announced_is_dropped_at_the_limit(app):
    """workbench.uploads: the parts, not only the announced size, are held to the limit."""
    import asyncio

    from viser import _messages

    ws, states = app.server.gui._websock_interface, app.server.gui._current_file_upload_states
    button, scene = app.controls.upload_button._impl.uuid, app.scene

    def receive(message):  # as viser dispatches a client's message
        asyncio.run(ws._handle_incoming_message(0, message))

    receive(_messages.FileTransferStartUpload(button, "liar", "liar.yaml", "text/yaml", 1000, 100))
    part = b"#" * (64 * 1024)
    for k in range(2 * scenes.MAX_FILE_BYTES // len(part)):
        receive(_messages.FileTransferPart(button, "liar", k, part))
        assert sum(len(p) for s in states.values() for p in s["parts"].values()) <= scenes.MAX_FILE_BYTES
    assert "liar" not in states
    assert wait_for(lambda: app.last_error.startswith("liar.yaml: ")
                    and f"larger than {scenes.MAX_FILE_BYTES} bytes" in app.last_error), app.last_error
    assert app.scene is scene


def test_a_good_upload_replaces_the_scene_and_the_gui_follows(app, tmp_path):
    new = app.scene.with_changes(name="uploaded", target_position=(0.45, -0.3, 0.15),
                                 obstacles=()).with_gains(v_des=0.22, alpha_obs=55.0)
    app.upload("bad.yaml", b"nonsense: 1\n")
    assert app.controls.error_md.visible
    rerun(app, lambda: app.upload("mine.yaml", scenes.dumps(new).encode()))
    assert app.scene == new
    assert not app.controls.error_md.visible  # the earlier error is cleared
    assert app.controls.gain_sliders["v_des"].value == 0.22 and app.controls.gain_sliders["alpha_obs"].value == 55.0
    np.testing.assert_allclose(app.controls.target_pos.value, (0.45, -0.3, 0.15))
    np.testing.assert_allclose(app.stage.target_gizmo.position, (0.45, -0.3, 0.15))
    assert app.stage.obstacles == [] and app.controls.obstacles == []
    assert app.shown.scene == new


def _served_with_own_robot(tmp_path):
    """A served scene file (the default scene) with a robot of the user's own beside it (CoRA's files)."""
    path = tmp_path / "scene.yaml"
    shutil.copy(scenes.bundled_path("default"), path)
    (tmp_path / "my_arm").mkdir()
    for f in ("cora.urdf", "robot.yaml"):
        shutil.copy(robots.BUNDLED["cora"].parent / f, tmp_path / "my_arm" / f)
    return path


def test_an_uploaded_scene_with_a_robot_file_in_the_served_folder_redraws_the_arm(tmp_path):
    path = _served_with_own_robot(tmp_path)
    with App(scene_path=path, port=0, light=True, autoplay=False, save_debounce_s=0.01) as app:
        assert app.wait_results(1, TIMEOUT)
        old_view = app.stage.arm.urdf_view
        scene = app.scene.with_changes(robot="my_arm/cora.urdf", name="by path")
        rerun(app, lambda: app.upload("by_path.yaml", scenes.dumps(scene).encode()))
        urdf = str((tmp_path / "my_arm" / "cora.urdf").resolve())
        assert app.scene.robot_ref == urdf and app.stage.arm.urdf_view is not old_view
        assert app.controls.robot_dropdown.value == "my_arm/cora.urdf"  # the dropdown names the user's robot
        assert "my_arm/cora.urdf" in app.controls.robot_dropdown.options
        assert "cora.urdf" in app.controls.title_md.content
        assert app.shown.scene.name == "by path" and app.shown.quats.shape[1] == 8
        app.playback.toggle(False)
        app.controls.playback.time_slider.value = 1.0
        k = int(round(1.0 / app.shown.scene.dt_s))
        for (frame, *_), want in zip(app.stage.arm.poser._moving, app.shown.quats[k]):
            np.testing.assert_allclose(frame.wxyz, want)
        # another robot than the file's: the served file keeps its scene until told
        assert app.saver.wait_saved(TIMEOUT) and scenes.load(path).robot == "cora"
        assert app.controls.save_here_button.visible and "not saved" in app.controls.file_md.content


def test_a_served_scene_of_ones_own_robot_description_is_drawn(tmp_path):
    path = _served_with_own_robot(tmp_path)
    data = scenes.load(path).to_dict() | {"robot": "my_arm/robot.yaml", "name": "own"}
    path.write_text(scenes.io.dump_data(data))
    with App(scene_path=path, port=0, light=True, autoplay=False, save_debounce_s=0.01) as app:
        assert app.wait_results(1, TIMEOUT)
        assert app.stage.arm.robot_ref == str((tmp_path / "my_arm" / "robot.yaml").resolve())
        assert app.stage.arm.poser.fast and app.shown.quats.shape[1] == 8
        assert app.controls.robot_dropdown.value == "my_arm/robot.yaml" and "robot.yaml" in app.controls.title_md.content
        assert tuple(app.server.initial_camera.look_at) != stage.VIEWS["cora"].look_at  # a view from its size
        rerun(app, lambda: app.move_target(position=(0.55, 0.0, 0.2)))
        assert app.saver.wait_saved(TIMEOUT) and scenes.load(path).robot == "my_arm/robot.yaml"  # the file follows


@pytest.mark.parametrize("robot", ["/etc/passwd.urdf", "../outside.urdf", "~/robot.yaml"])
def test_an_uploaded_scene_naming_another_path_on_the_server_is_refused(tmp_path, robot):
    path = _served_with_own_robot(tmp_path)
    with App(scene_path=path, port=0, light=True, autoplay=False) as app:
        assert app.wait_results(1, TIMEOUT)
        scene, generation = app.scene, app.runner.generation
        data = scene.to_dict() | {"robot": robot}
        app.upload("evil.yaml", scenes.io.dump_data(data).encode())
        assert app.controls.error_md.visible and app.last_error.startswith("evil.yaml: robot: an uploaded scene may")
        assert robot.removeprefix("~") in app.controls.error_md.content
        assert app.scene is scene and app.runner.generation == generation
        assert app.stage.arm.robot_ref == scene.robot_ref


def test_switching_robots_keeps_each_robots_scene_and_the_served_file(tmp_path):
    """cora -> panda -> cora -> panda: each switch draws the robot and restores its last scene;
    the served file holds the CoRA scene until *Save to the served file* binds it to the Panda."""
    path = tmp_path / "scene.yaml"
    shutil.copy(scenes.bundled_path("default"), path)
    with App(scene_path=path, port=0, light=True, autoplay=False, save_debounce_s=0.01) as app:
        assert app.wait_results(1, TIMEOUT)
        rerun(app, lambda: setattr(app.controls.gain_sliders["v_des"], "value", 0.2))
        cora = app.scene
        assert app.saver.wait_saved(TIMEOUT) and scenes.load(path) == cora
        assert app.server.initial_camera.position == pytest.approx(stage.VIEWS["cora"].position)

        rerun(app, lambda: setattr(app.controls.robot_dropdown, "value", "panda"))  # as the page's dropdown does
        assert app.scene == scenes.load_bundled("default-panda") and app.shown.scene.robot == "panda"
        arm = app.stage.arm
        assert arm.robot.name == "panda" and arm.poser.fast  # the locked fingers keep playback fast
        assert app.shown.quats.shape[1] == 7
        assert any(m.name.startswith("/robot/visual/") for m in arm.urdf_view._meshes)  # the visual meshes
        assert app.shown.traj.verdict.outcome == "reached"
        assert app.server.initial_camera.position == pytest.approx(stage.VIEWS["panda"].position)
        assert "Franka Panda" in app.controls.title_md.content
        assert app.controls.scene_dropdown.value == "default-panda"
        rerun(app, lambda: app.move_target(position=(0.5, -0.22, 0.2)))
        panda = app.scene
        assert app.saver.wait_saved(TIMEOUT) and scenes.load(path) == cora  # not the Panda's
        assert app.controls.save_here_button.visible
        assert "not saved" in app.controls.file_md.content and "CoRA" in app.controls.file_md.content

        rerun(app, lambda: app.switch_robot("cora"))
        assert app.scene == cora and app.stage.arm.robot.name == app.scene.load_robot().name
        assert not app.controls.save_here_button.visible and "saved as you edit" in app.controls.file_md.content
        rerun(app, lambda: app.switch_robot("panda"))
        assert app.scene == panda  # as it was left

        app.controls.save_here_button.value = True  # a click
        assert wait_for(lambda: app.file_robot == "panda")
        assert app.saver.wait_saved(TIMEOUT) and scenes.load(path) == panda
        assert not app.controls.save_here_button.visible
        with pytest.raises(scenes.SceneError, match="no default scene for robot 'nope'"):
            app.switch_robot("nope")
        assert app.controls.robot_dropdown.value == "panda" and app.scene == panda


def test_download_gives_the_scene_file(app):
    rerun(app, lambda: setattr(app.controls.gain_sliders["alpha_phi"], "value", 12.5))
    content = app.download()
    assert scenes.loads(content.decode()) == app.scene
    assert scenes.loads(content.decode()).gains().flat()["alpha_phi"] == 12.5


def test_bundled_dropdown_and_survey_case(app):
    assert "default" in app.controls.scene_dropdown.options
    rerun(app, lambda: setattr(app.controls.gain_sliders["v_des"], "value", 0.3))
    rerun(app, lambda: app.load_bundled("default"))
    assert app.scene == scenes.load_bundled("default")
    assert app.controls.gain_sliders["v_des"].value == forcelets.Gains().flat()["v_des"]
    scene = app.scene
    app.controls.case_text.value = "no-such-case-id"
    app.controls.case_button.value = True
    assert app.scene is scene
    assert app.controls.error_md.visible and "case" in app.controls.error_md.content


def test_a_survey_case_by_id(app):
    scene = survey.case("s2-t17-o13")
    assert scene is not None
    app.controls.case_text.value = "s2-t17-o13"
    rerun(app, lambda: setattr(app.controls.case_button, "value", True))
    assert app.scene == scene and app.shown.scene == scene
    np.testing.assert_allclose(app.controls.target_pos.value, scene.target_position)
    assert len(app.stage.obstacles) == len(scene.obstacles)


def test_playback_poses_the_arm_and_moves_the_plot_marker(app):
    shown = app.shown
    app.playback.toggle(False)
    t = 0.5 * float(shown.traj.t[-1])
    app.controls.playback.time_slider.value = t
    k = int(round(t / shown.scene.dt_s))
    for (frame, *_), want in zip(app.stage.arm.poser._moving, shown.quats[k]):
        np.testing.assert_allclose(frame.wxyz, want)
    def marker_at_t():
        data = app.controls.plots["goal"].data
        marked = ~np.isnan(data[-1])
        return np.count_nonzero(marked) == 2 and np.all(data[0][marked] == t)  # the playhead's two rows

    assert wait_for(marker_at_t, timeout=5)  # scrubbing redraws the plots at most PLAYHEAD_HZ
    # playing advances the time (the loop runs at the playback clock)
    app.controls.playback.time_slider.value = 0.0
    app.playback.toggle(True)
    assert wait_for(lambda: app.controls.playback.time_slider.value > 0.2, timeout=10)
    app.playback.toggle(False)
    assert app.controls.playback.play_button.label == "Play"


def test_a_scrub_while_a_result_is_drawn_is_kept(app, monkeypatch):
    """The runner's thread draws a result (Playback.show: it reads the time, then poses the arm)
    while a callback thread scrubs the slider: the scrub wins, whichever thread poses last. The
    race behind the uploaded-robot test's pose check that failed under load and passed alone
    (Playback.show read t_s, the scrub set it and posed, then show posed the time it had read);
    the runner is held at its pose so the scrub falls into that window every time."""
    app.playback.toggle(False)
    entered, release = threading.Event(), threading.Event()
    pose = app.playback._pose

    def held(shown, k):
        if threading.current_thread() is app.runner._thread and not release.is_set():
            entered.set()
            release.wait(TIMEOUT)
        pose(shown, k)

    monkeypatch.setattr(app.playback, "_pose", held)
    app.set_gain("v_des", 0.2)
    assert entered.wait(TIMEOUT), "the result was not drawn"
    scrub = threading.Thread(target=setattr, args=(app.controls.playback.time_slider, "value", 1.0))
    scrub.start()
    scrub.join(0.5)  # without the lock it is done by now, posed at 1 s, and the runner poses next
    release.set()
    scrub.join(TIMEOUT)
    assert app.wait_current(TIMEOUT)
    k = int(round(1.0 / app.shown.scene.dt_s))
    assert app.playback.t_s == 1.0 and app.controls.playback.time_slider.value == 1.0
    for (frame, *_), want in zip(app.stage.arm.poser._moving, app.shown.quats[k]):
        np.testing.assert_allclose(frame.wxyz, want)


def test_the_served_file_follows_the_edits(tmp_path):
    path = tmp_path / "scene.yaml"
    shutil.copy(scenes.bundled_path("default"), path)
    with App(scene_path=path, port=0, light=True, autoplay=False, save_debounce_s=0.05) as app:
        assert app.wait_results(1, TIMEOUT)
        app.controls.gain_sliders["alpha_obs"].value = 60.0
        assert wait_for(lambda: scenes.load(path).gains().flat()["alpha_obs"] == 60.0)
        app.controls.target_pos.value = (0.55, 0.05, 0.22)
        app.controls.gain_sliders["v_des"].value = 0.21
        app.controls.gain_sliders["v_des"].value = 0.23
        # all but at most the last edit are on disk at once (no waiting for the debounce)
        assert wait_for(lambda: scenes.load(path).target_position == (0.55, 0.05, 0.22), timeout=0.04 + 2)
        assert app.saver.wait_saved(TIMEOUT)
        on_disk = scenes.load(path)
        assert on_disk == app.scene
        assert on_disk.gains().flat()["v_des"] == 0.23 and on_disk.gains().flat()["alpha_obs"] == 60.0
        app.add_obstacle("sphere")
        assert app.saver.wait_saved(TIMEOUT)
        assert len(scenes.load(path).obstacles) == 2


def test_a_new_served_file_is_created(tmp_path):
    path = tmp_path / "new.yaml"
    with App(scene_path=path, port=0, light=True, autoplay=False, save_debounce_s=0.01) as app:
        assert app.saver.wait_saved(TIMEOUT)
        assert scenes.load(path) == app.scene == scenes.load_bundled("default")


def test_test_mode_from_environment(monkeypatch):
    monkeypatch.setenv("WORKBENCH_TEST_MODE", "1")
    assert app_module.light_mode_from_env()
    monkeypatch.setenv("WORKBENCH_TEST_MODE", "0")
    assert not app_module.light_mode_from_env()
    monkeypatch.delenv("WORKBENCH_TEST_MODE")
    assert not app_module.light_mode_from_env()


def test_workbench_serve_command_prints_the_url_and_serves(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "workbench")
    cmd = [exe] if os.path.exists(exe) else [sys.executable, "-m", "workbench.cli"]
    env = dict(os.environ, WORKBENCH_TEST_MODE="1", PYTHONUNBUFFERED="1")
    path = tmp_path / "served.yaml"
    proc = subprocess.Popen([*cmd, "serve", str(path), "--port", "0"], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env)
    try:
        url = None
        deadline = time.monotonic() + 60
        lines = []
        while url is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            lines.append(line)
            m = re.search(r"(http://127\.0\.0\.1:\d+)", line)
            if m:
                url = m.group(1)
        assert url, "".join(lines)
        with urllib.request.urlopen(url, timeout=10) as r:
            assert r.status == 200 and b"<html" in r.read().lower()
        assert wait_for(path.exists, timeout=30)
        assert scenes.load(path).name == "default"
    finally:
        proc.terminate()
        proc.wait(10)


def test_browser_edits_apply_in_arrival_order_with_their_own_values(app, monkeypatch):
    """viser hands plain callbacks to a thread pool, where they may run in any order. Three edits
    arrive (v_des, alpha_phi, v_des again) and their pooled callbacks run last-first: the scene still
    goes through exactly the states the user made, in order, never v_des's newest value with
    alpha_phi's old one."""
    import asyncio

    committed = []
    real_commit = app._commit

    def commit(new, sync=Sync.NONE):
        flat = new.gains().flat()
        committed.append((flat["v_des"], flat["alpha_phi"]))
        return real_commit(new, sync)

    monkeypatch.setattr(app, "_commit", commit)
    v_des, alpha_phi = app.controls.gain_sliders["v_des"], app.controls.gain_sliders["alpha_phi"]
    base = app.scene.gains().flat()
    arrivals = [(v_des, 0.11), (alpha_phi, 7.0), (v_des, 0.19)]
    pooled = []
    for handle, value in arrivals:  # what viser does on its event loop for each message
        handle._impl.value = value
        record, run = handle._impl.update_cb[-2:]
        event = SimpleNamespace(client_id=1, client=None, target=handle)
        asyncio.run(record(event))
        pooled.append((run, event))
    for run, event in reversed(pooled):  # the pool runs them last-first
        run(event)
    assert committed == [(0.11, base["alpha_phi"]), (0.11, 7.0), (0.19, 7.0)]
    assert app.scene.gains().flat()["v_des"] == 0.19
