"""The forcelets one at a time: the sigmoid, the regime indicators, each forcelet's direction and
zero set, and the mapping into joint space checked against the desired rates of its behavioural
variables (analytically and by finite differences in time along the flow θ̈ = F).

Each forcelet is called directly (they are numba functions, callable with numpy arrays and the
NamedTuple gains) on kinematic states from :meth:`robots.Robot.kinematics`. The expected values are
computed here, independently of the forcelet's code, from the formulas of docs/EQUATIONS.md.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import forcelets
import scenes
from forcelets.common import project_null_space, regime_blend, sigmoid, solve_damped_1, solve_damped_3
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
from forcelets.obstacles import keep_off_tool_task, obstacle_avoidance, tool_task_rows
from forcelets.orientation import orientation
from forcelets.reaching import reaching
from robots.distance import closest_segment_obstacle, closest_segment_segment, obstacle_arrays
from robots.geometry import Box, Cylinder, Sphere

H_T = 1e-6  # s, time step of the central differences along the flow (error ∝ H_T², checked to converge)


# ------------------------------------------------------------------------------- helpers

@pytest.fixture(scope="module")
def q_start() -> np.ndarray:
    """The default scene's start: a relaxed, non-singular posture (σ_min(J_tool) ≈ 0.42 m)."""
    return np.array(scenes.load_bundled("default").start)


