"""Homogeneous damping of null-space velocities (eq. 17–18).

F̃_damp = −α_damp θ̇, weighted by ι_st(γ) ι_st(d) in mode ``state`` (the paper's), by 1 in
``permanent`` (for Fig. 4), by 0 in ``off``. The math: docs/EQUATIONS.md § Homogeneous damping.
No reconstruction choice; α_damp is not given by the paper: 1 s⁻¹
(docs/MEASUREMENTS.md § damping-rate).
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


# the unit and slider range (min, max) of each gain of DampingGains
GAIN_META: dict[str, tuple[str, float, float]] = {"alpha_damp": ("1/s", 0.0, 10.0)}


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
