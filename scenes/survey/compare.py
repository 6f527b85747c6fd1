"""Planners side by side on the same survey cases: the comparison record (comparison.json) and its
figure (comparison.png), as ``workbench survey --planner attractor,pink`` writes them.

Per planner: reached, failure classes, median movement time, tool path length and minimum exact
clearance (of the movements it reached), compute per step (the median over movements of the
movement's wall time over its steps, the referee and verdict included, so both planners pay the
same judge); success by start, target and obstacle
position; and the cases only one planner reached. The same figures on the even and on the odd case
indices (``halves``): the pink gain sets were chosen on the even half
(docs/MEASUREMENTS.md § pink-baseline-gains), so the odd half is the one never used for choosing.
"""

from __future__ import annotations

import io
import json
import statistics
from collections import Counter
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

import forcelets
from scenes import provenance
from scenes.io import atomic_write
from scenes.survey.design import DEFAULT_ROBOT, N_OBSTACLES, N_STARTS, N_TARGETS, case_record
from scenes.survey.run import ERROR

__all__ = ["compare", "comparison_lines", "write_comparison"]


def _median(values) -> float | None:
    values = [v for v in values if v is not None]
    return float(statistics.median(values)) if values else None


def planner_stats(results: Sequence[dict]) -> dict:
    """One planner's figures over its results (run.simulate_case records)."""
    outcomes = Counter(r["outcome"] for r in results)
    reached = [r for r in results if r["outcome"] == "reached"]
    steps = sum(int(r.get("steps", 0)) for r in results)
    per_step = [1e6 * r["sim_s"] / r["steps"] for r in results if r.get("steps") and r.get("sim_s") is not None]
    classes = [c for c in (*forcelets.OUTCOMES, ERROR) if outcomes.get(c)] + sorted(
        k for k in outcomes if k not in forcelets.OUTCOMES and k != ERROR)
    n = len(results)
    return {
        "cases": n,
        "reached": len(reached),
        "success_rate": len(reached) / n if n else None,
        "failures": {k: outcomes[k] for k in classes if k != "reached"},
        "median_time_s": _median(r["time_s"] for r in reached),
        "median_path_m": _median(r.get("path_m") for r in reached),
        "median_min_clearance_m": _median(r.get("min_clearance_m") for r in reached),
        "median_peak_speed_m_s": _median(r.get("peak_speed_m_s") for r in reached),
        "steps": steps,
        "us_per_step": _median(per_step),  # the median over movements (a worker's first one pays its imports)
    }


def compare(results_by_planner: Mapping[str, Sequence[dict]], *, robot: str = DEFAULT_ROBOT,
            gains_by_planner: Mapping[str, dict] | None = None, selection: dict | None = None) -> dict:
    """The comparison record of planners run on the same cases (each list in the same case order)."""
    names = list(results_by_planner)
    if len(names) < 2:
        raise ValueError(f"a comparison needs at least two planners, got {names}")
    ids = [r["id"] for r in results_by_planner[names[0]]]
    for name in names[1:]:
        if [r["id"] for r in results_by_planner[name]] != ids:
            raise ValueError(f"planner {name!r} ran other cases than {names[0]!r}")
    recs = [case_record(i, robot) for i in ids]
    reached = {name: [r["outcome"] == "reached" for r in results_by_planner[name]] for name in names}

    def rates(key, keys, prefix):
        out = {}
        for k in keys:
            rows = [j for j, c in enumerate(recs) if key(c) == k]
            out[f"{prefix}{k}"] = {name: (sum(reached[name][j] for j in rows) / len(rows) if rows else None)
                                   for name in names} | {"cases": len(rows)}
        return out

    only = {name: [ids[j] for j in range(len(ids))
                   if reached[name][j] and not any(reached[o][j] for o in names if o != name)] for name in names}
    return {
        "title": "Planners side by side on the systematic survey",
        "robot": robot,
        "planners": names,
        "gains": dict(gains_by_planner or {}),
        "cases": len(ids),
        "selection": selection or {"kind": "given"},
        "stats": {name: planner_stats(results_by_planner[name]) for name in names},
        "halves": {half: {name: planner_stats([r for r, c in zip(results_by_planner[name], recs)
                                                if c.index % 2 == parity]) for name in names}
                   for half, parity in (("even", 0), ("odd", 1))},
        "reached_by_all": sum(all(reached[n][j] for n in names) for j in range(len(ids))),
        "reached_by_none": sum(not any(reached[n][j] for n in names) for j in range(len(ids))),
        "only_reached_by": only,
        "by_start": rates(lambda c: c.start, range(N_STARTS), "s"),
        "by_target": rates(lambda c: c.target, range(N_TARGETS), "t"),
        "by_obstacle": rates(lambda c: c.obstacle, range(N_OBSTACLES), "o"),
        "case_fields": ["id", *[f"{name}_outcome" for name in names], *[f"{name}_time_s" for name in names]],
        "case_results": [[ids[j], *[results_by_planner[n][j]["outcome"] for n in names],
                          *[results_by_planner[n][j]["time_s"] for n in names]] for j in range(len(ids))],
        "machine": provenance.machine(),
        "date": provenance.utc_now(),
        "git": provenance.git_commit(),
    }


