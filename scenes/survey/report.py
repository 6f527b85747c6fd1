"""The survey's report: the summary (survey.json), the headline, the figure (survey.png), and the
compact results record that README.md quotes (docs/results/survey.json)."""

from __future__ import annotations

import io
import json
import math
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

import numpy as np

import forcelets
from scenes import provenance
from scenes.codec import default_switches
from scenes.io import atomic_write
from scenes.survey.design import (
    DEFAULT_ROBOT,
    DT_S,
    DURATION_S,
    GRID,
    N_OBSTACLES,
    N_STARTS,
    N_TARGETS,
    PAPER,
    START_NAMES,
    TARGET_AXIS,
    case,
    case_record,
    starts_data,
    survey_design,
)
from scenes.survey.run import ERROR

ROBOT_TITLES = {"cora": "CoRA", "panda": "Franka Panda", "xarm7": "UFactory xArm7", "ur5": "UR5"}

__all__ = ["ROBOT_TITLES", "RATE_FIELDS", "RESULTS_FIELDS", "failure_lines", "headline", "outcome_counts", "rate_lines",
           "rates", "read_results", "results_record", "summarize", "write_figure", "write_report", "write_results"]

# a case's rate figures (forcelets/rates.py; scenes.survey.run.scene_result), where its robot has limits
RATE_FIELDS = ("velocity_ratio", "acceleration_ratio", "jerk_ratio", "chatter_steps")


def _rate(rows: list[dict]) -> dict:
    n = len(rows)
    ok = sum(r["outcome"] == "reached" for r in rows)
    return {"cases": n, "reached": ok, "success_rate": (ok / n) if n else None}


def rates(results: Sequence[dict]) -> dict:
    """The rate figures of the movements that reached their goal (``reached``: the outcome reached or
    over_limits): per quantity (velocity, acceleration of the 25 ms steps, jerk at 1 kHz) the median
    and the largest of each movement's largest ratio to its limit, and how many (and what share) are
    over it by more than the criteria's tolerance; the chatter steps per movement (median, mean,
    largest) and the share of movements without chatter. Cases without figures are left out."""
    rows = [r for r in results if r.get("reached") and r.get("chatter_steps") is not None]
    out: dict = {"movements": len(rows)}
    if not rows:
        return out
    top = 1.0 + forcelets.Criteria().rate_tolerance  # the survey's criteria
    for key in RATE_FIELDS[:3]:
        values = np.array([float(r[key]) for r in rows])
        over = int(np.count_nonzero(values > top))
        out[key] = {"median": round(float(np.median(values)), 4), "largest": round(float(values.max()), 4),
                    "over": over, "over_share": round(over / len(rows), 6)}
    chatter = np.array([int(r["chatter_steps"]) for r in rows])
    without = int(np.count_nonzero(chatter == 0))
    out["chatter_steps"] = {"median": float(np.median(chatter)), "mean": round(float(chatter.mean()), 3),
                            "largest": int(chatter.max()), "movements_without": without,
                            "without_share": round(without / len(rows), 6)}
    return out


def rate_lines(summary: dict) -> list[str]:
    """The summary's rate figures (:func:`rates`) in a few lines; none where it has none."""
    r = summary.get("rates") or {}
    if not r.get("movements"):
        return []
    lines = [f"  rate figures of the {r['movements']} movements that reached their goal (largest ratio to the limit):"]
    for key, name in zip(RATE_FIELDS, ("velocity", "acceleration", "jerk (1 kHz)")):
        q = r[key]
        lines.append(f"    {name:<13} median {q['median']:.2f}  largest {q['largest']:.2f}  "
                     f"over the limit {q['over']} ({percent(q['over_share'])}%)")
    c = r["chatter_steps"]
    lines.append(f"    chatter       {c['mean']:.1f} steps a movement (median {c['median']:g}, largest {c['largest']}); "
                 f"{c['movements_without']} without ({percent(c['without_share'])}%)")
    return lines


def robot_title(robot: str) -> str:
    return ROBOT_TITLES.get(robot, robot)


