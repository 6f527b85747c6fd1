"""Issue 28's table: how hard the survey's movements drive an arm against its rate limits, and how much
they chatter (forcelets/rates.py; docs/MEASUREMENTS.md § rate-limits-before).

``python -m benchmarks.bench_limits --robot panda --sample 30 --seed 777`` (the issue's sample),
``--robot cora --full`` (all 4536 cases), ``--robot all --full --out docs/results/rate_limits_before.json``
(the four arms one after another, each with its defaults as ``workbench survey --robot NAME`` runs
them; ``--out`` keeps the other arms' entries of an existing file). Per movement: the largest ratio to
the robot's limit of joint velocity, acceleration (the 25 ms steps' θ̈) and jerk at 1 kHz (the
verdict's figures), and the issue's first jerk (the steps' θ̈ held 1 ms each, from rest); the chatter
(steps where a joint's θ̈ flips sign with more than 1 rad/s² on both sides; with more than 2 rad/s², as
the issue first counted it). Then, over the movements: the median of the largest ratio, the largest,
the share over the limit; chatter steps per movement, the share of reached movements without chatter
and within every limit. A start in collision (no movement) is left out.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

ROBOTS = ("cora", "panda", "xarm7", "ur5")
HELD_JERK_S = 1e-3  # s, the controller's period: the first jerk, the 25 ms accelerations held 1 ms each
CHATTER_COARSE_RAD_S2 = 2.0  # the first chatter count (more than 2 rad/s² on both sides)
RATIOS = (
    ("velocity_ratio", "joint velocity"),
    ("acceleration_ratio", "joint acceleration (25 ms steps)"),
    ("jerk_ratio", "joint jerk at 1 kHz (the quintics)"),
    ("jerk_held_ratio", "joint jerk, the 25 ms accelerations held 1 ms each (the issue's)"),
)


def measure_chunk(ids: Sequence[str], robot: str) -> list[dict]:
    """The rate figures of the survey cases ``ids`` on ``robot`` (the survey's scene of each, its
    robot's default gains and switches, moved as ``scenes.survey.run.scene_result`` moves it)."""
    import robots
    from forcelets.rates import chatter_steps, step_accelerations
    from scenes.planners import simulate_with
    from scenes.survey import design

    rows = []
    for case_id in ids:
        scene = design.case(design.case_record(case_id, robot))
        arm = scene.load_robot()
        if robots.CollisionReferee(arm, scene.obstacles).check(np.array(scene.start)).in_collision:
            rows.append({"id": case_id, "outcome": "collision", "reached": False, "moved": False})
            continue
        traj = simulate_with(scene, "attractor")
        v = traj.verdict
        finite = np.isfinite(traj.dq).all(axis=1)
        ddq = step_accelerations(traj.dq[: len(finite) if finite.all() else int(np.argmin(finite))], scene.dt_s)
        held = np.abs(np.diff(ddq, axis=0, prepend=0.0)) / HELD_JERK_S / arm.rate_limits.jerk_rad_s3
        rows.append({
            "id": case_id, "outcome": v.outcome, "reached": bool(v.reached), "moved": True,
            **{k: getattr(v, k) for k in ("velocity_ratio", "velocity_joint", "acceleration_ratio",
                                          "acceleration_joint", "acceleration_t_s", "jerk_ratio", "jerk_joint",
                                          "jerk_t_s", "chatter_steps")},
            "jerk_held_ratio": float(held.max()) if held.size else 0.0,
            "chatter_steps_coarse": chatter_steps(ddq, CHATTER_COARSE_RAD_S2),
        })
    return rows


def measure(robot: str, ids: Sequence[str], workers: int = 1, chunk_size: int = 24) -> list[dict]:
    """:func:`measure_chunk` over ``ids`` on ``workers`` processes (the survey's runner), in ``ids``' order."""
    from scenes.survey.run import map_chunks

    chunks = [list(ids[i:i + chunk_size]) for i in range(0, len(ids), chunk_size)]
    if workers <= 1:
        rows = [r for chunk in chunks for r in measure_chunk(chunk, robot)]
    else:
        rows = [r for part in map_chunks(measure_chunk, chunks, (robot,), workers=workers) for r in part]
    order = {case_id: k for k, case_id in enumerate(ids)}
    return sorted(rows, key=lambda r: order[r["id"]])


def summarize(rows: Sequence[dict], tolerance: float = 1e-6) -> dict:
    """The issue's table over the movements (median of the largest ratio, the largest, the share over
    1 + ``tolerance``), the chatter, and the reached movements without chatter and within the limits."""
    moved = [r for r in rows if r["moved"]]
    n = len(moved)
    out: dict = {"cases": len(rows), "movements": n, "reached": sum(r["reached"] for r in moved)}
    if not n:
        return out
    top = 1.0 + tolerance
    for key, _ in RATIOS:
        values = np.array([r[key] for r in moved], dtype=float)
        worst = moved[int(np.argmax(values))]
        out[key] = {"median": round(float(np.median(values)), 4), "largest": round(float(values.max()), 4),
                    "over_share": round(float(np.mean(values > top)), 6), "largest_case": worst["id"]}
    chatter = np.array([r["chatter_steps"] for r in moved])
    coarse = np.array([r["chatter_steps_coarse"] for r in moved])
    reached = [r for r in moved if r["reached"]]
    within = [r for r in reached if max(r["velocity_ratio"], r["acceleration_ratio"], r["jerk_ratio"]) <= top]
    out["chatter"] = {
        "movements_with": int(np.count_nonzero(chatter)), "movements_with_coarse": int(np.count_nonzero(coarse)),
        "steps_median": float(np.median(chatter)), "steps_mean": round(float(chatter.mean()), 2),
        "steps_largest": int(chatter.max()),
        "reached_without_share": round(sum(r["chatter_steps"] == 0 for r in reached) / len(reached), 6)
        if reached else None,
    }
    out["reached_within_limits_share"] = round(len(within) / len(reached), 6) if reached else None
    return out


def table(robot: str, summary: dict) -> str:
    """The summary as the issue's markdown table and a line on the chatter."""
    n = summary["movements"]
    lines = [f"{robot}: {n} movements ({summary['reached']} reached)", "",
             "| | median of the largest ratio | largest | movements over the limit |", "|---|---|---|---|"]
    for key, name in RATIOS:
        if key in summary:
            q = summary[key]
            lines.append(f"| {name} | {q['median']:.2f} | {q['largest']:.2f} | {100 * q['over_share']:.0f} % |")
    if "chatter" in summary:
        c = summary["chatter"]
        without = "–" if c["reached_without_share"] is None else f"{100 * c['reached_without_share']:.1f} %"
        within = summary["reached_within_limits_share"]
        lines += ["", f"chatter (> 1 rad/s² both sides): {c['movements_with']}/{n} movements "
                      f"(> 2 rad/s²: {c['movements_with_coarse']}/{n}), {c['steps_mean']:.1f} steps a movement "
                      f"(median {c['steps_median']:g}, largest {c['steps_largest']}); reached without chatter "
                      f"{without}, reached within every limit "
                      f"{'–' if within is None else f'{100 * within:.1f} %'}"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.bench_limits", description=__doc__.split("\n\n")[0])
    p.add_argument("--robot", default="panda", help=f"one of {', '.join(ROBOTS)}, or all")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--sample", type=int, default=30, help="a random sample of this many cases (default 30)")
    group.add_argument("--full", action="store_true", help="every case of the survey (4536)")
    p.add_argument("--seed", type=int, default=777, help="the sample's seed (default 777, the issue's)")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--out", type=Path, default=None, help="write the summaries here (JSON; other arms' entries kept)")
    p.add_argument("--rows", type=Path, default=None, help="write the per-movement rows here (JSON)")
    args = p.parse_args(argv)
    from scenes import provenance
    from scenes.survey import design

    names = ROBOTS if args.robot == "all" else (args.robot,)
    if any(name not in ROBOTS for name in names):
        p.error(f"--robot must be one of {', '.join(ROBOTS)} or all, got {args.robot!r}")
    selection = {"kind": "all"} if args.full else {"kind": "sample", "n": args.sample, "seed": args.seed}
    results, all_rows = {}, {}
    for name in names:
        cases = design.select(robot=name) if args.full else design.select(sample=args.sample, seed=args.seed, robot=name)
        t0 = time.perf_counter()
        rows = measure(name, [c.id for c in cases], args.workers)
        summary = summarize(rows)
        results[name] = {**summary, "elapsed_s": round(time.perf_counter() - t0, 1), "workers": args.workers,
                         "date": provenance.utc_now(), "git": provenance.git_commit()}
        all_rows[name] = rows
        print(table(name, summary) + f"\n({results[name]['elapsed_s']} s, {args.workers} workers)\n", flush=True)
    if args.out is not None:
        record = json.loads(args.out.read_text()) if args.out.exists() else {}
        record.update({
            "title": "Issue 28's table: the survey's movements against each arm's rate limits (forcelets/rates.py)",
            "regenerate": "python -m benchmarks.bench_limits --robot all --full --workers 2 --out "
                          "docs/results/rate_limits_before.json (or --robot NAME: that arm's entry)",
            "selection": selection, "machine": provenance.machine(),
        })
        record.setdefault("robots", {}).update(results)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(record, indent=1, allow_nan=False) + "\n")
    if args.rows is not None:
        args.rows.write_text(json.dumps(all_rows, allow_nan=False) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
