"""Showcase ``intermediate-goals`` (beyond the paper, its section IV): one intermediate goal frees a trapped arm.

The paper leaves as future work the remedy for the local method's own trap: the arm reaches for
the target round one side of an obstacle, is too short on that route and comes to rest or circles
short of it. The remedy it names, an intermediate goal of the tool point before the target, is in
the engine (docs/EQUATIONS.md § Intermediate goals). Variants of
``scenes/bundled/showcase-intermediate-goals.yaml``:

- ``direct``: the paper's dynamics alone (``intermediate_goals`` off);
- ``goal``: the same movement through the scene's ONE intermediate goal, a fixed point stored in
  the scene file (no search: the planner leaves a scene's own goals alone);
- ``planner``: the scene without its goal, the planner's own search (forcelets/planning/detour.py); shown,
  not claimed.

Claims: ``direct`` is trapped (its outcome one of :data:`TRAPPED`, not a collision); ``goal``
reaches the target with no collision, no clamp and no joint-limit event (every joint's margin > 0),
its tool passes the goal within the switch radius (the one switch happens, before the target is
reached), and the least exact clearance to the cylinder is positive. They hold with the cylinder
moved by ±3 and ±6 mm along x, y and z (the goal stays where the scene file puts it).
How the scene was found: docs/MEASUREMENTS.md § showcase-intermediate-goals.
"""

from __future__ import annotations

import math

import numpy as np

from forcelets.goals import DEFAULT_SWITCH_RADIUS_M
from scenes.scene import Scene
from scenes.showcases.common import Claim, Result, Showcase, mark_end, reached, time_s

TRAPPED = ("stuck", "timeout", "cycle")  # the direct movement's outcomes that are a trap (not a collision)
SWITCH_RADIUS_M = DEFAULT_SWITCH_RADIUS_M  # a scene's goals switch at the engine's default radius (scene.task())


def vary(scene: Scene, variant: str) -> Scene:
    if variant == "planner":
        return scene.with_changes(intermediate_goals=())
    return scene


def distance_to(traj, point) -> np.ndarray:
    """|point − p_tool| (m) per step."""
    return np.linalg.norm(traj.p_tool - np.asarray(point, dtype=float), axis=1)


def judge(runs: dict) -> tuple[dict, list[Claim], str]:
    di, go, pl = runs["direct"], runs["goal"], runs["planner"]
    v = go.verdict
    n_goals = int(go.goals.shape[0])
    goal = go.goals[0] if n_goals else np.full(3, math.nan)
    radius = SWITCH_RADIUS_M
    pass_m = float(distance_to(go, goal).min()) if n_goals else math.nan
    switch_s = float(go.goal_switch_t[0]) if go.goal_switch_t else math.nan
    clearance = float(v.min_clearance_m)
    measured = {
        "direct_outcome": di.verdict.outcome, "direct_time_s": time_s(di),
        "direct_final_distance_m": float(di.verdict.final_distance_m),
        "direct_min_clearance_m": float(di.verdict.min_clearance_m),
        "goal_outcome": v.outcome, "goal_time_s": time_s(go), "goals": n_goals,
        "goal_m": [float(x) for x in goal], "goal_switch_s": switch_s, "goal_pass_m": pass_m,
        "switch_radius_m": radius, "goal_clamp_events": int(v.clamp_events),
        "goal_min_joint_margin_rad": float(v.min_joint_margin_rad), "goal_min_clearance_m": clearance,
        "planner_outcome": pl.verdict.outcome, "planner_time_s": time_s(pl),
        "planner_goals": int(pl.goals.shape[0]),
        "planner_rollouts": int(pl.plan.rollouts) if pl.plan is not None else 0,
    }
    claims = [
        Claim("direct_trapped", f"the paper's dynamics alone (goals off) do not reach the target: the arm is "
              f"trapped ({' or '.join(TRAPPED)}, not a collision)",
              di.verdict.outcome in TRAPPED,
              {"outcome": di.verdict.outcome, "time_s": time_s(di),
               "final_distance_m": float(di.verdict.final_distance_m)}),
        Claim("goal_reaches", "with the scene's one intermediate goal the target is reached", reached(go),
              {"outcome": v.outcome, "time_s": time_s(go)}),
        Claim("goal_clean", "and with no collision, no clamp and no joint-limit event (every joint's margin > 0)",
              bool(reached(go) and v.clamp_events == 0 and v.min_joint_margin_rad > 0.0),
              {"outcome": v.outcome, "clamp_events": int(v.clamp_events),
               "min_joint_margin_rad": float(v.min_joint_margin_rad)}),
        Claim("goal_passed", "the tool passes the goal within the switch radius, once, before the target is reached",
              bool(n_goals == 1 and len(go.goal_switch_t) == 1 and pass_m <= radius and switch_s < time_s(go)),
              {"goals": n_goals, "pass_m": pass_m, "switch_radius_m": radius, "switch_s": switch_s}),
        Claim("clearance_positive", "the least exact clearance to the cylinder (the referee's) is positive",
              bool(math.isfinite(clearance) and clearance > 0.0), {"min_clearance_m": clearance}),
    ]
    summary = (f"intermediate-goals: direct {di.verdict.outcome} at {time_s(di):.1f} s "
               f"({100 * di.verdict.final_distance_m:.0f} cm short); one goal: {v.outcome} at {time_s(go):.1f} s "
               f"(goal passed at {switch_s:.1f} s, {100 * pass_m:.1f} cm off), clearance {100 * clearance:.1f} cm; "
               f"planner: {pl.verdict.outcome} with {int(pl.goals.shape[0])} goal(s)"
               if reached(go) and n_goals and math.isfinite(clearance) else
               f"intermediate-goals: direct {di.verdict.outcome}, one goal {v.outcome} at {time_s(go):.1f} s, "
               f"planner {pl.verdict.outcome}")
    return measured, claims, summary


