"""Showcase ``joint-limits`` (Fig. 6, section III.D): the three joint-limit modes near the elbow's limit.

A movement whose final configuration is close to the limit of joint 5 (the elbow, ±π/2) because
of the obstacle, with the orientation forcelet off and damping permanent (as in the paper), in
the three joint-limit modes. Claims: ``clip`` reaches the target, runs into the limit (the clamp
acts on joint 5) and loses at least ``SHARP_DROP_RAD_S`` of θ̇5 in the one step at the limit;
``simple`` (eq. 19–21) does not reach the target but cycles: the distance to the target rises
again by ``CYCLE_RISE_M`` at least ``CYCLE_MIN_EXCURSIONS`` times (approach, pushed away by the
joint-limit forcelet, approach again); ``combined`` (eq. 22–24) reaches the target without
touching the limit (the clamp never acts, the margin of joint 5 stays > 0) and smoothly (no step
within ``NEAR_LIMIT_RAD`` of the limit changes θ̇5 by more than ``SMOOTH_FRACTION`` of the clip
mode's drop).

The engine's verdict calls a run a *cycle* only when the arm kept moving without a new best
distance for the last 20 s; in the simple mode d keeps swinging and now and then sets a new best
by a hair, so that label flips between ``cycle`` and ``timeout`` when the obstacle moves by
millimetres. The claims therefore count the cycle directly (:func:`excursions`) and accept either
label, so long as the target is not reached.
"""

from __future__ import annotations

import math

import numpy as np

from scenes.showcases.common import Claim, Result, Showcase, mark_end, reached, time_s

SHARP_DROP_RAD_S = 0.05  # rad/s lost by θ̇5 in the one step at the limit (2 rad/s² at dt = 25 ms)
CYCLE_RISE_M = 0.03  # m, d rising this much above its last minimum: pushed away from the target
CYCLE_MIN_EXCURSIONS = 5
NEAR_LIMIT_RAD = 0.2  # rad, "near the limit" for the smoothness check (the simple forcelet's range b_lim)
SMOOTH_FRACTION = 1.0 / 3.0  # combined's largest one-step |Δθ̇5| near the limit, at most this × clip's drop
ELBOW = "elbow"  # joint 5 of CoRA
AT_LIMIT_RAD = 1e-12  # a margin this small is "at the limit" (the clamp sets the angle to it)


def elbow_index(traj) -> int:
    """The column of the elbow (joint 5) in the trajectory's joint arrays."""
    names = tuple(traj.joint_names)
    return names.index(ELBOW) if ELBOW in names else 4


def limit_margin(traj, j: int) -> np.ndarray:
    """The distance of joint j to its nearer limit (rad), per step."""
    return np.minimum(traj.margin_upper[:, j], traj.margin_lower[:, j])


def limit_drops(traj, j: int) -> np.ndarray:
    """|Δθ̇_j| of every step that arrives at a limit of joint j (the clamp zeroes the velocity into it)."""
    at = limit_margin(traj, j) <= AT_LIMIT_RAD
    idx = np.where(at[1:] & ~at[:-1])[0]
    return np.abs(traj.dq[idx + 1, j] - traj.dq[idx, j])


def largest_step_near_limit(traj, j: int, near_rad: float = NEAR_LIMIT_RAD) -> float:
    """The largest one-step |Δθ̇_j| among steps that end within ``near_rad`` of a limit of joint j."""
    jumps = np.abs(np.diff(traj.dq[:, j]))
    sel = limit_margin(traj, j)[1:] < near_rad
    return float(jumps[sel].max()) if sel.any() else 0.0


def excursions(d: np.ndarray, rise_m: float = CYCLE_RISE_M) -> int:
    """How often d rises by ``rise_m`` above its running minimum (then the minimum starts anew):
    approach, be pushed away, approach again."""
    count, low, armed = 0, float(d[0]), False
    for x in map(float, d):
        if x < low:
            low, armed = x, True
        elif armed and x > low + rise_m:
            count, low, armed = count + 1, x, False
    return count


