"""The MotionBenchMaker benchmark's report: the results record (mbm_panda.json, mbm_panda_goals.json,
mbm_panda_route.json with the global route: docs/results/), its figures per scenario, the figure, and README.md's table (docs/MBM.md § Report).

Every figure of the record is computed from its per-problem list (:func:`scenario_table`), so a
record built by hand, or a stored one, sums up the same way.
"""

from __future__ import annotations

import io
import statistics
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import forcelets
from scenes import provenance
from scenes.io import atomic_write
from scenes.mbm.problems import DURATION_S, ROBOT, SCENARIOS
from scenes.mbm.treatment import EXCLUDED, ON_LIMIT_RAD
from scenes.survey.report import read_results, write_record
from scenes.survey.run import ERROR

__all__ = ["CASE_FIELDS", "RESULTS_NAMES", "RUNS", "headline", "read_results", "readme_block", "results_name", "scenario_table", "summarize",
           "write_figure", "write_report", "write_results"]

CASE_FIELDS = ("id", "outcome", "time_s", "final_distance_m", "min_clearance_m", "collision_link", "clamp_events",
               "steps", "sim_s", "planner_ms", "goals", "start_on_limit", "goal_on_limit", "goal_beyond_limit", "goal_in_contact",
               "reason", "route", "route_ms")


def results_name(intermediate_goals: bool, global_route: bool = False) -> str:
    """The results file's name: ``mbm_panda_route.json`` with the global route (over intermediate
    goals), else ``mbm_panda_goals.json`` with intermediate goals, else ``mbm_panda.json``."""
    return f"mbm_{ROBOT}{'_route' if global_route else '_goals' if intermediate_goals else ''}.json"


def _row(r: dict) -> list:
    clearance, distance = r.get("min_clearance_m"), r.get("final_distance_m")
    values = {**r, "min_clearance_m": None if clearance is None else round(float(clearance), 5),
              "final_distance_m": None if distance is None else round(float(distance), 5),
              "sim_s": r.get("sim_s"), "planner_ms": r.get("planner_ms"), "goals": r.get("goals"),
              "route": r.get("route"), "route_ms": r.get("route_ms"),
              "reason": r.get("reason") or r.get("error") or ""}
    return [values.get(k) for k in CASE_FIELDS]


def _median(values: list[float]) -> float | None:
    return round(statistics.median(values), 4) if values else None


def _stats(rows: list[dict]) -> dict:
    run = [r for r in rows if r["outcome"] != EXCLUDED]
    reached = [r for r in run if r["outcome"] == "reached"]
    failures = Counter(r["outcome"] for r in run if r["outcome"] != "reached")
    classes = [k for k in (*forcelets.OUTCOMES, ERROR) if failures.get(k)] + sorted(
        k for k in failures if k not in forcelets.OUTCOMES and k != ERROR)
    return {"problems": len(rows), "excluded": len(rows) - len(run), "cases": len(run), "reached": len(reached),
            "success_rate": len(reached) / len(run) if run else None,
            "failures": {k: failures[k] for k in classes},
            "collision_links": dict(Counter(r["collision_link"] for r in run
                                            if r["outcome"] == "collision" and r["collision_link"]).most_common()),
            "median_time_s": _median([r["time_s"] for r in reached]),
            "median_compute_s": _median([r["sim_s"] for r in run if r.get("sim_s") is not None])}


def scenario_table(record: dict) -> dict:
    """From a record's per-problem list: every scenario's problems, excluded, cases (run), reached,
    success rate, failure classes, collision links, median movement time (of the reached; s) and median
    compute per movement (s, the planner's rollouts included); ``"all"`` the same over every problem."""
    fields = record["case_fields"]
    rows = [dict(zip(fields, row)) for row in record["case_results"]]
    table = {s: _stats([r for r in rows if r["id"].split("/")[0] == s]) for s in SCENARIOS
             if any(r["id"].split("/")[0] == s for r in rows)}
    return {**table, "all": _stats(rows)}