def plot(fig, result: Result) -> None:
    (ax_xy, ax_xz), (ax_d, ax_c) = fig.subplots(2, 2)
    colors = {"direct": "C3", "goal": "C0", "planner": "C2"}
    labels = {"direct": "direct (goals off)", "goal": "one goal (the scene's)", "planner": "the planner's goals"}
    target = np.asarray(result.scene.target_position, dtype=float)
    obstacle = result.scene.obstacles[0]
    c = np.asarray(obstacle.center, dtype=float)
    for variant, traj in result.runs.items():
        kw = dict(color=colors[variant], lw=1.3, ls="--" if variant == "planner" else "-")
        label = f"{labels[variant]}: {traj.verdict.outcome} at {time_s(traj):.1f} s"
        ax_xy.plot(traj.p_tool[:, 0], traj.p_tool[:, 1], label=label, **kw)
        ax_xz.plot(traj.p_tool[:, 0], traj.p_tool[:, 2], **kw)
        ax_d.plot(traj.t, distance_to(traj, target), label=labels[variant], **kw)
        ax_c.plot(traj.t, traj.clearance.min(axis=1), **kw)
        mark_end(ax_d, traj, colors[variant])
        for g in traj.goals:
            ax_xy.plot(g[0], g[1], "x", color=colors[variant], ms=8)
            ax_xz.plot(g[0], g[2], "x", color=colors[variant], ms=8)
    go = result.runs["goal"]
    if go.goals.shape[0]:
        g = go.goals[0]
        r = result.measured["switch_radius_m"]
        ax_xy.add_patch(_circle(g[:2], r, colors["goal"]))
        ax_xz.add_patch(_circle(g[[0, 2]], r, colors["goal"]))
        for t in go.goal_switch_t:
            ax_d.axvline(t, color=colors["goal"], lw=0.8, ls="-.")
    ax_xy.add_patch(_circle(c[:2], obstacle.radius, "k", fill=True))
    half = 0.5 * obstacle.length
    from matplotlib.patches import Rectangle

    ax_xz.add_patch(Rectangle((c[0] - obstacle.radius, c[2] - half), 2 * obstacle.radius, 2 * half,
                              color="k", alpha=0.25))
    for ax, (i, j) in ((ax_xy, (0, 1)), (ax_xz, (0, 2))):
        ax.plot(target[i], target[j], "*", color="k", ms=11, label="target" if ax is ax_xy else None)
        start = result.runs["direct"].p_tool[0]
        ax.plot(start[i], start[j], "o", color="k", ms=5, label="start" if ax is ax_xy else None)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlabel("x (m)")
    ax_xy.set_ylabel("y (m)")
    ax_xz.set_ylabel("z (m)")
    ax_xy.set_title("tool path, top view (× a goal, circle its switch radius)", fontsize=9)
    ax_xz.set_title("tool path, side view", fontsize=9)
    fig.legend(*ax_xy.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=7, frameon=False)
    ax_d.set_xlabel("time (s)")
    ax_d.set_ylabel("tool to the final target (m)")
    ax_d.set_title("distance to the target (dash-dot: the goal passed)", fontsize=9)
    ax_d.grid(alpha=0.3)
    ax_c.axhline(0.0, color="k", lw=0.8)
    ax_c.set_xlabel("time (s)")
    ax_c.set_ylabel("nearest segment clearance (capsules, m)")
    ax_c.set_title("clearance to the cylinder", fontsize=9)
    ax_c.grid(alpha=0.3)


def _circle(center, radius, color, fill=False):
    from matplotlib.patches import Circle

    return Circle(tuple(center), radius, fill=fill, color=color, alpha=0.3 if fill else 0.6, lw=0.8)


def measured_text(m: dict) -> str:
    if m["goal_outcome"] != "reached" or m["goal_min_clearance_m"] is None or m["goal_pass_m"] is None:
        return f"direct {m['direct_outcome']}, one goal {m['goal_outcome']}, planner {m['planner_outcome']}"
    return (f"direct {m['direct_outcome']} at {m['direct_time_s']:.1f} s, "
            f"{100 * m['direct_final_distance_m']:.0f} cm short; one goal: reached at {m['goal_time_s']:.1f} s, "
            f"the goal passed {100 * m['goal_pass_m']:.1f} cm off at {m['goal_switch_s']:.1f} s, "
            f"{m['goal_clamp_events']} clamp events, clearance {100 * m['goal_min_clearance_m']:.1f} cm; "
            f"planner: {m['planner_outcome']} ({m['planner_goals']} goal(s))")


SHOWCASE = Showcase(
    name="intermediate-goals", scene="showcase-intermediate-goals", figure="beyond the paper",
    title="One intermediate goal frees a trapped arm",
    variants={"direct": {"intermediate_goals": False}, "goal": {"intermediate_goals": True},
              "planner": {"intermediate_goals": True}},
    judge=judge, plot=plot, vary=vary,
    variants_text=("`direct` (goals off: the paper's dynamics alone), `goal` (the scene's one fixed goal), "
                   "`planner` (the planner's own search; shown, not claimed)"),
    claims_text=(f"direct is trapped ({', '.join(TRAPPED)}); with the one goal the target is reached with no "
                 f"collision, clamp or joint-limit event, the tool passes the goal within the switch radius "
                 f"({SWITCH_RADIUS_M:g} m), the clearance stays > 0"),
    measured_text=measured_text)
