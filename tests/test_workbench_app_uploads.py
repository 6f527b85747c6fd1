"""The workbench app's scene uploads, driven server-side (no browser, a real viser server on a free
port): a malformed, oversized or outside-pointing upload changes nothing; a good one replaces the
scene, and a robot of one's own (in the served folder) is drawn; switching robots keeps each one's
scene.

Setting a GUI handle's ``.value`` on the server fires its callbacks as a browser edit would
(docs/BROWSER_TESTING.md); waits poll with timeouts, never fixed sleeps (tests/workbench_app.py).
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import workbench_app
from workbench_app import TIMEOUT, rerun, same_plots, snapshot, wait_for

import robots
import scenes
from workbench import stage
from workbench.app import App


@pytest.fixture
def app():
    yield from workbench_app.started_app()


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