def judge(runs: dict) -> tuple[dict, list[Claim], str]:
    clip, simple, comb = runs["clip"], runs["simple"], runs["combined"]
    j = elbow_index(clip)
    drops = limit_drops(clip, j)
    drop = float(drops.max()) if len(drops) else 0.0
    clip_m5 = float(limit_margin(clip, j).min())
    simple_exc = excursions(simple.d)
    comb_m5 = float(limit_margin(comb, j).min())
    comb_step = largest_step_near_limit(comb, j)
    dt = float(clip.t[1] - clip.t[0]) if len(clip) > 1 else math.nan
    measured = {
        "joint": clip.joint_names[j] if clip.joint_names else str(j + 1),
        "clip_outcome": clip.verdict.outcome, "clip_time_s": time_s(clip), "clip_clamp_events": clip.verdict.clamp_events,
        "clip_min_margin_rad": clip_m5, "clip_limit_arrivals": int(len(drops)),
        "clip_drop_rad_s": drop, "clip_drop_rad_s2": drop / dt if dt > 0 else math.nan,
        "clip_final_angle_rad": float(clip.q[-1, j]),
        "clip_joints_at_limit": [clip.joint_names[k] if clip.joint_names else str(k + 1)
                                 for k in range(clip.q.shape[1]) if limit_margin(clip, k).min() <= AT_LIMIT_RAD],
        "simple_outcome": simple.verdict.outcome, "simple_time_s": time_s(simple),
        "simple_excursions": simple_exc, "simple_min_margin_rad": float(limit_margin(simple, j).min()),
        "simple_final_distance_m": float(simple.verdict.final_distance_m),
        "simple_min_distance_m": float(simple.d.min()),
        "combined_outcome": comb.verdict.outcome, "combined_time_s": time_s(comb),
        "combined_clamp_events": comb.verdict.clamp_events, "combined_min_margin_rad": comb_m5,
        "combined_final_angle_rad": float(comb.q[-1, j]),
        "combined_largest_step_near_limit_rad_s": comb_step,
        "smoothness_ratio": drop / comb_step if comb_step > 0 else math.inf,
    }
    claims = [
        # reached, over the rate limits or not: the clamp's stop at the limit is this mode's sharp drop
        Claim("clip_reaches", "clip: the target is reached", bool(clip.verdict.reached),
              {"outcome": clip.verdict.outcome, "time_s": time_s(clip)}),
        Claim("clip_hits_limit", "clip: joint 5 runs into its limit (the clamp acts on it)",
              bool(clip_m5 <= AT_LIMIT_RAD and clip.verdict.clamp_events > 0),
              {"min_margin_rad": clip_m5, "clamp_events": clip.verdict.clamp_events}),
        Claim("clip_sharp_drop",
              f"clip: the velocity of joint 5 drops sharply at the limit: >= {SHARP_DROP_RAD_S:g} rad/s in one step",
              bool(drop >= SHARP_DROP_RAD_S), {"drop_rad_s": drop, "threshold": SHARP_DROP_RAD_S}),
        Claim("simple_fails", "simple (eq. 19-21): the target is not reached, the arm keeps moving "
              "(outcome cycle or timeout, not a clamp, collision or rest)",
              simple.verdict.outcome in ("cycle", "timeout"),
              {"outcome": simple.verdict.outcome, "final_distance_m": float(simple.verdict.final_distance_m)}),
        Claim("simple_cycles",
              f"simple: it cycles, approaching the target and being forced away: d rises again by "
              f">= {CYCLE_RISE_M:g} m at least {CYCLE_MIN_EXCURSIONS} times",
              bool(simple_exc >= CYCLE_MIN_EXCURSIONS), {"excursions": simple_exc, "threshold": CYCLE_MIN_EXCURSIONS}),
        Claim("combined_reaches", "combined (eq. 22-24): the target is reached and the clamp never acts",
              bool(reached(comb) and comb.verdict.clamp_events == 0),
              {"outcome": comb.verdict.outcome, "time_s": time_s(comb), "clamp_events": comb.verdict.clamp_events}),
        Claim("combined_keeps_margin", "combined: joint 5 never touches its limit (margin > 0 throughout)",
              bool(comb_m5 > 0.0), {"min_margin_rad": comb_m5}),
        Claim("combined_smooth",
              f"combined: no sharp drop: within {NEAR_LIMIT_RAD:g} rad of the limit no step changes the velocity "
              f"of joint 5 by more than {SMOOTH_FRACTION:.2g} of the clip mode's drop",
              bool(comb_step <= SMOOTH_FRACTION * drop) and drop > 0,
              {"largest_step_rad_s": comb_step, "clip_drop_rad_s": drop}),
    ]
    summary = (f"joint-limits: clip {clip.verdict.outcome} {time_s(clip):.1f} s (drop {drop:.2f} rad/s at the limit), "
               f"simple {simple.verdict.outcome} ({simple_exc} pushes back), combined {comb.verdict.outcome} "
               f"{time_s(comb):.1f} s (margin >= {comb_m5:.3f} rad, {comb.verdict.clamp_events} clamp events)")
    return measured, claims, summary


