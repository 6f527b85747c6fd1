"""The reaching forcelet (forcelets/reaching.py, eq. 7–9): its transport indicator ι_tr(d), and the
acceleration it realises at the tool, J F_pos + J̇θ̇, against the desired rates of the heading φ and the
speed |v| (analytically and by finite differences in time along the flow θ̈ = F_pos) in transport, the
damped oscillator in stabilization, and their blend. The expected values are computed here,
independently of the forcelet's code, from docs/EQUATIONS.md § Reaching."""

from __future__ import annotations

import math

import numpy as np
import pytest
from forcelet_calls import H_T, call_reaching, flow_pair, perpendicular, unit

import forcelets


def dq_for_tool_velocity(st_, v, rng, null_scale=0.5):
    """Joint rates giving tool velocity v exactly, plus a random null-space motion (so J̇θ̇ ≠ 0 is generic)."""
    J = st_.J_tool
    Jp = np.linalg.pinv(J)
    r = rng.normal(size=J.shape[1]) * null_scale
    return Jp @ v + (np.eye(J.shape[1]) - Jp @ J) @ r


def heading_and_speed(kin, target):
    v = kin.v_world_tool
    k = np.asarray(target) - kin.p_world_tool
    c = v @ k / (np.linalg.norm(v) * np.linalg.norm(k))
    return math.acos(np.clip(c, -1, 1)), float(np.linalg.norm(v))


# ------------------------------------------------------------------------------- transport indicator (eq. 7)

@pytest.mark.parametrize("d, expected", [(0.005, 0.0), (0.02, 0.0), (0.06, 0.5), (0.10, 1.0), (0.5, 1.0)])
def test_reaching_transport_indicator(cora, q_start, d, expected):
    g = forcelets.ReachingGains()
    kin = cora.kinematics(q_start, np.zeros(8))
    target = kin.p_world_tool + d * unit([1.0, 0.4, -0.3])
    _, (d_out, _, _, iota) = call_reaching(kin, target, g)
    assert d_out == pytest.approx(d, abs=1e-12)
    assert iota == pytest.approx(expected, abs=1e-9)


def test_reaching_transport_indicator_is_monotone_in_d(cora, q_start):
    kin = cora.kinematics(q_start, np.zeros(8))
    k = unit([1.0, 0.4, -0.3])
    iotas = [call_reaching(kin, kin.p_world_tool + d * k, forcelets.ReachingGains())[1][3]
             for d in np.linspace(0.0, 0.15, 31)]
    assert np.all(np.diff(iotas) >= 0) and iotas[0] == 0.0 and iotas[-1] == 1.0


# ------------------------------------------------------------------------------- reaching

def test_reaching_at_rest_pushes_toward_the_target(cora, q_start):
    """At rest (v = 0, J̇θ̇ = 0) far from the target: a = J F_pos ≈ α_v v_des k̂, along k."""
    g = forcelets.ReachingGains()
    kin = cora.kinematics(q_start, np.zeros(8))
    for direction in ([1, 0, 0], [0, 1, 0], [0, 0, -1], [1, 1, 1], [-1, 0.5, 0.2]):
        k_hat = unit(direction)
        F, (_, _, speed, iota) = call_reaching(kin, kin.p_world_tool + 0.4 * k_hat, g)
        assert speed == 0.0 and iota == 1.0
        a = kin.J_tool @ F + kin.dJdq_tool
        assert a @ k_hat > 0.0
        np.testing.assert_allclose(a, g.alpha_v * g.v_des * k_hat, rtol=0, atol=1e-2 * g.alpha_v * g.v_des)


def expected_transport_acceleration(v, k, g):
    """a_tr = f_v v̂ + α_φ sin φ |v| n̂ (docs/EQUATIONS.md, eq. 8), computed here from scratch."""
    speed = np.linalg.norm(v)
    v_hat = v / speed
    k_hat = unit(k)
    phi = math.acos(np.clip(v_hat @ k_hat, -1, 1))
    n_hat = unit(k_hat - (k_hat @ v_hat) * v_hat)
    f_v = -g.alpha_v * (speed - g.v_des)
    return f_v * v_hat + g.alpha_phi * math.sin(phi) * speed * n_hat, phi


