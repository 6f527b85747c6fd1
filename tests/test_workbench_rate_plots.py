"""The workbench's view of the arm's rate limits (workbench/plots.py, workbench/verdict.py): each joint's
acceleration and jerk as a share of its limit with the limit line, peaks kept through downsampling, and
the verdict line naming the joint and time of the largest share; pure functions, then the served app
(no browser)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import workbench_app
from workbench_app import strip_playhead

import robots
import scenes
from forcelets import resample
from workbench import plots, verdict

DT = 0.025


@pytest.fixture(scope="module")
def panda_traj():
    return scenes.simulate(scenes.load_bundled("default-panda"))


@pytest.fixture(scope="module")
def unstaged_traj():
    """default-panda as the engine moved it before issue 28's changes (one obstacle evaluation a step, no
    onset, no rate stage): over Franka's limits, which the plots and the line must show."""
    scene = scenes.load_bundled("default-panda").with_gains(rate_share=0.0, substeps_obs=1.0, onset_s=0.0)
    return scenes.simulate(scene)


@pytest.fixture(scope="module")
def limits():
    return robots.load("panda").rate_limits


def with_steps(traj, accelerations: np.ndarray):
    """``traj`` with its states replaced by the semi-implicit Euler states of these θ̈ per step from
    rest at its start (forcelets/stepper.py's euler_step)."""
    q, dq = np.empty((len(accelerations) + 1, traj.q.shape[1])), np.zeros((len(accelerations) + 1, traj.q.shape[1]))
    q[0] = traj.q[0]
    for k, a in enumerate(accelerations):
        dq[k + 1] = dq[k] + DT * a
        q[k + 1] = q[k] + DT * dq[k + 1]
    rows = len(q)
    return dataclasses.replace(traj, t=np.arange(rows) * DT, q=q, dq=dq, p_tool=traj.p_tool[:rows],
                               scalars=traj.scalars[:rows], margin_upper=traj.margin_upper[:rows],
                               margin_lower=traj.margin_lower[:rows], clearance=traj.clearance[:rows])


def test_the_shares_are_the_quintics_peaks_over_each_joints_limit(panda_traj, limits):
    cols = plots.rate_share_columns(panda_traj, limits)
    acceleration, _, jerk, _ = resample.interval_peaks(resample.quintics(resample.knots(panda_traj.t, panda_traj.q,
                                                                                       panda_traj.dq)))
    for j in range(7):
        np.testing.assert_array_equal(cols[f"jerk_share_j{j + 1}"][:-1], jerk[:, j] / limits.jerk_rad_s3[j])
        np.testing.assert_array_equal(cols[f"acceleration_share_j{j + 1}"][:-1],
                                      acceleration[:, j] / limits.acceleration_rad_s2[j])
    assert np.isnan(cols["jerk_share_j1"][-1])  # no interval after the last state
    assert np.all(np.isnan(cols["jerk_share_j8"]))  # the Panda has 7 joints
    assert np.all(cols["limit_line"] == 1.0)


def test_the_plots_keep_every_peak_and_draw_the_limit(unstaged_traj, limits):
    data = plots.plot_data(unstaged_traj, max_points=100, rate_limits=limits)
    cols = plots.rate_share_columns(unstaged_traj, limits)
    for key in plots.RATE_PLOT_KEYS:
        arrays = data[key]
        plot = next(p for p in plots.PLOTS if p.key == key)
        assert len(arrays) == len(plot.series) + 1 and arrays[0].size == 100
        assert plot.series[-1].key == "limit_line" and np.all(arrays[-1] == 1.0)
        for j in range(7):  # downsampled 5 to 1, the largest share is still drawn
            assert np.nanmax(arrays[1 + j]) == np.nanmax(cols[f"{key}_j{j + 1}"])
    assert plots.has_rate_data(data)
    # without issue 28's changes some joint's acceleration or jerk is over Franka's limit on default-panda
    assert max(np.nanmax(a) for key in plots.RATE_PLOT_KEYS for a in data[key][1:-1]) > 1.0


def test_binned_max_keeps_a_peak_between_kept_rows():
    values = np.array([0.0, 0.1, 5.0, 0.2, np.nan, np.nan, 0.3])
    np.testing.assert_array_equal(plots.binned_max(values, np.array([0, 3, 6])), [5.0, 0.2, 0.3])
    assert np.isnan(plots.binned_max(np.full(4, np.nan), np.array([0, 2]))).all()


def test_without_limits_the_plots_are_empty_and_hidden(panda_traj):
    data = plots.plot_data(panda_traj)
    assert not plots.has_rate_data(data)
    for key in plots.RATE_PLOT_KEYS:
        assert all(np.isnan(a).all() for a in data[key][1:])
    assert verdict.rate_line(panda_traj, None) == "" and verdict.rate_shares(panda_traj, None) == ()


def test_the_verdict_line_names_the_joint_and_time_of_the_largest_share(panda_traj, unstaged_traj, limits):
    # rest until 1 s, then 6 rad/s² on joint 3 (limit 10) for 0.25 s (to 1.5 rad/s, 0.69 of 2.175):
    # its acceleration is the largest share, at the onset, a little above 0.6 (the quintics through the
    # Euler positions overshoot a sudden step)
    acc = np.zeros((50, 7))
    acc[40:, 2] = 6.0
    traj = with_steps(panda_traj, acc)
    shares = {r.quantity: r for r in verdict.rate_shares(traj, limits)}
    top = shares["acceleration"]
    assert top.joint == 2 and top.joint_name == "panda_joint3" and abs(top.t_s - 1.0) <= DT
    assert 0.6 <= top.share <= 1.4 * 0.6
    peak = resample.largest_acceleration(traj.t, traj.q, traj.dq)
    assert top.share == peak.value[2] / 10.0 and top.t_s == peak.t_s[2]
    assert shares["jerk"].joint == 2 and shares["jerk"].share < top.share
    assert shares["velocity"].joint == 2 and shares["velocity"].t_s == pytest.approx(traj.t[-1], abs=DT)
    line = verdict.rate_line(traj, limits)
    assert line.startswith(f"rate limits (within, at 1 kHz): acceleration **{top.share:.2f} ×** its limit, joint 3 ")
    assert "panda_joint3" in line and f"at {top.t_s:.2f} s" in line and "jerk 0." in line and "velocity 0." in line
    # the movement without issue 28's changes: over the limit, and the line says which and when
    real = verdict.rate_line(unstaged_traj, limits)
    top = max(verdict.rate_shares(unstaged_traj, limits), key=lambda r: r.share)
    assert top.share > 1.0 and real.startswith(f"rate limits (over, at 1 kHz): {top.quantity} **{top.share:.2f} ×**")
    assert f"joint {top.joint + 1} " in real and f"at {top.t_s:.2f} s" in real
    # the engine's movement now: within
    assert verdict.rate_line(panda_traj, limits).startswith("rate limits (within, at 1 kHz): ")


def test_the_served_workbench_draws_the_shares_and_the_line():
    for app in workbench_app.started_app():
        shown = app.shown
        rate_limits = shown.scene.load_robot().rate_limits
        want = plots.plot_data(shown.traj, rate_limits=rate_limits)
        for key in plots.RATE_PLOT_KEYS:
            assert app.controls.plots[key].visible
            for drawn, w in zip(strip_playhead(app.controls.plots[key].data), want[key]):
                np.testing.assert_array_equal(drawn, w)
        assert verdict.rate_line(shown.traj, rate_limits) in app.controls.verdict_md.content
        assert "rate limits (" in app.controls.verdict_md.content
