"""R15's sub-steps as forcelets/obstacles.py runs them (docs/EQUATIONS.md § Obstacle avoidance): on the
pairs' own velocities u = J_q θ̇' − v_O, the projection off the tool's task folded into each pair's mapping,
an evaluation held for up to SUBSTEP_SPAN_MAX sub-steps where the forces barely change. Held against the
sub-steps taken here in Python on θ̇' itself: θ̇' ← θ̇' + h (F_before + K F_obs(θ̇')), K the keep-off."""

from __future__ import annotations

import numpy as np
import pytest
from forcelet_calls import approaching_dq, call_obstacles, obstacle_beside

import forcelets
from forcelets.compose import RecordRow, RobotArrays, Scratch, Switches, TaskArrays, compose
from forcelets.obstacle_substeps import SUBSTEP_SPAN_MAX
from forcelets.obstacles import keep_off_tool_task
from robots.distance import obstacle_arrays

DT = 0.025


def _near_target_state(cora, q_start, speed=0.3, psi=0.3, seed=0):
    """The hand segment 2 cm beside a sphere, approaching it; the target 6 cm off the tool (within the
    keep-off's reach b_task_null, so the projection acts)."""
    obs, _, J_q, d_hat = obstacle_beside(cora, q_start, "sphere", 0.02)
    dq, _ = approaching_dq(J_q, d_hat, speed, psi, np.random.default_rng(seed))
    kin = cora.kinematics(q_start.copy(), dq)
    target = kin.p_world_tool + np.array([0.0, 0.06, 0.0])
    return obs, kin, target


def _composed(cora, kin, obs, target, gains, sw):
    task = TaskArrays(target, np.array([0.0, 0.0, 1.0]), obstacle_arrays([obs]))
    parts = np.zeros((5, 8))
    scratch = Scratch.new(8)
    compose(
        kin,
        RobotArrays.of(cora),
        task,
        gains,
        sw.codes(),
        np.zeros(8),
        RecordRow.new(8, len(cora.segments)),
        scratch,
        DT,
        parts,
    )
    return parts, scratch


def _python_substeps(cora, kin, obs, target, gains, before):
    """The sub-steps on θ̇' in Python, one evaluation each, the keep-off applied to each F_obs."""
    g = gains.obstacles
    n_sub = int(g.substeps_obs)
    d = float(np.linalg.norm(target - kin.p_world_tool))
    dq_sub, shares = kin.dq.copy(), []
    T, G, y = np.zeros((5, 8)), np.zeros((5, 5)), np.zeros(5)
    for _ in range(n_sub):
        state = cora.kinematics(kin.q.copy(), dq_sub)
        f, _, _ = call_obstacles(cora, state, obs, g)
        keep_off_tool_task(f, d, kin.J_tool, kin.J_omega_tool, np.array([0.0, 0.0, 1.0]), g, T, G, y)
        shares.append(f)
        dq_sub = dq_sub + DT / n_sub * (before + f)
    return np.mean(shares, axis=0), shares


@pytest.mark.parametrize("seed", [0, 1])
def test_the_substeps_on_the_pairs_velocities_are_the_substeps_on_the_joint_rates(cora, q_start, seed):
    """Every evaluation its own sub-step (tolerance 0): the same sums as sub-stepping θ̇', with reaching and
    orientation acting before the forcelet and the keep-off projection on, to rounding."""
    obs, kin, target = _near_target_state(cora, q_start, seed=seed)
    gains = forcelets.Gains().replace(rate_share=0.0, substep_tol_obs=0.0)
    sw = Switches(damping="off")
    parts, _ = _composed(cora, kin, obs, target, gains, sw)
    before = parts[0] + parts[1]
    assert np.linalg.norm(before) > 0.1  # the shares before the forcelet move θ̇' in the sub-steps
    expected, shares = _python_substeps(cora, kin, obs, target, gains, before)
    assert np.linalg.norm(shares[0] - shares[-1]) > 0.1 * np.linalg.norm(shares[0])  # the forcelet turns u
    # the keep-off acts: without it the share differs
    unprojected, _ = _composed(cora, kin, obs, target, gains.replace(task_null_share=0.0), sw)
    assert np.linalg.norm(unprojected[2] - parts[2]) > 0.01 * np.linalg.norm(parts[2])
    np.testing.assert_allclose(parts[2], expected, atol=1e-9)


def test_a_held_evaluation_stays_within_the_tolerance_of_the_exact_mean(cora, q_start):
    """With the default tolerance the evaluations are held where the forces settle: fewer evaluations,
    the mean share within a few tolerances (mapped to joint space) of the exact one."""
    obs, kin, target = _near_target_state(cora, q_start, speed=0.05, psi=0.8)
    gains = forcelets.Gains().replace(rate_share=0.0)
    sw = Switches(damping="off")
    parts, scratch = _composed(cora, kin, obs, target, gains, sw)
    exact, exact_scratch = _composed(cora, kin, obs, target, gains.replace(substep_tol_obs=0.0), sw)
    n_held = int(scratch.pairs.evaluations[0])
    n_exact = int(exact_scratch.pairs.evaluations[0])
    assert n_exact == int(gains.obstacles.substeps_obs)  # one pair, every sub-step
    assert n_held < n_exact
    assert n_held >= n_exact // SUBSTEP_SPAN_MAX
    scale = np.linalg.norm(np.linalg.pinv(kin.J_points[10]), 2)  # rad/s² per m/s² of a pushed point, roughly
    assert np.linalg.norm(parts[2] - exact[2]) < 4 * gains.obstacles.substep_tol_obs * scale