@pytest.mark.parametrize("phi0, speed0", [(0.3, 0.05), (1.0, 0.1), (2.0, 0.25), (2.8, 0.15)])
def test_reaching_transport_realises_the_desired_cartesian_acceleration(cora, q_start, phi0, speed0):
    rng = np.random.default_rng(7)
    g0 = forcelets.ReachingGains(damping_pos=0.0)
    kin0 = cora.kinematics(q_start, np.zeros(8))
    k_hat = unit([0.8, 0.5, -0.3])
    target = kin0.p_world_tool + 0.35 * k_hat
    v = speed0 * (math.cos(phi0) * k_hat + math.sin(phi0) * perpendicular(k_hat))
    dq = dq_for_tool_velocity(kin0, v, rng)
    kin = cora.kinematics(q_start, dq)
    np.testing.assert_allclose(kin.v_world_tool, v, atol=1e-12)
    assert np.linalg.norm(kin.dJdq_tool) > 1e-3  # the drift term matters here

    a_tr, phi = expected_transport_acceleration(kin.v_world_tool, target - kin.p_world_tool, g0)
    assert phi == pytest.approx(phi0, abs=1e-9)
    F, (d, phi_out, speed, iota) = call_reaching(kin, target, g0)
    assert iota == 1.0 and phi_out == pytest.approx(phi, abs=1e-12) and speed == pytest.approx(speed0)
    # exact with λ_pos = 0
    np.testing.assert_allclose(kin.J_tool @ F + kin.dJdq_tool, a_tr, atol=1e-9 * max(1.0, np.linalg.norm(a_tr)))
    # within the damped pseudoinverse's error with the default λ_pos = 0.01
    g = forcelets.ReachingGains()
    F_damped, _ = call_reaching(kin, target, g)
    a = kin.J_tool @ F_damped + kin.dJdq_tool
    assert np.linalg.norm(a - a_tr) <= 1e-2 * np.linalg.norm(a_tr - kin.dJdq_tool)


@pytest.mark.parametrize("phi0, speed0", [(0.4, 0.05), (1.2, 0.1), (2.2, 0.22)])
def test_reaching_heading_and_speed_rates_by_finite_differences(cora, q_start, phi0, speed0):
    """Along θ̈ = F_pos: d|v|/dt = −α_v(|v| − v_des) and φ̇ = −α_φ sin φ + |v| sin φ / d.

    The second term of φ̇ is geometry, not the forcelet: k̂ turns as the tool moves (k̇ = −v), at
    rate |v| sin φ / d away from v̂; the forcelet turns v̂ toward k̂ at exactly α_φ sin φ (checked
    separately against the frozen direction k̂(0)).
    """
    rng = np.random.default_rng(11)
    g = forcelets.ReachingGains(damping_pos=0.0)
    kin0 = cora.kinematics(q_start, np.zeros(8))
    k_hat = unit([0.7, -0.2, 0.4])
    dist = 0.3
    target = kin0.p_world_tool + dist * k_hat
    v = speed0 * (math.cos(phi0) * k_hat + math.sin(phi0) * perpendicular(k_hat))
    dq = dq_for_tool_velocity(kin0, v, rng)
    kin = cora.kinematics(q_start, dq)
    F, (d, phi, speed, iota) = call_reaching(kin, target, g)
    assert iota == 1.0

    (qm, dqm), (qp, dqp) = flow_pair(q_start, dq, F)
    km = cora.kinematics(qm, dqm)
    phi_m, speed_m = heading_and_speed(km, target)
    v_m = km.v_world_tool.copy()
    kp = cora.kinematics(qp, dqp)
    phi_p, speed_p = heading_and_speed(kp, target)
    v_p = kp.v_world_tool.copy()

    dspeed = (speed_p - speed_m) / (2 * H_T)
    dphi = (phi_p - phi_m) / (2 * H_T)
    assert dspeed == pytest.approx(-g.alpha_v * (speed - g.v_des), abs=1e-6)
    assert dphi == pytest.approx(-g.alpha_phi * math.sin(phi) + speed * math.sin(phi) / d, abs=1e-6)
    # the turn of v̂ toward the frozen direction k̂(0): exactly the heading dynamics f_φ = −α_φ sin φ
    k0 = unit(target - kin.p_world_tool)
    frozen = [math.acos(np.clip(unit(w) @ k0, -1, 1)) for w in (v_m, v_p)]
    assert (frozen[1] - frozen[0]) / (2 * H_T) == pytest.approx(-g.alpha_phi * math.sin(phi), abs=1e-6)


@pytest.mark.parametrize("min_pull", [0.0, forcelets.ReachingGains().min_pull_m_s2])
@pytest.mark.parametrize("d0", [0.005, 0.015])
def test_reaching_stabilization_realises_the_damped_oscillator(cora, q_start, d0, min_pull):
    """d < a_d: a = −α_v v + κ k exactly (λ_pos = 0), which pulls toward the target at rest.

    κ = α_p in the paper (min_pull 0); with the extension κ = max(α_p, min_pull / (d + scale)),
    stiffer than α_p at both distances here."""
    rng = np.random.default_rng(5)
    g = forcelets.ReachingGains(damping_pos=0.0, min_pull_m_s2=min_pull)
    kin0 = cora.kinematics(q_start, np.zeros(8))
    k = d0 * unit([0.2, -1.0, 0.5])
    target = kin0.p_world_tool + k
    dq = dq_for_tool_velocity(kin0, 0.03 * unit([1, 1, 0]), rng)
    kin = cora.kinematics(q_start, dq)
    F, (_, _, _, iota) = call_reaching(kin, target, g)
    assert iota == 0.0
    d = np.linalg.norm(target - kin.p_world_tool)
    stiffness = max(g.alpha_p, min_pull / (d + g.min_pull_scale_m))
    assert (stiffness > g.alpha_p) == (min_pull > 0)
    expected = -g.alpha_v * kin.v_world_tool + stiffness * (target - kin.p_world_tool)
    np.testing.assert_allclose(kin.J_tool @ F + kin.dJdq_tool, expected, atol=1e-9)


