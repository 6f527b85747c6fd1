"""Compute per movement with the global route (issue 29's bar: median ≤ 0.5 s on the project's 2-core VM).

- ``mbm_route_compute_ms``: the median over a fixed sample of MotionBenchMaker problems of one movement's
  compute, planning included (the goal search, RRTConnect, the simplifier, the followed movement and its
  verdict): ``sim_s`` of :func:`scenes.mbm.run.simulate_problem`, ``--global-route``, as the results file
  records it; ``mbm_route_compute_p90_ms`` its 90th percentile, ``mbm_route_reached`` how many of the sample
  reached, ``mbm_route_sample`` which problems.
- The sample: problems 0005, 0015, ..., 0095 of each scenario (70) from the cached problems file (the user
  cache of scenes/mbm/fetch.py, or ``--problems``); where it is absent, the ten fixture problems of
  tests/fixtures/mbm/ (nothing is downloaded). One process, one movement at a time, after one movement that
  compiles (not counted).

    .venv/bin/python -m benchmarks.bench_mbm_route [--problems PATH]
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from benchmarks import ROOT, p90

FIXTURES = ROOT / "tests" / "fixtures" / "mbm" / "problems"
NUMBERS = tuple(range(5, 100, 10))  # 0005, 0015, ..., 0095 of each scenario


def source(problems: str | Path | None = None) -> tuple[Path, bool]:
    """The problems to sample, and whether they are the full set (False: the fixtures)."""
    from scenes.mbm.fetch import PROBLEMS_FILE, cache_dir

    if problems is not None:
        return Path(problems), True
    cached = cache_dir() / PROBLEMS_FILE
    return (cached, True) if cached.is_file() else (FIXTURES, False)


def sample(path: Path, full: bool) -> list[str]:
    from scenes.mbm import open_problems
    from scenes.mbm.problems import SCENARIOS, problem_id

    held = open_problems(path).files
    if not full:
        return sorted(held)
    ids = [problem_id(s, n) for s in SCENARIOS for n in NUMBERS]
    return [i for i in ids if i in held]


def run(problems: str | Path | None = None) -> dict:
    from scenes.mbm.run import simulate_problem

    path, full = source(problems)
    ids = sample(path, full)
    simulate_problem(ids[0], path, False, True)  # compiles (numba), loads the robot
    rows = [simulate_problem(pid, path, False, True) for pid in ids]
    compute_ms = [1000.0 * r["sim_s"] for r in rows if r.get("sim_s") is not None]
    return {"mbm_route_compute_ms": statistics.median(compute_ms), "mbm_route_compute_p90_ms": p90(compute_ms),
            "mbm_route_reached": sum(r["outcome"] == "reached" for r in rows),
            "mbm_route_sample": f"{len(rows)} problems ({'0005, 0015, ..., 0095 of each scenario' if full else 'the fixtures'})"}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="python -m benchmarks.bench_mbm_route", description=__doc__.split("\n\n")[0])
    parser.add_argument("--problems", default=None, help="MBM's problems (a tar.bz2 or a directory like it)")
    for key, value in run(parser.parse_args().problems).items():
        print(f"{key:28s} {value}")
