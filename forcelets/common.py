"""Shared pieces of the forcelets: the sigmoid (eq. 5), the regime blend (eq. 4, 6), damped pseudoinverses (eq. 1–3).

The math: docs/EQUATIONS.md § Shared pieces (the singularity-robust damping of the reaching inverse
there too). The null-space projection of the obstacle forcelet's keep-off of the tool's task
(:func:`project_null_space`) uses the same damped inverse.
"""

from __future__ import annotations

import math

from forcelets._jit import njit


@njit
def sigmoid(x: float, a: float, b: float) -> float:
    """Eq. 5: σ(x, a, b) = 0 for x ≤ a, ½(1 − cos(π(x − a)/(b − a))) between, 1 for x ≥ b.

    ``x ≤ a`` is tested before ``x ≥ b``: eq. 23 calls σ with a > b when ν < 0
    and must get 1 there.
    """
    if x <= a:
        return 0.0
    if x >= b:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * (x - a) / (b - a)))


@njit
def regime_blend(iota_tr: float, f_tr: float, f_st: float) -> float:
    """Eq. 4 and 6: f = ι_tr f_tr + ι_st f_st with ι_st = 1 − ι_tr.

    ι_tr = σ(χ, a_χ, b_χ) of the behavioural variable χ (eq. 4) shares a
    forcelet between its transport (f_tr) and its stabilization (f_st) regime.
    """
    return iota_tr * f_tr + (1.0 - iota_tr) * f_st


@njit
def norm3(a) -> float:
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


@njit
def smallest_eigenvalue_sym3(a00, a01, a02, a11, a12, a22) -> float:
    """The smallest eigenvalue of a symmetric 3×3 matrix (closed form, trigonometric)."""
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    q = (a00 + a11 + a22) / 3.0
    if p1 < 1e-30:
        return min(a00, min(a11, a22))
    p2 = (a00 - q) ** 2 + (a11 - q) ** 2 + (a22 - q) ** 2 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    b00, b11, b22 = (a00 - q) / p, (a11 - q) / p, (a22 - q) / p
    b01, b02, b12 = a01 / p, a02 / p, a12 / p
    r = 0.5 * (b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02))
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    return q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)


@njit(inline="always")
def _damped_gram_3(J, lam2):
    """The upper triangle (a00, a01, a02, a11, a12, a22) of J Jᵀ + λ² I, J (3, n), λ² = ``lam2``."""
    a00 = lam2
    a01 = 0.0
    a02 = 0.0
    a11 = lam2
    a12 = 0.0
    a22 = lam2
    for j in range(J.shape[1]):
        j0 = J[0, j]
        j1 = J[1, j]
        j2 = J[2, j]
        a00 += j0 * j0
        a01 += j0 * j1
        a02 += j0 * j2
        a11 += j1 * j1
        a12 += j1 * j2
        a22 += j2 * j2
    return a00, a01, a02, a11, a12, a22


@njit(inline="always")
def _adjugate_sym3(a00, a01, a02, a11, a12, a22):
    """The adjugate's upper triangle (c00, c01, c02, c11, c12, c22) of a symmetric 3 × 3 matrix and its
    determinant: its inverse is c / det."""
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    return c00, c01, c02, c11, c12, c22, a00 * c00 + a01 * c01 + a02 * c02


@njit
def solve_damped_3(J, x, damping: float, out, damping_singular: float = 0.0) -> None:
    """out = J⁺ x with the damped pseudoinverse J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹, J of shape (3, n).

    Eq. 1–3 map a desired rate of a 3-D behavioural variable into joint space
    through J⁺; the damping λ keeps it finite near singularities. With
    ``damping_singular`` = λ_s > 0 the damping grows where J loses rank
    (singularity-robust inverse, Nakamura & Hanafusa 1986):
    λ² = damping² + max(0, λ_s² − σ_min²), σ_min the smallest singular value of J.
    """
    n = J.shape[1]
    lam2 = damping * damping
    a00, a01, a02, a11, a12, a22 = _damped_gram_3(J, lam2)
    if damping_singular > 0.0:
        s_min2 = smallest_eigenvalue_sym3(a00 - lam2, a01, a02, a11 - lam2, a12, a22 - lam2)
        extra = damping_singular * damping_singular - max(s_min2, 0.0)
        if extra > 0.0:
            a00 += extra
            a11 += extra
            a22 += extra
    # symmetric 3×3 solve by the adjugate
    c00, c01, c02, c11, c12, c22, det = _adjugate_sym3(a00, a01, a02, a11, a12, a22)
    if abs(det) < 1e-300:
        for j in range(n):
            out[j] = 0.0
        return
    y0 = (c00 * x[0] + c01 * x[1] + c02 * x[2]) / det
    y1 = (c01 * x[0] + c11 * x[1] + c12 * x[2]) / det
    y2 = (c02 * x[0] + c12 * x[1] + c22 * x[2]) / det
    for j in range(n):
        out[j] = J[0, j] * y0 + J[1, j] * y1 + J[2, j] * y2


