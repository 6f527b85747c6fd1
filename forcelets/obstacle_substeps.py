"""R15: the obstacle forcelet's sub-steps inside the Euler step (docs/EQUATIONS.md § Obstacle avoidance).

The forcelet's share of a step is the mean over ``substeps_obs`` sub-steps of θ̇' ← θ̇' + h (F_before +
F_obs(θ̇')), the pairs within reach frozen as forcelets/obstacles.py's :func:`obstacle_avoidance` found them.
Run on the pairs' own velocities u = J_q θ̇' − v_O, with a closed-form quiet rest and evaluations held where
the forces settle (why and what it costs: docs/MEASUREMENTS.md § obstacle-substeps).
"""

from __future__ import annotations

from forcelets._jit import njit
from forcelets.common import null_space_factor, pinv_damped_3, project_factored, sigmoid
from forcelets.obstacles import _pair_force, tool_task_rows

SUBSTEP_SPAN_MAX = 8  # R15: the most sub-steps one evaluation of the pairs' forces is held for


@njit(inline="always")
def _pair_mapping(Jq, pinv, p, damping, share, T, L, y, work_n) -> None:
    """Pair ``p``'s mapping into joint space for the step: its damped J_q⁺ (λ = ``damping``) into
    ``pinv[p]`` (``Jq``, ``pinv``: :class:`ObstaclePairs`' arrays), each column kept off the tool's task by
    ``share`` (:func:`keep_off_tool_task`'s projection: T its task rows, L the factor of its r × r system,
    :func:`forcelets.common.null_space_factor`; share 0: none). ``y`` (5,), ``work_n`` (n,) scratch."""
    n = work_n.shape[0]
    pinv_damped_3(Jq[p], damping, pinv[p])
    if share > 0.0:
        for r in range(3):
            for j in range(n):
                work_n[j] = pinv[p, j, r]
            project_factored(T, L, work_n, share, y)
            for j in range(n):
                pinv[p, j, r] = work_n[j]