def _fmt(value, spec: str, unit: str = "") -> str:
    return "n/a" if value is None else f"{value:{spec}}{unit}"


def comparison_lines(comparison: dict) -> list[str]:
    """The comparison as printed lines: one per planner, then the cases only one reached."""
    lines = []
    for name in comparison["planners"]:
        s = comparison["stats"][name]
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "none"
        lines.append(f"  {name:<10} {s['reached']}/{s['cases']} reached ({_fmt(100 * s['success_rate'], '.1f', '%')}); "
                     f"failures: {fails}; median time {_fmt(s['median_time_s'], '.2f', ' s')}, path "
                     f"{_fmt(s['median_path_m'], '.3f', ' m')}, min clearance {_fmt(s['median_min_clearance_m'], '.3f', ' m')}; "
                     f"{_fmt(s['us_per_step'], '.0f', ' us')} per step")
    for name, only in comparison["only_reached_by"].items():
        lines.append(f"  only {name} reached: {len(only)}" + (f" ({', '.join(only[:5])}{', ...' if len(only) > 5 else ''})"
                                                            if only else ""))
    return lines


def write_comparison(out_dir: str | Path, comparison: dict) -> tuple[Path, Path]:
    """Write DIR/comparison.json and DIR/comparison.png (atomically); returns both paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    json_path = out / "comparison.json"
    atomic_write(json_path, (json.dumps(comparison, indent=1) + "\n").encode())
    png_path = write_comparison_figure(comparison, out / "comparison.png")
    return json_path, png_path


def write_comparison_figure(comparison: dict, path: str | Path) -> Path:
    """Side by side: success by start, by target, by obstacle position; failure classes; the medians
    and compute per step; the cases only one planner reached."""
    from matplotlib.figure import Figure

    names = comparison["planners"]
    fig = Figure(figsize=(15, 8.5), layout="constrained")
    axes = fig.subplots(2, 3)
    width = 0.8 / len(names)
    for ax, key, title in ((axes[0, 0], "by_start", "success by start"), (axes[0, 1], "by_target", "success by target"),
                           (axes[0, 2], "by_obstacle", "success by obstacle position")):
        groups = comparison[key]
        labels = list(groups)
        x = np.arange(len(labels))
        for k, name in enumerate(names):
            values = [np.nan if groups[g][name] is None else 100.0 * groups[g][name] for g in labels]
            ax.bar(x + (k - (len(names) - 1) / 2) * width, values, width, label=name)
        ax.set_xticks(x, labels, rotation=90 if len(labels) > 8 else 0, fontsize=7 if len(labels) > 8 else 9)
        ax.set_ylim(0, 105)
        ax.set_ylabel("reached (%)")
        ax.set_title(title)
        ax.legend(fontsize=8, loc="lower right")
    ax = axes[1, 0]
    classes = sorted({k for n in names for k in comparison["stats"][n]["failures"]})
    x = np.arange(len(classes))
    for k, name in enumerate(names):
        ax.bar(x + (k - (len(names) - 1) / 2) * width, [comparison["stats"][name]["failures"].get(c, 0) for c in classes],
               width, label=name)
    ax.set_xticks(x, classes)
    ax.set_ylabel("movements")
    ax.set_title("failures by class")
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    metrics = (("median_time_s", "time (s)"), ("median_path_m", "path (m)"),
               ("median_min_clearance_m", "min clearance (m)"))
    x = np.arange(len(metrics))
    for k, name in enumerate(names):
        s = comparison["stats"][name]
        ax.bar(x + (k - (len(names) - 1) / 2) * width, [np.nan if s[m] is None else s[m] for m, _ in metrics],
               width, label=name)
    ax.set_xticks(x, [label for _, label in metrics])
    if any((comparison["stats"][n][m] or 0) > 0 for n in names for m, _ in metrics):
        ax.set_yscale("log")
    ax.set_title("medians of the reached movements")
    ax.legend(fontsize=8)
    ax = axes[1, 2]
    ax.axis("off")
    text = [f"{comparison['cases']} cases, {comparison['robot']}", ""]
    for name in names:
        s = comparison["stats"][name]
        text.append(f"{name}: {s['reached']}/{s['cases']} reached, {_fmt(s['us_per_step'], '.0f', ' µs')} per step")
        gains = comparison["gains"].get(name)
        if gains and name != "attractor":
            text.append("   " + ", ".join(f"{k} {v}" for k, v in gains.items()))
    text.append("")
    text.append(f"reached by all: {comparison['reached_by_all']}, by none: {comparison['reached_by_none']}")
    for name, only in comparison["only_reached_by"].items():
        text.append(f"only {name}: {len(only)}")
    ax.text(0, 1, "\n".join(text), va="top", ha="left", fontsize=9, family="monospace", wrap=True)
    fig.suptitle(comparison["title"])
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    atomic_write(Path(path), buf.getvalue())
    return Path(path)
