"""Obstacle avoidance for every link segment against every obstacle (eq. 16).

:func:`obstacle_avoidance` (eq. 16 over every segment and obstacle, and the push-away) and
:func:`keep_off_tool_task` (the projection near the target), with their gains. The paper gives
only eq. 16's structure and defers the rest to its reference [1], so all of it is reconstructed
and every value chosen. The math: docs/EQUATIONS.md § Obstacle avoidance; for moving obstacles,
docs/EQUATIONS.md § Moving obstacles and targets.

Reconstruction choices (docs/EQUATIONS.md R8, R13, R14):
- the capsule model: segments and cylinder obstacles as capsules, boxes exact;
- the closest points q, o and the clearance δ;
- ψ and m from the velocity u of q, and the weights w_δ, w_ψ, w_m;
- f_obs an acceleration, w_m's step-to-step switching kept (docs/MEASUREMENTS.md § obstacle-force-law);
- the direction ê ⟂ u away from O, plus κ_up ẑ (upward when heading straight at O);
- the mapping J_q⁺, damped by λ_obs;
- R13 u relative to a moving obstacle (docs/MEASUREMENTS.md § moving-obstacle-relative-velocity);
- R14 the cut of a turn's lead ahead of a moving obstacle (docs/MEASUREMENTS.md § moving-obstacle-ahead-cut).
Extensions, off in ``PAPER``: the speed gate ``b_speed`` (docs/MEASUREMENTS.md § obstacle-speed-gate),
the push-away ``alpha_push`` (docs/MEASUREMENTS.md § obstacle-push-away), the keep-off of the tool's
task ``task_null_share`` (docs/MEASUREMENTS.md § obstacle-task-null-space; with reaching's pull:
docs/MEASUREMENTS.md § near-target-extensions), the ahead cut ``ahead_cut``, ``ahead_rise``.
Why the values: docs/MEASUREMENTS.md § obstacle-prototype-gains, § obstacle-kappa-up.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from forcelets._jit import njit
from forcelets.common import pinv_damped_3, project_null_space, sigmoid
from robots.distance import (
    SHAPE_BOX,
    SHAPE_CAPSULE,
    box_clearance_lower_bound,
    clamp_to_box,
    clearance_lower_bound,
    closest_segment_box,
    closest_segment_capsule,
)


class ObstacleGains(NamedTuple):
    """Gains of the obstacle forcelet; the paper defers all of them to [1] **[?]**."""

    alpha_obs: float = 40.0  # m/s², magnitude
    a_delta: float = 0.0  # m, full strength below this clearance
    b_delta: float = 0.08  # m, no effect beyond this clearance
    a_psi: float = math.pi / 4  # rad, full strength when heading within this angle
    b_psi: float = math.pi / 2  # rad, no effect when heading away beyond this
    a_m: float = 0.0  # m/s, approach speed where the weight starts
    b_m: float = 0.03  # m/s, approach speed of full weight
    kappa_up: float = 0.1  # upward share of the direction
    damping_obs: float = 0.3  # λ of the damped pseudoinverse of J_q
    alpha_push: float = 5.0  # m/s², extension: push-away of a close segment (0 = off, the paper)
    b_push: float = 0.02  # m, extension: range of the push-away
    b_speed: float = 0.01  # m/s, extension: full strength only above this segment speed (0 = off, the paper)
    task_null_share: float = (
        1.0  # extension: share of F_obs kept out of the tool's task at the target (0 = off, the paper)
    )
    b_task_null: float = 0.1  # m, extension: tool–target distance below which that share fades in
    damping_task_null: float = 0.01  # λ of the pseudoinverse of the tool's task in that projection
    ahead_cut: float = 0.7  # extension: share of the turn's lead along a moving obstacle's motion taken out (0 = off)
    b_ahead: float = 0.01  # m/s, extension: the obstacle's speed across u at which that cut is whole
    ahead_rise: float = 0.5  # extension: share of that cut given to a turn upward, ẑ ⟂ u (0 = none)
    substeps_obs: float = 25.0  # R15: sub-steps of this forcelet inside the Euler step, kinematics frozen (1 = none)
    substep_tol_obs: float = (
        0.05  # m/s², R15: a pair's f_obs changing less than this lets the next evaluation span twice
    )


# the unit and slider range (min, max) of each gain of ObstacleGains
GAIN_META: dict[str, tuple[str, float, float]] = {
    "alpha_obs": ("m/s²", 0.0, 200.0),
    "a_delta": ("m", 0.0, 0.1),
    "b_delta": ("m", 0.005, 0.4),
    "a_psi": ("rad", 0.0, math.pi),
    "b_psi": ("rad", 0.01, math.pi),
    "a_m": ("m/s", 0.0, 0.2),
    "b_m": ("m/s", 0.001, 0.5),
    "kappa_up": ("", 0.0, 2.0),
    "damping_obs": ("", 0.0, 1.0),
    "alpha_push": ("m/s²", 0.0, 100.0),
    "b_push": ("m", 0.001, 0.2),
    "b_speed": ("m/s", 0.0, 0.2),
    "task_null_share": ("", 0.0, 1.0),
    "b_task_null": ("m", 0.001, 0.5),
    "damping_task_null": ("", 0.0, 0.2),
    "ahead_cut": ("", 0.0, 2.0),
    "b_ahead": ("m/s", 0.001, 0.2),
    "ahead_rise": ("", 0.0, 2.0),
    "substeps_obs": ("", 1.0, 100.0),
    "substep_tol_obs": ("m/s²", 0.0, 1.0),
}


# the broad phase skips a pair only when its lower bound on δ is this far beyond the reach and the
# nearest clearance: far above the rounding of δ and of the bound (~1e-16 m), so every pair that can
# act or be the nearest is computed exactly (docs/MEASUREMENTS.md § obstacle-broad-phase)
BROAD_PHASE_SLACK_M = 1e-9


class ObstaclePairs(NamedTuple):
    """The pairs (segment, obstacle) within reach in one step, their kinematics frozen for its sub-steps:
    preallocated scratch of :func:`obstacle_avoidance` and :func:`pair_forces` (docs/EQUATIONS.md
    § Obstacle avoidance, R15)."""

    Jq: np.ndarray  # (P, 3, n) m/rad, the Jacobian of the segment's closest point q
    pinv: np.ndarray  # (P, n, 3) rad/m, its damped pseudoinverse (λ_obs), filled when first needed
    has_pinv: np.ndarray  # (P,) int64, 1 where pinv is filled this step
    direction: np.ndarray  # (P, 3) the unit vector d̂ from q to the obstacle's closest point o
    v_obstacle: np.ndarray  # (P, 3) m/s, the obstacle's velocity (world)
    delta: np.ndarray  # (P,) m, the clearance δ (capsule model)
    w_delta: np.ndarray  # (P,) its weight w_δ = 1 − σ(δ, a_δ, b_δ), fixed for the step
    push: np.ndarray  # (P,) m/s², the push-away α_push (1 − σ(δ, 0, b_push)), fixed for the step (0: off)
    n_pairs: np.ndarray  # (1,) int64, how many pairs this step
    u: np.ndarray  # (P, 3) m/s, the sub-steps' relative velocity of q (obstacle_substeps)
    u_rate: np.ndarray  # (P, 3) m/s², J_q times the shares composed before this forcelet, held in the sub-steps
    force_sum: np.ndarray  # (P, 3) m/s², each pair's f_obs summed over the sub-steps
    mapped: np.ndarray  # (n,) rad/s², the sub-step's Σ of the pairs' f_obs mapped to joint space
    u_step: np.ndarray  # (P, 3) m/s², the rate of u in the last sub-step
    f_last: np.ndarray  # (P, 3) m/s², each pair's f_obs at the last evaluation
    evaluations: np.ndarray  # (1,) int64, pair forces evaluated in sub-steps since the scratch was made (a cost figure)
    cos_psi: np.ndarray  # (2,) cos a_ψ, cos b_ψ of the step's gains (w_ψ without acos where it is 0 or 1)

    @classmethod
    def new(cls, n: int, capacity: int) -> ObstaclePairs:
        """Room for ``capacity`` pairs (segments × obstacles: every pair can be within reach)."""
        capacity = max(int(capacity), 1)
        return cls(
            np.zeros((capacity, 3, n)),
            np.zeros((capacity, n, 3)),
            np.zeros(capacity, dtype=np.int64),
            np.zeros((capacity, 3)),
            np.zeros((capacity, 3)),
            np.zeros(capacity),
            np.zeros(capacity),
            np.zeros(capacity),
            np.zeros(1, dtype=np.int64),
            np.zeros((capacity, 3)),
            np.zeros((capacity, 3)),
            np.zeros((capacity, 3)),
            np.zeros(n),
            np.zeros((capacity, 3)),
            np.zeros((capacity, 3)),
            np.zeros(1, dtype=np.int64),
            np.zeros(2),
        )


@njit
def obstacle_avoidance(
    points,
    J_points,
    dq,
    seg_radius,
    obstacles,
    g,
    out,
    clearance_out,
    pairs,
    slack_m=BROAD_PHASE_SLACK_M,
    reach_moving_m=-1.0,
    weight_moving=1.0,
    forces=True,
):
    """Eq. 16 summed over every segment and obstacle: joint accelerations ``out`` (n,) at θ̇ = ``dq``.

    ``points`` (2S, 3) and ``J_points`` (2S, 3, n): the segment end points and their
    Jacobians (segment k runs from point 2k to 2k+1); ``seg_radius`` (S,);
    ``obstacles``: :class:`robots.distance.ObstacleArrays` (M obstacles). Writes each
    segment's clearance to its nearest obstacle (capsule model, m) into
    ``clearance_out`` (S,), and every pair within reach into ``pairs`` (:class:`ObstaclePairs`, whose
    capacity must be S × M), for :func:`pair_forces` at other velocities (the sub-steps, compose).
    Returns the magnitude Σ f_obs (m/s²).

    The broad phase: a pair whose δ is at least the reach (``b_delta``, or ``b_push`` if larger)
    adds nothing, so per segment the obstacle of the smallest lower bound on δ
    (:func:`robots.distance.clearance_lower_bound`, kept in ``obstacles.bound_work_m``) is computed
    first, its δ an upper bound on the nearest, and then, in index order (the sum's order
    unchanged), only the pairs whose bounds (a box's own too) are below max(reach, the nearest δ so
    far) + ``slack_m``: forces and clearances are those of every pair (``slack_m`` = inf computes
    every pair; docs/MEASUREMENTS.md § obstacle-broad-phase).

    A pair whose obstacle moves (a velocity ≠ 0 in ``obstacles``) may have its own reach and weight: its
    b_delta ``reach_moving_m`` (≤ 0: ``g``'s) and its w_δ and push times ``weight_moving``. Along a global
    route compose narrows ``g`` for the static clutter the route was planned clear of and gives a moving
    obstacle the forcelet's own reach and, by ``weight_moving`` = 1 / the route's share, its whole
    strength (docs/EQUATIONS.md § Route following).
    """
    n = out.shape[0]
    n_seg = seg_radius.shape[0]
    n_obs = obstacles.kind.shape[0]
    kind = obstacles.kind
    obstacle_p0 = obstacles.p0
    obstacle_p1 = obstacles.p1
    obstacle_center, obstacle_R, obstacle_half = obstacles.center, obstacles.R, obstacles.half
    count = 0
    reach = g.b_delta
    if g.b_push > reach and g.alpha_push > 0.0:
        reach = g.b_push
    pairs.cos_psi[0] = math.cos(g.a_psi)
    pairs.cos_psi[1] = math.cos(g.b_psi)
    reach_static = reach
    b_moving = reach_moving_m if reach_moving_m > 0.0 else g.b_delta
    reach_moving = b_moving
    if g.b_push > reach_moving and g.alpha_push > 0.0:
        reach_moving = g.b_push
    if reach_moving > reach:  # the broad phase's reach the larger where an obstacle moves
        for m_i in range(n_obs):
            v = obstacles.velocity[m_i]
            if v[0] != 0.0 or v[1] != 0.0 or v[2] != 0.0:
                reach = reach_moving
                break
    for k in range(n_seg):
        ia = 2 * k
        ib = 2 * k + 1
        a = points[ia]
        b = points[ib]
        r_k = seg_radius[k]
        seed = -1  # the obstacle of the smallest bound; -1: none (one obstacle, or a point not finite)
        if n_obs > 1:
            seed_bound = np.inf
            bound_m = obstacles.bound_work_m
            for m_i in range(n_obs):
                bound = clearance_lower_bound(a, b, obstacles, m_i) - r_k
                bound_m[m_i] = bound
                if bound < seed_bound:
                    seed_bound = bound
                    seed = m_i
        best = np.inf
        s0 = dx0 = dy0 = dz0 = dist0 = delta0 = 0.0
        # visit 0: the seed's exact pair (its δ, an upper bound on the nearest, kept); visits 1..M: obstacle
        # visit − 1, in index order, unless its bounds rule it out (never without a seed: every pair)
        for visit in range(0 if seed >= 0 else 1, n_obs + 1):
            m_i = seed if visit == 0 else visit - 1
            if visit > 0 and m_i == seed:
                s, dx, dy, dz, dist, delta = s0, dx0, dy0, dz0, dist0, delta0
            else:
                if visit > 0 and seed >= 0:
                    threshold = max(reach, best) + slack_m
                    if obstacles.bound_work_m[m_i] >= threshold:
                        continue
                    if kind[m_i] == SHAPE_BOX and box_clearance_lower_bound(a, b, obstacles, m_i) - r_k >= threshold:
                        continue
                # the exact pair, written out here once (an inlined helper returning it cost 0.6 µs a call)
                if kind[m_i] == SHAPE_CAPSULE:  # by coordinates: no array bound per pair (§ step-reference-counts)
                    r_o = obstacles.radius[m_i]
                    s, ox, oy, oz = closest_segment_capsule(
                        a[0], a[1], a[2], b[0], b[1], b[2], obstacle_p0, obstacle_p1, m_i
                    )
                else:  # a box: closest_segment_obstacle's, on its rows (not the obstacles' every array)
                    r_o = 0.0
                    s = closest_segment_box(a, b, obstacle_center[m_i], obstacle_R[m_i], obstacle_half[m_i])
                    ox, oy, oz = clamp_to_box(
                        a[0] + s * (b[0] - a[0]),
                        a[1] + s * (b[1] - a[1]),
                        a[2] + s * (b[2] - a[2]),
                        obstacle_center[m_i],
                        obstacle_R[m_i],
                        obstacle_half[m_i],
                    )
                qx = a[0] + s * (b[0] - a[0])
                qy = a[1] + s * (b[1] - a[1])
                qz = a[2] + s * (b[2] - a[2])
                dx, dy, dz = ox - qx, oy - qy, oz - qz
                dist = math.sqrt(dx * dx + dy * dy + dz * dz)
                delta = dist - r_k - r_o
                if visit == 0:
                    s0, dx0, dy0, dz0, dist0, delta0 = s, dx, dy, dz, dist, delta
                    if delta < best:
                        best = delta
                    continue
            if delta < best:
                best = delta
            v = obstacles.velocity[m_i]
            moving = v[0] != 0.0 or v[1] != 0.0 or v[2] != 0.0
            if delta >= (reach_moving if moving else reach_static):
                continue
            # a pair within reach: its geometry and q's Jacobian, frozen for the step's sub-steps
            if count >= pairs.delta.shape[0]:
                raise ValueError("obstacle_avoidance: more pairs within reach than ObstaclePairs holds (S × M)")
            p = count
            count += 1
            if dist > 1e-12:
                pairs.direction[p, 0] = dx / dist
                pairs.direction[p, 1] = dy / dist
                pairs.direction[p, 2] = dz / dist
            else:
                pairs.direction[p, 0] = 0.0
                pairs.direction[p, 1] = 0.0
                pairs.direction[p, 2] = 1.0
            for r in range(3):
                pairs.v_obstacle[p, r] = obstacles.velocity[m_i, r]
            pairs.delta[p] = delta
            pairs.w_delta[p] = 1.0 - sigmoid(delta, g.a_delta, g.b_delta)
            pairs.push[p] = g.alpha_push * (1.0 - sigmoid(delta, 0.0, g.b_push)) if g.alpha_push > 0.0 else 0.0
            if moving:
                pairs.w_delta[p] = weight_moving * (1.0 - sigmoid(delta, g.a_delta, b_moving))
                pairs.push[p] *= weight_moving
            pairs.has_pinv[p] = 0
            for j in range(n):
                pairs.Jq[p, 0, j] = (1.0 - s) * J_points[ia, 0, j] + s * J_points[ib, 0, j]
                pairs.Jq[p, 1, j] = (1.0 - s) * J_points[ia, 1, j] + s * J_points[ib, 1, j]
                pairs.Jq[p, 2, j] = (1.0 - s) * J_points[ia, 2, j] + s * J_points[ib, 2, j]
        clearance_out[k] = best
    pairs.n_pairs[0] = count
    if not forces:  # the sub-steps evaluate the pairs themselves (compose): ``out`` 0, nothing mapped yet
        for j in range(n):
            out[j] = 0.0
        return 0.0
    return pair_forces(pairs, dq, g, out)


@njit
def pair_forces(pairs, dq, g, out):
    """Eq. 16 (and the push-away) of every pair in ``pairs`` at the joint velocity ``dq``, the pairs'
    geometry and Jacobians as :func:`obstacle_avoidance` found them: joint accelerations ``out`` (n,),
    each pair's f_obs mapped by its damped pseudoinverse (computed on first use, kept for the step).
    Returns Σ f_obs (m/s²)."""
    n = out.shape[0]
    for j in range(n):
        out[j] = 0.0
    total = 0.0
    Jq, pinv, has_pinv = pairs.Jq, pairs.pinv, pairs.has_pinv
    direction, v_obstacle, w_delta, push = pairs.direction, pairs.v_obstacle, pairs.w_delta, pairs.push
    cos_a_psi, cos_b_psi = pairs.cos_psi[0], pairs.cos_psi[1]
    for p in range(pairs.n_pairs[0]):
        # velocity of q relative to the obstacle (0 for one at rest)
        ux = -v_obstacle[p, 0]
        uy = -v_obstacle[p, 1]
        uz = -v_obstacle[p, 2]
        for j in range(n):
            ux += Jq[p, 0, j] * dq[j]
            uy += Jq[p, 1, j] * dq[j]
            uz += Jq[p, 2, j] * dq[j]
        fx, fy, fz, f_mag = _pair_force(
            ux,
            uy,
            uz,
            direction[p, 0],
            direction[p, 1],
            direction[p, 2],
            w_delta[p],
            push[p],
            v_obstacle[p, 0],
            v_obstacle[p, 1],
            v_obstacle[p, 2],
            cos_a_psi,
            cos_b_psi,
            g,
        )
        if f_mag <= 0.0:
            continue
        total += f_mag
        if has_pinv[p] == 0:
            pinv_damped_3(Jq[p], g.damping_obs, pinv[p])
            has_pinv[p] = 1
        for j in range(n):
            out[j] += pinv[p, j, 0] * fx + pinv[p, j, 1] * fy + pinv[p, j, 2] * fz
    return total


@njit(inline="always")
def _pair_force(ux, uy, uz, dhx, dhy, dhz, w_delta, push, vox, voy, voz, cos_a_psi, cos_b_psi, g):
    """f_obs of a pair (a Cartesian acceleration, m/s², world) for the relative velocity u of its point q,
    and its magnitude: eq. 16's weights and direction, the extensions, the push-away. The pair as
    :class:`ObstaclePairs` holds it: d̂, w_δ, the push, v_O; cos a_ψ and cos b_ψ of the step's gains. A
    segment not approaching faster than a_m (w_m = 0: f_obs = 0 exactly) skips the rest of eq. 16. Scalars
    only: the sub-steps call it several times a step, where an array argument costs its reference count
    (docs/MEASUREMENTS.md § step-reference-counts)."""
    speed = math.sqrt(ux * ux + uy * uy + uz * uz)
    m_app = ux * dhx + uy * dhy + uz * dhz
    fx = 0.0
    fy = 0.0
    fz = 0.0
    f_mag = 0.0
    if w_delta > 0.0 and speed > 1e-9 and m_app > g.a_m:
        # w_ψ = 1 − σ(ψ, a_ψ, b_ψ), ψ = acos(m / |u|): acos only on the ramp (cos is decreasing on [0, π])
        c_psi = min(1.0, max(-1.0, m_app / speed))
        if c_psi >= cos_a_psi:
            w_psi = 1.0
        elif c_psi <= cos_b_psi:
            w_psi = 0.0
        else:
            w_psi = 1.0 - sigmoid(math.acos(c_psi), g.a_psi, g.b_psi)
        w_m = sigmoid(m_app, g.a_m, g.b_m)
        f_mag = g.alpha_obs * w_delta * w_psi * w_m
        if g.b_speed > 0.0:
            f_mag *= sigmoid(speed, 0.0, g.b_speed)
        if f_mag > 0.0:
            uhx, uhy, uhz = ux / speed, uy / speed, uz / speed
            # away from O, perpendicular to u: −(d̂ − ⟨d̂, û⟩ û)
            c = dhx * uhx + dhy * uhy + dhz * uhz
            ex, ey, ez = -(dhx - c * uhx), -(dhy - c * uhy), -(dhz - c * uhz)
            en = math.sqrt(ex * ex + ey * ey + ez * ez)
            if en < 1e-6:  # heading straight at O: turn upward, else straight back
                ex, ey, ez = -uhz * uhx, -uhz * uhy, 1.0 - uhz * uhz
                en = math.sqrt(ex * ex + ey * ey + ez * ez)
                if en < 1e-6:
                    ex, ey, ez, en = -dhx, -dhy, -dhz, 1.0
            ex, ey, ez = ex / en, ey / en, ez / en
            if g.ahead_cut > 0.0:
                # a moving obstacle: p̂ = v_O across û; the turn's lead ahead of the obstacle,
                # ⟨ê, p̂⟩ > 0, is cut by h (v_O = 0, a static obstacle: skipped)
                cv = vox * uhx + voy * uhy + voz * uhz
                px, py, pz = vox - cv * uhx, voy - cv * uhy, voz - cv * uhz
                pn = math.sqrt(px * px + py * py + pz * pz)
                if pn > 1e-9:
                    px, py, pz = px / pn, py / pn, pz / pn
                    lead = ex * px + ey * py + ez * pz
                    if lead > 0.0:
                        h = g.ahead_cut * sigmoid(pn, 0.0, g.b_ahead) * lead
                        ex, ey, ez = ex - h * px, ey - h * py, ez - h * pz
                        if g.ahead_rise > 0.0:  # what was cut goes, by that share, upward (ẑ ⟂ u)
                            zx, zy, zz = -uhz * uhx, -uhz * uhy, 1.0 - uhz * uhz
                            zn = math.sqrt(zx * zx + zy * zy + zz * zz)
                            if zn > 1e-6:
                                r = g.ahead_rise * h / zn
                                ex, ey, ez = ex + r * zx, ey + r * zy, ez + r * zz
            ez = ez + g.kappa_up
            en = math.sqrt(ex * ex + ey * ey + ez * ez)
            fx, fy, fz = f_mag * ex / en, f_mag * ey / en, f_mag * ez / en
    if push > 0.0:
        fx -= push * dhx
        fy -= push * dhy
        fz -= push * dhz
        f_mag += push
    return fx, fy, fz, f_mag


@njit
def tool_task_rows(J_tool, J_omega, axis_obj, T) -> None:
    """T (5, n): the rows of the tool's task, its position (3) and the two angular rates that
    tilt the grasp axis off the object axis a_obj (a turn about a_obj leaves γ alone)."""
    ax, ay, az = axis_obj[0], axis_obj[1], axis_obj[2]
    if abs(ax) < 0.9:  # e ⊥ a_obj, b = a_obj × e
        ex, ey, ez = 0.0, -az, ay
    else:
        ex, ey, ez = az, 0.0, -ax
    en = math.sqrt(ex * ex + ey * ey + ez * ez)
    ex, ey, ez = ex / en, ey / en, ez / en
    bx, by, bz = ay * ez - az * ey, az * ex - ax * ez, ax * ey - ay * ex
    for j in range(T.shape[1]):
        T[0, j] = J_tool[0, j]
        T[1, j] = J_tool[1, j]
        T[2, j] = J_tool[2, j]
        T[3, j] = ex * J_omega[0, j] + ey * J_omega[1, j] + ez * J_omega[2, j]
        T[4, j] = bx * J_omega[0, j] + by * J_omega[1, j] + bz * J_omega[2, j]


@njit
def keep_off_tool_task(f, d, J_tool, J_omega, axis_obj, g, T, G, y) -> None:
    """Near the target, move the obstacle forcelet's F_obs (eq. 16 and the push; ``f``, in place) into the
    null space of the tool's task.

    f ← (1 − s) f + s (I − T⁺ T) f = (I − s T⁺ T) f with s = ``task_null_share`` · (1 − σ(d, 0,
    ``b_task_null``)), T the tool's task (:func:`tool_task_rows`). An extension, off in ``PAPER``:
    docs/EQUATIONS.md § Obstacle avoidance. ``T`` (5, n), ``G`` (5, 5), ``y`` (5,) are scratch.
    """
    share = g.task_null_share * (1.0 - sigmoid(d, 0.0, g.b_task_null))
    if share <= 0.0:
        return
    tool_task_rows(J_tool, J_omega, axis_obj, T)
    project_null_space(T, f, g.damping_task_null, share, G, y)
