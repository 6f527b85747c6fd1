"""The pure parts of issue 16's workbench views: arrow geometry, clearance colours, the stacked plot's
columns, the phase view's rates, the explanation's markup-safe text (no server, no browser)."""

from __future__ import annotations

import numpy as np
from test_explain import synthetic

from forcelets.breakdown import FORCELETS
from workbench import arrows, phase, plots
from workbench.failure_view import plain


def test_clearance_colours_run_from_red_to_green_and_grey_without_obstacles():
    c = arrows.clearance_colors(np.array([0.0, 0.04, 0.08, 0.5, np.inf]), 0.08).astype(int)
    assert c[0, 0] > 200 and c[0, 1] == 0  # touching: red
    assert c[1, 0] > 200 and c[1, 1] > 190  # half the range: yellow
    assert c[2, 0] == 0 and c[2, 1] == 200 and np.array_equal(c[2], c[3])  # at and beyond b_δ: green
    assert np.array_equal(c[4], [150, 150, 150])


def test_arrows_start_at_their_points_and_short_or_switched_off_ones_are_parked():
    starts = np.array([[0.1, 0.2, 0.3], [0.0, 0.0, 0.5]])
    vectors = np.array([[0.1, 0.0, 0.0], [0.001, 0.0, 0.0]])  # the second is too short to see
    out = arrows._arrows(starts, vectors, True)
    np.testing.assert_allclose(out[0], [[0.1, 0.2, 0.3], [0.2, 0.2, 0.3]], atol=1e-7)
    np.testing.assert_array_equal(out[1], [arrows.PARKED, arrows.PARKED])
    assert np.all(arrows._arrows(starts, vectors, False) == arrows.PARKED)


def test_the_arrows_wear_the_plots_colours():
    mags = next(p for p in plots.PLOTS if p.key == "magnitudes")
    assert len(arrows.FORCELET_COLORS) == len(FORCELETS)
    for name, color in zip(FORCELETS, arrows.FORCELET_COLORS):
        assert next(s.color for s in mags.series if s.key == f"mag_{name}") == color
        assert color.lstrip("#") in arrows.legend_markdown()


def test_the_stacked_plot_adds_the_magnitudes_up():
    n = 50
    rng = np.random.default_rng(3)
    mags = {name: rng.uniform(0, 1, n) for name in FORCELETS}
    cols = plots.plot_columns(synthetic("timeout", mags))
    running = np.zeros(n)
    for name in FORCELETS:
        running = running + mags[name]
        np.testing.assert_allclose(cols[f"stack_{name}"], running)
    stacked = next(p for p in plots.PLOTS if p.key == "stacked")
    assert stacked.series[0].key == "stack_joint_limits"  # drawn from the top down: each band stays visible
    assert all(s["fill"] for s in stacked.uplot_series()[1:-1])


def test_phase_rates_are_the_time_derivatives():
    n = 100
    traj = synthetic("timeout", {"reaching": np.zeros(n)})
    traj.scalars[:, 0] = 0.3 - 0.1 * traj.t  # d falls at 0.1 m/s
    cols = phase.phase_columns(traj, 0.025)
    np.testing.assert_allclose(cols["dd"], -0.1, atol=1e-12)


def test_the_explanation_is_shown_as_text_not_markup():
    assert plain("hand_link *x* <b>") == "hand\\_link \\*x\\* &lt;b&gt;"
    assert "\n" not in plain("a\nb")