def unit(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    return x / np.linalg.norm(x)


def perpendicular(a, hint=(0.3, -0.5, 0.8)) -> np.ndarray:
    """A unit vector perpendicular to a."""
    a = unit(a)
    h = np.asarray(hint, dtype=float)
    return unit(h - (h @ a) * a)


def rodrigues(axis, angle) -> np.ndarray:
    k = unit(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def dq_for_tool_velocity(st_, v, rng, null_scale=0.5):
    """Joint rates giving tool velocity v exactly, plus a random null-space motion (so J̇θ̇ ≠ 0 is generic)."""
    J = st_.J_tool
    Jp = np.linalg.pinv(J)
    r = rng.normal(size=J.shape[1]) * null_scale
    return Jp @ v + (np.eye(J.shape[1]) - Jp @ J) @ r


def call_reaching(kin, target, g):
    out = np.zeros(kin.q.shape[0])
    d, phi, speed, iota = reaching(kin.p_world_tool, kin.v_world_tool, kin.J_tool, kin.dJdq_tool,
                                   np.asarray(target, dtype=float), g, out, np.zeros(3))
    return out, (d, phi, speed, iota)


def call_orientation(kin, axis_obj, g, d=0.0, v_des=0.15, coupling_on=False):
    out = np.zeros(kin.q.shape[0])
    res = orientation(kin.axis_world_grasp, kin.omega_world_tool, kin.J_omega_tool, kin.dJdq_omega_tool,
                      np.asarray(axis_obj, dtype=float), d, v_des, coupling_on, g, out)
    return out, res


def flow_pair(q, dq, ddq, h=H_T):
    """States at t = ±h along the flow with θ̈ = ddq held constant: (q, θ̇) at −h and at +h."""
    return ((q - h * dq + 0.5 * h * h * ddq, dq - h * ddq),
            (q + h * dq + 0.5 * h * h * ddq, dq + h * ddq))


def heading_and_speed(kin, target):
    v = kin.v_world_tool
    k = np.asarray(target) - kin.p_world_tool
    c = v @ k / (np.linalg.norm(v) * np.linalg.norm(k))
    return math.acos(np.clip(c, -1, 1)), float(np.linalg.norm(v))


def gamma_rho(kin, axis_obj):
    """γ = ∠(a_obj, a_eef) and ρ = γ̇ from the grasp axis rate ȧ_eef = ω × a_eef (not the code's n-form)."""
    a = kin.axis_world_grasp
    c = float(np.clip(a @ axis_obj, -1, 1))
    gamma = math.acos(c)
    a_dot = np.cross(kin.omega_world_tool, a)
    return gamma, -(a_dot @ axis_obj) / math.sin(gamma)


# ------------------------------------------------------------------------------- sigmoid (eq. 5)

@pytest.mark.parametrize("a, b", [(0.0, 1.0), (0.02, 0.1), (-0.3, 0.4), (0.05, 0.3)])
def test_sigmoid_ends_and_midpoint(a, b):
    assert sigmoid(a, a, b) == 0.0
    assert sigmoid(a - 1e-3, a, b) == 0.0
    assert sigmoid(a - 10.0, a, b) == 0.0
    assert sigmoid(b, a, b) == 1.0
    assert sigmoid(b + 1e-3, a, b) == 1.0
    assert sigmoid(b + 10.0, a, b) == 1.0
    assert sigmoid(0.5 * (a + b), a, b) == pytest.approx(0.5, abs=1e-15)
    # the cosine shape: σ at a quarter of the way is ½(1 − cos(π/4))
    assert sigmoid(a + 0.25 * (b - a), a, b) == pytest.approx(0.5 * (1 - math.cos(math.pi / 4)), abs=1e-14)


@settings(deadline=None, max_examples=60)
@given(a=st.floats(-5, 5), width=st.floats(1e-3, 5), u=st.lists(st.floats(0, 1), min_size=2, max_size=12))
def test_sigmoid_monotone_and_within_unit_interval(a, width, u):
    b = a + width
    xs = sorted(a + ui * width for ui in u)
    ys = [sigmoid(x, a, b) for x in xs]
    assert all(0.0 <= y <= 1.0 for y in ys)
    assert all(y1 <= y2 + 1e-15 for y1, y2 in zip(ys, ys[1:]))
    # symmetric about the midpoint: σ(a + t) + σ(b − t) = 1
    for x in xs:
        assert sigmoid(x, a, b) + sigmoid(a + b - x, a, b) == pytest.approx(1.0, abs=1e-9)


def test_sigmoid_strictly_increasing_inside():
    xs = np.linspace(0.02, 0.1, 41)[1:-1]
    ys = np.array([sigmoid(x, 0.02, 0.1) for x in xs])
    assert np.all(np.diff(ys) > 0)
    assert 0.0 < ys.min() and ys.max() < 1.0


def test_sigmoid_with_a_above_b_tests_x_le_a_first():
    """Eq. 23 calls σ(δ, ν/2, ν) with ν < 0, i.e. a > b: x ≤ a gives 0, x > a (> b) gives 1."""
    a, b = -0.2, -0.4  # ν = −0.4
    assert sigmoid(0.1, a, b) == 1.0  # x > a > b: 1, not 0
    assert sigmoid(-0.1, a, b) == 1.0
    assert sigmoid(-0.2, a, b) == 0.0  # x ≤ a is tested first
    assert sigmoid(-0.3, a, b) == 0.0  # between b and a: still x ≤ a
    assert sigmoid(-1.0, a, b) == 0.0


@settings(deadline=None, max_examples=40)
@given(iota=st.floats(0, 1), f_tr=st.floats(-1e3, 1e3), f_st=st.floats(-1e3, 1e3))
def test_regime_blend_shares_the_forcelet_between_transport_and_stabilization(iota, f_tr, f_st):
    """Eq. 4 and 6: f = ι_tr f_tr + ι_st f_st with ι_st = 1 − ι_tr; ι_tr = 1 is pure transport, 0 pure
    stabilization."""
    assert regime_blend(iota, f_tr, f_st) == pytest.approx(iota * f_tr + (1 - iota) * f_st, abs=1e-9)
    assert regime_blend(1.0, f_tr, f_st) == f_tr
    assert regime_blend(0.0, f_tr, f_st) == f_st


# ------------------------------------------------------------------------------- damped solves

@settings(deadline=None, max_examples=30)
@given(seed=st.integers(0, 2**32 - 1), lam=st.floats(0.0, 0.5))
def test_damped_pseudoinverse_solves_match_the_formula(seed, lam):
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(3, 8))
    x = rng.normal(size=3)
    out = np.zeros(8)
    solve_damped_3(J, x, lam, out)
    np.testing.assert_allclose(out, J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(3), x), rtol=1e-9, atol=1e-12)
    row = rng.normal(size=8)
    out1 = np.zeros(8)
    solve_damped_1(row, 0.7, lam, out1)
    np.testing.assert_allclose(out1, row * 0.7 / (row @ row + lam**2), rtol=1e-12)