def summarize(results: Sequence[dict], *, elapsed_s: float | None = None, workers: int | None = None,
              scheduler: str = "", selection: dict | None = None, chunk_size: int | None = None,
              robot: str = DEFAULT_ROBOT, criteria: forcelets.Criteria | None = None) -> dict:
    """The survey's summary (survey.json): counts, rates by start, target and grid position, setup;
    ``criteria``: those the cases were judged by (None: the default ones, the survey's)."""
    outcomes = Counter(r["outcome"] for r in results)
    criteria = forcelets.Criteria() if criteria is None else criteria
    # over_limits listed where the rate limits are judged or it occurs (a record from before them unchanged)
    classes = [k for k in forcelets.OUTCOMES if k != "over_limits" or criteria.rate_limits or outcomes.get(k)]
    classes += [ERROR] if outcomes.get(ERROR) else []
    classes += sorted(k for k in outcomes if k not in classes)
    n = len(results)
    reached = outcomes.get("reached", 0)
    recs = [case_record(r["id"], robot) for r in results]
    d = survey_design(robot)
    by = lambda key, keys: {  # noqa: E731
        k: _rate([r for r, c in zip(results, recs) if key(c) == k]) for k in keys}
    sample_scene = case(recs[0]) if recs else case(0, robot)
    starts = starts_data(robot)
    title = "Systematic survey (Reimann, Iossifidis, Schöner, ICRA 2011, section III.A)"
    if robot != DEFAULT_ROBOT:
        title += f" on the {robot_title(robot)}, in the design scaled to its reach (k = {d.scale:.4f})"
    return {
        "title": title,
        "robot": robot,
        "cases": n,
        "reached": reached,
        "success_rate": reached / n if n else None,
        "outcomes": {k: outcomes.get(k, 0) for k in classes},
        "failures": {k: outcomes[k] for k in classes if k != "reached" and outcomes.get(k)},
        "start_in_collision": sum(bool(r.get("start_in_collision")) for r in results),
        "collision_links": dict(Counter(r["collision_link"] for r in results
                                        if r["outcome"] == "collision" and r["collision_link"]).most_common()),
        "errors": [{"id": r["id"], "error": r.get("error", "")} for r in results if r["outcome"] == ERROR][:20],
        "failures_by_start": {f"s{s}": dict(Counter(r["outcome"] for r, c in zip(results, recs)
                                                    if c.start == s and r["outcome"] != "reached"))
                              for s in range(N_STARTS)},
        "by_start": {f"s{s}": by(lambda c: c.start, [s])[s] | {"name": START_NAMES[s]} for s in range(N_STARTS)},
        "by_target": {f"t{t}": by(lambda c: c.target, [t])[t] | {"position_m": list(d.targets[t])}
                      for t in range(N_TARGETS)},
        "by_obstacle": {f"o{o}": by(lambda c: c.obstacle, [o])[o] | {"ijk": list(GRID[o])}
                        for o in range(N_OBSTACLES)},
        "paper": PAPER,
        "selection": selection or {"kind": "given"},
        "machine": provenance.machine(),
        "date": provenance.utc_now(),
        "git": provenance.git_commit(),
        "elapsed_s": None if elapsed_s is None else round(float(elapsed_s), 2),
        "workers": workers,
        "scheduler": scheduler or "local process pool",
        "chunk_size": chunk_size,
        "setup": {
            "forward_distance_m": starts.get("forward_distance_m", d.forward_distance_m),
            "starts_file": f"scenes/data/{d.starts_path.name}",
            **({} if robot == DEFAULT_ROBOT else {"design": starts["design"]}),
            "duration_s": DURATION_S,
            "dt_s": DT_S,
            "obstacle": {"shape": "cylinder", "axis": list(TARGET_AXIS), "radius_m": d.obstacle_radius_m,
                         "length_m": d.obstacle_length_m},
            "gains": sample_scene.gains().flat(),
            "switches": sample_scene.switches.as_dict(),
            "criteria": criteria.as_dict(),
        },
        "rates": rates(results),
        "case_fields": ["id", "outcome", "time_s", "reached", "clamp_events", "min_clearance_m",
                        "collision_link", "start_in_collision", *RATE_FIELDS],
        "case_results": [[r["id"], r["outcome"], r["time_s"], r["reached"], r["clamp_events"],
                          None if r["min_clearance_m"] is None else round(r["min_clearance_m"], 5),
                          r["collision_link"], r["start_in_collision"], *(r.get(k) for k in RATE_FIELDS)]
                         for r in results],
    }


