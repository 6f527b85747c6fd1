"""The joint limit forcelet (forcelets/joint_limits.py, eq. 19–24): the margins, the clip mode, the
combined limit's push on a joint approaching a limit (and its silence when moving away), its lookahead
velocity (given by compose), and the simple limit within b_lim. The expected values are computed here
from docs/EQUATIONS.md § Joint limits."""

from __future__ import annotations

import numpy as np
import pytest

import forcelets
from forcelets.common import sigmoid
from forcelets.compose import RecordRow, RobotArrays, Scratch, Switches, TaskArrays, compose
from forcelets.joint_limits import LIMIT_MODES, joint_limits
from robots.distance import obstacle_arrays
from robots.geometry import Sphere

LOWER = np.full(3, -1.5)
UPPER = np.full(3, 1.5)


def call_limits(q, dq, mode, g=forcelets.JointLimitGains()):
    out = np.full(len(q), np.nan)
    mu = np.zeros(len(q))
    ml = np.zeros(len(q))
    joint_limits(np.asarray(q, float), np.asarray(dq, float), LOWER, UPPER, LIMIT_MODES[mode], g, out, mu, ml)
    return out, mu, ml


def test_joint_limit_margins_and_clip_mode():
    out, mu, ml = call_limits([1.4, -1.2, 0.0], [3.0, -3.0, 0.0], "clip")
    np.testing.assert_allclose(mu, [0.1, 2.7, 1.5])
    np.testing.assert_allclose(ml, [2.9, 0.3, 1.5])
    assert np.all(out == 0.0)


def test_combined_limit_zero_when_moving_away():
    # near the upper limit moving down, near the lower limit moving up (ν ≤ 0 for the near limit)
    out, _, _ = call_limits([1.45, -1.45, 1.2], [-0.5, 0.5, -0.2], "combined")
    assert np.all(out == 0.0)
    # far from both limits at rest: zero too
    out, _, _ = call_limits([0.0, 0.5, -0.5], [0.0, 0.0, 0.0], "combined")
    assert np.all(out == 0.0)


@pytest.mark.parametrize("delta, speed", [(0.3, 0.5), (0.02, 0.0), (0.5, 2.0), (0.01, 1.0)])
def test_combined_limit_pushes_away_when_approaching(delta, speed):
    g = forcelets.JointLimitGains()
    out, _, _ = call_limits([1.5 - delta, -1.5 + delta, 0.0], [speed, -speed, 0.0], "combined", g)
    assert out[0] < 0 and out[1] > 0  # away from the upper / the lower limit
    assert out[0] == pytest.approx(-out[1])  # mirrored
    nu = speed + g.c_lim
    w = 1 - sigmoid(delta, 0.5 * nu, nu)
    assert out[0] == pytest.approx(-g.alpha_lim_combined * w * nu / max(delta, g.delta_floor_rad))
    # closer to the limit at the same speed, the push is stronger (∝ 1/δ)
    closer, _, _ = call_limits([1.5 - 0.5 * delta, 0.0, 0.0], [speed, 0.0, 0.0], "combined", g)
    if 0.5 * delta >= g.delta_floor_rad:
        assert closer[0] < out[0]
    else:  # within the guard of δ → 0
        assert closer[0] <= out[0]


def test_combined_limit_is_finite_at_the_limit():
    out, _, _ = call_limits([1.5, -1.5, 0.0], [0.2, -0.2, 0.0], "combined")
    assert np.all(np.isfinite(out)) and out[0] < 0 and out[1] > 0


def test_combined_limit_at_the_velocity_the_other_forcelets_are_about_to_give():
    """At rest 0.15 rad from the upper limit (beyond ν = c) eq. 22–24 are silent; at the lookahead
    velocity (what compose passes: the other forcelets' 20 rad/s² over half a 25 ms step) they act
    when that throws the joint toward the limit, and stay silent when it moves the joint away."""
    g = forcelets.JointLimitGains()
    assert g.lookahead_steps > 0
    q = [UPPER[0] - 0.15, 0.0, 0.0]
    F_rest, _, _ = call_limits(q, [0.0, 0.0, 0.0], "combined", g)
    assert F_rest[0] == 0.0
    ahead = g.lookahead_steps * 0.025 * 20.0
    F_toward, _, _ = call_limits(q, [ahead, 0.0, 0.0], "combined", g)
    assert F_toward[0] < 0.0  # pushed back from the upper limit
    F_away, _, _ = call_limits(q, [-ahead, 0.0, 0.0], "combined", g)
    assert F_away[0] == 0.0
    assert forcelets.PAPER.joint_limits.lookahead_steps == 0.0


def _compose_at(cora, q, target, limits, dt):
    kin = cora.kinematics(q, np.zeros(8))
    ddq = np.zeros(8)
    far = TaskArrays(target, kin.axis_world_grasp, obstacle_arrays([Sphere([3.0, 3.0, 3.0], 0.1)]))
    # the rate stage off: these tests take compose's sum apart by forcelet, before the stage's window
    compose(kin, RobotArrays.of(cora), far, forcelets.Gains().replace(rate_share=0.0), Switches(joint_limits=limits).codes(), ddq,
            RecordRow.new(8, len(cora.segments)), Scratch.new(8), dt)
    return ddq


def test_compose_gives_the_combined_limit_the_lookahead_velocity(cora, q_start):
    """A joint at rest 0.12 rad from a limit (beyond ν = c: eq. 22–24 silent on θ̇ = 0) that the reaching
    forcelet is about to accelerate toward it: with the Euler step given, compose evaluates the limit
    forcelet on θ̇ + k Δt ΣF_others and it brakes the joint; without (dt = 0), it does not act."""
    target = cora.kinematics(q_start, np.zeros(8)).p_world_tool + np.array([0.0, 0.3, 0.2])
    others = _compose_at(cora, q_start, target, "clip", 0.025)  # clip: no limit forcelet
    j = int(np.argmax(np.abs(others[[2, 4, 6]]))) * 2 + 2  # a ±π/2 pivot
    q = q_start.copy()
    toward_upper = others[j] > 0
    q[j] = cora.upper_rad[j] - 0.12 if toward_upper else cora.lower_rad[j] + 0.12
    others = _compose_at(cora, q, target, "clip", 0.025)
    assert (others[j] > 0) == toward_upper and abs(others[j]) > 2.0, others  # still thrown at that limit
    lim_now = _compose_at(cora, q, target, "combined", 0.0) - others
    lim_ahead = _compose_at(cora, q, target, "combined", 0.025) - others
    assert abs(lim_now[j]) < 1e-9
    assert (lim_ahead[j] < 0) == toward_upper and abs(lim_ahead[j]) > 1e-3


def test_simple_limit_pushes_away_within_b_lim():
    g = forcelets.JointLimitGains()
    for delta in (0.0, 0.05, 0.1, 0.19):
        out, _, _ = call_limits([1.5 - delta, -1.5 + delta, 0.0], [0.0, 0.0, 0.0], "simple", g)
        expected = g.alpha_lim_simple * (1 - sigmoid(delta, g.a_lim, g.b_lim))
        assert out[0] == pytest.approx(-expected) and out[1] == pytest.approx(expected)
        assert out[0] < 0 < out[1] and out[2] == 0.0
    out, _, _ = call_limits([1.5 - g.b_lim, -1.5 + 0.25, 0.0], [5.0, -5.0, 0.0], "simple", g)
    assert np.all(out == 0.0)  # beyond b_lim: nothing, however fast