def _differences(rows: list[dict]) -> dict:
    """What our Panda reads differently, counted and (where few) named (docs/MBM.md § Treatment)."""
    start_on = [r["id"] for r in rows if r["start_on_limit"]]
    goal_on = [r["id"] for r in rows if r["goal_on_limit"]]
    return {"on_limit_rad": ON_LIMIT_RAD,
            "start_or_goal_on_limit": len(set(start_on) | set(goal_on)), "start_on_limit": len(start_on),
            "goal_on_limit": len(goal_on),
            "goal_beyond_limit": [r["id"] for r in rows if r["goal_beyond_limit"]],
            "goal_in_contact": [r["id"] for r in rows if r["goal_in_contact"]],
            "excluded": {r["id"]: r["reason"] for r in rows if r["outcome"] == EXCLUDED}}


def summarize(results: Sequence[dict], *, intermediate_goals: bool, source: dict, selection: dict,
              elapsed_s: float | None = None, workers: int | None = None, global_route: bool = False) -> dict:
    """The results record of one run of the benchmark (one case a line when written); with
    ``global_route`` its switches say so and its name is :func:`results_name`'s for the route."""
    how = " with the global route" if global_route else " with intermediate goals" if intermediate_goals else " alone"
    flags = "--global-route" if global_route else f"--{'' if intermediate_goals else 'no-'}intermediate-goals"
    switches = {"intermediate_goals": bool(intermediate_goals), **({"global_route": True} if global_route else {})}
    record = {"title": "MotionBenchMaker's Panda problems (Chamzas et al., RA-L 2022), by the engine" + how,
              "robot": ROBOT,
              "regenerate": (f"workbench benchmark mbm --robot {ROBOT} {flags} --workers 2 --out DIR, then "
                             f"copy DIR/{results_name(intermediate_goals, global_route)} to docs/results/"),
              "source": source, "date": provenance.utc_now(), "git": provenance.git_commit(),
              "machine": provenance.machine(), "workers": workers,
              "elapsed_s": None if elapsed_s is None else round(float(elapsed_s), 2), "selection": selection,
              "switches": switches,
              "duration_s": DURATION_S, "criteria": forcelets.Criteria().as_dict(),
              "case_fields": list(CASE_FIELDS), "case_results": [_row(r) for r in results]}
    rows = [dict(zip(CASE_FIELDS, row)) for row in record["case_results"]]
    table = scenario_table(record)
    everything = table.pop("all")
    head = {k: everything[k] for k in ("problems", "excluded", "cases", "reached", "success_rate", "failures")}
    case_results = record.pop("case_results")
    return {**record, **head, "by_scenario": table, "differences": _differences(rows),
            "errors": [{"id": r["id"], "error": r["reason"]} for r in rows if r["outcome"] == ERROR][:20],
            "case_results": case_results}


def headline(record: dict) -> str:
    rate = "n/a" if record["success_rate"] is None else f"{100 * record['success_rate']:.1f}%"
    failures = ", ".join(f"{v} {k}" for k, v in record["failures"].items()) or "no failures"
    return (f"{record['reached']}/{record['cases']} reached ({rate}); {failures}; "
            f"{record['excluded']} excluded")


def write_results(record: dict, path: str | Path) -> Path:
    """The record, one problem a line (a re-run's diff shows the problems that changed)."""
    return write_record(record, path)


