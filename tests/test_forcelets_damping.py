"""Homogeneous damping (forcelets/damping.py, eq. 17–18): its three modes, and the kinetic energy it
takes out along the flow. docs/EQUATIONS.md § Homogeneous damping."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import forcelets
from forcelets.damping import DAMPING_MODES, damping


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
