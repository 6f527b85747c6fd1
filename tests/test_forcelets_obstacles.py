"""The obstacle avoidance forcelet (forcelets/obstacles.py, eq. 16 and its extensions): its zero set
(beyond b_δ, moving away, at rest beyond b_push), the push f_obs ê on an approaching segment beside a
sphere, a cylinder and a box, its sum over obstacles, the broad phase (the same forces and clearances
as every pair, among many obstacles), the cut of a turn ahead of a moving obstacle, and the keep-off
of the tool's task near the target. The expected values are computed here, independently
of the forcelet's code, from docs/EQUATIONS.md § Obstacle avoidance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from forcelet_calls import SEGMENT, approaching_dq, call_obstacles, obstacle_beside, unit

import forcelets
from forcelets.common import sigmoid
from forcelets.obstacles import (
    BROAD_PHASE_SLACK_M,
    ObstaclePairs,
    keep_off_tool_task,
    obstacle_avoidance,
    tool_task_rows,
)
from robots.distance import clearance_lower_bound, obstacle_arrays
from robots.geometry import Box, Cylinder, Sphere


def expected_obstacle_push(u, d_hat, delta, g):
    """f_obs ê from docs/EQUATIONS.md (eq. 16), computed here: the magnitude and the Cartesian direction."""
    speed = np.linalg.norm(u)
    m = u @ d_hat
    psi = math.acos(np.clip(m / speed, -1, 1))
    f = g.alpha_obs * (1 - sigmoid(delta, g.a_delta, g.b_delta)) * (1 - sigmoid(psi, g.a_psi, g.b_psi)) \
        * sigmoid(m, g.a_m, g.b_m)
    u_hat = u / speed
    e = -unit(d_hat - (d_hat @ u_hat) * u_hat)
    e = unit(e + g.kappa_up * np.array([0, 0, 1.0]))
    return f, e


@pytest.mark.parametrize("shape", ["sphere", "cylinder", "box"])
def test_obstacle_is_exactly_zero_beyond_b_delta(cora, q_start, shape):
    g = forcelets.ObstacleGains()
    obs, mid, J_q, d_hat = obstacle_beside(cora, q_start, shape, g.b_delta + 0.002)
    dq, _ = approaching_dq(J_q, d_hat, 0.3, 0.0, np.random.default_rng(0))
    kin = cora.kinematics(q_start, dq)
    F, total, clearance = call_obstacles(cora, kin, obs, g)
    assert clearance[SEGMENT] == pytest.approx(g.b_delta + 0.002, abs=1e-6)
    assert total == 0.0 and np.all(F == 0.0)
    # just inside the range the same approach is pushed back
    obs, mid, J_q, d_hat = obstacle_beside(cora, q_start, shape, g.b_delta - 0.01)
    F, total, _ = call_obstacles(cora, kin, obs, g)
    assert total > 0.0 and np.any(F != 0.0)


@pytest.mark.parametrize("shape", ["sphere", "cylinder", "box"])
def test_obstacle_is_exactly_zero_when_the_segment_moves_away(cora, q_start, shape):
    g = forcelets.ObstacleGains()
    obs, mid, J_q, d_hat = obstacle_beside(cora, q_start, shape, 0.02)
    rng = np.random.default_rng(1)
    for psi in (math.pi, 0.75 * math.pi, 0.55 * math.pi):  # moving away, m < 0
        dq, u = approaching_dq(J_q, d_hat, 0.2, psi, rng)
        F, total, clearance = call_obstacles(cora, cora.kinematics(q_start, dq), obs, g)
        assert clearance[SEGMENT] == pytest.approx(0.02, abs=1e-6)
        assert total == 0.0 and np.all(F == 0.0)
    F, total, _ = call_obstacles(cora, cora.kinematics(q_start, np.zeros(8)), obs, g)
    assert total == 0.0 and np.all(F == 0.0)  # at rest (m = 0) as well


@pytest.mark.parametrize("shape", ["sphere", "cylinder", "box"])
@pytest.mark.parametrize("psi", [0.3, 0.6, 1.0])
def test_obstacle_pushes_an_approaching_segment_away(cora, q_start, shape, psi):
    """Approaching within range: f_obs as in docs/EQUATIONS.md; J_q F = f ê exactly with λ_obs = 0, and
    with the default λ_obs the realised acceleration of the closest point still reduces the approach
    speed (a component away from the obstacle) and turns u away from it."""
    rng = np.random.default_rng(2)
    delta = 0.03
    obs, mid, J_q, d_hat = obstacle_beside(cora, q_start, shape, delta)
    dq, u = approaching_dq(J_q, d_hat, 0.2, psi, rng)
    kin = cora.kinematics(q_start, dq)
    np.testing.assert_allclose(J_q @ dq, u, atol=1e-12)
    g0 = forcelets.ObstacleGains(damping_obs=0.0)
    f, e = expected_obstacle_push(u, d_hat, delta, g0)
    assert f > 0
    F0, total, clearance = call_obstacles(cora, kin, obs, g0)
    assert total == pytest.approx(f, rel=1e-6)
    np.testing.assert_allclose(J_q @ F0, f * e, atol=1e-6 * f)

    g = forcelets.ObstacleGains()
    F, total, _ = call_obstacles(cora, kin, obs, g)
    acc = J_q @ F  # the forcelet's share of the closest point's acceleration
    assert acc @ d_hat < 0  # dm/dt < 0: the approach slows
    u_hat = unit(u)
    away_perp = -(d_hat - (d_hat @ u_hat) * u_hat)
    assert acc @ away_perp > 0  # ψ grows: u turns away from the obstacle
    assert acc @ e > 0.5 * np.linalg.norm(acc)


def test_obstacle_forcelet_sums_over_obstacles(cora, q_start):
    rng = np.random.default_rng(4)
    g = forcelets.ObstacleGains()
    o1, _, J_q, d_hat = obstacle_beside(cora, q_start, "sphere", 0.03)
    dq, _ = approaching_dq(J_q, d_hat, 0.2, 0.5, rng)
    kin = cora.kinematics(q_start, dq)
    o2 = Sphere([3.0, 3.0, 3.0], 0.1)  # far away
    o3, _, _, _ = obstacle_beside(cora, q_start, "box", 0.05)
    parts = [call_obstacles(cora, kin, o, g) for o in (o1, o2, o3)]
    out = np.zeros(8)
    clearance = np.zeros(len(cora.segments))
    total = obstacle_avoidance(kin.points_world, kin.J_points, kin.dq, cora.segment_radii_m,
                               obstacle_arrays([o1, o2, o3]), g, out, clearance, ObstaclePairs.new(8, 3 * len(cora.segments)))
    np.testing.assert_allclose(out, sum(p[0] for p in parts), atol=1e-12)
    assert total == pytest.approx(sum(p[1] for p in parts))
    np.testing.assert_allclose(clearance, np.minimum.reduce([p[2] for p in parts]))


def _crowd(rng, points, m):
    """M random obstacles (turned boxes, boards, turned cylinders, spheres) about random points of the
    arm, 0–0.4 m off, a third of them moving (their velocities as forcelets/motion.py writes them)."""
    obstacles = []
    for i in range(m):
        c = points[rng.integers(len(points))] + rng.uniform(-0.4, 0.4, 3)
        q = rng.normal(size=4) + 1e-3
        kind = i % 4
        if kind == 0:
            obstacles.append(Box(c, rng.uniform(0.02, 0.3, 3), orientation=q / np.linalg.norm(q)))
        elif kind == 1:  # a board
            obstacles.append(Box(c, [rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0), 0.04], axis=rng.normal(size=3) + 1e-3))
        elif kind == 2:
            obstacles.append(Cylinder(c, rng.normal(size=3) + 1e-3, rng.uniform(0.01, 0.08), rng.uniform(0.05, 0.6)))
        else:
            obstacles.append(Sphere(c, rng.uniform(0.01, 0.1)))
    arrays = obstacle_arrays(obstacles)
    arrays.velocity[: m // 3] = rng.uniform(-0.2, 0.2, (m // 3, 3))
    return arrays


def _avoid(arm, kin, arrays, g, slack_m):
    n, n_seg = arm.n_joints, len(arm.segments)
    out, clearance = np.zeros(n), np.zeros(n_seg)
    total = obstacle_avoidance(kin.points_world, kin.J_points, kin.dq, arm.segment_radii_m, arrays, g, out,
                               clearance, ObstaclePairs.new(n, n_seg * arrays.kind.shape[0]), slack_m)
    return out, total, clearance


@pytest.mark.parametrize("gains", ["default", "wide b_delta", "push wider than b_delta", "no push"])
def test_broad_phase_gives_the_forces_and_clearances_of_every_pair(panda, gains):
    """Random states of the Panda among 24 random obstacles: the forcelet with its broad phase and
    with it off (a slack of +inf: every pair computed) give bit-identical θ̈, Σ f_obs and clearances
    (the sum's order kept), while the bound rules out many pairs and some still act."""
    g = forcelets.ObstacleGains()
    g = {"default": g, "wide b_delta": g._replace(b_delta=0.25), "no push": g._replace(alpha_push=0.0),
         "push wider than b_delta": g._replace(b_delta=0.03, b_push=0.12)}[gains]
    reach = max(g.b_delta, g.b_push if g.alpha_push > 0 else 0.0)
    rng = np.random.default_rng(27)
    skipped = acting = 0
    for _ in range(25):
        q = rng.uniform(panda.lower_rad, panda.upper_rad)
        kin = panda.kinematics(q, rng.normal(scale=0.8, size=panda.n_joints))
        arrays = _crowd(rng, kin.points_world, 24)
        out, total, clearance = _avoid(panda, kin, arrays, g, BROAD_PHASE_SLACK_M)
        out_all, total_all, clearance_all = _avoid(panda, kin, arrays, g, math.inf)
        assert np.array_equal(out, out_all)
        assert total == total_all
        assert np.array_equal(clearance, clearance_all)
        acting += total > 0.0
        for k in range(len(panda.segments)):
            a, b = kin.points_world[2 * k], kin.points_world[2 * k + 1]
            threshold = max(reach, clearance[k]) + BROAD_PHASE_SLACK_M
            skipped += sum(clearance_lower_bound(a, b, arrays, m) - panda.segment_radii_m[k] >= threshold
                           for m in range(24))
    assert skipped > 0.3 * 25 * 24 * len(panda.segments)
    assert acting >= 5


def test_broad_phase_leaves_a_non_finite_state_to_every_pair(panda):
    """A segment point that is not finite (a diverging run): the same NaNs as every pair computed."""
    rng = np.random.default_rng(5)
    kin = panda.kinematics(panda.start_posture_rad, rng.normal(size=panda.n_joints))
    arrays = _crowd(rng, kin.points_world, 12)
    kin.points_world[3] = [np.nan, 0.0, np.inf]
    g = forcelets.ObstacleGains()
    for a, b in zip(_avoid(panda, kin, arrays, g, BROAD_PHASE_SLACK_M), _avoid(panda, kin, arrays, g, math.inf)):
        assert np.array_equal(a, b, equal_nan=True)


@pytest.mark.parametrize("shape", ["sphere", "cylinder", "box"])
def test_push_away_acts_on_a_resting_segment_only_within_b_push(cora, q_start, shape):
    """The push-away extension: a segment at rest (w_m = 0, so eq. 16 is zero) closer than b_push is
    pushed straight away, α_push (1 − σ(δ, 0, b_push)) along −d̂; beyond b_push, and with α_push = 0
    (the paper), nothing acts."""
    g = forcelets.ObstacleGains()
    assert g.alpha_push > 0
    at_rest = cora.kinematics(q_start, np.zeros(8))
    delta = 0.4 * g.b_push
    obs, mid, J_q, d_hat = obstacle_beside(cora, q_start, shape, delta)
    g0 = g._replace(damping_obs=0.0)
    F, total, _ = call_obstacles(cora, at_rest, obs, g0)
    push = g.alpha_push * (1 - sigmoid(delta, 0.0, g.b_push))
    assert total == pytest.approx(push, rel=1e-9)
    np.testing.assert_allclose(J_q @ F, -push * d_hat, atol=1e-6 * push)
    F, _, _ = call_obstacles(cora, at_rest, obs, g)
    assert (J_q @ F) @ d_hat < 0  # with λ_obs too: away from the obstacle
    F, total, _ = call_obstacles(cora, at_rest, obs, g._replace(alpha_push=0.0))
    assert total == 0.0 and np.all(F == 0.0)
    obs, _, _, _ = obstacle_beside(cora, q_start, shape, g.b_push + 0.002)
    F, total, _ = call_obstacles(cora, at_rest, obs, g)
    assert total == 0.0 and np.all(F == 0.0)


def call_obstacles_moving(cora, kin, obstacle, v_obstacle, g):
    """:func:`call_obstacles` with the obstacle moving at ``v_obstacle`` (m/s, world)."""
    arrays = obstacle_arrays([obstacle])
    arrays.velocity[0] = v_obstacle
    out = np.zeros(8)
    total = obstacle_avoidance(kin.points_world, kin.J_points, kin.dq, cora.segment_radii_m, arrays, g, out,
                               np.full(len(cora.segments), np.inf), ObstaclePairs.new(8, len(cora.segments)))
    return out, total


def test_a_turn_leading_ahead_of_a_moving_obstacle_is_cut(cora, q_start):
    """Moving obstacles (an extension): eq. 16 reads u = J_q θ̇ − v_O; of the turn ê, its lead along the
    obstacle's motion across u, ⟨ê, p̂⟩ > 0 with p̂ = v_O ⊥ û, is cut by ``ahead_cut`` before ê is
    normalised (docs/EQUATIONS.md); a turn that already passes behind, and every turn near an obstacle
    at rest, is left as it was."""
    delta, psi = 0.03, 0.5
    obs, mid, J_q, d_hat = obstacle_beside(cora, q_start, "sphere", delta)  # d̂ horizontal
    side = unit(np.cross(d_hat, [0, 0, 1.0]))  # horizontal, ⟂ d̂
    w = 0.2 * (math.cos(psi) * d_hat + math.sin(psi) * side)  # the paper's turn: ê ∝ −sin ψ d̂ + cos ψ side
    dq = np.linalg.pinv(J_q) @ w
    kin = cora.kinematics(q_start, dq)
    g = forcelets.ObstacleGains(damping_obs=0.0)  # J_q F = f ê exactly
    assert g.ahead_cut > 0 and forcelets.PAPER.obstacles.ahead_cut == 0.0
    for v_o, cut in ((0.05 * side, True), (-0.05 * side, False)):
        u = w - v_o
        f, e_paper = expected_obstacle_push(u, d_hat, delta, g)
        u_hat = unit(u)
        p = v_o - (v_o @ u_hat) * u_hat
        p_hat = unit(p)
        e = -unit(d_hat - (d_hat @ u_hat) * u_hat)
        lead = e @ p_hat
        assert lead > 0.9 if cut else lead < -0.9
        F_paper, total_paper = call_obstacles_moving(cora, kin, obs, v_o, g._replace(ahead_cut=0.0))
        np.testing.assert_allclose(J_q @ F_paper, f * e_paper, atol=1e-6 * f)
        F, total = call_obstacles_moving(cora, kin, obs, v_o, g)
        assert total == total_paper == pytest.approx(f, rel=1e-6)  # the magnitude is eq. 16's
        if not cut:
            np.testing.assert_array_equal(F, F_paper)
            continue
        h = g.ahead_cut * sigmoid(np.linalg.norm(p), 0.0, g.b_ahead) * lead
        up = unit(np.array([0, 0, 1.0]) - u_hat[2] * u_hat)  # ẑ ⟂ u
        e_cut = e - h * p_hat + g.ahead_rise * h * up
        np.testing.assert_allclose(J_q @ F, f * unit(e_cut + g.kappa_up * np.array([0, 0, 1.0])), atol=1e-6 * f)
        assert (J_q @ F) @ p_hat < 0.6 * (J_q @ F_paper) @ p_hat  # less of a lead, more of a rise
        assert (J_q @ F)[2] > 3.0 * (J_q @ F_paper)[2] > 0.0
        F_whole, _ = call_obstacles_moving(cora, kin, obs, v_o, g._replace(ahead_cut=1.0))
        assert abs((J_q @ F_whole) @ p_hat) < 1e-6 * f  # the whole cut: no lead at all
    # an obstacle at rest: the cut is not even looked at
    at_rest = call_obstacles(cora, kin, obs, forcelets.ObstacleGains())
    np.testing.assert_array_equal(at_rest[0], call_obstacles(cora, kin, obs, forcelets.ObstacleGains(ahead_cut=0.0))[0])


def test_tool_task_rows_are_position_and_the_two_tilt_rates():
    """With J_ω = [I 0] the tilt rows are the unit vectors e_a, e_b: orthonormal and ⊥ a_obj, so a turn
    about a_obj is not part of the task."""
    rng = np.random.default_rng(11)
    for axis in ([0, 0, 1.0], [1.0, 0, 0], unit(rng.normal(size=3)), unit([0.95, 0.1, 0.3])):
        axis = np.asarray(axis)
        J_tool = rng.normal(size=(3, 8))
        J_omega = np.hstack([np.eye(3), np.zeros((3, 5))])
        T = np.zeros((5, 8))
        tool_task_rows(J_tool, J_omega, axis, T)
        np.testing.assert_array_equal(T[:3], J_tool)
        E = T[3:, :3]
        np.testing.assert_allclose(E @ E.T, np.eye(2), atol=1e-12)
        np.testing.assert_allclose(E @ axis, 0.0, atol=1e-12)


@pytest.mark.parametrize("d", [0.0, 0.02, 0.2])
def test_obstacle_forcelet_keeps_off_the_tool_task_near_the_target(cora, q_start, d):
    """keep_off_tool_task: at the target (d = 0) F_obs moves the tool neither in position nor in γ
    (to the damping λ); far from it (d ≥ b_task_null) F_obs is untouched; between, the blend."""
    g = forcelets.ObstacleGains()
    kin = cora.kinematics(q_start, np.zeros(8))
    axis_obj = unit([0.1, 0.2, 1.0])
    f0 = np.random.default_rng(12).normal(size=8)
    T = np.zeros((5, 8))
    tool_task_rows(kin.J_tool, kin.J_omega_tool, axis_obj, T)
    f = f0.copy()
    keep_off_tool_task(f, d, kin.J_tool, kin.J_omega_tool, axis_obj, g, np.zeros((5, 8)), np.zeros((5, 5)),
                       np.zeros(5))
    share = g.task_null_share * (1 - sigmoid(d, 0.0, g.b_task_null))
    lam = g.damping_task_null
    null_f = f0 - T.T @ np.linalg.solve(T @ T.T + lam**2 * np.eye(5), T @ f0)
    np.testing.assert_allclose(f, (1 - share) * f0 + share * null_f, atol=1e-12)
    if d == 0.0:
        assert np.linalg.norm(T @ f) < 1e-3 * np.linalg.norm(T @ f0)
        assert np.linalg.norm(f) > 0.1 * np.linalg.norm(f0)  # the null-space part stays
    if d >= g.b_task_null:
        np.testing.assert_array_equal(f, f0)
