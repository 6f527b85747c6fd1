"""``workbench benchmark mbm --robot panda [--scenario NAME,...] [--limit N] [--workers K] [--out DIR]
[--problems PATH] [--intermediate-goals | --no-intermediate-goals] [--global-route] [--planner attractor|ompl]
[--moving-obstacle SPEED]``.

MotionBenchMaker's 700 Panda problems (scenes/mbm/, docs/MBM.md), moved by the engine: the problems
file fetched once into the user cache by pip (or ``--problems``: a local tar.bz2 or directory), every
problem (or a scenario's, or the first N) run on K worker processes. Writes DIR/mbm_panda.json (the
engine alone), DIR/mbm_panda_goals.json (with intermediate goals) or DIR/mbm_panda_route.json (with the
global route, beyond the paper: docs/MEASUREMENTS.md § global-route-following; the request's goal
configuration seeds its goal search), DIR/mbm_panda_ompl.json (``--planner ompl``: the open-loop baseline,
OMPL's route timed by TOPP-RA and executed as it is), each ``_moving`` with ``--moving-obstacle SPEED`` (a
sphere of 5 cm crossing the route at SPEED m/s: docs/MBM.md § The moving sphere), and the figure beside it, and
prints the headline and the table per scenario. Exit 0 when it ran, 2 on bad input (one line).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

SUITES = ("mbm",)
ROBOTS = ("panda",)  # MBM's problems are written for the Panda; other robots' problems: not yet


def register(sub) -> None:
    p = sub.add_parser("benchmark", help="run a motion-planning benchmark (MotionBenchMaker) and write its report",
                       description=__doc__.split("\n\n")[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("suite", metavar="SUITE", help="the benchmark: mbm (MotionBenchMaker)")
    p.add_argument("--robot", default="panda", metavar="NAME", help="the robot (panda, the only one for now)")
    p.add_argument("--scenario", default=None, metavar="NAME[,NAME]",
                   help="only these scenarios (bookshelf_small, bookshelf_tall, bookshelf_thin, box, cage, "
                        "table_pick, table_under_pick)")
    p.add_argument("--limit", type=int, default=None, metavar="N",
                   help="only the first N problems of the selection (scenario order, then number)")
    p.add_argument("--workers", type=int, default=2, metavar="K", help="worker processes (default 2)")
    p.add_argument("--out", default="mbm-out", metavar="DIR", help="where the report goes (default ./mbm-out)")
    p.add_argument("--problems", default=None, metavar="PATH",
                   help="a local copy of the problems: problems.tar.bz2 or a directory laid out like it "
                        "(default: the user cache, fetched once by pip)")
    p.add_argument("--intermediate-goals", action=argparse.BooleanOptionalAction, default=None,
                   help="intermediate goals on (or off: the engine alone); default the robot's own (on for the Panda)")
    p.add_argument("--global-route", action="store_true",
                   help="a route planned in joint space and followed (beyond the paper; over intermediate goals), "
                        "the request's goal configuration one seed of its goal search: DIR/mbm_panda_route.json")
    p.add_argument("--planner", choices=("attractor", "ompl"), default="attractor",
                   help="attractor (the engine, default) or ompl: the open-loop baseline (the same route timed by "
                        "TOPP-RA at the rate limits and executed as it is): DIR/mbm_panda_ompl.json")
    p.add_argument("--moving-obstacle", type=float, default=None, metavar="SPEED",
                   help="add a sphere of radius 5 cm crossing each problem's route mid-movement at SPEED m/s "
                        "(docs/MBM.md § The moving sphere): the results file's name ends in _moving")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_benchmark)


def _bad(message: str) -> int:
    print(f"workbench benchmark: {message}", file=sys.stderr)
    return 2


def _source(path: Path, given: str | None) -> dict:
    from scenes.mbm import fetch

    return {"package": f"{fetch.PACKAGE} {fetch.VERSION} (sdist {fetch.SDIST_NAME}, SHA-256 {fetch.SDIST_SHA256})",
            "member": fetch.PROBLEMS_MEMBER, "expected_sha256": fetch.PROBLEMS_SHA256,
            "given": given, "sha256": fetch.sha256(path) if path.is_file() else None}


def _benchmark(args: argparse.Namespace) -> int:
    if args.suite not in SUITES:
        return _bad(f"unknown benchmark {args.suite!r} (known: {', '.join(SUITES)})")
    if args.robot not in ROBOTS:
        return _bad(f"MotionBenchMaker's problems are run on {', '.join(ROBOTS)} only, not {args.robot!r} "
                    f"(its problems for other robots are written for their own models)")
    if args.limit is not None and args.limit < 0:
        return _bad("--limit needs a number ≥ 0")
    if args.workers < 1:
        return _bad("--workers needs a number ≥ 1")
    speed = args.moving_obstacle
    if speed is not None and not (math.isfinite(speed) and speed > 0.0):
        return _bad(f"--moving-obstacle needs a positive speed in m/s, got {speed:g}")
    if args.planner == "ompl" and (args.global_route or args.intermediate_goals):
        return _bad("--planner ompl is the open-loop baseline: it takes no --global-route or --intermediate-goals")
    from scenes import mbm
    from scenes.codec import default_switches

    scenarios = [s.strip() for s in args.scenario.split(",") if s.strip()] if args.scenario else None
    try:
        path = mbm.problems_path(args.problems)
        ids = mbm.select(mbm.open_problems(path), scenarios, args.limit)
    except (mbm.FetchError, ValueError) as exc:
        return _bad(str(exc))
    goals = default_switches(args.robot).intermediate_goals if args.intermediate_goals is None \
        else args.intermediate_goals
    if args.planner == "ompl":
        goals = False
    from tqdm import tqdm

    from scenes.mbm import report
    from scenes.mbm.run import run_benchmark

    out = Path(args.out)
    how = ("the open-loop baseline (ompl)" if args.planner == "ompl" else
           f"intermediate goals {'on' if goals else 'off'}{', global route on' if args.global_route else ''}")
    print(f"benchmark mbm: {len(ids)} problems on the {args.robot}, {how}"
          f"{f', a sphere crossing at {speed:g} m/s' if speed is not None else ''}, "
          f"{args.workers} workers -> {out}", flush=True)
    t0 = time.perf_counter()
    try:
        with tqdm(total=len(ids), unit="problem", disable=args.no_progress, file=sys.stderr) as bar:
            results = run_benchmark(ids, path, intermediate_goals=goals, global_route=args.global_route,
                                    planner=args.planner, moving_obstacle_m_s=speed, workers=args.workers,
                                    progress=bar.update)
    except KeyboardInterrupt:
        print("benchmark mbm: interrupted", file=sys.stderr)
        return 130
    elapsed = time.perf_counter() - t0
    selection = {"scenarios": scenarios or "all", "limit": args.limit, "problems": len(ids)}
    source = _source(path, args.problems)
    if source["sha256"] not in (None, source["expected_sha256"]):
        print(f"benchmark mbm: note: {path} is not the benchmark's problems file (SHA-256 {source['sha256']}, "
              f"expected {source['expected_sha256']}); the results say so", file=sys.stderr)
    record = report.summarize(results, intermediate_goals=goals, source=source, selection=selection,
                              elapsed_s=elapsed, workers=args.workers, global_route=args.global_route,
                              planner=args.planner, moving_obstacle_m_s=speed)
    try:
        json_path, png_path = report.write_report(out, record)
    except OSError as exc:
        return _bad(f"cannot write the report into {out}: {exc}")
    print(report.headline(record))
    for name, row in record["by_scenario"].items():
        failures = ", ".join(f"{v} {k}" for k, v in row["failures"].items()) or "none"
        print(f"  {name:<17} {row['reached']:3d}/{row['cases']:<3d} failures: {failures}")
    for pid, reason in record["differences"]["excluded"].items():
        print(f"  excluded {pid}: {reason}")
    print(f"wall time {elapsed:.1f} s (load {os.getloadavg()[0]:.1f}); wrote {json_path} and {png_path}")
    return 0