@settings(deadline=None, max_examples=30)
@given(seed=st.integers(0, 2**32 - 1), lam=st.floats(0.0, 0.5), rows=st.integers(1, 5),
       share=st.floats(0.0, 1.0))
def test_null_space_projection_matches_the_formula(seed, lam, rows, share):
    rng = np.random.default_rng(seed)
    T = rng.normal(size=(rows, 8))
    x = rng.normal(size=8)
    out = x.copy()
    project_null_space(T, out, lam, 1.0, np.zeros((rows, rows)), np.zeros(rows))
    expected = x - T.T @ np.linalg.solve(T @ T.T + lam**2 * np.eye(rows), T @ x)
    np.testing.assert_allclose(out, expected, rtol=1e-9, atol=1e-12)
    blended = x.copy()
    project_null_space(T, blended, lam, share, np.zeros((rows, rows)), np.zeros(rows))
    np.testing.assert_allclose(blended, (1 - share) * x + share * expected, rtol=1e-9, atol=1e-12)


def test_undamped_null_space_projection_removes_exactly_the_task_part():
    rng = np.random.default_rng(8)
    T = rng.normal(size=(5, 8))
    x = rng.normal(size=8)
    out = x.copy()
    project_null_space(T, out, 0.0, 1.0, np.zeros((5, 5)), np.zeros(5))
    np.testing.assert_allclose(T @ out, 0.0, atol=1e-12)  # no task rate left
    np.testing.assert_allclose(out, (np.eye(8) - np.linalg.pinv(T) @ T) @ x, atol=1e-12)
    again = out.copy()
    project_null_space(T, again, 0.0, 1.0, np.zeros((5, 5)), np.zeros(5))
    np.testing.assert_allclose(again, out, atol=1e-12)  # a projection: idempotent


def test_undamped_solve_is_exact_and_in_row_space():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(3, 8))
    x = rng.normal(size=3)
    out = np.zeros(8)
    solve_damped_3(J, x, 0.0, out)
    np.testing.assert_allclose(J @ out, x, atol=1e-12)
    np.testing.assert_allclose(out, np.linalg.pinv(J) @ x, atol=1e-12)  # the minimum-norm solution


# ------------------------------------------------------------------------------- regime indicators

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


@pytest.mark.parametrize("gamma, expected", [(0.01, 0.0), (0.05, 0.0), (0.175, 0.5), (0.3, 1.0), (1.0, 1.0)])
def test_orientation_transport_indicator(cora, q_start, gamma, expected):
    kin = cora.kinematics(q_start, np.zeros(8))
    a_eef = kin.axis_world_grasp
    a_obj = rodrigues(perpendicular(a_eef), gamma) @ a_eef
    _, (g_out, _, _, iota) = call_orientation(kin, a_obj, forcelets.OrientationGains())
    assert g_out == pytest.approx(gamma, abs=1e-7)
    assert iota == pytest.approx(expected, abs=1e-6)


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
    a_st = -g.alpha_v * kin.v_world_tool + g.alpha_p * kk
    np.testing.assert_allclose(kin.J_tool @ F + kin.dJdq_tool, iota * a_tr + (1 - iota) * a_st, atol=1e-9)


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


# ------------------------------------------------------------------------------- obstacles

SEGMENT = 5  # the hand segment: at the default start, clear of the other segments sideways


def call_obstacles(cora, kin, obstacle, g=forcelets.ObstacleGains()):
    n_seg = len(cora.segments)
    out = np.zeros(8)
    clearance = np.full(n_seg, np.inf)
    total = obstacle_avoidance(kin.points_world, kin.J_points, kin.dq, cora.segment_radii_m,
                               obstacle_arrays([obstacle]), g, out, clearance, np.zeros((3, 8)),
                               np.zeros(8), np.zeros(3))
    return out, total, clearance


S_ALONG = 0.8  # where along the hand segment the obstacle stands (far from the wrist segment)


