"""Issue 28's engine change (docs/EQUATIONS.md § The rate stage): the obstacle forcelet's sub-steps inside
the Euler step (R15), the smooth onset of reaching and orientation (R16), and the rate stage that scales
all but the obstacle and joint-limit shares into the arm's velocity and acceleration limits (R17)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from forcelet_calls import approaching_dq, call_obstacles, obstacle_beside

import forcelets
import scenes
from forcelets.compose import PAPER, RecordRow, RobotArrays, Scratch, Switches, TaskArrays, compose
from forcelets.rate_limits import QUINTIC_JERK_FACTOR, RateGains, rate_stage, rate_window
from forcelets.rates import largest_jerk
from robots.distance import obstacle_arrays

DT = 0.025
XARM7_CASE = 11  # s0-t0-o11: the obstacle forcelet acts


INF = np.inf


def _stage(ddq, safe, dq, v_max, a_max, share=1.0, dt=DT, j_max=None, ddq_prev=None):
    """The stage on plain lists; returns (θ̈, cut, window lo, window hi, kept)."""
    n = len(ddq)
    out = np.array(ddq, dtype=float)
    lo, hi, kept = np.zeros(n), np.zeros(n), np.zeros((2, n))
    jerk = np.full(n, INF) if j_max is None else np.array(j_max, float)
    prev = np.zeros(n) if ddq_prev is None else np.array(ddq_prev, float)
    cut = rate_stage(
        out,
        np.array(safe, float),
        np.array(dq, float),
        prev,
        np.array(v_max, float),
        np.array(a_max, float),
        jerk,
        share,
        dt,
        lo,
        hi,
        kept,
    )
    return out, cut, lo, hi, kept


def _window(dq, ddq_prev, v_max, a_max, j_max, share=1.0, dt=DT):
    return rate_window(dq, ddq_prev, v_max, a_max, j_max, share, dt)


def _quintic_jerk(ddq_steps):
    """The largest quintic jerk (rates.py's) of a movement from rest whose steps' θ̈ are ``ddq_steps``."""
    n = len(ddq_steps) + 1
    q, dq = np.zeros((n, 1)), np.zeros((n, 1))
    for k, a in enumerate(ddq_steps):  # the semi-implicit Euler step (eq. 26)
        dq[k + 1] = dq[k] + DT * a
        q[k + 1] = q[k] + DT * dq[k + 1]
    return float(largest_jerk(np.arange(n) * DT, q, dq).value[0])


def test_kappa_is_the_largest_quintic_jerk_per_change_of_the_steps_acceleration():
    """κ: a change δ of θ̈ from one step to the next gives at most κ δ / Δt of the jerk rates.py measures;
    the alternating pattern reaches it, a single change gives 3.25 δ / Δt, random changes stay below."""
    delta = 1.0
    zigzag = [0.0] * 5 + [delta * (k % 2) for k in range(40)] + [0.0] * 5
    assert _quintic_jerk(zigzag) == pytest.approx(QUINTIC_JERK_FACTOR * delta / DT, rel=1e-9)
    assert _quintic_jerk([0.0] * 10 + [delta] * 20) == pytest.approx(3.25 * delta / DT, rel=1e-9)
    rng = np.random.default_rng(5)
    for _ in range(20):
        steps = np.cumsum(rng.uniform(-delta, delta, 60))
        assert _quintic_jerk(list(steps)) <= QUINTIC_JERK_FACTOR * delta / DT * (1 + 1e-9)


def test_the_acceleration_window_is_the_share_of_the_limit():
    assert _window(0.0, 0.0, INF, 10.0, INF, share=0.9) == pytest.approx((-9.0, 9.0))
    out, cut, *_ = _stage([40.0, -3.0], [0.0, 0.0], [0.0, 0.0], [INF, INF], [10.0, 10.0], share=0.9)
    np.testing.assert_allclose(out, [9.0, -27.0 / 40.0])  # the rest scaled uniformly: direction kept
    assert cut == 0.0


def test_the_velocity_window_looks_ahead_to_braking_under_the_jerk_bound():
    j_max = 200.0
    delta = j_max * DT / QUINTIC_JERK_FACTOR
    braking = -delta + np.sqrt(delta**2 + 2 * delta * 0.1 / DT)  # 0.1 rad/s of room
    assert _window(0.9, 1.5, 1.0, 100.0, j_max)[1] == pytest.approx(braking, rel=1e-12)  # θ̈_prev 1.5: not the jerk's
    assert _window(-0.9, -1.5, 1.0, 100.0, j_max)[0] == pytest.approx(-braking, rel=1e-12)
    # without a jerk bound: the velocity after one Euler step at the limit
    assert _window(0.9, 0.0, 1.0, 100.0, INF)[1] == pytest.approx(0.1 / DT)
    # a joint pushed on at full force: θ̇ reaches the limit and never passes it, the window never empty
    dq, prev, top = 0.0, 0.0, 0.0
    for _ in range(200):
        out, *_, lo, hi, _ = _stage([50.0], [0.0], [dq], [1.0], [100.0], j_max=[j_max], ddq_prev=[prev])
        assert lo[0] <= hi[0] and abs(out[0] - prev) <= delta * (1 + 1e-12)
        dq, prev = dq + DT * out[0], out[0]
        top = max(top, dq)
    assert 0.99 < top <= 1.0 + 1e-12


def test_the_jerk_window_is_the_previous_acceleration_plus_minus_delta():
    j_max = 500.0
    delta = 0.95 * j_max * DT / QUINTIC_JERK_FACTOR
    assert _window(0.0, 5.0, INF, 20.0, j_max, share=0.95) == pytest.approx((5.0 - delta, 5.0 + delta))
    # the sum asks for −20: θ̈ falls by δ this step
    out, *_ = _stage([-20.0], [0.0], [0.0], [INF], [20.0], share=0.95, j_max=[j_max], ddq_prev=[5.0])
    assert out[0] == pytest.approx(5.0 - delta)
    # at the start (θ̈_prev = 0, at rest) the first step moves θ̈ by at most δ
    out, *_ = _stage([15.0], [0.0], [0.0], [INF], [20.0], share=0.95, j_max=[j_max])
    assert out[0] == pytest.approx(delta)


def test_the_rest_is_scaled_to_zero_before_the_safe_share_loses_anything():
    # safe 4 within the limit 5, the rest 8 on joint 0: the rest scaled to 1/8, safe whole
    out, cut, _, _, kept = _stage([12.0, 1.0], [4.0, 0.0], [0.0, 0.0], [INF, INF], [5.0, 5.0])
    np.testing.assert_allclose(out, [5.0, 1.0 / 8.0])
    assert cut == 0.0 and kept[0].tolist() == [1.0, 1.0] and kept[1] == pytest.approx([1 / 8, 1 / 8])
    # safe alone at the limit: the rest gets nothing there, safe whole; a joint held at its window's end
    # does not hold the others back
    out, cut, *_ = _stage([9.0, 1.0], [5.0, 0.0], [0.0, 0.0], [INF, INF], [5.0, 5.0])
    np.testing.assert_allclose(out, [5.0, 1.0])
    # safe beyond the limit on joint 0: the rest gets nothing there, safe held at the window's end (cut);
    # pass 1 gives joint 1 half its safe share (s₁ = 0.5), pass 2 the rest of it where there is room
    out, cut, *_ = _stage([11.0, 2.0], [10.0, 2.0], [0.0, 0.0], [INF, INF], [5.0, 5.0])
    np.testing.assert_allclose(out, [5.0, 2.0])
    assert cut == 1.0
    out, cut, *_ = _stage([11.0, 2.0], [10.0, 2.0], [0.0, 0.0], [INF, 0.025], [5.0, 5.0])  # joint 1: 1 rad/s² room
    np.testing.assert_allclose(out, [5.0, 1.0])  # s₁ = 0.5 by both windows; nothing left for pass 2
    # the rest may pull a joint that safe holds at an end back into the window, never push it past
    out, *_ = _stage([3.0, 0.0], [10.0, 0.0], [0.0, 0.0], [INF, INF], [5.0, 5.0])
    np.testing.assert_allclose(out, [3.0, 0.0])
    # within every window: untouched, bit for bit; off (share 0): untouched whatever the limits
    ddq = [0.3, -0.2]
    out, cut, _, _, kept = _stage(ddq, [0.1, 0.0], [0.0, 0.0], [1.0, 1.0], [5.0, 5.0], j_max=[500.0, 500.0])
    assert out.tolist() == ddq and cut == 0.0 and kept.tolist() == [[1.0, 1.0], [1.0, 1.0]]
    out, *_ = _stage([90.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, 1.0], [5.0, 5.0], share=0.0)
    assert out.tolist() == [90.0, 0.0]


def test_the_safe_share_is_scaled_about_the_windows_point_nearest_zero():
    """θ̈_prev 5, δ 1: the window [4, 6] excludes 0; pass 1 takes a safe share of 8 on joint 0 to 6 and joint
    1's safe 1 by the same share of its way from its c (0) — direction kept about c; pass 2 gives joint 1 the
    rest of it."""
    j_max = [QUINTIC_JERK_FACTOR / DT] * 2  # δ = 1 with share 1
    out, cut, lo, hi, kept = _stage(
        [8.0, 1.0], [8.0, 1.0], [0.0, 0.0], [INF, INF], [20.0, 20.0], j_max=j_max, ddq_prev=[5.0, 0.0]
    )
    np.testing.assert_allclose([lo[0], hi[0]], [4.0, 6.0])
    np.testing.assert_allclose(kept[0], [6.0 / 8.0, 0.5])  # a₁ = c + s₁ (safe − c), s₁ = (6 − 4) / (8 − 4)
    np.testing.assert_allclose(out, [6.0, 1.0])
    assert cut == 1.0


def test_the_stage_allocates_nothing():
    """The stage runs in every step: its compiled code holds no allocation."""
    import numba

    fresh = numba.njit(rate_stage.py_func)  # not from the cache, so that its code can be read
    args = [
        np.ones(2),
        np.zeros(2),
        np.zeros(2),
        np.zeros(2),
        np.ones(2),
        np.ones(2),
        np.ones(2),
        0.95,
        DT,
        np.zeros(2),
        np.zeros(2),
        np.zeros((2, 2)),
    ]
    fresh(*args)
    llvm = fresh.inspect_llvm(fresh.signatures[0])
    assert not re.search(r"call [^\n]*rate_window", llvm)  # the window inlined: all of the stage's code is here
    assert "NRT_MemInfo_alloc" not in llvm and "NRT_Allocate" not in llvm

    @numba.njit
    def allocating(x):
        return np.zeros(x.shape[0]) + x

    allocating(np.ones(2))  # the check sees an allocation where there is one
    assert "NRT_MemInfo_alloc" in allocating.inspect_llvm(allocating.signatures[0])


def test_an_xarm7_movement_near_its_obstacle_stays_within_its_jerk_limit():
    """The xArm7's 500 rad/s³ at 1 kHz (forcelets/rates.py's quintics) held by construction, as its
    velocity and acceleration, on a survey case whose obstacle forcelet acts."""
    from scenes import survey

    scene = survey.case(XARM7_CASE, robot="xarm7")
    traj = scenes.simulate(scene)
    v = traj.verdict
    assert traj.scalars[:, list(forcelets.SCALARS).index("mag_obstacles")].max() > 1.0
    assert v.reached and v.outcome == "reached"
    assert v.jerk_ratio <= 0.95 * (1 + 1e-9)
    assert v.acceleration_ratio <= 0.95 * (1 + 1e-9) and v.velocity_ratio <= 0.95 * (1 + 1e-9)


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
    compose(
        kin, arm, task, gains, sw.codes(), np.zeros(8), RecordRow.new(8, len(cora.segments)), Scratch.new(8), DT, parts
    )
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
    compose(
        kin,
        arm,
        task,
        gains.replace(substeps_obs=1.0),
        sw.codes(),
        np.zeros(8),
        RecordRow.new(8, len(cora.segments)),
        Scratch.new(8),
        DT,
        parts,
    )
    np.testing.assert_allclose(parts[2], shares[0], atol=1e-12)


def test_reaching_and_orientation_fade_in_over_the_onset(cora, q_start):
    """R16: at t = 0 reaching and orientation give nothing, at t = onset_s / 2 half (σ of eq. 5), from
    onset_s on all of it (the rate stage off: from rest its jerk window would hold the shares back)."""
    kin = cora.kinematics(q_start.copy(), np.zeros(8))
    gains = forcelets.Gains().replace(rate_share=0.0)
    task = TaskArrays(kin.p_world_tool + np.array([0.2, 0.1, 0.0]), np.array([0.0, 1.0, 0.0]), obstacle_arrays([]))
    arm = RobotArrays.of(cora)
    sw = Switches(obstacles=False).codes()

    def shares(t_s):
        parts = np.zeros((5, 8))
        compose(
            kin, arm, task, gains, sw, np.zeros(8), RecordRow.new(8, len(cora.segments)), Scratch.new(8), DT, parts, t_s
        )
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


def test_the_movements_own_jerk_bound_narrows_the_jerk_window_where_the_arms_is_higher():
    """``jerk_smooth_rad_s3``: the jerk window's δ from the smaller of the arm's limit and the movement's own
    bound (0: the arm's alone); a step's θ̈ then changes by less than 2 rad/s², so it cannot flip from above
    1 rad/s² to below −1 (no chatter: forcelets/rates.py's count) whatever the forcelets ask."""
    smooth = 500.0
    delta_smooth = smooth * DT / QUINTIC_JERK_FACTOR
    lo, hi = rate_window(0.0, 1.5, INF, 20.0, 7500.0, 1.0, DT, smooth)
    assert (lo, hi) == pytest.approx((1.5 - delta_smooth, 1.5 + delta_smooth))
    assert delta_smooth < 2.0  # a flip across ±1 rad/s² needs a change above 2
    # the arm's own lower: the arm's (the xArm7's 500 against a smoother 1000 asked)
    lo, hi = rate_window(0.0, 0.0, INF, 20.0, 500.0, 1.0, DT, 1000.0)
    assert hi == pytest.approx(500.0 * DT / QUINTIC_JERK_FACTOR)
    # off (0): the arm's limit alone
    lo, hi = rate_window(0.0, 0.0, INF, 100.0, 7500.0, 1.0, DT, 0.0)
    assert hi == pytest.approx(7500.0 * DT / QUINTIC_JERK_FACTOR)
    assert RateGains().jerk_smooth_rad_s3 == smooth and PAPER.rate_limits.jerk_smooth_rad_s3 == 0.0


def test_a_chattering_panda_case_is_smooth_with_the_movements_jerk_bound():
    """s1-t11-o0 on the Panda (one of the reached movements whose θ̈ swings through zero at the arm's limits alone): with the arm's jerk
    limit alone its θ̈ still swings through zero between steps; with the movement's own bound it does not,
    and it still reaches."""
    from scenes.survey.run import simulate_case

    off = simulate_case("s1-t11-o0", "panda", gains={"jerk_smooth_rad_s3": 0.0})
    on = simulate_case("s1-t11-o0", "panda")
    assert on["outcome"] == "reached" and on["chatter_steps"] == 0
    assert off["chatter_steps"] > 0, off
