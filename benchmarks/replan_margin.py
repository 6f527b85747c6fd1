"""The route's replanning (forcelets/planning/replan.py) on a family of crossings: how its margin and the
planner's modelled latency were chosen (docs/MEASUREMENTS.md § route-replanning).

The Panda's default task with the global route on and no cylinder; a sphere (radius 0.06 m) waits 0.4 m
beside the tool's way (at +y, or above), moves onto it and rests where the tool is, on the route planned
without it, at t_park = 4, 5, ..., 11 s; it moves early (from t = 1 s to 4 s) or late (from t_park − 2.5 s
to t_park − 0.5 s, arriving just before the tool would): 32 variants, numbered 0..31, the four of each
t_park in a rotated order so that each half (even ones to choose on) holds both sides and both arrivals.
Each is run with replanning off and with the settings given; reached, collisions, replans (adopted), the
planner's compute of the replans and the median time to reach are printed per setting and half.

    python -m benchmarks.replan_margin [--margins 0.01,0.03,0.06] [--latencies 0.25,0.5,1.0]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import robots
import scenes
from forcelets.motion import Motion
from forcelets.planning.replan import ReplanParams

PARK_TIMES_S = (4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0)
SIDES = {"y": np.array([0.0, 0.4, 0.0]), "z": np.array([0.0, 0.0, 0.4])}


def base_scene() -> scenes.Scene:
    scene = scenes.load_bundled("default-panda")
    return scene.with_changes(obstacles=(), switches=dataclasses.replace(scene.switches, global_route=True)
                              ).with_gains(obstacle_share_route=1.0)


def variants() -> list[tuple[str, scenes.Scene]]:
    """(name, scene) of the 32 crossings (see the module docstring)."""
    base = base_scene()
    free = scenes.simulate(base)
    combos = [(side, arrival) for arrival in ("early", "late") for side in SIDES]
    out = []
    for i, t_park in enumerate(PARK_TIMES_S):
        park = free.p_tool[int(round(t_park / base.dt_s))]
        for j in range(len(combos)):
            side, arrival = combos[(j + i) % len(combos)]
            start = park + SIDES[side]
            t0, t1 = (1.0, 4.0) if arrival == "early" else (t_park - 2.5, t_park - 0.5)
            motion = Motion.waypoints([[0.0, *start], [t0, *start], [t1, *park]])
            scene = base.with_changes(obstacles=(robots.Sphere(center=start, radius=0.06),), obstacle_motions=(motion,))
            out.append((f"park {t_park:.0f} s from {side}, {arrival}", scene))
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--margins", default="0.01,0.03,0.06")
    p.add_argument("--latencies", default="0.25,0.5,1.0")
    args = p.parse_args(argv)
    margins = [float(v) for v in args.margins.split(",")]
    latencies = [float(v) for v in args.latencies.split(",")]
    settings = [("off", ReplanParams(enabled=False))]
    settings += [(f"margin {m} latency 0.5", ReplanParams(margin_m=m)) for m in margins]
    settings += [(f"margin 0.03 latency {lat}", ReplanParams(margin_m=0.03, latency_s=lat)) for lat in latencies
                 if lat != 0.5]
    cases = variants()
    for label, params in settings:
        t0 = time.perf_counter()
        rows, checks = [], []
        for k, (name, scene) in enumerate(cases):
            traj = scenes.simulate(scene, replan=params)
            compute = [r.route.compute_s for r in traj.replans if r.route is not None]
            checks.extend(r.route.validity_checks for r in traj.replans if r.route is not None)
            rows.append((k, name, traj.verdict.outcome, len(traj.replans), sum(r.adopted for r in traj.replans),
                         compute, traj.verdict.time_s))
        for half, keep in (("even", 0), ("odd", 1), ("all", None)):
            sel = [r for r in rows if keep is None or r[0] % 2 == keep]
            reached = sum(r[2] == "reached" for r in sel)
            collided = sum(r[2] == "collision" for r in sel)
            compute = [c for r in sel for c in r[5]]
            t_reach = [r[6] for r in sel if r[2] == "reached"]
            print(f"{label:26s} {half:4s}: reached {reached}/{len(sel)}, collision {collided}, replans "
                  f"{sum(r[3] for r in sel)} ({sum(r[4] for r in sel)} adopted), replan compute median "
                  f"{np.median(compute) if compute else float('nan'):.2f} s, 90th percentile "
                  f"{np.percentile(compute, 90) if compute else float('nan'):.2f} s, max {max(compute, default=float('nan')):.2f} s "
                  f"({sum(c > params.latency_s for c in compute)} above the latency), "
                  f"reached in median {np.median(t_reach) if t_reach else float('nan'):.1f} s")
        total = sum(c for r in rows for c in r[5])
        if checks:
            print(f"    replans' validity checks: median {np.median(checks):.0f}, max {max(checks)}; compute "
                  f"{1e6 * total / sum(checks):.0f} µs a check")
        print("   ", "; ".join(f"{r[0]} {r[2]}" for r in rows), f"[{time.perf_counter() - t0:.0f} s]", flush=True)


if __name__ == "__main__":
    main()
