"""The workbench app's files, driven server-side (no browser, a real viser server on a free port): the
download, the bundled and survey scenes, the served file following the edits, test mode, and the
`workbench serve` command.

Setting a GUI handle's ``.value`` on the server fires its callbacks as a browser edit would
(docs/BROWSER_TESTING.md); waits poll with timeouts, never fixed sleeps (tests/workbench_app.py).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest
import workbench_app
from workbench_app import TIMEOUT, rerun, wait_for

import forcelets
import scenes
from scenes import survey
from workbench import app as app_module
from workbench.app import App


@pytest.fixture
def app():
    yield from workbench_app.started_app()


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