def plot(fig, result: Result) -> None:
    axes = fig.subplots(2, 1, sharex=True)
    colors = {"clip": "tab:blue", "simple": "tab:red", "combined": "tab:green"}
    labels = {"clip": "clip (no forcelet)", "simple": "simple (eq. 21)", "combined": "combined (eq. 24)"}
    clip = result.runs["clip"]
    j = elbow_index(clip)
    q_end = float(clip.q[-1, j])
    for variant, traj in result.runs.items():
        c = colors.get(variant)
        axes[0].plot(traj.t, traj.q[:, j], color=c, lw=1.2,
                     label=f"{labels.get(variant, variant)}: {traj.verdict.outcome} at {time_s(traj):.1f} s")
        axes[1].plot(traj.t, traj.dq[:, j], color=c, lw=1.0)
        mark_end(axes[0], traj, c)
    margin = limit_margin(clip, j)
    drops_at = np.where((margin[1:] <= AT_LIMIT_RAD) & (margin[:-1] > AT_LIMIT_RAD))[0]
    if len(drops_at):
        axes[1].plot(clip.t[drops_at], clip.dq[drops_at, j], "o", mfc="none", color=colors["clip"], ms=7,
                     label="clip: the clamp stops θ5 at the limit")
        axes[1].legend(fontsize=8, loc="upper right")
    robot = result.scene.load_robot()
    robot_limit = float(robot.upper_rad[j] if q_end >= 0 else robot.lower_rad[j])
    axes[0].axhline(robot_limit, color="k", ls="--", lw=1.0, label=f"limit θ5 = {robot_limit:+.3f} rad")
    axes[0].set_ylabel("θ5, elbow (rad)")
    axes[0].legend(fontsize=8, loc="best")
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[1].set_ylabel("θ̇5 (rad/s)")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title("elbow angle in the three joint-limit modes (orientation off, damping permanent)", fontsize=9)


def measured_text(m: dict) -> str:
    return (f"clip {m['clip_outcome']} {m['clip_time_s']:.1f} s, drop {m['clip_drop_rad_s']:.2f} rad/s; "
            f"simple {m['simple_outcome']}: {m['simple_excursions']} pushes back in {m['simple_time_s']:.0f} s; "
            f"combined {m['combined_outcome']} {m['combined_time_s']:.1f} s, margin ≥ {m['combined_min_margin_rad']:.3f} "
            f"rad, largest step {m['combined_largest_step_near_limit_rad_s']:.3f} rad/s")


SHOWCASE = Showcase(
    name="joint-limits", scene="showcase-joint-limits", figure="Fig. 6",
    title="Joint limit avoidance",
    # as in the paper: the orientation forcelet off and damping permanent, to isolate the joint limits
    variants={mode: {"joint_limits": mode, "orientation": False, "damping": "permanent"}
              for mode in ("clip", "simple", "combined")},
    judge=judge, plot=plot,
    variants_text=("joint limits `clip`, `simple` (eq. 19–21), `combined` (eq. 22–24); orientation off, "
                   "damping permanent, as in the paper"),
    claims_text=(f"clip reaches, the clamp stops the elbow (joint 5) at its limit with a drop of θ̇5 ≥ "
                 f"{SHARP_DROP_RAD_S:g} rad/s in one step; simple does not reach and cycles (d rises again by "
                 f"≥ {CYCLE_RISE_M * 100:g} cm at least {CYCLE_MIN_EXCURSIONS} times); combined reaches, the clamp "
                 f"never acts, the elbow's margin stays > 0, and near the limit no step changes θ̇5 by more than "
                 f"{SMOOTH_FRACTION:.2g} × clip's drop"),
    measured_text=measured_text)
