"""Showcase ``reactive`` (beyond the paper): an obstacle crosses the reaching path mid-movement.

The attractor dynamics map the scene's current state to the current rate of change, so an
obstacle that moves needs no re-planning: each step sees it where it is (forcelets/motion.py),
with the segments' velocities relative to it (forcelets/obstacles.py). Three variants of
``scenes/bundled/showcase-reactive.yaml``:

- ``reactive``: the cylinder crosses the straight reach at 0.1 m/s over the point the tool passes
  at mid-movement;
- ``static``: the cylinder stands still where it starts, off the path (the scene that does not move);
- ``blind``: it moves as in ``reactive``, with the obstacle forcelet off.

Claims: ``reactive`` reaches with no contact (the referee at the cylinder's pose at every step);
its tool path deviates from the ``static`` run's by at least :data:`DEVIATION_MIN_M` at some
time; and ``blind`` collides, so the cylinder does cross where the arm goes. They hold with the
cylinder's speed changed by ±10 % (:func:`with_speed`, a test) and with it moved by ±3 and ±6 mm.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from forcelets.motion import Motion
from scenes.scene import Scene
from scenes.showcases.common import Claim, Result, Showcase, reached, reaches, time_s

DEVIATION_MIN_M = 0.05  # m; measured 0.11–0.23 m (docs/MEASUREMENTS.md § moving-obstacle-ahead-cut)
SPEED_FACTORS = (0.9, 1.1)  # the claims hold with the obstacle this much slower and faster


def vary(scene: Scene, variant: str) -> Scene:
    if variant == "static":
        return scene.with_changes(obstacle_motions=())
    if variant == "blind":
        return scene.with_changes(switches=dataclasses.replace(scene.switches, obstacles=False))
    return scene


def with_speed(scene: Scene, factor: float) -> Scene:
    """The scene with every moving obstacle ``factor`` times as fast along the same path (waypoint
    times divided by it, velocities multiplied)."""
    motions = []
    for m in scene.obstacle_motions:
        if m is None:
            motions.append(None)
        elif m.velocity_m_s is not None:
            motions.append(Motion(velocity_m_s=m.velocity_m_s * factor))
        else:
            motions.append(Motion(times_s=m.times_s / factor, points_m=m.points_m))
    return scene.with_changes(obstacle_motions=tuple(motions))


def deviation_m(a, b) -> float:
    """The largest distance between two tool paths at the same times (the shorter held at its end)."""
    n = max(len(a), len(b))
    pa = np.vstack([a.p_tool, np.repeat(a.p_tool[-1:], n - len(a), axis=0)])
    pb = np.vstack([b.p_tool, np.repeat(b.p_tool[-1:], n - len(b), axis=0)])
    return float(np.linalg.norm(pa - pb, axis=1).max())


def judge(runs: dict) -> tuple[dict, list[Claim], str]:
    re, st, bl = runs["reactive"], runs["static"], runs["blind"]
    dev = deviation_m(re, st)
    clearance = re.verdict.min_clearance_m
    measured = {"reactive_time_s": time_s(re), "static_time_s": time_s(st), "deviation_m": dev,
                "min_clearance_m": clearance, "reactive_outcome": re.verdict.outcome,
                "static_outcome": st.verdict.outcome, "blind_outcome": bl.verdict.outcome,
                "blind_time_s": time_s(bl)}
    claims = [
        reaches("reactive_reaches", "with the obstacle crossing its path the movement still completes", re),
        Claim("no_contact", "and never touches the moving obstacle (the referee at its pose at every step)",
              bool(re.verdict.outcome != "collision" and math.isfinite(clearance) and clearance > 0.0),
              {"min_clearance_m": clearance}),
        Claim("path_deviates", f"its tool path deviates from the static scene's by at least {DEVIATION_MIN_M:g} m",
              bool(dev >= DEVIATION_MIN_M), {"deviation_m": dev, "threshold_m": DEVIATION_MIN_M}),
        Claim("blind_collides", "with the obstacle forcelet off the arm meets the moving obstacle",
              bool(bl.verdict.outcome == "collision"), {"outcome": bl.verdict.outcome, "time_s": time_s(bl)}),
    ]
    summary = (f"reactive: reached at {time_s(re):.1f} s (static {time_s(st):.1f} s), path {100 * dev:.0f} cm off "
               f"the static one, clearance {100 * clearance:.1f} cm; blind: {bl.verdict.outcome} at {time_s(bl):.1f} s"
               if reached(re) and math.isfinite(clearance) else
               f"reactive: {re.verdict.outcome} at {time_s(re):.1f} s; blind: {bl.verdict.outcome}")
    return measured, claims, summary


def plot(fig, result: Result) -> None:
    ax_xy, ax_d = fig.subplots(1, 2)
    colors = {"reactive": "C0", "static": "C7", "blind": "C3"}
    for variant, traj in result.runs.items():
        ax_xy.plot(traj.p_tool[:, 0], traj.p_tool[:, 1], color=colors[variant], lw=1.4,
                   label=f"{variant}: {traj.verdict.outcome} at {time_s(traj):.1f} s")
    re = result.runs["reactive"]
    if re.obstacle_positions is not None:
        c = re.obstacle_positions[:, 0]
        ax_xy.plot(c[:, 0], c[:, 1], color="k", ls="--", lw=1.0, label="obstacle centre")
        for k in range(0, len(re), max(1, len(re) // 8)):
            ax_xy.add_patch(_circle(c[k, :2], result.scene.obstacles[0].radius))
    ax_xy.set_aspect("equal")
    ax_xy.set_xlabel("x (m)")
    ax_xy.set_ylabel("y (m)")
    ax_xy.set_title("tool path (top view)", fontsize=9)
    ax_xy.legend(fontsize=7)
    ax_xy.grid(alpha=0.3)
    for variant in ("reactive", "static"):
        traj = result.runs[variant]
        ax_d.plot(traj.t, traj.clearance.min(axis=1), color=colors[variant], lw=1.2, label=variant)
    ax_d.axhline(0.0, color="k", lw=0.8)
    ax_d.set_xlabel("time (s)")
    ax_d.set_ylabel("nearest segment clearance (capsules, m)")
    ax_d.set_title("clearance to the obstacle", fontsize=9)
    ax_d.legend(fontsize=7)
    ax_d.grid(alpha=0.3)


def _circle(center, radius):
    from matplotlib.patches import Circle

    return Circle(tuple(center), radius, fill=False, color="k", alpha=0.25, lw=0.8)


def measured_text(m: dict) -> str:
    if m["min_clearance_m"] is None or m["reactive_outcome"] != "reached":
        return f"reactive {m['reactive_outcome']}, blind {m['blind_outcome']}"
    return (f"reached at {m['reactive_time_s']:.1f} s (static {m['static_time_s']:.1f} s), "
            f"{100 * m['deviation_m']:.0f} cm off the static path, clearance {100 * m['min_clearance_m']:.1f} cm; "
            f"blind: {m['blind_outcome']}")


SHOWCASE = Showcase(
    name="reactive", scene="showcase-reactive", figure="beyond the paper",
    title="An obstacle crossing the reaching path",
    variants={"reactive": {}, "static": {}, "blind": {}},
    judge=judge, plot=plot, vary=vary,
    variants_text="`reactive` (the cylinder crosses at 0.1 m/s), `static` (it stands still), `blind` (F_obs off)",
    claims_text=(f"reactive reaches with no contact; its path deviates from the static one by ≥ "
                 f"{DEVIATION_MIN_M:g} m; blind collides; all with the speed ±10 %"),
    measured_text=measured_text)