def percent(rate: float, digits: int = 1) -> str:
    """A rate as a percentage with ``digits`` decimals, more where fewer would round a rate below 1 up
    to 100 (4534/4536 is "99.96", not "100.0")."""
    text = f"{100.0 * rate:.{digits}f}"
    while rate < 1.0 and float(text) >= 100.0 and digits < 6:
        digits += 1
        text = f"{100.0 * rate:.{digits}f}"
    return text


def headline(summary: dict) -> str:
    """E.g. ``4423/4536 reached with all constraints met (97.5%)`` (CoRA's), ``Franka Panda: 4400/4536
    reached with all constraints met (97.0%)`` (another robot's: named)."""
    n, ok = summary["cases"], summary["reached"]
    rate = f"{percent(ok / n)}%" if n else "n/a"
    robot = summary.get("robot", DEFAULT_ROBOT)
    named = "" if robot == DEFAULT_ROBOT else f"{robot_title(robot)}: "
    return f"{named}{ok}/{n} reached with all constraints met ({rate})"


def failure_lines(summary: dict) -> list[str]:
    lines = []
    for k, v in summary["failures"].items():
        extra = ""
        if k == "collision" and summary["start_in_collision"]:
            extra = f" ({summary['start_in_collision']} already at the start)"
        lines.append(f"  {k:<12} {v:5d}{extra}")
    return (lines or ["  (no failures)"]) + rate_lines(summary)


