"""``make bench``: run every benchmark, write benchmarks/results.json, print a table.

    .venv/bin/python -m benchmarks [--skip-survey] [--survey-limit N]

Figures and targets (issue 7): step_us ≤ 40, rerun_ms ≤ 40, edit_to_plot_ms ≤ 100,
survey_s ≤ 120 (stretch 30) with --workers 2, survey_peak_mb ≤ 1024; (issue 14) step_us of every
bundled robot, the Panda's ≤ 20, and the referee's ms per check on each (benchmarks/bench_robots.py);
with intermediate goals (issue 15) survey_goals_s ≤ 120 and planner_median_ms ≤ 150; (issue 18) step_us_moving,
and live mode's drag → step latency live_drag_to_step_ms ≤ 25 (one step; benchmarks/bench_live.py); (issue 27)
step_us_mbm, the Panda among MotionBenchMaker's 21 obstacles, at most 3 × the Panda's step with one
(step_ratio_mbm ≤ 3, the two in the same turns: benchmarks/bench_engine.py); (issue 29) mbm_route_compute_ms ≤ 500,
a movement with the global route, planning included, on a fixed sample of MBM's problems (benchmarks/bench_mbm_route.py).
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

RESULTS = ROOT / "benchmarks" / "results.json"
TARGETS = {"step_us": 40.0, "step_us_panda": 20.0, "rerun_ms": 40.0, "edit_to_plot_ms": 100.0, "survey_s": 120.0,
           "survey_peak_mb": 1024.0, "survey_goals_s": 120.0, "planner_median_ms": 150.0,
           "live_drag_to_step_ms": 25.0, "step_ratio_mbm": 3.0, "mbm_route_compute_ms": 500.0}


def _tree_rss_mb(pid: int) -> float:
    """Resident memory of a process and all its descendants (Linux /proc), MB."""
    children: dict[int, list[int]] = {}
    rss = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            ppid, pages = int(fields[1]), int(fields[21])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(entry))
        rss[int(entry)] = pages * os.sysconf("SC_PAGE_SIZE")
    total, stack = 0, [pid]
    while stack:
        p = stack.pop()
        total += rss.get(p, 0)
        stack.extend(children.get(p, []))
    return total / 2**20


def survey(limit: int | None) -> dict:
    """Wall time and peak memory (the whole process tree, sampled every 0.2 s) of `workbench survey`."""
    exe = Path(sys.executable).parent / "workbench"
    with tempfile.TemporaryDirectory() as out:
        cmd = [str(exe), "survey", "--workers", "2", "--out", out]
        if limit:
            cmd += ["--limit", str(limit)]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        peak = 0.0
        while proc.poll() is None:
            peak = max(peak, _tree_rss_mb(proc.pid))
            time.sleep(0.2)
        elapsed = time.perf_counter() - t0
        stdout = proc.stdout.read() if proc.stdout else ""
        if proc.returncode != 0:
            return {"survey_error": f"workbench survey exited {proc.returncode}"}
        summary = {}
        path = Path(out) / "survey.json"
        if path.is_file():
            data = json.loads(path.read_text())
            summary = {k: data[k] for k in ("success_rate", "reached", "total") if k in data}
        line = next((ln for ln in stdout.splitlines() if "reached" in ln), "")
        return {"survey_s": elapsed, "survey_peak_mb": peak, "survey_line": line.strip(),
                "survey_cases": limit or 4536, **{f"survey_{k}": v for k, v in summary.items()}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("--skip-survey", action="store_true", help="leave out the full survey")
    parser.add_argument("--survey-limit", type=int, default=None, help="survey only the first N cases")
    args = parser.parse_args(argv)

    from benchmarks import bench_edit_to_plot, bench_engine, bench_goals, bench_live, bench_mbm_route, bench_robots

    load_before = os.getloadavg()[0]
    figures: dict = {}
    figures.update(bench_engine.run())
    figures.update(bench_robots.run())
    figures.update(bench_edit_to_plot.run())
    figures.update(bench_live.run())
    figures.update(bench_mbm_route.run())  # a movement with the global route, planning included (issue 29)
    if not args.skip_survey:
        figures.update(survey(args.survey_limit))
        figures.update(bench_goals.run(args.survey_limit))  # the survey with intermediate goals (issue 15)
    result = {
        "machine": {"host": platform.node(), "cpu_count": os.cpu_count(), "python": platform.python_version(),
                    "platform": platform.platform(), "processor": platform.processor(),
                    # the 1-minute load average when the run began and ended: the machine is shared
                    "load_avg_1min": [round(load_before, 2), round(os.getloadavg()[0], 2)]},
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": commit(),
        "figures": figures,
        "targets": TARGETS,
    }
    RESULTS.write_text(json.dumps(result, indent=2) + "\n")
    print(f"{'figure':28s} {'value':>12s} {'target':>10s}")
    for key, value in figures.items():
        if isinstance(value, (int, float)):
            target = TARGETS.get(key)
            mark = "" if target is None else ("  ok" if value <= target else "  MISSED")
            print(f"{key:28s} {value:12.2f} {'' if target is None else f'{target:10.0f}'}{mark}")
        else:
            print(f"{key:28s} {value}")
    print(f"written: {RESULTS.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