@njit
def obstacle_substeps(J_tool, J_omega, axis_obj, d, dq, ddq, pairs, f, work_n, T, G, y, g, dt, n_sub, route_share):
    """R15: the forcelet's share (into ``f``, (n,)) the mean over ``n_sub`` sub-steps of the Euler step,
    h = dt / n_sub, on θ̇' ← θ̇' + h (``ddq`` + ``route_share`` F_obs(θ̇')): ``ddq`` the shares composed
    before this forcelet, held; J_q, the closest points and δ of the step's pairs frozen (``pairs``,
    :class:`ObstaclePairs`, as :func:`obstacle_avoidance` found them); F_obs kept off the tool's task near
    the target (:func:`keep_off_tool_task`: the tool's Jacobians ``J_tool`` and ``J_omega``, the object
    axis, the distance ``d``; ``T`` (5, n), ``G`` (5, 5), ``y`` (5,) its scratch). ``work_n`` (n,) scratch.
    Returns the mean Σ f_obs (m/s²). Arrays are taken one by one and read by index, not as the step's
    NamedTuples or as views: each array a call binds costs the step its reference count
    (docs/MEASUREMENTS.md § step-reference-counts).

    θ̇' enters F_obs only through each pair's u = J_q θ̇' − v_O, and the projection off the task is
    linear, so the sub-steps run on the pairs' u (3 numbers each): u ← u + h (J_q ``ddq`` + ρ J_q Σ_p M_p
    f_p), M_p = (I − s T⁺T) J_q⁺ of pair p, formed once a step when the pair first pushes; the share is
    Σ_p M_p (Σ_k f_p,k) / n_sub. The same sums as sub-stepping θ̇' (up to rounding), without the
    projection's r × r solve and the θ̇' updates at every sub-step. docs/EQUATIONS.md § Obstacle avoidance."""
    n = dq.shape[0]
    n_pairs = pairs.n_pairs[0]
    Jq = pairs.Jq
    pinv = pairs.pinv
    has_pinv = pairs.has_pinv
    direction = pairs.direction
    v_obstacle = pairs.v_obstacle
    w_delta = pairs.w_delta
    push = pairs.push
    u = pairs.u
    u_rate = pairs.u_rate
    u_step = pairs.u_step
    force_sum = pairs.force_sum
    mapped = pairs.mapped
    f_last = pairs.f_last
    cos_a_psi = pairs.cos_psi[0]
    cos_b_psi = pairs.cos_psi[1]
    a_m = g.a_m
    share = g.task_null_share * (1.0 - sigmoid(d, 0.0, g.b_task_null))
    if share > 0.0:
        tool_task_rows(J_tool, J_omega, axis_obj, T)
        if not null_space_factor(T, g.damping_task_null, G):
            share = 0.0  # rank-deficient without damping: project_null_space leaves F_obs as it is
    for p in range(n_pairs):
        has_pinv[p] = 0
        for r in range(3):
            ur = -v_obstacle[p, r]
            ar = 0.0
            for j in range(n):
                ur += Jq[p, r, j] * dq[j]
                ar += Jq[p, r, j] * ddq[j]
            u[p, r] = ur
            u_rate[p, r] = ar
            force_sum[p, r] = 0.0
    h = dt / n_sub
    total = 0.0
    k = 0  # sub-steps done
    span = 1  # sub-steps the next evaluation is held for
    while k < n_sub:
        span = min(span, n_sub - k)
        pushing = False
        quiet = True  # no pair approaching faster than a_m: every f_obs is the push-away alone, constant
        change = 0.0  # the largest change of a pair's f_obs since the last evaluation (m/s²)
        for j in range(n):
            mapped[j] = 0.0
        pairs.evaluations[0] += n_pairs
        for p in range(n_pairs):
            dhx, dhy, dhz = direction[p, 0], direction[p, 1], direction[p, 2]
            ux, uy, uz = u[p, 0], u[p, 1], u[p, 2]
            fx, fy, fz, f_mag = _pair_force(
                ux,
                uy,
                uz,
                dhx,
                dhy,
                dhz,
                w_delta[p],
                push[p],
                v_obstacle[p, 0],
                v_obstacle[p, 1],
                v_obstacle[p, 2],
                cos_a_psi,
                cos_b_psi,
                g,
            )
            if quiet and ux * dhx + uy * dhy + uz * dhz > a_m:
                quiet = False
            if k > 0:
                change = max(change, abs(fx - f_last[p, 0]), abs(fy - f_last[p, 1]), abs(fz - f_last[p, 2]))
            f_last[p, 0] = fx
            f_last[p, 1] = fy
            f_last[p, 2] = fz
            if f_mag <= 0.0:
                continue
            total += span * f_mag
            force_sum[p, 0] += span * fx
            force_sum[p, 1] += span * fy
            force_sum[p, 2] += span * fz
            if has_pinv[p] == 0:
                _pair_mapping(Jq, pinv, p, g.damping_obs, share, T, G, y, work_n)
                has_pinv[p] = 1
            for j in range(n):
                mapped[j] += pinv[p, j, 0] * fx + pinv[p, j, 1] * fy + pinv[p, j, 2] * fz
            pushing = True
        k += span
        if k >= n_sub:
            break
        for p in range(n_pairs):
            for r in range(3):
                du = u_rate[p, r]
                if pushing:
                    acc = 0.0
                    for j in range(n):
                        acc += Jq[p, r, j] * mapped[j]
                    du += route_share * acc
                u_step[p, r] = du
                u[p, r] += span * h * du
        if quiet:
            # every pair's approach speed m = ⟨u, d̂⟩, moved on by u_step (its constant rate) to the step's end
            span_s = (n_sub - k) * h
            for p in range(n_pairs):
                m_end = 0.0
                for r in range(3):
                    m_end += (u[p, r] + span_s * u_step[p, r]) * direction[p, r]
                if m_end > a_m:
                    quiet = False
                    break
        if quiet:
            # u moves on a line (the forces constant) and m stays at most a_m at the last sub-step, so at
            # every one between: the remaining sub-steps' forces are this one's (exact, without stepping)
            rest = n_sub - k
            for p in range(n_pairs):
                push_p = push[p]
                if push_p > 0.0:
                    total += rest * push_p
                    for r in range(3):
                        force_sum[p, r] -= rest * push_p * direction[p, r]
            break
        # the forces barely changed over the last span: hold the next evaluation twice as long (R15)
        span = min(2 * span, SUBSTEP_SPAN_MAX) if k > span and change <= g.substep_tol_obs else 1
    for j in range(n):
        f[j] = 0.0
    for p in range(n_pairs):
        if has_pinv[p] == 0:
            continue
        fx, fy, fz = force_sum[p, 0] / n_sub, force_sum[p, 1] / n_sub, force_sum[p, 2] / n_sub
        for j in range(n):
            f[j] += pinv[p, j, 0] * fx + pinv[p, j, 1] * fy + pinv[p, j, 2] * fz
    return total / n_sub
