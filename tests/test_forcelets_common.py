"""The forcelets' shared pieces (forcelets/common.py): the sigmoid (eq. 5), the regime blend (eq. 4, 6)
and the damped pseudoinverse solves and null-space projection (eq. 1–3), each checked against its
formula of docs/EQUATIONS.md § Shared pieces, computed here with numpy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from forcelets.common import project_null_space, regime_blend, sigmoid, solve_damped_1, solve_damped_3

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
