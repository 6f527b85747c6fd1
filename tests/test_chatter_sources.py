"""The Panda's chatter sources removed in the reaching forcelet (docs/MEASUREMENTS.md § chatter-sources-panda):
the turn's acceleration of eq. 8 swung through the near-singular inverse of λ_s = 0.1 m (now 0.3 m). The
heading at rest (R18, off by default) is tested on the forcelet itself (tests/test_forcelets_reaching.py)."""

from __future__ import annotations

import numpy as np

from forcelets.breakdown import FORCELETS, I_REACHING, breakdown, target_at_row
from forcelets.rates import chatter_steps, step_accelerations
from scenes.simulation import simulate
from scenes.survey import design

CASE = "s0-t5-o19"  # an even-indexed survey case (154) that chattered once at λ_s = 0.1 m


def _flip_steps(ddq):
    a, b = ddq[:-1], ddq[1:]
    return (a * b < 0.0) & (np.abs(a) > 1.0) & (np.abs(b) > 1.0)


def test_the_reaching_swing_through_the_near_singular_inverse_is_gone():
    """At λ_s = 0.1 m joint 4's θ̈ swings from −3.8 to +3.3 rad/s² in one step, the reaching share's jump;
    at the default 0.3 m the same case reaches its target without a chatter step. Both with the rate
    stage's jerk window at the arm's own limit (``jerk_smooth_rad_s3`` 0), which would otherwise spread the
    swing over a few steps whatever λ_s is, and the final pull at its value of then (0.25 m/s²)."""
    scene = design.case(CASE, "panda").with_gains(jerk_smooth_rad_s3=0.0, min_pull_m_s2=0.25)
    traj = simulate(scene)
    assert traj.verdict.reached and traj.verdict.chatter_steps == 0
    assert chatter_steps(step_accelerations(traj.dq, scene.dt_s)) == 0

    before = scene.with_gains(damping_pos_singular=0.1)
    old = simulate(before)
    ddq = step_accelerations(old.dq, before.dt_s)
    flips = _flip_steps(ddq)
    assert old.verdict.chatter_steps >= 1 and flips.any()
    k, j = (int(x) for x in np.argwhere(flips)[0])
    robot, task, gains, sw = before.load_robot(), before.task(), before.gains(), before.switches.codes()
    parts = []
    for row in (k, k + 1):
        target = target_at_row(old.goals, old.goal_switch_t, task.target_position, before.dt_s, row)
        b = breakdown(robot, task.arrays()._replace(target_position=target), gains, sw, old.q[row], old.dq[row],
                      before.dt_s, t_s=float(old.t[row]))
        np.testing.assert_allclose(b.ddq, ddq[row], atol=1e-9)  # the breakdown is the recorded step
        parts.append(b.ddq_parts[:, j])
    jump = parts[1] - parts[0]
    assert int(np.argmax(np.abs(jump))) == I_REACHING, dict(zip(FORCELETS, jump))
    assert abs(jump[I_REACHING]) > 2.0  # rad/s² in one 25 ms step

