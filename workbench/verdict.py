"""A trajectory's verdict as text for the panel (pure functions)."""

from __future__ import annotations

import math
import re
from typing import NamedTuple

import numpy as np

import forcelets
from workbench.plots import movement_peaks


def literal(text: str) -> str:
    """``text`` as a markdown code span, shown verbatim whatever it holds (a file name, a value
    from an uploaded file): inside a code span markdown interprets nothing, no HTML tag, entity,
    emphasis, link or backslash escape. The fence is a backtick longer than the longest run of
    backticks in the text, and line breaks become spaces (a line break could end the paragraph, or
    start an HTML block or a heading, before the span closes)."""
    text = " ".join(str(text).splitlines())
    fence = "`" * (1 + max((len(run) for run in re.findall("`+", text)), default=0))
    return f"{fence} {text} {fence}"  # one space each side is dropped: a backtick at either end is safe


def headline(v: forcelets.Verdict) -> str:
    """One line: what happened and when, e.g. "reached in 15.5 s", "collision at 3.2 s (hand_link)"."""
    t = f"{v.time_s:.2f} s"
    if v.outcome == "reached":
        return f"reached in {t}"
    if v.outcome == "collision":
        return f"collision at {t} ({v.collision_link})" if v.collision_link else f"collision at {t}"
    if v.outcome == "joint_limit":
        return f"joint limit at {t}"
    if v.outcome == "timeout":
        return f"timeout ({t})" + (" (goal reached, a constraint not met)" if v.reached else "")
    if v.outcome == "stuck":
        return f"stuck at {t}"
    if v.outcome == "cycle":
        return f"cycling at {t} (moving without progress)"
    if v.outcome == "diverged":
        return f"diverged at {t}"
    if v.outcome == "over_limits":
        quantity, ratio, joint, t_s = v.largest_rate()
        return f"reached in {t}, over the arm's rate limits ({quantity} {ratio:.2f} × its limit, joint {joint + 1} at {t_s:.3f} s)"
    return f"{v.outcome} at {t}"


def _mm(x: float) -> str:
    return "—" if not math.isfinite(x) else f"{1000.0 * x:.1f} mm"


def _rad(x: float) -> str:
    return "—" if not math.isfinite(x) else f"{x:.3f} rad"


def key_numbers(v: forcelets.Verdict) -> dict[str, str]:
    return {
        "min clearance": _mm(v.min_clearance_m) if math.isfinite(v.min_clearance_m) else "no obstacles",
        "min joint margin": _rad(v.min_joint_margin_rad),
        "clamp events": str(v.clamp_events),
        "final distance": _mm(v.final_distance_m),
        "final γ": _rad(v.final_gamma_rad),
    }


def rate_figures_line(v: forcelets.Verdict) -> str:
    """The verdict's rate figures in one line (forcelets/rates.py), the largest ratio first, e.g.
    (default-panda) "rate figures (25 ms steps, jerk at 1 kHz; not judged): acceleration 2.27 × its
    limit, joint 2 at 6.050 s · velocity 0.42 × (joint 4, 3.750 s) · jerk 1.17 × (joint 2, 6.050 s) ·
    chatter 76 steps"; "" where they were not measured (a robot without limits)."""
    if v.velocity_joint < 0:
        return ""
    top = v.largest_rate()
    figures = [("velocity", v.velocity_ratio, v.velocity_joint, v.velocity_t_s),
               ("acceleration", v.acceleration_ratio, v.acceleration_joint, v.acceleration_t_s),
               ("jerk", v.jerk_ratio, v.jerk_joint, v.jerk_t_s)]
    judged = ("over the limits" if v.outcome == "over_limits" else "within the limits") if v.rates_judged \
        else "not judged"
    head = (f"rate figures (25 ms steps, jerk at 1 kHz; {judged}): {top[0]} {top[1]:.2f} × its limit, "
            f"joint {top[2] + 1} at {top[3]:.3f} s")
    rest = [f"{q} {r:.2f} × (joint {j + 1}, {t:.3f} s)" for q, r, j, t in figures if q != top[0]]
    steps = "1 step" if v.chatter_steps == 1 else f"{v.chatter_steps} steps"
    return " · ".join([head, *rest, f"chatter {steps}"])


