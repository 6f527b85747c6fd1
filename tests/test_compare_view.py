"""*Compare with pink* in the workbench (workbench/compare_view.py), without a browser: the plot's
columns and the ghost's segments, the verdict text, and the view on a real viser server: ticking the
box plans the shown scene by pink off the caller's thread and draws it; a newer engine edit stops an
older pink run; without the extra ``baselines`` the box is disabled and says why."""

from __future__ import annotations

import dataclasses
import threading

import numpy as np
import pytest
import viser

import forcelets
import scenes
from scenes.planners import simulate_with
from workbench import compare_view
from workbench.playback import Shown
from workbench.stage import path_segments

TIMEOUT = 60.0


@pytest.fixture(scope="module")
def scene():
    """The default scene without its obstacle: pink reaches it in a few dozen steps (a test's budget)."""
    return scenes.load_bundled("default").with_changes(obstacles=())


@pytest.fixture(scope="module")
def engine(scene):
    return scenes.simulate(scene)


@pytest.fixture(scope="module")
def server():
    s = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield s
    s.stop()


def _shown(generation, scene, traj):
    return Shown(generation, scene, traj, np.zeros((len(traj), 0, 4)), {}, 0.01)


def test_the_plot_puts_both_movements_on_one_time_axis_each_nan_after_its_end(engine):
    short = dataclasses.replace(engine, t=engine.t[:40], scalars=engine.scalars[:40])  # a shorter movement
    t, d_engine, d_pink, g_engine, g_pink = compare_view.compare_data(engine, short, max_points=10_000)
    n = len(engine)
    assert len(t) == n and np.array_equal(t, engine.t)
    np.testing.assert_array_equal(d_engine, engine.d)
    np.testing.assert_array_equal(g_engine, engine.gamma)
    np.testing.assert_array_equal(d_pink[:40], engine.d[:40])
    assert np.all(np.isnan(d_pink[40:])) and np.all(np.isnan(g_pink[40:]))
    # the pink movement the longer one: its time axis
    t2, *_ = compare_view.compare_data(short, engine, max_points=10_000)
    assert np.array_equal(t2, engine.t)
    assert all(len(a) <= 50 for a in compare_view.compare_data(engine, short, max_points=50))


def test_the_ghost_joins_the_path_points_in_order():
    p = np.cumsum(np.ones((1000, 3)), axis=0)
    seg = path_segments(p, max_points=100)
    assert seg.shape == (99, 2, 3)
    np.testing.assert_array_equal(seg[0, 0], p[0])
    np.testing.assert_array_equal(seg[-1, 1], p[-1])
    np.testing.assert_array_equal(seg[1:, 0], seg[:-1, 1])  # one unbroken line
    assert path_segments(p[:1]).shape == (1, 2, 3)


def test_the_verdict_text_names_the_gain_set_the_outcome_and_the_compute(engine):
    text = compare_view.pink_markdown(engine.verdict, "speed-matched", 0.5, engine.verdict)
    assert text.startswith("**pink (speed-matched): reached in")
    assert "engine: reached in" in text and f"{engine.verdict.steps} steps" in text and "500 ms" in text


pink = pytest.importorskip("pink")


def test_ticking_the_box_plans_the_shown_scene_by_pink_and_draws_its_ghost(server, scene, engine):
    generation = [1]
    view = compare_view.CompareView(server, lambda: generation[0])
    try:
        assert view.reason is None and not view.box.disabled and not view.path.visible
        shown = _shown(1, scene, engine)
        view.show(shown)  # off: nothing is planned
        assert view.runner.runs == 0
        caller = threading.current_thread()
        view.box.value = True  # as a browser tick does (on_update)
        assert view.done.wait(TIMEOUT)
        assert view.runner._thread is not caller and view.runner.runs == 1
        traj = view.traj
        assert traj is not None and traj.verdict.reached  # pink meets the target (its rates are judged too: issue 28)
        assert view.path.visible and view.plot.visible
        assert np.allclose(view.path.points[-1, 1], traj.p_tool[-1], atol=1e-6)
        assert "**pink (natural): reached in" in view.verdict_md.content
        expected = simulate_with(scene, "pink", "natural")  # the same movement as the planner gives
        np.testing.assert_allclose(traj.q, expected.q)
        assert view.plot.data[2][0] == pytest.approx(traj.d[0])
        # a newer engine result: the old ghost goes until pink planned the new scene
        generation[0] = 2
        newer = _shown(2, scene.with_changes(target_position=(0.55, -0.1, 0.3)), engine)
        view.show(newer)
        assert not view.path.visible and "planning" in view.verdict_md.content
        assert view.done.wait(TIMEOUT) and view.path.visible and view.traj is not traj
        # unticked: the ghost and the plot go
        view.box.value = False
        assert not view.path.visible and not view.plot.visible and view.verdict_md.content == ""
    finally:
        view.close()


def test_a_newer_engine_edit_stops_an_older_pink_run(server, scene, engine):
    generation = [1]
    view = compare_view.CompareView(server, lambda: generation[0])
    try:
        view.gains_dropdown.value = "speed-matched"  # slow joints: hundreds of steps to the target
        view.box.value = True
        shown = _shown(1, scene, engine)
        view._latest = shown
        generation[0] = 2  # the user edited again: the engine's runner has a newer generation
        assert view.stale(shown, "speed-matched")
        with pytest.raises(forcelets.Cancelled):
            view.work((shown, "speed-matched"), lambda: False)
        generation[0] = 1
        assert not view.stale(shown, "speed-matched") and view.stale(shown, "natural")  # another gain set
    finally:
        view.close()


def test_without_the_extra_the_box_is_disabled_and_says_why(server, monkeypatch):
    from forcelets.planning import pink as baseline_pink

    def missing():
        raise baseline_pink.PinkUnavailable("no module named 'pink'")

    monkeypatch.setattr(baseline_pink, "_import_pink", missing)
    assert "attractor-workbench[baselines]" in compare_view.unavailable_reason()
    view = compare_view.CompareView(server, lambda: 0)
    try:
        assert view.box.disabled and view.gains_dropdown.disabled
        assert "attractor-workbench[baselines]" in view.box.hint
        assert "baselines" in view.verdict_md.content
        view.box.value = True  # a stale page ticks it anyway: nothing runs
        assert not view.on and view.runner.runs == 0
    finally:
        view.close()