def write_figure(summary: dict, path: str | Path) -> Path:
    """The survey figure (PNG): success by grid position, by target, by start; failures by class.

    Drawn on a ``matplotlib.figure.Figure`` of its own: no pyplot, no change of the backend."""
    # imported here, not at the top: matplotlib takes a while to import, and most users of
    # scenes.survey (the workbench's case loader, the workers) never draw
    import matplotlib
    from matplotlib.figure import Figure

    path = Path(path)
    robot = summary.get("robot", DEFAULT_ROBOT)
    d = survey_design(robot)
    cmap = matplotlib.colormaps["RdYlGn"].with_extremes(bad="#dddddd")
    fig = Figure(figsize=(16, 12.5), layout="constrained")
    gs = fig.add_gridspec(3, 6, height_ratios=[1.0, 1.0, 0.9])

    def cell(ax, m, text, xt, yt, title):
        im = ax.imshow(np.ma.masked_invalid(m), cmap=cmap, vmin=0.0, vmax=1.0, aspect="auto")
        for (r, c), s in np.ndenumerate(text):
            ax.text(c, r, s, ha="center", va="center", fontsize=8)
        ax.set_xticks(range(len(xt)), xt)
        ax.set_yticks(range(len(yt)), yt)
        ax.set_title(title, fontsize=10)
        return im

    def label(rate: dict) -> tuple[float, str]:
        if not rate["cases"]:
            return math.nan, "–"
        return rate["success_rate"], f"{100 * rate['success_rate']:.0f}%\n{rate['reached']}/{rate['cases']}"

    im = None
    for col, k in enumerate((-1, 0, 1)):
        ax = fig.add_subplot(gs[0, 2 * col:2 * col + 2])
        m = np.full((3, 3), math.nan)
        text = np.full((3, 3), "", dtype=object)
        for o, (i, j, kk) in enumerate(GRID):
            if kk == k:
                m[1 - j, i + 1], text[1 - j, i + 1] = label(summary["by_obstacle"][f"o{o}"])
        im = cell(ax, m, text, ["i=−1\n(near start)", "i=0", "i=+1\n(near target)"], ["j=+1", "j=0", "j=−1"],
                  f"success by obstacle grid position, k = {k:+d} (along e3)" if k else
                  "success by obstacle grid position, k = 0 (along e3)")
    fig.colorbar(im, ax=fig.axes, shrink=0.6, label="success rate", location="right")

    ax = fig.add_subplot(gs[1, 0:4])
    rows = [(x, z) for x in d.target_x_m for z in d.target_z_m[::-1]]
    m = np.full((len(rows), len(d.target_y_m)), math.nan)
    text = np.full(m.shape, "", dtype=object)
    for t, (x, y, z) in enumerate(d.targets):
        m[rows.index((x, z)), d.target_y_m.index(y)], text[rows.index((x, z)), d.target_y_m.index(y)] = \
            label(summary["by_target"][f"t{t}"])
    digits = 1 if robot == DEFAULT_ROBOT else 3
    cell(ax, m, text, [f"y={y:+.{digits}f}" for y in d.target_y_m],
         [f"x={x:.{digits}f} z={z:.{digits}f}" for x, z in rows],
         "success by target (m; y > 0 is the robot's left)")

    ax = fig.add_subplot(gs[1, 4:6])
    names = [f"s{s}\n{START_NAMES[s]}" for s in range(N_STARTS)]
    vals = [summary["by_start"][f"s{s}"]["success_rate"] or 0.0 for s in range(N_STARTS)]
    bars = ax.bar(range(N_STARTS), vals, color="#4c9a5b")
    for b, s in zip(bars, range(N_STARTS)):
        r = summary["by_start"][f"s{s}"]
        ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 0.01, f"{r['reached']}/{r['cases']}",
                ha="center", va="bottom", fontsize=8)
    ax.set_xticks(range(N_STARTS), names, fontsize=8)
    ax.set_ylim(0, 1.12)
    ax.set_ylabel("success rate")
    ax.set_title("success by start", fontsize=10)

    ax = fig.add_subplot(gs[2, 0:3])
    classes = [k for k in summary["outcomes"] if k != "reached"]
    counts = [summary["outcomes"][k] for k in classes]
    bars = ax.bar(classes, counts, color="#c0504d")
    for b, v in zip(bars, counts):
        ax.text(b.get_x() + b.get_width() / 2, b.get_height(), str(v), ha="center", va="bottom", fontsize=9)
    ax.set_ylabel("cases")
    ax.set_title(f"failures by class ({summary['cases'] - summary['reached']} of {summary['cases']}; "
                 f"{summary['start_in_collision']} in collision at the start)", fontsize=10)

    links = summary["collision_links"]
    if links:
        ax.text(0.99, 0.97, "collisions by link:\n" + "\n".join(f"{k}: {v}" for k, v in links.items()),
                transform=ax.transAxes, ha="right", va="top", fontsize=8,
                bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.8})

    ax = fig.add_subplot(gs[2, 3:6])
    per_start = summary.get("failures_by_start", {})
    bottom = np.zeros(N_STARTS)
    colours = matplotlib.colormaps["tab10"]
    for n_class, k in enumerate(classes):
        vals = np.array([per_start.get(f"s{s}", {}).get(k, 0) for s in range(N_STARTS)], dtype=float)
        if vals.any():
            ax.bar(range(N_STARTS), vals, bottom=bottom, label=k, color=colours(n_class))
            bottom += vals
    ax.set_xticks(range(N_STARTS), names, fontsize=8)
    ax.set_ylabel("cases")
    if bottom.any():
        ax.legend(fontsize=8)
    ax.set_title("failures by start and class", fontsize=10)

    sel = summary.get("selection", {})
    sel_text = sel.get("kind", "")
    if sel_text == "sample":
        sel_text = f"random sample of {sel.get('n')} (seed {sel.get('seed')})"
    elif sel_text == "limit":
        sel_text = f"first {sel.get('n')} cases"
    paper = summary["paper"]
    if robot == DEFAULT_ROBOT:
        first = f"CoRA systematic survey: {headline(summary)}"
    else:
        first = f"{robot_title(robot)} systematic survey (CoRA's design × {d.scale:.3f}): {headline(summary)}"
    fig.suptitle(f"{first}  —  paper{'' if robot == DEFAULT_ROBOT else ' (CoRA)'}: {paper['reached']}/{paper['cases']} "
                 f"({100 * paper['success_rate']:.1f}%)\n"
                 f"{sel_text}; {summary['date']}; commit {summary['git'].get('commit', '')[:10]}"
                 f"{' (modified)' if summary['git'].get('dirty') else ''}; "
                 f"{summary['elapsed_s']} s on {summary['machine']['cpu_count']} CPUs", fontsize=12)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, buf.getvalue())
    return path


