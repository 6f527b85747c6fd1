"""Showcase ``damping`` (Fig. 4, section III.B): state-dependent damping against damping permanently on.

The same movement with state-dependent damping (eq. 18) and with damping permanently on. Claims:
both reach the target; with permanent damping markedly later, ``t_permanent / t_state >=
DAMPING_MIN_RATIO`` (the paper: about 3×).
"""

from __future__ import annotations

import math

from scenes.showcases.common import Claim, Result, Showcase, mark_end, reached, reaches, time_s

DAMPING_MIN_RATIO = 2.0  # t_permanent / t_state: "markedly later" (the paper: about 3×)


def judge(runs: dict) -> tuple[dict, list[Claim], str]:
    st, pm = runs["state"], runs["permanent"]
    ratio = time_s(pm) / time_s(st) if reached(st) and reached(pm) else math.nan
    measured = {"state_time_s": time_s(st), "permanent_time_s": time_s(pm), "ratio": ratio,
                "state_outcome": st.verdict.outcome, "permanent_outcome": pm.verdict.outcome}
    claims = [
        reaches("state_reaches", "with state-dependent damping (eq. 18) the movement completes", st),
        reaches("permanent_reaches", "with permanent damping it completes as well", pm),
        Claim("permanent_markedly_later",
              f"with permanent damping it completes markedly later: t_permanent / t_state >= "
              f"{DAMPING_MIN_RATIO:g} (the paper: about 3x)",
              bool(ratio >= DAMPING_MIN_RATIO), {"ratio": ratio, "threshold": DAMPING_MIN_RATIO}),
    ]
    summary = (f"damping: state {time_s(st):.1f} s, permanent {time_s(pm):.1f} s ({ratio:.1f}x)"
               if math.isfinite(ratio) else
               f"damping: state {st.verdict.outcome} at {time_s(st):.1f} s, permanent {pm.verdict.outcome} "
               f"at {time_s(pm):.1f} s")
    return measured, claims, summary


def plot(fig, result: Result) -> None:
    axes = fig.subplots(2, 1, sharex=True)
    labels = {"state": "state-dependent damping (eq. 18)", "permanent": "damping permanently on"}
    for ax, variant in zip(axes, ("state", "permanent")):
        traj = result.runs[variant]
        for i in range(traj.q.shape[1]):
            ax.plot(traj.t, traj.q[:, i], lw=1.1, label=f"θ{i + 1}")
        mark_end(ax, traj, "k")
        ax.set_title(f"{labels[variant]}: {traj.verdict.outcome} at {time_s(traj):.1f} s", fontsize=9)
        ax.set_ylabel("joint angles θ (rad)")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=8, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 1.32), frameon=False)
    axes[1].set_xlabel("time (s)")


def measured_text(m: dict) -> str:
    if m["ratio"] is None:
        return f"state {m['state_outcome']}, permanent {m['permanent_outcome']}"
    return f"{m['state_time_s']:.1f} s and {m['permanent_time_s']:.1f} s: {m['ratio']:.1f}×"


SHOWCASE = Showcase(
    name="damping", scene="showcase-damping", figure="Fig. 4",
    title="Effect of state-dependent damping",
    variants={"state": {"damping": "state"}, "permanent": {"damping": "permanent"}},
    judge=judge, plot=plot,
    variants_text="damping `state` (eq. 18), `permanent`",
    claims_text=(f"both reach the target; permanent markedly later: t_permanent / t_state ≥ {DAMPING_MIN_RATIO:g} "
                 f"(paper ≈ 3)"),
    measured_text=measured_text)
