"""The gripper orientation forcelet (forcelets/orientation.py, eq. 10–15): its transport indicator ι_tr(γ),
the rate ρ̇ of the angle γ between grasp and object axes by finite differences in time along the flow
θ̈ = F_γ, the object axis's lack of sign, and the coupling weight w_γ to reaching. The expected values
are computed here, independently of the forcelet's code, from docs/EQUATIONS.md § Gripper orientation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from forcelet_calls import H_T, call_orientation, flow_pair, perpendicular, rodrigues

import forcelets
from forcelets.common import sigmoid


def gamma_rho(kin, axis_obj):
    """γ = ∠(a_obj, a_eef) and ρ = γ̇ from the grasp axis rate ȧ_eef = ω × a_eef (not the code's n-form)."""
    a = kin.axis_world_grasp
    c = float(np.clip(a @ axis_obj, -1, 1))
    gamma = math.acos(c)
    a_dot = np.cross(kin.omega_world_tool, a)
    return gamma, -(a_dot @ axis_obj) / math.sin(gamma)


# ------------------------------------------------------------------------------- transport indicator (eq. 11)

@pytest.mark.parametrize("gamma, expected", [(0.01, 0.0), (0.05, 0.0), (0.175, 0.5), (0.3, 1.0), (1.0, 1.0)])
def test_orientation_transport_indicator(cora, q_start, gamma, expected):
    kin = cora.kinematics(q_start, np.zeros(8))
    a_eef = kin.axis_world_grasp
    a_obj = rodrigues(perpendicular(a_eef), gamma) @ a_eef
    _, (g_out, _, _, iota) = call_orientation(kin, a_obj, forcelets.OrientationGains())
    assert g_out == pytest.approx(gamma, abs=1e-7)
    assert iota == pytest.approx(expected, abs=1e-6)


# ------------------------------------------------------------------------------- orientation

def orientation_state(cora, q, gamma0, rho_sign, rng):
    """A moving state whose object axis lies at angle γ0 from the grasp axis."""
    kin0 = cora.kinematics(q, np.zeros(8))
    a_eef = kin0.axis_world_grasp
    a_obj = rodrigues(perpendicular(a_eef), gamma0) @ a_eef
    dq = rng.normal(size=8) * 0.4
    kin = cora.kinematics(q, dq)
    _, rho = gamma_rho(kin, a_obj)
    if np.sign(rho) != rho_sign:
        dq = -dq
        kin = cora.kinematics(q, dq)
    return kin, a_obj, dq


@pytest.mark.parametrize("gamma0, rho_sign", [(0.6, 1), (0.9, -1), (0.03, 1), (0.02, -1)])
def test_orientation_rate_by_finite_differences(cora, q_start, gamma0, rho_sign):
    """Along θ̈ = F_γ (coupling off, λ_ori = 0): ρ̇ = ρ̇_des of the regime; and ρ = γ̇."""
    rng = np.random.default_rng(21)
    g = forcelets.OrientationGains(damping_ori=0.0)
    kin, a_obj, dq = orientation_state(cora, q_start, gamma0, rho_sign, rng)
    F, (gamma, rho, w_gamma, iota) = call_orientation(kin, a_obj, g)
    assert w_gamma == 1.0
    gamma_ref, rho_ref = gamma_rho(kin, a_obj)
    assert gamma == pytest.approx(gamma0, abs=1e-7) and gamma == pytest.approx(gamma_ref, abs=1e-12)
    assert rho == pytest.approx(rho_ref, rel=1e-9, abs=1e-12)
    assert abs(rho) > 1e-3

    (qm, dqm), (qp, dqp) = flow_pair(q_start, dq, F)
    gm, rm = gamma_rho(cora.kinematics(qm, dqm), a_obj)
    gp, rp = gamma_rho(cora.kinematics(qp, dqp), a_obj)
    assert (gp - gm) / (2 * H_T) == pytest.approx(rho, rel=1e-6, abs=1e-7)  # ρ is γ̇
    rho_dot = (rp - rm) / (2 * H_T)
    if gamma0 > g.b_gamma:
        assert iota == 1.0
        expected = -g.alpha_rho * (rho - g.rho_des)
    else:
        assert gamma0 < g.a_gamma and iota == 0.0
        expected = -g.alpha_rho * rho - g.alpha_gamma * gamma
    assert rho_dot == pytest.approx(expected, rel=1e-5, abs=1e-5)


def test_orientation_at_rest_turns_toward_the_object_axis(cora, q_start):
    """From rest with γ > b_γ, F_γ drives γ down: ρ̇ = α_ρ ρ_des < 0, with the default damping."""
    g = forcelets.OrientationGains()
    kin0 = cora.kinematics(q_start, np.zeros(8))
    a_eef = kin0.axis_world_grasp
    a_obj = rodrigues(perpendicular(a_eef, (1, 0, 0)), 0.8) @ a_eef
    F, (gamma, rho, _, _) = call_orientation(kin0, a_obj, g)
    assert rho == 0.0
    # realised angular acceleration J_ω F: the grasp axis accelerates toward a_obj
    a_ddot = np.cross(kin0.J_omega_tool @ F, a_eef)
    assert a_ddot @ (a_obj - (a_obj @ a_eef) * a_eef) > 0
    (qm, dqm), (qp, dqp) = flow_pair(q_start, np.zeros(8), F)
    rho_dot = (gamma_rho(cora.kinematics(qp, dqp), a_obj)[1] - gamma_rho(cora.kinematics(qm, dqm), a_obj)[1]) / (2 * H_T)
    assert rho_dot == pytest.approx(g.alpha_rho * g.rho_des, rel=1e-2)


def test_orientation_object_axis_has_no_sign(cora, q_start):
    kin = cora.kinematics(q_start, np.random.default_rng(1).normal(size=8) * 0.3)
    a_eef = kin.axis_world_grasp
    a_obj = rodrigues(perpendicular(a_eef), 0.5) @ a_eef
    g = forcelets.OrientationGains()
    F1, r1 = call_orientation(kin, a_obj, g)
    F2, r2 = call_orientation(kin, -a_obj, g)
    np.testing.assert_allclose(F1, F2, atol=1e-14)
    assert r1[0] == pytest.approx(r2[0]) == pytest.approx(0.5, abs=1e-7)


def test_orientation_is_zero_when_aligned(cora, q_start):
    kin = cora.kinematics(q_start, np.ones(8) * 0.2)
    F, (gamma, rho, _, _) = call_orientation(kin, kin.axis_world_grasp.copy(), forcelets.OrientationGains())
    assert gamma < 1e-6 and np.all(F == 0.0)


@pytest.mark.parametrize("d, expect_on", [(0.0, True), (1.0, False)])
def test_orientation_coupling_weight(cora, q_start, d, expect_on):
    """w_γ = σ(T_γ − T_d, −ε, ε): on (1) when orienting takes longer than reaching, off (0) otherwise,
    and it scales the whole forcelet."""
    g = forcelets.OrientationGains()
    kin = cora.kinematics(q_start, np.random.default_rng(2).normal(size=8) * 0.3)
    a_obj = rodrigues(perpendicular(kin.axis_world_grasp), 0.6) @ kin.axis_world_grasp
    F_free, _ = call_orientation(kin, a_obj, g, d=d, coupling_on=False)
    F, (gamma, _, w, _) = call_orientation(kin, a_obj, g, d=d, coupling_on=True)
    t_gamma, t_d = gamma / abs(g.rho_des), d / 0.15
    assert w == pytest.approx(sigmoid(t_gamma - t_d, -g.epsilon_s, g.epsilon_s))
    assert w == (1.0 if expect_on else 0.0)
    np.testing.assert_allclose(F, w * F_free, atol=1e-14)
