"""The complete behaviour (forcelets/compose.py, eq. 25): gain names unique across the forcelets, and
θ̈ = F_pos + F_γ + F_obs + F_damp + F_lim, each forcelet as computed alone, with the record's scalars,
the joint limits' lookahead and forcelets switched off. docs/EQUATIONS.md § The complete behaviour."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from forcelet_calls import (
    approaching_dq,
    call_obstacles,
    call_orientation,
    call_reaching,
    obstacle_beside,
    perpendicular,
    rodrigues,
)

import forcelets
from forcelets.compose import (
    GAIN_GROUPS,
    GAIN_META,
    SCALARS,
    Gains,
    RecordRow,
    RobotArrays,
    Scratch,
    Switches,
    TaskArrays,
    compose,
)
from forcelets.damping import DAMPING_MODES, damping
from forcelets.joint_limits import LIMIT_MODES, joint_limits
from forcelets.obstacles import keep_off_tool_task
from robots.distance import obstacle_arrays


def test_gain_names_are_unique_across_forcelets():
    """A scene file gives gains flat (``alpha_obs: 40``), so a name in two groups would be ambiguous."""
    names = [name for cls in GAIN_GROUPS.values() for name in cls._fields]
    duplicated = sorted({n for n in names if names.count(n) > 1})
    assert not duplicated, f"gain names in more than one group: {duplicated}"
    assert sorted(Gains.names()) == sorted(names)
    assert set(GAIN_GROUPS) == set(Gains._fields)
    for group, cls in GAIN_GROUPS.items():
        assert isinstance(getattr(Gains(), group), cls)
        module = importlib.import_module(f"forcelets.{group}")
        assert set(module.GAIN_META) == set(cls._fields), group  # every gain has its unit and slider range
    assert set(GAIN_META) == set(Gains.names())


def test_compose_is_the_sum_of_the_forcelets(cora, q_start):
    """θ̈ = F_pos + F_γ + F_obs + F_damp + F_lim, each as computed alone, and the record's scalars."""
    rng = np.random.default_rng(8)
    obs, _, J_q, d_hat = obstacle_beside(cora, q_start, "sphere", 0.03)
    dq, _ = approaching_dq(J_q, d_hat, 0.2, 0.4, rng)
    q = q_start.copy()
    kin = cora.kinematics(q, dq)
    target = kin.p_world_tool + np.array([0.04, 0.0, 0.0])  # in the blend of the position regimes
    a_obj = rodrigues(perpendicular(kin.axis_world_grasp), 0.1) @ kin.axis_world_grasp
    gains = forcelets.Gains()
    sw = Switches()
    ddq = np.zeros(8)
    row = RecordRow.new(8, len(cora.segments))
    arm = RobotArrays.of(cora)
    task = TaskArrays(target, a_obj, obstacle_arrays([obs]))
    scratch, parts = Scratch.new(8), np.full((5, 8), np.nan)
    compose(kin, arm, task, gains, sw.codes(), ddq, row, scratch, 0.0, parts)
    F_pos, (d, _, _, iota_d) = call_reaching(kin, target, gains.reaching)
    F_ori, (gamma, _, _, iota_g) = call_orientation(kin, a_obj, gains.orientation, d=d, coupling_on=True)
    F_obs, total, _ = call_obstacles(cora, kin, obs, gains.obstacles)
    assert 0 < d < gains.obstacles.b_task_null  # near the target: F_obs is kept partly off the tool's task
    F_obs_alone = F_obs.copy()
    keep_off_tool_task(F_obs, d, kin.J_tool, kin.J_omega_tool, a_obj, gains.obstacles, np.zeros((5, 8)),
                       np.zeros((5, 5)), np.zeros(5))
    assert np.linalg.norm(F_obs - F_obs_alone) > 1e-3 * np.linalg.norm(F_obs_alone)
    F_damp = np.zeros(8)
    w = damping(dq, DAMPING_MODES["state"], 1 - iota_d, 1 - iota_g, gains.damping, F_damp)
    F_lim = np.zeros(8)
    joint_limits(q, dq, cora.lower_rad, cora.upper_rad, LIMIT_MODES["combined"], gains.joint_limits, F_lim,
                 np.zeros(8), np.zeros(8))
    assert 0 < iota_d < 1 and 0 < iota_g < 1 and w > 0 and total > 0  # every forcelet acts
    np.testing.assert_allclose(ddq, F_pos + F_ori + F_obs + F_damp + F_lim, atol=1e-12)
    # each forcelet's share, in the order of eq. 25 (forcelets/breakdown.py reads them)
    np.testing.assert_allclose(parts, np.array([F_pos, F_ori, F_obs, F_damp, F_lim]), atol=1e-12)
    named = dict(zip(SCALARS, row.scalars))
    assert named["mag_reaching"] == pytest.approx(np.linalg.norm(F_pos))
    assert named["mag_orientation"] == pytest.approx(np.linalg.norm(F_ori))
    assert named["mag_obstacles"] == pytest.approx(total)
    assert named["damping_weight"] == pytest.approx((1 - iota_d) * (1 - iota_g))
    # with the Euler step given, the combined limit forcelet sees the velocity the others are about to give
    dt = 0.025  # one sub-step of the obstacle forcelet and no rate stage: the sum as it is (R17, R19 elsewhere)
    compose(kin, arm, task, gains.replace(substeps_obs=1.0, rate_share=0.0), sw.codes(), ddq, row, Scratch.new(8), dt)
    others = F_pos + F_ori + F_obs + F_damp
    F_lim_ahead = np.zeros(8)
    joint_limits(q, dq + gains.joint_limits.lookahead_steps * dt * others, cora.lower_rad, cora.upper_rad,
                 LIMIT_MODES["combined"], gains.joint_limits, F_lim_ahead, np.zeros(8), np.zeros(8), dt)
    np.testing.assert_allclose(ddq, others + F_lim_ahead, atol=1e-12)
    # a forcelet switched off contributes nothing
    compose(kin, arm, task, gains, Switches(obstacles=False, orientation=False, damping="off").codes(), ddq, row,
            scratch, 0.0, parts)
    np.testing.assert_allclose(ddq, F_pos + F_lim, atol=1e-12)
    assert not parts[1:4].any()  # the shares of the forcelets switched off are zero
    np.testing.assert_allclose(parts[[0, 4]], [F_pos, F_lim], atol=1e-12)
    # without parts, the same θ̈ (the integration step's call)
    ddq_alone = np.zeros(8)
    compose(kin, arm, task, gains, Switches(obstacles=False, orientation=False, damping="off").codes(), ddq_alone,
            row, scratch)
    np.testing.assert_array_equal(ddq_alone, ddq)