def write_figure(record: dict, path: str | Path) -> Path:
    """Outcomes by scenario (stacked), the median compute per movement, the collisions by link."""
    import matplotlib
    from matplotlib.figure import Figure

    table = record["by_scenario"]
    names = list(table)
    fig = Figure(figsize=(14, 8), layout="constrained")
    gs = fig.add_gridspec(2, 2, height_ratios=[1.3, 1.0])
    ax = fig.add_subplot(gs[0, :])
    classes = ["reached", *[k for k in (*forcelets.OUTCOMES, ERROR, EXCLUDED) if k != "reached"]]
    colours = {"reached": "#4c9a5b", "collision": "#ff7f0e", "joint_limit": "#9467bd", "timeout": "#d62728",
               "stuck": "#8c564b", "cycle": "#e377c2", "diverged": "#17becf", EXCLUDED: "#bbbbbb", ERROR: "#000000"}
    tab = matplotlib.colormaps["tab10"]
    bottom = [0] * len(names)
    for n, k in enumerate(classes):
        vals = [table[s]["reached"] if k == "reached" else table[s]["excluded"] if k == EXCLUDED
                else table[s]["failures"].get(k, 0) for s in names]
        if any(vals):
            ax.bar(names, vals, bottom=bottom, label=k, color=colours.get(k, tab(n)))
            bottom = [b + v for b, v in zip(bottom, vals)]
    for i, s in enumerate(names):
        ax.text(i, bottom[i], f"{table[s]['reached']}/{table[s]['cases']}", ha="center", va="bottom", fontsize=9)
    ax.set_ylabel("problems")
    ax.set_ylim(0, 1.12 * max(bottom + [1]))
    if any(bottom):
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.set_title("outcome by scenario (reached/run)", fontsize=10)
    ax = fig.add_subplot(gs[1, 0])
    ax.bar(names, [table[s]["median_compute_s"] or 0.0 for s in names], color="#5b7fb5")
    ax.set_ylabel("s")
    ax.set_title("median compute per movement (the planner's rollouts included)", fontsize=10)
    ax.tick_params(axis="x", labelsize=8, rotation=20)
    ax = fig.add_subplot(gs[1, 1])
    links = Counter()
    for s in names:
        links.update(table[s]["collision_links"])
    if links:
        keys = [k for k, _ in links.most_common()]
        ax.barh(keys, [links[k] for k in keys], color="#c0504d")
        ax.invert_yaxis()
    ax.set_title("collisions by link", fontsize=10)
    fig.suptitle(f"{record['title']}\n{headline(record)}\n{record['date']}; commit "
                 f"{record['git'].get('commit', '')[:10]}{' (modified)' if record['git'].get('dirty') else ''}; "
                 f"{record['elapsed_s']} s on {record['workers']} workers", fontsize=11)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, buf.getvalue())
    return path


def write_report(out_dir: str | Path, record: dict) -> tuple[Path, Path]:
    """``mbm_panda[_goals|_route].json`` and ``.png`` into ``out_dir``."""
    name = results_name(record["switches"]["intermediate_goals"], record["switches"].get("global_route", False))
    json_path = write_results(record, Path(out_dir) / name)
    return json_path, write_figure(record, json_path.with_suffix(".png"))


def _pct(rate: float | None) -> str:
    return "n/a" if rate is None else f"{100 * rate:.1f} %"


def _failures(failures: dict) -> str:
    return ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in sorted(failures.items(), key=lambda kv: -kv[1])) or "none"


RUNS = (("engine", "engine alone"), ("goals", "with intermediate goals"), ("route", "with the global route"))
RESULTS_NAMES = {"engine": results_name(False), "goals": results_name(True), "route": results_name(False, True)}


def readme_block(records: dict) -> str:
    """README.md's table: per scenario, the engine alone, with intermediate goals and with the global
    route (``records``: ``{"engine": record, "goals": record, "route": record}``, any None or missing
    where not measured)."""
    runs = [(key, title, records.get(key)) for key, title in RUNS]
    lines = ["| scenario | " + " | ".join(f"{t}: reached | failures | median time, compute" for _, t, _ in runs)
             + " |", "|---|" + "---|---|---|" * len(runs)]
    tables = {key: None if rec is None else scenario_table(rec) for key, _, rec in runs}
    for s in (*SCENARIOS, "all"):
        cells = []
        for key, _, _ in runs:
            row = (tables[key] or {}).get(s)
            if row is None:
                cells.append("not measured | |")
                continue
            time_s = "–" if row.get("median_time_s") is None else f"{row['median_time_s']:.1f} s"
            compute = "–" if row.get("median_compute_s") is None else f"{row['median_compute_s']:.2f} s"
            cells.append(f"**{row['reached']}/{row['cases']}** ({_pct(row['success_rate'])}) | "
                         f"{_failures(row['failures'])} | {time_s}, {compute}")
        lines.append(f"| {s} | " + " | ".join(cells) + " |")
    notes = [f"{title}: `docs/results/{RESULTS_NAMES[key]}`, {rec['date'][:10]}, commit "
             f"{rec['git'].get('commit', '')[:10]}, {rec['elapsed_s']} s on {rec['workers']} workers, "
             f"{rec['excluded']} excluded" for key, title, rec in runs if rec is not None]
    return "\n".join(lines) + "\n\nMeasured by `workbench benchmark mbm --robot panda` (docs/MBM.md): " + \
        ("; ".join(notes) or "not yet") + ".\n"
