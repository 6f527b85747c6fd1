"""The workbench app's edits, driven server-side (no browser, a real viser server on a free port): the
first scene drawn, sliders, switches, presets, gizmos and obstacles re-running it, the newest edit
winning, and playback posing the arm.

Setting a GUI handle's ``.value`` on the server fires its callbacks as a browser edit would
(docs/BROWSER_TESTING.md); waits poll with timeouts, never fixed sleeps (tests/workbench_app.py).
"""

from __future__ import annotations

import threading
import time
import urllib.request
from types import SimpleNamespace

import numpy as np
import pytest
import workbench_app
from workbench_app import TIMEOUT, rerun, same_plots, snapshot, strip_playhead, wait_for

import forcelets
import scenes
from workbench import edits, plots
from workbench.app import Sync


@pytest.fixture
def app():
    yield from workbench_app.started_app()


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

    def simulate(scene, should_stop=None, **kwargs):
        if scene.gains().flat()["v_des"] == 0.05:  # this one runs until something stops it
            started.set()
            while not should_stop():
                time.sleep(0.001)
            raise forcelets.Cancelled()
        return real(scene, should_stop=should_stop, **kwargs)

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
