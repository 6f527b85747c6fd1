"""Gripper orientation: align the grasp axis a_eef with the object axis a_obj (eq. 10–15).

:func:`orientation` and its gains, the temporal coupling w_γ (eq. 13–14) included. The math:
docs/EQUATIONS.md § Gripper orientation.

Reconstruction choices (docs/EQUATIONS.md, the list at its end):
- R4 the object axis has no sign: flipped into a_eef's hemisphere, γ ∈ [0, π/2];
- R5 the joint-space mapping through J_γ = nᵀ J_ω, with the drift ṅᵀω + nᵀJ̇_ωθ̇ (F_γ = 0 at γ ≈ 0);
- R6 eq. 14's argument order T_γ − T_d, as the paper's text says;
- R7 w_γ scales the whole mapped forcelet, drift included (docs/MEASUREMENTS.md § coupling-weights-drift).
Why the values: ε = 0.5 s against the paper's 0.01 s in ``PAPER`` (docs/MEASUREMENTS.md
§ coupling-slope); a_γ, b_γ (docs/MEASUREMENTS.md § regime-thresholds).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from forcelets._jit import njit
from forcelets.common import regime_blend, sigmoid, solve_damped_1


class OrientationGains(NamedTuple):
    """Gains of the orientation forcelet and its temporal coupling (section V)."""

    alpha_gamma: float = 10.0  # 1/s², angle stiffness of the stabilization (eq. 12)
    alpha_rho: float = 15.0  # 1/s, rate relaxation (eq. 11, 12)
    rho_des: float = -0.3  # rad/s, desired transport rate of γ (eq. 11)
    a_gamma: float = 0.05  # rad, below: pure stabilization [?]
    b_gamma: float = 0.3  # rad, above: pure transport [?]
    epsilon_s: float = 0.5  # s, slope of the coupling switch (eq. 14); the paper: 0.01
    damping_ori: float = 0.01  # λ of the damped pseudoinverse [?]


# the unit and slider range (min, max) of each gain of OrientationGains
GAIN_META: dict[str, tuple[str, float, float]] = {
    "alpha_gamma": ("1/s²", 0.0, 40.0),
    "alpha_rho": ("1/s", 0.0, 40.0),
    "rho_des": ("rad/s", -2.0, -0.01),
    "a_gamma": ("rad", 0.0, 0.5),
    "b_gamma": ("rad", 0.01, 1.5),
    "epsilon_s": ("s", 0.001, 5.0),
    "damping_ori": ("", 0.0, 0.2),
}


@njit
def orientation(axis_eef, omega, J_omega, dJdq_omega, axis_obj, d, v_des, coupling_on, g, out):
    """Eq. 10–15: joint accelerations ``out`` (n,) that align a_eef with a_obj.

    ``axis_eef``: grasp axis (unit, world); ``omega``: tool angular velocity;
    ``J_omega``, ``dJdq_omega``: angular Jacobian (3, n) and drift; ``axis_obj``:
    object axis (unit); ``d``: tool–target distance (m) and ``v_des`` (m/s) for
    the coupling; ``coupling_on``: apply w_γ (else w_γ = 1).
    Returns (γ, ρ, w_γ, ι_tr(γ)).
    """
    n_joints = out.shape[0]
    ox, oy, oz = axis_obj[0], axis_obj[1], axis_obj[2]
    ex, ey, ez = axis_eef[0], axis_eef[1], axis_eef[2]
    c = ox * ex + oy * ey + oz * ez
    if c < 0.0:  # the object axis has no sign
        ox, oy, oz, c = -ox, -oy, -oz, -c
    c = min(1.0, c)
    gamma = math.acos(c)
    # u = a_obj × a_eef, |u| = sin γ
    ux = oy * ez - oz * ey
    uy = oz * ex - ox * ez
    uz = ox * ey - oy * ex
    s = math.sqrt(ux * ux + uy * uy + uz * uz)

    t_gamma = gamma / max(abs(g.rho_des), 1e-9)
    t_d = d / max(v_des, 1e-9)
    w_gamma = sigmoid(t_gamma - t_d, -g.epsilon_s, g.epsilon_s) if coupling_on else 1.0
    iota_tr = sigmoid(gamma, g.a_gamma, g.b_gamma)

    if s < 1e-6:
        for j in range(n_joints):
            out[j] = 0.0
        return gamma, 0.0, w_gamma, iota_tr
    nx, ny, nz = ux / s, uy / s, uz / s
    wx, wy, wz = omega[0], omega[1], omega[2]
    rho = nx * wx + ny * wy + nz * wz
    # ȧ_eef = ω × a_eef;  u̇ = a_obj × ȧ_eef;  ṅ = (u̇ − n ⟨n, u̇⟩) / |u|
    adx = wy * ez - wz * ey
    ady = wz * ex - wx * ez
    adz = wx * ey - wy * ex
    udx = oy * adz - oz * ady
    udy = oz * adx - ox * adz
    udz = ox * ady - oy * adx
    nu = nx * udx + ny * udy + nz * udz
    ndx = (udx - nx * nu) / s
    ndy = (udy - ny * nu) / s
    ndz = (udz - nz * nu) / s
    drift = ndx * wx + ndy * wy + ndz * wz + nx * dJdq_omega[0] + ny * dJdq_omega[1] + nz * dJdq_omega[2]

    f_tr = -g.alpha_rho * (rho - g.rho_des)
    f_st = -g.alpha_rho * rho - g.alpha_gamma * gamma
    f = regime_blend(iota_tr, f_tr, f_st)
    # J_γ = nᵀ J_ω, written into out, then scaled in place into J_γ⁺ (w_γ (f − drift))
    for j in range(n_joints):
        out[j] = nx * J_omega[0, j] + ny * J_omega[1, j] + nz * J_omega[2, j]
    solve_damped_1(out, w_gamma * (f - drift), g.damping_ori, out)
    return gamma, rho, w_gamma, iota_tr