def obstacle_beside(cora, q, shape, delta):
    """An obstacle at clearance δ from the hand segment's axis point at S_ALONG, horizontally beside it
    (perpendicular to the segment, so that point is the closest one).

    Returns (obstacle, closest point q_S on the segment axis, its Jacobian J_q, d̂ toward the obstacle).
    Only the hand segment is within the forcelet's range (b_δ) of the obstacle: checked here.
    """
    kin = cora.kinematics(q, np.zeros(8))
    A, B = kin.points_world[2 * SEGMENT], kin.points_world[2 * SEGMENT + 1]
    side = unit(np.cross(B - A, [0, 0, 1]))
    r_s = cora.segments[SEGMENT].radius_m
    mid = (1 - S_ALONG) * A + S_ALONG * B
    if shape == "sphere":
        r = 0.04
        obs = Sphere(mid + (r_s + r + delta) * side, r)
    elif shape == "cylinder":  # vertical, its axis crossing the level of the segment's middle
        r = 0.03
        obs = Cylinder(mid + (r_s + r + delta) * side, (0, 0, 1), r, 0.2)
    else:  # a small cube facing the segment
        h = 0.01
        obs = Box(mid + (r_s + delta + h) * side, (2 * h, 2 * h, 2 * h), axis=side)
    # the closest point the forcelet uses: S_ALONG for the sphere and the cylinder; for the cube, whose
    # face is parallel to the segment, any point facing it is nearest, so take the one it finds
    s_q, ox, oy, oz = closest_segment_obstacle(A, B, obstacle_arrays([obs]), 0)
    if shape != "box":
        assert s_q == pytest.approx(S_ALONG, abs=1e-9)
    else:
        assert abs(s_q - S_ALONG) < 0.01 * math.sqrt(2) / np.linalg.norm(B - A) + 1e-6  # within the face
    mid = (1 - s_q) * A + s_q * B
    side = unit(np.array([ox, oy, oz]) - mid)
    J_q = (1 - s_q) * kin.J_points[2 * SEGMENT] + s_q * kin.J_points[2 * SEGMENT + 1]
    _, _, clearance = call_obstacles(cora, kin, obs)
    assert clearance[SEGMENT] == pytest.approx(delta, abs=1e-6)
    others = np.delete(clearance, SEGMENT)
    assert np.all(others > forcelets.ObstacleGains().b_delta + 0.005), others
    return obs, mid, J_q, side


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


def approaching_dq(J_q, d_hat, speed, psi, rng):
    """Joint rates moving the closest point at the given speed, at heading ψ to the obstacle."""
    t = perpendicular(d_hat, (0, 0, 1))
    u = speed * (math.cos(psi) * d_hat + math.sin(psi) * t)
    Jp = np.linalg.pinv(J_q)
    dq = Jp @ u + (np.eye(8) - Jp @ J_q) @ rng.normal(size=8) * 0.05
    return dq, u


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
                               obstacle_arrays([o1, o2, o3]), g, out, clearance, np.zeros((3, 8)),
                               np.zeros(8), np.zeros(3))
    np.testing.assert_allclose(out, sum(p[0] for p in parts), atol=1e-12)
    assert total == pytest.approx(sum(p[1] for p in parts))
    np.testing.assert_allclose(clearance, np.minimum.reduce([p[2] for p in parts]))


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
                               np.full(len(cora.segments), np.inf), np.zeros((3, 8)), np.zeros(8), np.zeros(3))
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


def _brute_segment_segment(p0, p1, q0, q1, n=401):
    s = np.linspace(0, 1, n)
    P = p0 + s[:, None] * (p1 - p0)
    Q = q0 + s[:, None] * (q1 - q0)
    return np.min(np.linalg.norm(P[:, None] - Q[None], axis=-1))


@settings(deadline=None, max_examples=40)
@given(seed=st.integers(0, 2**32 - 1))
def test_closest_points_of_two_segments_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    p0, p1, q0, q1 = rng.uniform(-1, 1, (4, 3))
    s, t = closest_segment_segment(p0, p1, q0, q1)
    d = np.linalg.norm(p0 + s * (p1 - p0) - (q0 + t * (q1 - q0)))
    assert 0 <= s <= 1 and 0 <= t <= 1
    brute = _brute_segment_segment(p0, p1, q0, q1)
    assert brute - 5e-3 <= d <= brute + 1e-9  # the grid is 1/400 fine


