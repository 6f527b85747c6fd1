"""Cost of intermediate goals (forcelets/planning/detour.py): the survey with ``--intermediate-goals``.

- ``survey_goals_s``: wall time of ``workbench survey --workers 2 --intermediate-goals`` (the
  planner on for every movement), with its headline (``survey_goals_reached``).
- ``planner_median_ms``, ``planner_p95_ms``: the planner's compute per survey movement (every
  rollout it made, the direct one included), from the survey's ``planner.json``.

    .venv/bin/python benchmarks/bench_goals.py [--limit N]
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run(limit: int | None = None) -> dict:
    exe = Path(sys.executable).parent / "workbench"
    with tempfile.TemporaryDirectory() as out:
        cmd = [str(exe), "survey", "--workers", "2", "--intermediate-goals", "--no-progress", "--out", out]
        if limit:
            cmd += ["--limit", str(limit)]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        elapsed = time.perf_counter() - t0
        if proc.returncode != 0:
            return {"survey_goals_error": f"workbench survey --intermediate-goals exited {proc.returncode}"}
        survey = json.loads((Path(out) / "survey.json").read_text())
        planner = json.loads((Path(out) / "planner.json").read_text())
    return {"survey_goals_s": elapsed, "survey_goals_reached": survey.get("reached"),
            "survey_goals_success_rate": survey.get("success_rate"),
            "planner_median_ms": planner["median_ms"], "planner_p95_ms": planner["p95_ms"]}


if __name__ == "__main__":
    limit = int(sys.argv[sys.argv.index("--limit") + 1]) if "--limit" in sys.argv else None
    for key, value in run(limit).items():
        print(f"{key:28s} {value}")
