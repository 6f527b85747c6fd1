"""Obstacle avoidance for every link segment against every obstacle (eq. 16).

The paper gives only the structure, f_obs = α_obs · w_δ · w_ψ · w_m, and defers
the rest to [1], which is not available: everything below is a reconstruction
**[R]** with values chosen by measurement **[?]** (docs/EQUATIONS.md, eq. 16).

Per segment S (a capsule: axis A→B, radius r_S) and obstacle O:

- closest points q on S's axis and o on O's core (a cylinder's axis segment, a
  sphere's centre, a box's volume); d_vec = o − q, δ = |d_vec| − r_S − r_O.
  A cylinder is modelled as the capsule around its axis (conservative: the
  exact cylinder lies inside it; the referee judges collisions exactly).
- u = J_q θ̇ − v_O, the velocity of q relative to the obstacle, with J_q = (1 − s) J_A + s J_B
  interpolating the end points' Jacobians and v_O the obstacle's velocity (0 for the paper's
  obstacles, which stand still); ψ = ∠(u, d_vec) (0: heading straight at O); m = ⟨u, d̂⟩, the
  approach speed.
- weights: w_δ = 1 − σ(δ, a_δ, b_δ), w_ψ = 1 − σ(ψ, a_ψ, b_ψ), w_m = σ(m, a_m, b_m).
- direction ê: perpendicular to u in the plane of u and d_vec, away from O
  (the turn that increases ψ), plus κ_up ẑ, normalised.
- F_obs^S = J_q⁺ (f_obs ê), J_q⁺ damped with λ_obs.

Values: α_obs, b_δ, a_ψ, b_ψ, b_m and λ_obs are a prototype's, and none of their
neighbours measured better on the full survey (docs/MEASUREMENTS.md
§ obstacle-prototype-gains); κ_up = 0.1 was chosen on the full survey
(docs/MEASUREMENTS.md § obstacle-kappa-up).

f_obs is an acceleration (m/s²). w_m switches it on and off from one 25 ms step
to the next, so a segment near an obstacle bounces and single movements are
sensitive to tiny perturbations; smoother forms, and a reading of f_obs as a
turning rate of u, avoided less: in this reconstruction the bounce is what
avoids obstacles (docs/MEASUREMENTS.md § obstacle-force-law).

Extensions (switchable; zero in the ``paper`` preset), each aimed at a failure
class a prototype of this reconstruction showed on the survey
(docs/MEASUREMENTS.md § prototype-survey):

- ``b_speed`` > 0: f_obs is scaled by σ(|u|, 0, b_speed), so that a segment
  creeping at a few mm/s near a target beside the obstacle is not pushed
  sideways by w_m's small but steady share (it held the tool 1–2 cm short of
  the target). On by default at 0.01 m/s; the damping showcase (Fig. 4) pins
  b_speed 0, the value it was designed with (docs/MEASUREMENTS.md
  § obstacle-speed-gate).
- ``alpha_push`` > 0: a push straight away from O, α_push (1 − σ(δ, 0, b_push)),
  independent of motion: w_m needs m > 0, so a segment creeping sideways into
  an obstacle is otherwise never pushed away (the hand, late in the movement,
  at a few mm/s: most of the survey's collisions). Alone it trades collisions
  for tools held short of targets beside the obstacle; together with the next
  one and reaching's final-approach pull it removes those collisions. Default
  α_push = 1 m/s², b_push = 0.01 m (docs/MEASUREMENTS.md § obstacle-push-away).
- ``task_null_share`` > 0 (:func:`keep_off_tool_task`): within ``b_task_null``
  of the target, F_obs (eq. 16 and the push) is moved, by that share, into the
  null space of the tool's task, its position and the tilt of its grasp axis
  (the 5 rows of :func:`tool_task_rows`; a turn about the object axis stays
  free): s = share · (1 − σ(d, 0, b_task_null)), F_obs ← (1 − s) F_obs +
  s (I − T⁺T) F_obs. Near the target the segments that approach the obstacle
  are the hand's and forearm's, and eq. 16 turns them by turning the tool: the
  tool was held or tossed about short of the target (the timeouts). In the null
  space the arm reconfigures around the tool instead (CoRA has 8 joints for a
  5-D task). Far from the target the forcelet acts as the paper's. Default
  share 1 within b_task_null = 0.05 m, λ = 0.01 (docs/MEASUREMENTS.md
  § obstacle-task-null-space).

Moving obstacles (beyond the paper; forcelets/motion.py): the forcelet sees each obstacle where it
is at the step, and u is the segment's velocity **relative to the obstacle**, u = J_q θ̇ − v_O
(everything above reads u: ψ, m, the speed gate and the direction ê ⟂ u). This is a
reconstruction beyond the paper **[R]**: the paper's obstacles stand still, where the two are the
same (v_O = 0 gives the same numbers bit for bit). An obstacle that moves toward a resting arm
then reads as the arm heading at it (m = |v_O| > 0) and the segment is turned off its path; in
the world frame (u = J_q θ̇) a resting segment has m = 0 and only the 1 cm push acts, too late
(docs/MEASUREMENTS.md § moving-obstacle-relative-velocity).

- ``ahead_cut``, ``ahead_rise`` > 0 (moving obstacles only): of the turn ê its lead along the
  obstacle's motion across u, ⟨ê, p̂⟩ > 0 with p̂ = (v_O − ⟨v_O, û⟩ û)/|…|, is cut and, by the
  share ``ahead_rise``, given to a turn upward: ê ← ê − h p̂ + ahead_rise · h ẑ_⟂ with
  h = ahead_cut · σ(|v_O − ⟨v_O, û⟩ û|, 0, b_ahead) · ⟨ê, p̂⟩ and ẑ_⟂ the unit ẑ ⟂ u, before
  κ_up is added and ê normalised. A turn that passes behind the obstacle (⟨ê, p̂⟩ ≤ 0) is left
  alone. The segment then rises over an obstacle that crosses its path rather than running ahead
  of it: a slow obstacle no longer herds the arm in front of it to where it comes to rest (the
  0.05 m/s survey's failures). A reconstruction beyond the paper **[R]**; v_O = 0 skips it, so
  static scenes are bit-identical. Defaults 0.7 and 0.5, chosen on even survey cases at 0.05 m/s;
  a whole cut, a mirror to pass behind, and more rise did worse (docs/MEASUREMENTS.md
  § moving-obstacle-ahead-cut).

The last two and reaching's ``min_pull_m_s2`` (forcelets/reaching.py) work as
one; their ablations are in docs/MEASUREMENTS.md § near-target-extensions. A
range that grows with the time to contact was measured and dropped
(docs/MEASUREMENTS.md § obstacle-time-to-contact).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from forcelets._jit import njit
from forcelets.common import project_null_space, sigmoid, solve_damped_3
from robots.distance import SHAPE_CAPSULE, closest_segment_obstacle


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
    alpha_push: float = 1.0  # m/s², extension: push-away of a close segment (0 = off, the paper)
    b_push: float = 0.01  # m, extension: range of the push-away
    b_speed: float = 0.01  # m/s, extension: full strength only above this segment speed (0 = off, the paper)
    task_null_share: float = 1.0  # extension: share of F_obs kept out of the tool's task at the target (0 = off, the paper)
    b_task_null: float = 0.05  # m, extension: tool–target distance below which that share fades in
    damping_task_null: float = 0.01  # λ of the pseudoinverse of the tool's task in that projection
    ahead_cut: float = 0.7  # extension: share of the turn's lead along a moving obstacle's motion taken out (0 = off)
    b_ahead: float = 0.01  # m/s, extension: the obstacle's speed across u at which that cut is whole
    ahead_rise: float = 0.5  # extension: share of that cut given to a turn upward, ẑ ⟂ u (0 = none)

    META = {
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
    }


@njit
def obstacle_avoidance(points, J_points, dq, seg_radius, obstacles, g, out, clearance_out, Jq, work_n, work3):
    """Eq. 16 summed over every segment and obstacle: joint accelerations ``out`` (n,).

    ``points`` (2S, 3) and ``J_points`` (2S, 3, n): the segment end points and their
    Jacobians (segment k runs from point 2k to 2k+1); ``seg_radius`` (S,);
    ``obstacles``: :class:`robots.distance.ObstacleArrays` (M obstacles). Writes each
    segment's clearance to its nearest obstacle (capsule model, m) into
    ``clearance_out`` (S,). ``Jq`` (3, n), ``work_n`` (n,), ``work3`` (3,) are
    scratch. Returns the magnitude Σ f_obs (m/s²).
    """
    n = out.shape[0]
    n_seg = seg_radius.shape[0]
    n_obs = obstacles.kind.shape[0]
    for j in range(n):
        out[j] = 0.0
    total = 0.0
    for k in range(n_seg):
        ia = 2 * k
        ib = 2 * k + 1
        a = points[ia]
        b = points[ib]
        best = np.inf
        for m_i in range(n_obs):
            r_o = obstacles.radius[m_i] if obstacles.kind[m_i] == SHAPE_CAPSULE else 0.0
            s, ox, oy, oz = closest_segment_obstacle(a, b, obstacles, m_i)
            qx = a[0] + s * (b[0] - a[0])
            qy = a[1] + s * (b[1] - a[1])
            qz = a[2] + s * (b[2] - a[2])
            dx, dy, dz = ox - qx, oy - qy, oz - qz
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            delta = dist - seg_radius[k] - r_o
            if delta < best:
                best = delta
            reach = g.b_delta
            if g.b_push > reach and g.alpha_push > 0.0:
                reach = g.b_push
            if delta >= reach:
                continue
            if dist > 1e-12:
                dhx, dhy, dhz = dx / dist, dy / dist, dz / dist
            else:
                dhx, dhy, dhz = 0.0, 0.0, 1.0
            # velocity of q relative to the obstacle (0 for one at rest) and q's Jacobian
            ux = -obstacles.velocity[m_i, 0]
            uy = -obstacles.velocity[m_i, 1]
            uz = -obstacles.velocity[m_i, 2]
            for j in range(n):
                j0 = (1.0 - s) * J_points[ia, 0, j] + s * J_points[ib, 0, j]
                j1 = (1.0 - s) * J_points[ia, 1, j] + s * J_points[ib, 1, j]
                j2 = (1.0 - s) * J_points[ia, 2, j] + s * J_points[ib, 2, j]
                Jq[0, j] = j0
                Jq[1, j] = j1
                Jq[2, j] = j2
                ux += j0 * dq[j]
                uy += j1 * dq[j]
                uz += j2 * dq[j]
            speed = math.sqrt(ux * ux + uy * uy + uz * uz)
            m_app = ux * dhx + uy * dhy + uz * dhz
            w_delta = 1.0 - sigmoid(delta, g.a_delta, g.b_delta)
            fx = 0.0
            fy = 0.0
            fz = 0.0
            f_mag = 0.0
            if w_delta > 0.0 and speed > 1e-9:
                psi = math.acos(min(1.0, max(-1.0, m_app / speed)))
                w_psi = 1.0 - sigmoid(psi, g.a_psi, g.b_psi)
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
                        vox = obstacles.velocity[m_i, 0]
                        voy = obstacles.velocity[m_i, 1]
                        voz = obstacles.velocity[m_i, 2]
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
            if g.alpha_push > 0.0:
                push = g.alpha_push * (1.0 - sigmoid(delta, 0.0, g.b_push))
                if push > 0.0:
                    fx -= push * dhx
                    fy -= push * dhy
                    fz -= push * dhz
                    f_mag += push
            if f_mag <= 0.0:
                continue
            total += f_mag
            work3[0] = fx
            work3[1] = fy
            work3[2] = fz
            solve_damped_3(Jq, work3, g.damping_obs, work_n)
            for j in range(n):
                out[j] += work_n[j]
        clearance_out[k] = best
    return total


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
    ``b_task_null``)), T the tool's task (:func:`tool_task_rows`). An extension: see the module
    docstring. ``T`` (5, n), ``G`` (5, 5), ``y`` (5,) are scratch.
    """
    share = g.task_null_share * (1.0 - sigmoid(d, 0.0, g.b_task_null))
    if share <= 0.0:
        return
    tool_task_rows(J_tool, J_omega, axis_obj, T)
    project_null_space(T, f, g.damping_task_null, share, G, y)
