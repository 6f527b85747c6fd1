"""Reaching: bring the tool point to the target (eq. 4–9 of the paper, mapped by eq. 1–3).

:func:`reaching` and its gains. The math: docs/EQUATIONS.md § Reaching (the regime blend and the
damped inverse: docs/EQUATIONS.md § Shared pieces).

Reconstruction choices (docs/EQUATIONS.md, the list at its end):
- R1 the mapping into joint space carries the second-order term, F = J⁺ (a − J̇θ̇);
- R2 eq. 8's heading and speed dynamics as one Cartesian acceleration a_tr (v̂ = k̂ at rest);
- R3 the sign of eq. 9's position term;
- R18 below ``heading_rest_m_s`` the heading v̂ is that of v + (1 − σ(|v|, 0, v_rest)) v_rest k̂: k̂ at rest,
  continuously, where R2 takes v̂ = k̂ only at |v| = 0; off by default (docs/MEASUREMENTS.md
  § chatter-sources-panda).
Why the values: a_d, b_d (docs/MEASUREMENTS.md § regime-thresholds); the singularity-robust
damping λ_s, an addition (docs/MEASUREMENTS.md § reaching-singular-damping; 0.3 m against the chatter of the
near-singular inverse: docs/MEASUREMENTS.md § chatter-sources-panda); the final-approach
pull ``min_pull_m_s2``, an extension off in ``PAPER`` (docs/MEASUREMENTS.md § final-pull-floor); the
smooth onset ``onset_s`` (R16, applied in forcelets/compose.py; docs/MEASUREMENTS.md § rate-stage).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from forcelets._jit import njit
from forcelets.common import norm3, regime_blend, sigmoid, solve_damped_3


class ReachingGains(NamedTuple):
    """Gains of the reaching forcelet; defaults are the paper's (section V) where it gives them."""

    alpha_phi: float = 10.0  # 1/s, heading relaxation rate (eq. 7)
    v_des: float = 0.15  # m/s, desired transport speed (eq. 8)
    alpha_v: float = 15.0  # 1/s, speed relaxation rate (eq. 8, 9)
    alpha_p: float = 5.0  # 1/s², position stiffness of the stabilization (eq. 9)
    a_d: float = 0.02  # m, below: pure stabilization (eq. 4) [?]
    b_d: float = 0.10  # m, above: pure transport (eq. 4) [?]
    damping_pos: float = 0.01  # m, λ of the damped pseudoinverse [?]
    damping_pos_singular: float = 0.3  # m, λ_s: extra damping where σ_min(J) < λ_s (0 = paper; was 0.1)
    min_pull_m_s2: float = 0.4  # m/s², extension: floor of the final-approach pull (0 = paper)
    min_pull_scale_m: float = 0.01  # m, extension: distance over which the floor fades in
    onset_s: float = 0.5  # s, R16: reaching and orientation fade in over this time from the start (0 = paper)
    heading_rest_m_s: float = 0.0  # m/s, R18: below this speed the heading v̂ blends toward k̂ (0 = paper)


# the unit and slider range (min, max) of each gain of ReachingGains
GAIN_META: dict[str, tuple[str, float, float]] = {
    "alpha_phi": ("1/s", 0.0, 40.0),
    "v_des": ("m/s", 0.01, 0.5),
    "alpha_v": ("1/s", 0.0, 40.0),
    "alpha_p": ("1/s²", 0.0, 40.0),
    "a_d": ("m", 0.0, 0.2),
    "b_d": ("m", 0.01, 0.5),
    "damping_pos": ("m", 0.0, 0.2),
    "damping_pos_singular": ("m", 0.0, 0.5),
    "min_pull_m_s2": ("m/s²", 0.0, 2.0),
    "min_pull_scale_m": ("m", 0.001, 0.1),
    "onset_s": ("s", 0.0, 2.0),
    "heading_rest_m_s": ("m/s", 0.0, 0.2),
}


