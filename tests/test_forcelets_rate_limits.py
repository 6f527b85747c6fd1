"""Issue 28's engine change (docs/EQUATIONS.md § The rate stage): the obstacle forcelet's sub-steps inside
the Euler step (R15), the smooth onset of reaching and orientation (R16), and the rate stage that scales
all but the obstacle and joint-limit shares into the arm's velocity and acceleration limits (R17)."""

from __future__ import annotations

import numpy as np
import pytest
from forcelet_calls import approaching_dq, call_obstacles, obstacle_beside

import forcelets
import scenes
from forcelets.compose import RecordRow, RobotArrays, Scratch, Switches, TaskArrays, compose
from forcelets.rate_limits import rate_stage
from robots.distance import obstacle_arrays

DT = 0.025


def _stage(ddq, safe, dq, v_max, a_max, share=1.0, dt=DT):
    out = np.array(ddq, dtype=float)
    s = rate_stage(out, np.array(safe, float), np.array(dq, float), np.array(v_max, float),
                   np.array(a_max, float), share, dt)
    return out, s


def test_the_rate_stage_scales_the_rest_into_the_acceleration_limit_and_keeps_the_safe_share():
    # joint 0: the rest 9 over a limit of 5 (safe 1: the rest may add 4 of its 8); joint 1: within
    out, s = _stage([9.0, 1.0], [1.0, 0.0], [0.0, 0.0], [np.inf, np.inf], [5.0, 5.0])
    assert s == pytest.approx(0.5)
    np.testing.assert_allclose(out, [5.0, 0.5])
    # the safe share alone past the limit: kept whole, the rest only where it pulls back
    out, s = _stage([7.0, 2.0], [8.0, 0.0], [0.0, 0.0], [np.inf, np.inf], [5.0, 5.0])
    assert s == 1.0  # the rest (−1 on joint 0) pulls joint 0 back toward its limit
    np.testing.assert_allclose(out, [7.0, 2.0])
    out, s = _stage([9.0, 2.0], [8.0, 0.0], [0.0, 0.0], [np.inf, np.inf], [5.0, 5.0])
    assert s == 0.0 and out.tolist() == [8.0, 0.0]
    # within every limit: untouched, bit for bit
    ddq = [0.3, -0.2]
    out, s = _stage(ddq, [0.1, 0.0], [0.0, 0.0], [1.0, 1.0], [5.0, 5.0])
    assert s == 1.0 and out.tolist() == ddq
    # off (share 0): untouched whatever the limits
    out, s = _stage([90.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [5.0, 5.0], share=0.0)
    assert out.tolist() == [90.0, 0.0]


def test_the_rate_stage_keeps_the_velocity_after_the_step_within_its_limit():
    # θ̇ 0.95 of a 1 rad/s limit: the step may add at most 0.05 rad/s, θ̈ ≤ 2 rad/s²
    out, s = _stage([4.0], [0.0], [0.95], [1.0], [10.0])
    assert 0.95 + DT * out[0] == pytest.approx(1.0)
    # a share of the limits
    out, s = _stage([40.0], [0.0], [0.0], [np.inf], [10.0], share=0.9)
    assert out[0] == pytest.approx(9.0)
    # past the velocity limit by more than a step's braking: braked at the acceleration limit
    out, s = _stage([3.0], [0.0], [2.0], [1.0], [10.0])
    assert out[0] <= 0.0 or s == 0.0


def _obstacle_state(cora, q_start, rng_seed=3):
    obs, _, J_q, d_hat = obstacle_beside(cora, q_start, "sphere", 0.02)
    dq, _ = approaching_dq(J_q, d_hat, 0.3, 0.3, np.random.default_rng(rng_seed))
    return obs, cora.kinematics(q_start.copy(), dq)


def test_the_obstacle_share_is_the_mean_over_its_substeps(cora, q_start):
    """R15: F_obs the mean of F_obs(θ̇') over n sub-steps, θ̇' ← θ̇' + h (F_before + F_obs(θ̇')), the
    kinematics frozen; F_before the shares composed before it (reaching, orientation: switched off here,
    so none) — against the sub-steps taken here in Python with the forcelet called alone."""
    obs, kin = _obstacle_state(cora, q_start)
    gains = forcelets.Gains().replace(rate_share=0.0, task_null_share=0.0)
    sw = Switches(reaching=False, orientation=False, damping="off")
    target = kin.p_world_tool + np.array([0.3, 0.0, 0.0])
    task = TaskArrays(target, np.array([0.0, 0.0, 1.0]), obstacle_arrays([obs]))
    arm = RobotArrays.of(cora)
    parts = np.zeros((5, 8))
    n_sub = int(gains.obstacles.substeps_obs)
    compose(kin, arm, task, gains, sw.codes(), np.zeros(8), RecordRow.new(8, len(cora.segments)),
            Scratch.new(8), DT, parts)
    dq_sub, shares = kin.dq.copy(), []
    for _ in range(n_sub):
        state = cora.kinematics(kin.q.copy(), dq_sub)
        f, _, _ = call_obstacles(cora, state, obs, gains.obstacles)
        shares.append(f)
        dq_sub = dq_sub + DT / n_sub * f
    expected = np.mean(shares, axis=0)
    assert np.linalg.norm(shares[0]) > 1.0  # the forcelet acts at full strength at first ...
    assert np.linalg.norm(shares[0] - shares[-1]) > 0.1 * np.linalg.norm(shares[0])  # ... and less as it turns u
    np.testing.assert_allclose(parts[2], expected, atol=1e-9)
    # one sub-step: the forcelet at θ̇, as before R15
    compose(kin, arm, task, gains.replace(substeps_obs=1.0), sw.codes(), np.zeros(8),
            RecordRow.new(8, len(cora.segments)), Scratch.new(8), DT, parts)
    np.testing.assert_allclose(parts[2], shares[0], atol=1e-12)


def test_reaching_and_orientation_fade_in_over_the_onset(cora, q_start):
    """R16: at t = 0 reaching and orientation give nothing, at t = onset_s / 2 half (σ of eq. 5), from
    onset_s on all of it."""
    kin = cora.kinematics(q_start.copy(), np.zeros(8))
    gains = forcelets.Gains()
    task = TaskArrays(kin.p_world_tool + np.array([0.2, 0.1, 0.0]), np.array([0.0, 1.0, 0.0]), obstacle_arrays([]))
    arm = RobotArrays.of(cora)
    sw = Switches(obstacles=False).codes()

    def shares(t_s):
        parts = np.zeros((5, 8))
        compose(kin, arm, task, gains, sw, np.zeros(8), RecordRow.new(8, len(cora.segments)), Scratch.new(8),
                DT, parts, t_s)
        return parts[:2]

    full = shares(np.inf)
    assert np.abs(full).max() > 0.1
    np.testing.assert_array_equal(shares(0.0), 0.0)
    np.testing.assert_allclose(shares(0.5 * gains.reaching.onset_s), 0.5 * full, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(shares(gains.reaching.onset_s), full)


def _chatter_steps(ddq, threshold=1.0):
    a, b = ddq[:-1], ddq[1:]
    return int(np.count_nonzero(((a * b < 0) & (np.abs(a) > threshold) & (np.abs(b) > threshold)).any(axis=1)))


def test_the_panda_default_movement_has_no_chatter_and_stays_within_its_limits():
    """Issue 28's example: ``default-panda`` reached 17 rad/s² on joint 2 (2.3 × its limit) and its obstacle
    forcelet bounced; now every step's θ̈ is within the acceleration limits and none flips sign with more
    than 1 rad/s² on both sides."""
    scene = scenes.load_bundled("default-panda")
    traj = scenes.simulate(scene)
    robot = scene.load_robot()
    ddq = np.diff(traj.dq, axis=0) / float(scene.dt_s)
    assert traj.verdict.reached
    assert _chatter_steps(ddq) == 0
    assert np.all(np.abs(ddq) <= np.asarray(robot.rate_limits.acceleration_rad_s2) * (1 + 1e-9))
    assert np.all(np.abs(traj.dq) <= np.asarray(robot.rate_limits.velocity_rad_s) * (1 + 1e-9))
    assert traj.scalars[:, list(forcelets.SCALARS).index("mag_obstacles")].max() > 0  # the obstacle acted
