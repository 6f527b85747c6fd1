"""Homogeneous damping of null-space velocities (eq. 17–18).

F̃_damp = −α_damp θ̇ (eq. 17). In the paper's state-dependent mode (eq. 18) it
acts only when both goals stabilize: F_damp = ι_st(γ) · ι_st(d) · F̃_damp.
``permanent`` (always on) exists for Fig. 4; ``off`` disables it.
α_damp is not given by the paper **[?]**: 1 s⁻¹ (docs/MEASUREMENTS.md § damping-rate).
"""

from __future__ import annotations

from typing import NamedTuple

from forcelets._jit import njit

DAMPING_OFF = 0
DAMPING_STATE = 1
DAMPING_PERMANENT = 2
DAMPING_MODES = {"off": DAMPING_OFF, "state": DAMPING_STATE, "permanent": DAMPING_PERMANENT}


class DampingGains(NamedTuple):
    alpha_damp: float = 1.0  # 1/s, damping rate (eq. 17) [?]

    META = {"alpha_damp": ("1/s", 0.0, 10.0)}


@njit
def damping(dq, mode, iota_st_d, iota_st_gamma, g, out) -> float:
    """Eq. 17–18 into ``out`` (n,); returns the weight applied (0 … 1)."""
    if mode == DAMPING_PERMANENT:
        weight = 1.0
    elif mode == DAMPING_STATE:
        weight = iota_st_gamma * iota_st_d
    else:
        weight = 0.0
    c = -g.alpha_damp * weight
    for j in range(out.shape[0]):
        out[j] = c * dq[j]
    return weight
