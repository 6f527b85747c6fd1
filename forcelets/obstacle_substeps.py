"""R15: the obstacle forcelet's sub-steps inside the Euler step (docs/EQUATIONS.md § Obstacle avoidance).

The forcelet's share of a step is the mean over ``substeps_obs`` sub-steps of θ̇' ← θ̇' + h (F_before +
F_obs(θ̇')), the pairs within reach frozen as forcelets/obstacles.py's :func:`obstacle_avoidance` found them.
Run on the pairs' own velocities u = J_q θ̇' − v_O, with a closed-form quiet rest and evaluations held where
the forces settle (why and what it costs: docs/MEASUREMENTS.md § obstacle-substeps).
"""

from __future__ import annotations

from forcelets._jit import njit
from forcelets.common import project_null_space, sigmoid
from forcelets.obstacles import _pair_force, pinv_column, tool_task_rows

SUBSTEP_SPAN_MAX = 8  # R15: the most sub-steps one evaluation of the pairs' forces is held for


@njit
def _pair_mapping(pairs, p, g, share, T, G, y, work_n, work3) -> None:
    """Pair ``p``'s mapping into joint space for the step: its damped J_q⁺ (``pairs.pinv[p]``), each column
    kept off the tool's task by ``share`` (:func:`keep_off_tool_task`'s projection, T its task rows, filled;
    ``G`` (5, 5), ``y`` (5,), ``work_n`` (n,), ``work3`` (3,) scratch)."""
    Jq = pairs.Jq[p]
    pinv = pairs.pinv[p]
    n = pinv.shape[0]
    for r in range(3):
        pinv_column(Jq, r, g.damping_obs, work_n, work3)
        if share > 0.0:
            project_null_space(T, work_n, g.damping_task_null, share, G, y)
        for j in range(n):
            pinv[j, r] = work_n[j]
    pairs.has_pinv[p] = 1


@njit(inline="always")
def _stays_quiet(pairs, n_pairs, a_m, span_s) -> bool:
    """Every pair's approach speed m = ⟨u, d̂⟩, moved on by ``pairs.u_step`` (its constant rate) for
    ``span_s``, stays at most ``a_m``."""
    for p in range(n_pairs):
        m_end = 0.0
        for r in range(3):
            m_end += (pairs.u[p, r] + span_s * pairs.u_step[p, r]) * pairs.direction[p, r]
        if m_end > a_m:
            return False
    return True


@njit
def obstacle_substeps(kin, axis_obj, d, dq, ddq, scratch, g, dt, n_sub, route_share):
    """R15: the forcelet's share (into ``scratch.f_part``) the mean over ``n_sub`` sub-steps of the Euler
    step, h = dt / n_sub, on θ̇' ← θ̇' + h (``ddq`` + ``route_share`` F_obs(θ̇')): ``ddq`` the shares
    composed before this forcelet, held; J_q, the closest points and δ of the step's pairs frozen
    (``scratch.pairs``, as :func:`obstacle_avoidance` found them); F_obs kept off the tool's task near the
    target (:func:`keep_off_tool_task`, ``kin``'s tool Jacobians, the object axis, the distance ``d``).
    ``scratch``: :class:`forcelets.compose.Scratch`. Returns the mean Σ f_obs (m/s²).

    θ̇' enters F_obs only through each pair's u = J_q θ̇' − v_O, and the projection off the task is
    linear, so the sub-steps run on the pairs' u (3 numbers each): u ← u + h (J_q ``ddq`` + ρ J_q Σ_p M_p
    f_p), M_p = (I − s T⁺T) J_q⁺ of pair p, formed once a step when the pair first pushes; the share is
    Σ_p M_p (Σ_k f_p,k) / n_sub. The same sums as sub-stepping θ̇' (up to rounding), without the
    projection's r × r solve and the θ̇' updates at every sub-step. docs/EQUATIONS.md § Obstacle avoidance."""
    n = dq.shape[0]
    f = scratch.f_part
    pairs = scratch.pairs
    n_pairs = pairs.n_pairs[0]
    u = pairs.u
    u_rate = pairs.u_rate
    force_sum = pairs.force_sum
    mapped = pairs.mapped
    work_n = scratch.work_n
    work3 = scratch.work3
    share = g.task_null_share * (1.0 - sigmoid(d, 0.0, g.b_task_null))
    if share > 0.0:
        tool_task_rows(kin.J_tool, kin.J_omega_tool, axis_obj, scratch.task_T)
    for p in range(n_pairs):
        Jq = pairs.Jq[p]
        pairs.has_pinv[p] = 0
        for r in range(3):
            ur = -pairs.v_obstacle[p, r]
            ar = 0.0
            for j in range(n):
                ur += Jq[r, j] * dq[j]
                ar += Jq[r, j] * ddq[j]
            u[p, r] = ur
            u_rate[p, r] = ar
            force_sum[p, r] = 0.0
    h = dt / n_sub
    total = 0.0
    f_last = pairs.f_last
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
            fx, fy, fz, f_mag = _pair_force(u[p, 0], u[p, 1], u[p, 2], pairs, p, g)
            if (
                quiet
                and u[p, 0] * pairs.direction[p, 0] + u[p, 1] * pairs.direction[p, 1] + u[p, 2] * pairs.direction[p, 2]
                > g.a_m
            ):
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
            if pairs.has_pinv[p] == 0:
                _pair_mapping(pairs, p, g, share, scratch.task_T, scratch.task_G, scratch.task_y, work_n, work3)
            pinv = pairs.pinv[p]
            for j in range(n):
                mapped[j] += pinv[j, 0] * fx + pinv[j, 1] * fy + pinv[j, 2] * fz
            pushing = True
        k += span
        if k >= n_sub:
            break
        for p in range(n_pairs):
            Jq = pairs.Jq[p]
            for r in range(3):
                du = u_rate[p, r]
                if pushing:
                    acc = 0.0
                    for j in range(n):
                        acc += Jq[r, j] * mapped[j]
                    du += route_share * acc
                pairs.u_step[p, r] = du
                u[p, r] += span * h * du
        if quiet and _stays_quiet(pairs, n_pairs, g.a_m, (n_sub - k) * h):
            # u moves on a line (the forces constant) and m stays at most a_m at the last sub-step, so at
            # every one between: the remaining sub-steps' forces are this one's (exact, without stepping)
            rest = n_sub - k
            for p in range(n_pairs):
                push = pairs.push[p]
                if push > 0.0:
                    total += rest * push
                    for r in range(3):
                        force_sum[p, r] -= rest * push * pairs.direction[p, r]
            break
        # the forces barely changed over the last span: hold the next evaluation twice as long (R15)
        span = min(2 * span, SUBSTEP_SPAN_MAX) if k > span and change <= g.substep_tol_obs else 1
    for j in range(n):
        f[j] = 0.0
    for p in range(n_pairs):
        if pairs.has_pinv[p] == 0:
            continue
        pinv = pairs.pinv[p]
        fx, fy, fz = force_sum[p, 0] / n_sub, force_sum[p, 1] / n_sub, force_sum[p, 2] / n_sub
        for j in range(n):
            f[j] += pinv[j, 0] * fx + pinv[j, 1] * fy + pinv[j, 2] * fz
    return total / n_sub
