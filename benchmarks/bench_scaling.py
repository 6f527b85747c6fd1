"""The survey on a Dask cluster of 1 and of 2 workers: how its wall time scales (issue 17).

    .venv/bin/python -m benchmarks.bench_scaling [--workers 1 2] [--sample N --seed S] [--out FILE]

For each worker count it starts a ``distributed.LocalCluster`` (one process per worker, one thread
each, as the README tells a cluster to run) and runs ``workbench survey --scheduler ADDRESS`` on it,
the command a user runs against a real cluster, timing it from outside. Writes
``docs/results/dask_scaling.json`` (the README's "dask-scaling" block, ``python -m scripts.readme``):
per worker count the wall time, the movements reached (equal for every count, or the run says so)
and the speed-up against one worker. Run it on a quiet machine: the figure is a wall time.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks import ROOT, commit

RESULTS = ROOT / "docs" / "results" / "dask_scaling.json"


def survey_on_cluster(n_workers: int, selection: list[str]) -> dict:
    """Wall time and outcome of ``workbench survey --scheduler`` on a fresh local cluster of ``n_workers``."""
    from distributed import LocalCluster

    exe = Path(sys.executable).parent / "workbench"
    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            tempfile.TemporaryDirectory() as out:
        cmd = [str(exe), "survey", "--scheduler", cluster.scheduler_address, "--no-progress", "--out", out, *selection]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall_s = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"workbench survey on {n_workers} workers exited {proc.returncode}:\n{proc.stderr[-2000:]}")
        record = json.loads((Path(out) / "survey.json").read_text())
    return {"workers": n_workers, "wall_s": round(wall_s, 1), "reached": record["reached"], "cases": record["cases"]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.bench_scaling", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts (default: 1 2)")
    parser.add_argument("--sample", type=int, help="a random sample of N cases instead of all 4536")
    parser.add_argument("--seed", type=int, default=0, help="seed of --sample")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results file (default: {RESULTS.relative_to(ROOT)})")
    args = parser.parse_args(argv)
    selection = ["--sample", str(args.sample), "--seed", str(args.seed)] if args.sample else []

    load_before = os.getloadavg()[0]
    runs = [survey_on_cluster(n, selection) for n in args.workers]
    if len({r["reached"] for r in runs}) != 1:
        raise SystemExit(f"the worker counts disagree on what is reached: {runs}")
    base = next((r["wall_s"] for r in runs if r["workers"] == 1), runs[0]["wall_s"] * runs[0]["workers"])
    for r in runs:
        r["speedup"] = round(base / r["wall_s"], 2)
    record = {
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": commit(),
        "machine": {"cpu_count": os.cpu_count(), "python": platform.python_version(),
                    "load_avg_1min": [round(load_before, 2), round(os.getloadavg()[0], 2)]},
        "selection": {"kind": "sample", "n": args.sample, "seed": args.seed} if args.sample else {"kind": "all"},
        "runs": runs,
    }
    args.out.write_text(json.dumps(record, indent=2) + "\n")
    for r in runs:
        print(f"{r['workers']} workers: {r['wall_s']:7.1f} s  ×{r['speedup']:.2f}  {r['reached']}/{r['cases']} reached")
    print(f"written: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