def segment_box_distance(p0, p1, box, n=4001):
    """The exact segment–box distance: min over s of the convex dist(P(s), box), on a grid then refined."""
    R, c, half = box.rotation, box.center, 0.5 * box.size

    def dist(s):
        P = p0 + np.multiply.outer(s, p1 - p0)
        loc = (P - c) @ R
        return np.linalg.norm(loc - np.clip(loc, -half, half), axis=-1)

    ss = np.linspace(0, 1, n)
    i = int(np.argmin(dist(ss)))
    lo, hi = ss[max(i - 1, 0)], ss[min(i + 1, n - 1)]
    for _ in range(100):  # ternary search on the convex function
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        if dist(m1) < dist(m2):
            hi = m2
        else:
            lo = m1
    return float(dist(0.5 * (lo + hi)))


def code_segment_box(p0, p1, box):
    arrays = obstacle_arrays([box])
    s, ox, oy, oz = closest_segment_obstacle(np.asarray(p0, float), np.asarray(p1, float), arrays, 0)
    o = np.array([ox, oy, oz])
    assert np.all(np.abs(arrays.R[0].T @ (o - arrays.center[0])) <= arrays.half[0] + 1e-9)  # o lies in the box
    return float(np.linalg.norm(p0 + s * (np.asarray(p1) - p0) - o))


@pytest.mark.parametrize("axis", [(0, 0, 1), (1, 2, 3), (-0.3, 1, 0.2)])
def test_closest_points_segment_box_when_the_segment_points_at_a_face(axis):
    box = Box([0.2, -0.1, 0.3], [0.3, 0.2, 0.1], axis=axis)
    n = box.rotation[:, 2]
    for gap in (0.01, 0.2):
        p0 = box.center + (0.05 + gap + 0.3) * n
        p1 = box.center + (0.05 + gap) * n + 0.01 * box.rotation[:, 0]
        assert code_segment_box(p0, p1, box) == pytest.approx(segment_box_distance(p0, p1, box), abs=1e-9)
        assert code_segment_box(p0, p1, box) == pytest.approx(gap, abs=1e-3)


@pytest.mark.parametrize("case", ["tilted over a table", "random"])
def test_closest_points_segment_box_for_a_segment_nearly_parallel_to_a_face(case):
    """A segment tilted 3.8° over a table-top box: the nearest point is its low end (clearance 3 cm).
    Alternating projections from s = 0.5 creep toward it by cos² 3.8° ≈ 0.996 a step (the former
    24-iteration version stopped 9 mm short here, 3.3 cm in the second, random case)."""
    if case == "tilted over a table":
        box = Box([0.0, 0.0, -0.05], [1.0, 1.0, 0.1])  # top face at z = 0
        p0, p1 = np.array([0.0, 0.0, 0.05]), np.array([0.3, 0.0, 0.03])
        assert segment_box_distance(p0, p1, box) == pytest.approx(0.03, abs=1e-9)
    else:
        rng = np.random.default_rng(10696)
        p0, p1, _, _ = rng.uniform(-1, 1, (4, 3))
        box = Box(rng.uniform(-0.5, 0.5, 3), rng.uniform(0.05, 0.6, 3), axis=rng.normal(size=3))
    assert code_segment_box(p0, p1, box) == pytest.approx(segment_box_distance(p0, p1, box), abs=1e-9)


@settings(deadline=None, max_examples=60)
@given(seed=st.integers(0, 2**32 - 1), inside=st.booleans())
def test_closest_points_segment_box_against_brute_force(seed, inside):
    rng = np.random.default_rng(seed)
    box = Box(rng.uniform(-0.5, 0.5, 3), rng.uniform(0.02, 0.6, 3), axis=rng.normal(size=3))
    p0, p1 = rng.uniform(-1, 1, (2, 3))
    if inside:  # one end inside the box: distance 0
        p1 = box.center + box.rotation @ (0.4 * box.size * rng.uniform(-1, 1, 3))
    exact = segment_box_distance(p0, p1, box)
    assert code_segment_box(p0, p1, box) == pytest.approx(exact, abs=1e-9)
    if inside:
        assert exact == 0.0