@njit(inline="always")
def pinv_damped_3(J, damping: float, out) -> None:
    """out (n, 3) = J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹ of J (3, n): :func:`solve_damped_3`'s columns J⁺ e_r (without the
    singular damping) from one Gram matrix and one adjugate, to the bit (x = e_r adds only exact zeros)."""
    n = J.shape[1]
    lam2 = damping * damping
    a00, a01, a02, a11, a12, a22 = _damped_gram_3(J, lam2)
    c00, c01, c02, c11, c12, c22, det = _adjugate_sym3(a00, a01, a02, a11, a12, a22)
    if abs(det) < 1e-300:
        for j in range(n):
            out[j, 0] = 0.0
            out[j, 1] = 0.0
            out[j, 2] = 0.0
        return
    i00, i01, i02 = c00 / det, c01 / det, c02 / det
    i11, i12, i22 = c11 / det, c12 / det, c22 / det
    for j in range(n):
        j0 = J[0, j]
        j1 = J[1, j]
        j2 = J[2, j]
        out[j, 0] = j0 * i00 + j1 * i01 + j2 * i02
        out[j, 1] = j0 * i01 + j1 * i11 + j2 * i12
        out[j, 2] = j0 * i02 + j1 * i12 + j2 * i22


@njit
def solve_damped_1(Jrow, x: float, damping: float, out) -> None:
    """out = J⁺ x for a scalar behavioural variable (J a row of n entries)."""
    n = Jrow.shape[0]
    s = damping * damping
    for j in range(n):
        s += Jrow[j] * Jrow[j]
    if s < 1e-300:
        for j in range(n):
            out[j] = 0.0
        return
    y = x / s
    for j in range(n):
        out[j] = Jrow[j] * y


@njit(inline="always")
def cholesky_factor_in_place(G) -> bool:
    """G (r, r) symmetric positive definite, read from its lower triangle, which is overwritten by the
    Cholesky factor L (G = L Lᵀ): no allocation, no LAPACK call. False where a pivot is not positive (G
    not positive definite to rounding; L then incomplete)."""
    r = G.shape[0]
    for a in range(r):
        s = G[a, a]
        for k in range(a):
            s -= G[a, k] * G[a, k]
        if s <= 1e-300:
            return False
        G[a, a] = math.sqrt(s)
        for b in range(a + 1, r):
            s = G[b, a]
            for k in range(a):
                s -= G[b, k] * G[a, k]
            G[b, a] = s / G[a, a]
    return True


@njit(inline="always")
def cholesky_solve_factored(L, y) -> None:
    """y ← (L Lᵀ)⁻¹ y in place, L the lower triangle of :func:`cholesky_factor_in_place`'s result."""
    r = L.shape[0]
    for a in range(r):  # L z = y
        s = y[a]
        for k in range(a):
            s -= L[a, k] * y[k]
        y[a] = s / L[a, a]
    for a in range(r - 1, -1, -1):  # Lᵀ w = z
        s = y[a]
        for k in range(a + 1, r):
            s -= L[k, a] * y[k]
        y[a] = s / L[a, a]


@njit(inline="always")
def cholesky_solve_in_place(G, y) -> bool:
    """y ← G⁻¹ y for a symmetric positive definite G (r, r), read from its lower triangle, which is
    overwritten by the Cholesky factor L (G = L Lᵀ): no allocation, no LAPACK call. False (y left as it
    was) where a pivot is not positive (G not positive definite to rounding)."""
    if not cholesky_factor_in_place(G):
        return False
    cholesky_solve_factored(G, y)
    return True


@njit(inline="always")
def null_space_factor(T, damping: float, G) -> bool:
    """G (r, r) ← the Cholesky factor of T Tᵀ + λ² I (T (r, n), λ = ``damping``), the r × r system of
    :func:`project_null_space`, once for any number of vectors projected with :func:`project_factored`.
    False where it is not positive definite (rank-deficient without damping)."""
    r = T.shape[0]
    n = T.shape[1]
    lam2 = damping * damping
    for a in range(r):
        for b in range(a + 1):
            s = lam2 if a == b else 0.0
            for j in range(n):
                s += T[a, j] * T[b, j]
            G[a, b] = s
    return cholesky_factor_in_place(G)


@njit(inline="always")
def project_factored(T, L, x, share: float, y) -> None:
    """x ← (I − s T⁺ T) x in place with the factor L of :func:`null_space_factor`: the arithmetic of
    :func:`project_null_space`, without forming and factoring its r × r system again."""
    r = T.shape[0]
    n = T.shape[1]
    for a in range(r):
        acc = 0.0
        for j in range(n):
            acc += T[a, j] * x[j]
        y[a] = acc
    cholesky_solve_factored(L, y)
    for j in range(n):
        acc = 0.0
        for a in range(r):
            acc += T[a, j] * y[a]
        x[j] -= share * acc


@njit
def project_null_space(T, x, damping: float, share: float, G, y) -> None:
    """x ← (I − s T⁺ T) x in place, s = ``share``: remove (s = 1) what x would do to the task rates T θ̇.

    T (r, n) stacks the task Jacobians; T⁺ = Tᵀ (T Tᵀ + λ² I)⁻¹ is damped by λ,
    so that a task losing rank does not blow the projection up. ``G`` (r, r) and
    ``y`` (r,) are scratch. The r × r system is solved by Cholesky (T Tᵀ + λ² I
    is symmetric positive definite for λ > 0, or T of full row rank).
    """
    if not null_space_factor(T, damping, G):  # rank-deficient without damping: leave x unchanged
        return
    project_factored(T, G, x, share, y)