def test_reaching_blend_between_the_regimes(cora, q_start):
    """a_d < d < b_d: a = ι_tr a_tr + (1 − ι_tr) a_st."""
    rng = np.random.default_rng(9)
    g = forcelets.ReachingGains(damping_pos=0.0)
    kin0 = cora.kinematics(q_start, np.zeros(8))
    k = 0.045 * unit([1.0, 0.3, 0.1])
    target = kin0.p_world_tool + k
    dq = dq_for_tool_velocity(kin0, 0.08 * unit([0.2, 1, 0.3]), rng)
    kin = cora.kinematics(q_start, dq)
    F, (d, _, _, iota) = call_reaching(kin, target, g)
    assert 0.0 < iota < 1.0
    assert iota == pytest.approx(0.5 * (1 - math.cos(math.pi * (d - g.a_d) / (g.b_d - g.a_d))), abs=1e-12)
    kk = target - kin.p_world_tool
    a_tr, _ = expected_transport_acceleration(kin.v_world_tool, kk, g)
    stiffness = max(g.alpha_p, g.min_pull_m_s2 / (d + g.min_pull_scale_m))  # the final-approach floor at 4.5 cm
    a_st = -g.alpha_v * kin.v_world_tool + stiffness * kk
    np.testing.assert_allclose(kin.J_tool @ F + kin.dJdq_tool, iota * a_tr + (1 - iota) * a_st, atol=1e-9)


# ------------------------------------------------------------------------------- the heading at rest (R18)

@pytest.mark.parametrize("v_rest", [0.05, 0.0])
def test_reaching_heading_is_continuous_at_rest(cora, q_start, v_rest):
    """R18: as the tool's speed goes to 0 along any direction u, the transport acceleration goes to the one
    at rest, α_v v_des k̂ (toward the target); with ``heading_rest_m_s`` = 0 (the paper's step at rest) it
    does not: v̂ = u up to the last 10⁻⁹ m/s, so moving slowly away the tool accelerates away from k."""
    g = forcelets.ReachingGains(heading_rest_m_s=v_rest, damping_pos_singular=0.0)
    rng = np.random.default_rng(3)
    k_hat = unit([1.0, 0.4, -0.3])
    at_rest = g.alpha_v * g.v_des * k_hat
    worst = 0.0
    for u in (-k_hat, perpendicular(k_hat), unit([0.2, -1.0, 0.5])):
        kin = cora.kinematics(q_start, np.zeros(8))
        kin = cora.kinematics(q_start, dq_for_tool_velocity(kin, 1e-4 * u, rng, null_scale=0.0))
        F, _ = call_reaching(kin, kin.p_world_tool + 0.4 * k_hat, g)
        worst = max(worst, float(np.linalg.norm(kin.J_tool @ F + kin.dJdq_tool - at_rest)))
    if v_rest > 0.0:
        assert worst < 0.02 * g.alpha_v * g.v_des
    else:
        assert worst > 1.0 * g.alpha_v * g.v_des  # u = −k̂: −α_v v_des k̂ against +α_v v_des k̂


def test_reaching_heading_gate_leaves_the_faster_tool_alone(cora, q_start):
    """From ``heading_rest_m_s`` (0.05 m/s) up the heading is v̂ itself: F_pos the same to the bit with it off."""
    rng = np.random.default_rng(4)
    k_hat = unit([1.0, 0.4, -0.3])
    for speed in (0.05, 0.1, 0.3):
        kin = cora.kinematics(q_start, np.zeros(8))
        kin = cora.kinematics(q_start, dq_for_tool_velocity(kin, speed * 1.0001 * perpendicular(k_hat), rng))
        on, res_on = call_reaching(kin, kin.p_world_tool + 0.3 * k_hat, forcelets.ReachingGains(heading_rest_m_s=0.05))
        off, res_off = call_reaching(kin, kin.p_world_tool + 0.3 * k_hat, forcelets.ReachingGains(heading_rest_m_s=0.0))
        assert np.array_equal(on, off) and res_on == res_off
