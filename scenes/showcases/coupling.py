"""Showcase ``coupling`` (Fig. 5, section III.C): the temporal coupling of the orientation to reaching.

The same movement with the temporal coupling of the orientation to reaching (eq. 13–15) on and
off. Claims: both reach; coupling shortens the movement by at least ``COUPLING_MIN_SAVING`` (the
paper: more than 20 %, almost 2 s); and w_γ drops while the arm evades the obstacle: below
``W_LOW`` at a step where the obstacle forcelet acts and γ is still above ``GAMMA_LEFT_RAD`` (so
not because orienting is done), after having been at least ``W_HIGH`` before the obstacle was met.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from scenes.showcases.common import Claim, Result, Showcase, fmt, mark_end, reached, reaches, time_s

COUPLING_MIN_SAVING = 0.10  # 1 − t_on / t_off (the paper: more than 20 %)
W_HIGH = 0.9  # w_γ before the obstacle is met
W_LOW = 0.5  # w_γ while evading
GAMMA_LEFT_RAD = 0.1  # rad, γ still to go at the dip (the drop is not because orienting is done)


def coupling_dip(traj) -> dict:
    """w_γ before the obstacle is met, and its lowest value while the obstacle forcelet acts with
    γ > GAMMA_LEFT_RAD still to go."""
    evading = traj.mag_obstacles > 0.0
    out: dict[str, Any] = {"obstacle_met_s": None, "w_before": None, "w_min_evading": None, "dip_s": None,
                           "gamma_at_dip_rad": None, "evading_s": float(evading.sum() * (traj.t[1] - traj.t[0]))
                           if len(traj) > 1 else 0.0}
    if not evading.any():
        return out
    first = int(np.argmax(evading))
    out["obstacle_met_s"] = float(traj.t[first])
    out["w_before"] = float(traj.w_gamma[:first + 1].max())
    idx = np.where(evading & (traj.gamma > GAMMA_LEFT_RAD))[0]
    if len(idx):
        k = int(idx[np.argmin(traj.w_gamma[idx])])
        out.update(w_min_evading=float(traj.w_gamma[k]), dip_s=float(traj.t[k]), gamma_at_dip_rad=float(traj.gamma[k]))
    return out


def judge(runs: dict) -> tuple[dict, list[Claim], str]:
    on, off = runs["coupled"], runs["uncoupled"]
    both = reached(on) and reached(off)
    saving = 1.0 - time_s(on) / time_s(off) if both else math.nan
    dip = coupling_dip(on)
    w_ok = (dip["w_before"] is not None and dip["w_min_evading"] is not None
            and dip["w_before"] >= W_HIGH and dip["w_min_evading"] <= W_LOW)
    measured = {"coupled_time_s": time_s(on), "uncoupled_time_s": time_s(off), "saving": saving,
                "saved_s": time_s(off) - time_s(on) if both else math.nan,
                "coupled_outcome": on.verdict.outcome, "uncoupled_outcome": off.verdict.outcome,
                "initial_gamma_rad": float(on.gamma[0]), **{f"w_gamma_{k}": v for k, v in dip.items()}}
    claims = [
        reaches("coupled_reaches", "with the temporal coupling (eq. 13-15) the movement completes", on),
        reaches("uncoupled_reaches", "with the orientation forcelet always on it completes as well", off),
        Claim("coupling_shortens",
              f"coupling the orientation to reaching shortens the movement by at least "
              f"{COUPLING_MIN_SAVING:.0%} (the paper: more than 20 %, almost 2 s)",
              bool(saving >= COUPLING_MIN_SAVING), {"saving": saving, "threshold": COUPLING_MIN_SAVING}),
        Claim("w_gamma_drops_while_evading",
              f"w_gamma drops while the arm evades the obstacle: from >= {W_HIGH:g} before the obstacle is "
              f"met to <= {W_LOW:g} while the obstacle forcelet acts (gamma > {GAMMA_LEFT_RAD:g} rad still to go)",
              bool(w_ok), dip),
    ]
    if both:
        summary = (f"coupling: on {time_s(on):.1f} s, off {time_s(off):.1f} s ({saving:.0%} shorter); "
                   f"w_gamma {fmt(dip['w_before'])} -> {fmt(dip['w_min_evading'])} while evading")
    else:
        summary = (f"coupling: on {on.verdict.outcome} at {time_s(on):.1f} s, off {off.verdict.outcome} "
                   f"at {time_s(off):.1f} s")
    return measured, claims, summary


def plot(fig, result: Result) -> None:
    axes = fig.subplots(2, 1, sharex=True)
    labels = {"uncoupled": "orientation forcelet always on", "coupled": "orientation coupled to reaching (eq. 15)"}
    for ax, variant in zip(axes, ("uncoupled", "coupled")):
        traj = result.runs[variant]
        evading = traj.mag_obstacles > 0.0
        ax.fill_between(traj.t, 0, 1, where=evading, color="orange", alpha=0.18, lw=0,
                        transform=ax.get_xaxis_transform(), label="obstacle forcelet acts")
        ax.plot(traj.t, traj.gamma, color="tab:blue", lw=1.3, label="γ (rad)")
        ax.plot(traj.t, traj.w_gamma, color="tab:green", lw=1.3, label="w_γ")
        ax.plot(traj.t, traj.d / traj.d[0], color="tab:red", lw=1.3, label="d / d(0)")
        mark_end(ax, traj, "k")
        ax.set_title(f"{labels[variant]}: {traj.verdict.outcome} at {time_s(traj):.1f} s", fontsize=9)
        ax.set_ylim(-0.05, max(1.65, float(traj.gamma.max()) + 0.05))
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=4, fontsize=8, loc="upper right")
    axes[1].set_xlabel("time (s)")


def measured_text(m: dict) -> str:
    if m["saving"] is None:
        return f"coupled {m['coupled_outcome']}, uncoupled {m['uncoupled_outcome']}"
    text = f"{m['coupled_time_s']:.1f} s and {m['uncoupled_time_s']:.1f} s: {m['saving']:.0%} shorter"
    if m["w_gamma_w_min_evading"] is not None:
        text += (f"; w_γ {m['w_gamma_w_before']:.2f} → {m['w_gamma_w_min_evading']:.2f} at {m['w_gamma_dip_s']:.1f} s "
                 f"(γ = {m['w_gamma_gamma_at_dip_rad']:.2f} rad)")
    return text.replace("%", " %")


SHOWCASE = Showcase(
    name="coupling", scene="showcase-coupling", figure="Fig. 5",
    title="Temporal coupling of orientation to reaching",
    variants={"coupled": {"coupling": True}, "uncoupled": {"coupling": False}},
    judge=judge, plot=plot,
    variants_text="coupling on, off",
    claims_text=(f"both reach; coupling shortens the movement by ≥ {COUPLING_MIN_SAVING:.0%} (paper > 20 %, ≈ 2 s); "
                 f"w_γ drops from ≥ {W_HIGH:g} to ≤ {W_LOW:g} while the obstacle forcelet acts "
                 f"(γ > {GAMMA_LEFT_RAD:g} rad still to go)").replace("0%", "0 %"),
    measured_text=measured_text)