def markdown(v: forcelets.Verdict, elapsed_ms: float | None = None, scene_name: str = "") -> str:
    """The verdict panel: the headline in bold, then the key numbers, the rate figures."""
    lines = [f"### {headline(v)}", ""]
    nums = key_numbers(v)
    lines.append(" · ".join(f"{k}: **{val}**" for k, val in nums.items()))
    if rates := rate_figures_line(v):
        lines += ["", rates]
    extra = []
    if scene_name:
        extra.append(f"scene {literal(scene_name)}")
    extra.append(f"{v.steps} steps")
    if elapsed_ms is not None:
        extra.append(f"integrated in {elapsed_ms:.0f} ms")
    lines += ["", "<small>" + ", ".join(extra) + "</small>"]
    return "\n".join(lines)


def error_markdown(message: str) -> str:
    return f"### the integration failed\n\n{literal(message)}"


class RateShare(NamedTuple):
    """The largest share of one rate limit over the movement: its value (1 = the limit), the joint
    (index and name) and the time (s)."""

    quantity: str  # "velocity", "acceleration" or "jerk"
    share: float
    joint: int
    joint_name: str
    t_s: float


def rate_shares(traj: forcelets.Trajectory, rate_limits, peaks=None) -> tuple[RateShare, ...]:
    """Per quantity, the largest share of the robot's ``rate_limits`` (``robots.RateLimits``) of the
    movement at the controller's rate (forcelets/resample.py): velocity every 5 ms, acceleration
    and jerk exact from the quintics; () without limits or with fewer than two finite
    states. ``peaks``: the trajectory's ``workbench.plots.movement_peaks``, when the caller has them."""
    if rate_limits is None:
        return ()
    peaks = peaks if peaks is not None else movement_peaks(traj)
    if peaks is None:
        return ()
    limits = {"velocity": rate_limits.velocity_rad_s, "acceleration": rate_limits.acceleration_rad_s2,
              "jerk": rate_limits.jerk_rad_s3}
    names = traj.joint_names or tuple(f"joint {j + 1}" for j in range(traj.q.shape[1]))
    out = []
    for quantity, limit in limits.items():
        value, when = peaks.largest("speed" if quantity == "velocity" else quantity)
        share = value / limit
        j = int(np.argmax(share))
        out.append(RateShare(quantity, float(share[j]), j, names[j], float(when[j])))
    return tuple(out)


def rate_line(traj: forcelets.Trajectory, rate_limits, peaks=None) -> str:
    """One line for the panel: the largest share of a rate limit, its quantity, joint and time, then
    the others', e.g. (default-panda) "rate limits (over, at 1 kHz): acceleration **3.85 ×** its
    limit, joint 2 (`panda_joint2`) at 6.05 s · velocity 0.42 × (joint 4, 3.73 s) · jerk 1.17 ×
    (joint 2, 6.05 s)"; "" without limits."""
    shares = rate_shares(traj, rate_limits, peaks)
    if not shares:
        return ""
    top = max(shares, key=lambda r: r.share)
    over = "over" if top.share > 1.0 else "within"
    head = (f"rate limits ({over}, at 1 kHz): {top.quantity} **{top.share:.2f} ×** its limit, joint {top.joint + 1} "
            f"({literal(top.joint_name)}) at {top.t_s:.2f} s")
    rest = [f"{r.quantity} {r.share:.2f} × (joint {r.joint + 1}, {r.t_s:.2f} s)" for r in shares if r is not top]
    return " · ".join([head, *rest])
