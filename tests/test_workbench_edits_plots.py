"""The workbench's pure parts: rotations, scene edits, plot arrays and verdict text."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import forcelets
import robots
import scenes
from workbench import edits, plots, verdict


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