@njit
def reaching(p, v, J, dJdq, target, g, out, work3):
    """Eq. 7–9: joint accelerations ``out`` (n,) that bring the tool to ``target``.

    ``p``, ``v``: tool point position (m) and velocity (m/s), world frame;
    ``J``, ``dJdq``: its Jacobian (3, n) and drift J̇θ̇ (3,); ``g``: ReachingGains;
    ``work3``: a scratch 3-vector. Returns (d, φ, |v|, ι_tr(d)).
    """
    k0 = target[0] - p[0]
    k1 = target[1] - p[1]
    k2 = target[2] - p[2]
    d = math.sqrt(k0 * k0 + k1 * k1 + k2 * k2)
    speed = norm3(v)
    # heading frame: v̂ and n̂ (perpendicular to v̂, toward k)
    if d > 1e-12:
        kh0, kh1, kh2 = k0 / d, k1 / d, k2 / d
    else:
        kh0, kh1, kh2 = 0.0, 0.0, 0.0
    v_rest = g.heading_rest_m_s
    if v_rest > 0.0 and speed < v_rest:
        # R18: the heading v̂ of v + (1 − σ(|v|, 0, v_rest)) v_rest k̂: k̂ at rest, v̂ itself from v_rest up
        lift = (1.0 - sigmoid(speed, 0.0, v_rest)) * v_rest
        h0, h1, h2 = v[0] + lift * kh0, v[1] + lift * kh1, v[2] + lift * kh2
        hn = math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
        if hn > 1e-9:
            vh0, vh1, vh2 = h0 / hn, h1 / hn, h2 / hn
        else:
            vh0, vh1, vh2 = kh0, kh1, kh2
    elif speed > 1e-9:
        vh0, vh1, vh2 = v[0] / speed, v[1] / speed, v[2] / speed
    else:
        vh0, vh1, vh2 = kh0, kh1, kh2
    c = vh0 * kh0 + vh1 * kh1 + vh2 * kh2
    c = min(1.0, max(-1.0, c))
    phi = math.acos(c) if speed > 1e-9 else 0.0
    n0, n1, n2 = kh0 - c * vh0, kh1 - c * vh1, kh2 - c * vh2
    nn = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    sin_phi = math.sin(phi)
    if nn > 1e-12:
        n0, n1, n2 = n0 / nn, n1 / nn, n2 / nn
    else:
        n0, n1, n2 = 0.0, 0.0, 0.0
        if phi > 0.5 * math.pi:  # heading straight away: any perpendicular turns it back
            sin_phi = 1.0
            if abs(vh2) < 0.9:
                n0, n1, n2 = -vh1, vh0, 0.0
            else:
                n0, n1, n2 = 0.0, -vh2, vh1
            nn = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
            n0, n1, n2 = n0 / nn, n1 / nn, n2 / nn

    f_v = -g.alpha_v * (speed - g.v_des)
    turn = g.alpha_phi * sin_phi * speed
    iota_tr = sigmoid(d, g.a_d, g.b_d)

    pull = g.alpha_p
    if g.min_pull_m_s2 > 0.0 and d > 1e-12:
        floor = g.min_pull_m_s2 / (d + g.min_pull_scale_m)
        if floor > pull:
            pull = floor
    # a = ι_tr a_tr + ι_st a_st (eq. 4, 6), less the drift J̇θ̇
    work3[0] = regime_blend(iota_tr, f_v * vh0 + turn * n0, -g.alpha_v * v[0] + pull * k0) - dJdq[0]
    work3[1] = regime_blend(iota_tr, f_v * vh1 + turn * n1, -g.alpha_v * v[1] + pull * k1) - dJdq[1]
    work3[2] = regime_blend(iota_tr, f_v * vh2 + turn * n2, -g.alpha_v * v[2] + pull * k2) - dJdq[2]
    solve_damped_3(J, work3, g.damping_pos, out, g.damping_pos_singular)
    return d, phi, speed, iota_tr