def write_report(out_dir: str | Path, summary: dict) -> tuple[Path, Path]:
    """Write ``survey.json`` and ``survey.png`` into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    json_path = out / "survey.json"
    atomic_write(json_path, (json.dumps(summary, indent=1, allow_nan=False) + "\n").encode())
    return json_path, write_figure(summary, out / "survey.png")


# ---------------------------------------------------------------------------- the results record

RESULTS_FIELDS = ("id", "outcome", "time_s", "clamp_events")  # a case of the results record


def results_record(summary: dict) -> dict:
    """The compact record of a survey run that README.md quotes (docs/results/survey.json): counts,
    rates by start, where and on what code it ran, and every case's outcome and time; where the
    summary's criteria judge the rate limits, also the rate figures (:func:`rates`, and per case
    :data:`RATE_FIELDS`), so that a record written with them off is the one from before them."""
    fields = summary["case_fields"]
    judged = bool(summary["setup"]["criteria"].get("rate_limits")) and "rates" in summary
    record_fields = RESULTS_FIELDS + (RATE_FIELDS if judged else ())
    keep = [fields.index(f) for f in record_fields]
    git = summary.get("git", {})
    robot = summary.get("robot", DEFAULT_ROBOT)
    switches = summary["setup"]["switches"]  # as Switches.as_dict: intermediate_goals only where on
    goals = switches.get("intermediate_goals", False)
    flag = "" if goals == default_switches(robot).intermediate_goals else \
        (" --intermediate-goals" if goals else " --no-intermediate-goals")
    flag += " --global-route" if switches.get("global_route", False) else ""  # named only where on
    return {
        "title": summary["title"],
        **({} if robot == DEFAULT_ROBOT else {"robot": robot, "scale": summary["setup"]["design"]["scale"]}),
        "regenerate": ("make results (runs `workbench survey --workers 2`, then `python -m scripts.readme results`)"
                       if robot == DEFAULT_ROBOT and "--global-route" not in flag else
                       f"make results (runs `workbench survey --robot {robot}{flag} --workers 2`, then "
                       f"`python -m scripts.readme results --survey ...`)"),
        "date": summary["date"],
        "git": {"commit": git.get("commit", ""), "dirty": git.get("dirty"), "modified": git.get("modified", [])},
        "machine": {k: summary["machine"].get(k) for k in ("cpu_count", "platform", "python", "numpy")},
        "workers": summary.get("workers"),
        "elapsed_s": summary.get("elapsed_s"),
        "selection": summary.get("selection"),
        "switches": switches,  # the cases' forcelet switches (a robot's defaults, or a flag's change)
        "cases": summary["cases"],
        "reached": summary["reached"],
        "success_rate": summary["success_rate"],
        "outcomes": summary["outcomes"],
        "start_in_collision": summary["start_in_collision"],
        "collision_links": summary["collision_links"],
        "by_start": summary["by_start"],
        **({"rates": summary["rates"]} if judged else {}),
        "paper": summary["paper"],
        "case_fields": list(record_fields),
        # the ratios to six digits; the rest as they are
        "case_results": [[row[k] if f not in RATE_FIELDS[:3] or row[k] is None else round(row[k], 6)
                          for f, k in zip(record_fields, keep)] for row in summary["case_results"]],
    }


def outcome_counts(record: dict) -> dict[str, int]:
    """Cases per outcome, counted from a record's (or a summary's) per-case list."""
    k = record["case_fields"].index("outcome")
    return dict(Counter(row[k] for row in record["case_results"]))


def write_results(summary_or_record: dict, path: str | Path) -> Path:
    """Write the results record (one case a line, so that a re-run's diff shows the cases that changed)."""
    record = summary_or_record if "regenerate" in summary_or_record else results_record(summary_or_record)
    return write_record(record, path)


def write_record(record: dict, path: str | Path) -> Path:
    """Write a record with a ``case_results`` list as JSON, one case a line (the survey's, MBM's)."""
    head = {k: v for k, v in record.items() if k != "case_results"}
    text = json.dumps(head, indent=1, allow_nan=False)[:-2]
    rows = ",\n".join("  " + json.dumps(row, allow_nan=False) for row in record["case_results"])
    text += f',\n "case_results": [\n{rows}\n ]\n}}\n'
    json.loads(text)  # the hand-joined text is JSON
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, text.encode())
    return path


def read_results(path: str | Path) -> dict:
    return json.loads(Path(path).read_text())