# ------------------------------------------------------------------------------- damping

@settings(deadline=None, max_examples=40)
@given(seed=st.integers(0, 2**32 - 1), iota_d=st.floats(0, 1), iota_g=st.floats(0, 1))
def test_damping_modes(seed, iota_d, iota_g):
    dq = np.random.default_rng(seed).normal(size=8)
    g = forcelets.DampingGains()
    out = np.full(8, np.nan)
    w = damping(dq, DAMPING_MODES["off"], iota_d, iota_g, g, out)
    assert w == 0.0 and np.all(out == 0.0)
    w = damping(dq, DAMPING_MODES["permanent"], iota_d, iota_g, g, out)
    assert w == 1.0
    np.testing.assert_allclose(out, -g.alpha_damp * dq, rtol=1e-15)
    assert out @ dq < 0  # d/dt ½θ̇ᵀθ̇ = F·θ̇ < 0: kinetic energy decreases
    w = damping(dq, DAMPING_MODES["state"], iota_d, iota_g, g, out)
    assert w == pytest.approx(iota_d * iota_g)
    np.testing.assert_allclose(out, -g.alpha_damp * iota_d * iota_g * dq, rtol=1e-14, atol=1e-300)
    assert out @ dq <= 0


def test_damping_lowers_kinetic_energy_along_the_flow():
    dq = np.random.default_rng(0).normal(size=8)
    g = forcelets.DampingGains(alpha_damp=1.0)
    out = np.zeros(8)
    energy = [0.5 * dq @ dq]
    for _ in range(20):
        damping(dq, DAMPING_MODES["state"], 0.8, 0.9, g, out)
        dq = dq + 0.025 * out
        energy.append(0.5 * dq @ dq)
    assert np.all(np.diff(energy) < 0)


# ------------------------------------------------------------------------------- joint limits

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
    compose(kin, RobotArrays.of(cora), far, forcelets.Gains(), Switches(joint_limits=limits).codes(), ddq,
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


# ------------------------------------------------------------------------------- composition (eq. 25)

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
    scratch = Scratch.new(8)
    compose(kin, arm, task, gains, sw.codes(), ddq, row, scratch)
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
    np.testing.assert_allclose(scratch.parts, np.array([F_pos, F_ori, F_obs, F_damp, F_lim]), atol=1e-12)
    named = dict(zip(SCALARS, row.scalars))
    assert named["mag_reaching"] == pytest.approx(np.linalg.norm(F_pos))
    assert named["mag_orientation"] == pytest.approx(np.linalg.norm(F_ori))
    assert named["mag_obstacles"] == pytest.approx(total)
    assert named["damping_weight"] == pytest.approx((1 - iota_d) * (1 - iota_g))
    # with the Euler step given, the combined limit forcelet sees the velocity the others are about to give
    dt = 0.025
    compose(kin, arm, task, gains, sw.codes(), ddq, row, Scratch.new(8), dt)
    others = F_pos + F_ori + F_obs + F_damp
    F_lim_ahead = np.zeros(8)
    joint_limits(q, dq + gains.joint_limits.lookahead_steps * dt * others, cora.lower_rad, cora.upper_rad,
                 LIMIT_MODES["combined"], gains.joint_limits, F_lim_ahead, np.zeros(8), np.zeros(8), dt)
    np.testing.assert_allclose(ddq, others + F_lim_ahead, atol=1e-12)
    # a forcelet switched off contributes nothing
    compose(kin, arm, task, gains, Switches(obstacles=False, orientation=False, damping="off").codes(), ddq, row,
            scratch)
    np.testing.assert_allclose(ddq, F_pos + F_lim, atol=1e-12)
    assert not scratch.parts[1:4].any()  # the shares of the forcelets switched off are zero
    np.testing.assert_allclose(scratch.parts[[0, 4]], [F_pos, F_lim], atol=1e-12)
