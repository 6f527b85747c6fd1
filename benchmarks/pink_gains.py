"""Choosing the pink baseline's gain sets on one half of the survey (docs/MEASUREMENTS.md § pink-baseline-gains).

``python -m benchmarks.pink_gains --half even --sample 120 --seed 1 --out pink-gains-out
--candidate '{"velocity_limit_rad_s": 0.5}' --candidate ...`` runs the engine and every candidate
(fields of ``forcelets.planning.pink.PinkGains``) on a sample of the cases with even (or odd) index,
and writes one JSON file per run (kept: a second call computes only the missing ones) and prints a
table: reached, failure classes, median movement time of the reached, median peak tool speed, µs a step.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections import Counter
from pathlib import Path

import numpy as np

from scenes import survey


def half_sample(half: str, n: int | None, seed: int) -> list:
    """The cases of one half (index parity), or a random sample of ``n`` of them (in index order)."""
    parity = {"even": 0, "odd": 1}[half]
    ids = [c for c in survey.cases() if c.index % 2 == parity]
    if n is None or n >= len(ids):
        return ids
    chosen = np.sort(np.random.default_rng(seed).choice(len(ids), size=n, replace=False))
    return [ids[int(i)] for i in chosen]


def stats(results: list[dict]) -> dict:
    reached = [r for r in results if r["outcome"] == "reached"]
    steps = sum(r["steps"] for r in results)
    return {"cases": len(results), "reached": len(reached),
            "failures": dict(Counter(r["outcome"] for r in results if r["outcome"] != "reached").most_common()),
            "median_time_s": statistics.median(r["time_s"] for r in reached) if reached else None,
            "median_peak_speed_m_s": statistics.median(r["peak_speed_m_s"] for r in reached) if reached else None,
            "median_path_m": statistics.median(r["path_m"] for r in reached) if reached else None,
            "us_per_step": statistics.median(1e6 * r["sim_s"] / r["steps"] for r in results
                                             if r.get("steps") and "sim_s" in r) if steps else None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--half", choices=("even", "odd"), default="even")
    ap.add_argument("--sample", type=int, default=None)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--candidate", action="append", default=[], help="a JSON object of PinkGains fields")
    ap.add_argument("--no-engine", action="store_true")
    ap.add_argument("--out", default="pink-gains-out")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    selection = half_sample(args.half, args.sample, args.seed)
    runs = ([] if args.no_engine else [("attractor", None)]) + [("pink", json.loads(c)) for c in args.candidate]
    for planner, fields in runs:
        key = f"{args.half}-{args.sample}-{args.seed}-{planner}-{json.dumps(fields, sort_keys=True)}"
        path = out / ("".join(ch if ch.isalnum() else "_" for ch in key)[:180] + ".json")
        if not path.exists():
            t0 = time.perf_counter()
            results = survey.run_survey(selection, workers=args.workers, chunk_size=5, planner=planner,
                                        pink_set=fields)
            path.write_text(json.dumps({"planner": planner, "gains": fields, "half": args.half,
                                        "sample": args.sample, "seed": args.seed,
                                        "elapsed_s": time.perf_counter() - t0, "results": results}))
        data = json.loads(path.read_text())
        s = stats(data["results"])
        print(f"{planner:9s} {json.dumps(fields)}: {s['reached']}/{s['cases']} {s['failures']} "
              f"t_med {s['median_time_s']} peak_med {s['median_peak_speed_m_s']} path_med {s['median_path_m']} "
              f"{s['us_per_step'] or 0:.0f} us/step ({data['elapsed_s']:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
