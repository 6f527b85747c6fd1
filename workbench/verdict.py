"""A trajectory's verdict as text for the panel (pure functions)."""

from __future__ import annotations

import math
import re

import forcelets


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


def markdown(v: forcelets.Verdict, elapsed_ms: float | None = None, scene_name: str = "") -> str:
    """The verdict panel: the headline in bold, then the key numbers."""
    lines = [f"### {headline(v)}", ""]
    nums = key_numbers(v)
    lines.append(" · ".join(f"{k}: **{val}**" for k, val in nums.items()))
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
