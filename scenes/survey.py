"""The systematic survey of the paper (section III.A): 6 starts × 28 targets × 27 obstacles = 4536 movements.

Cases and their ids (design/SURVEY.md; the numbering is fixed here and kept):

- start ``s`` (0..5): the tool point at (x0, y, z) with x0 = :data:`FORWARD_DISTANCE_M`,
  y = START_Y_M[s // 2] ∈ (−0.4 right, 0.0 front, +0.4 left) and z = START_Z_M[s % 2] ∈
  (0.15, 0.35); its joint angles are data, ``scenes/data/survey_starts.yaml`` (how they were
  found: :mod:`scenes.survey_starts`, ``python -m scenes.survey --regenerate-starts``).
- target ``t`` (0..27): t = 14 ix + 2 iy + iz for x = (0.6, 0.7)[ix], y = (−0.6, −0.4, …, 0.6)[iy],
  z = (0.2, 0.4)[iz]; object axis vertical.
- obstacle ``o`` (0..26): o = 9 (i + 1) + 3 (j + 1) + (k + 1), i, j, k ∈ {−1, 0, 1}, centre
  c = (p0 + g)/2 + (L/2)(i e1 + j e2 + k e3), L = |g − p0|/6, e1 = unit(g − p0), e3 = ẑ made
  orthogonal to e1 (Gram–Schmidt), e2 = e3 × e1; o = 13 is the midpoint. A vertical cylinder,
  diameter 0.08 m, length 0.30 m.
- id ``"s{s}-t{t}-o{o}"`` (e.g. ``"s2-t17-o13"``), index (28 s + t) · 27 + o ∈ 0..4535.

>>> from scenes import survey
>>> rec = survey.case_record("s2-t17-o13")           # lightweight: ids, positions
>>> scene = survey.case("s2-t17-o13")                # a scenes.Scene (defaults, 60 s, dt 0.025)
>>> results = survey.run_survey(survey.select(sample=50, seed=1))   # doctest: +SKIP

:func:`run_survey` maps :func:`simulate_chunk` over any ``concurrent.futures.Executor`` (a local
process pool by default, or ``distributed.Client(address).get_executor()``), chunks of case ids
per task. Success is the engine's verdict "reached" (within the time limit, no collision by the
exact referee, the clamp never acted, nothing non-finite). A start already in collision is
reported as "collision" with ``start_in_collision`` true and counts in the denominator.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from functools import cache, lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml

import forcelets
import robots

__all__ = ["N_CASES", "SurveyCase", "case", "case_id", "case_record", "cases", "headline", "obstacle_centres",
           "parse_id", "run_survey", "select", "simulate_case", "simulate_chunk", "start_configurations",
           "summarize", "write_figure", "write_report"]

FORWARD_DISTANCE_M = 0.30  # why: scenes/survey_starts.py and the starts file
START_Y_M = (-0.4, 0.0, 0.4)
START_Z_M = (0.15, 0.35)
START_NAMES = ("right-low", "right-high", "front-low", "front-high", "left-low", "left-high")
TARGET_X_M = (0.6, 0.7)
TARGET_Y_M = (-0.6, -0.4, -0.2, 0.0, 0.2, 0.4, 0.6)
TARGET_Z_M = (0.2, 0.4)
TARGETS = tuple((x, y, z) for x in TARGET_X_M for y in TARGET_Y_M for z in TARGET_Z_M)
TARGET_AXIS = (0.0, 0.0, 1.0)
GRID = tuple((i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1))
OBSTACLE_RADIUS_M = 0.04
OBSTACLE_LENGTH_M = 0.30
DURATION_S = 60.0
DT_S = 0.025
N_STARTS, N_TARGETS, N_OBSTACLES = 6, len(TARGETS), len(GRID)
N_CASES = N_STARTS * N_TARGETS * N_OBSTACLES
STARTS_PATH = Path(__file__).resolve().parent / "data" / "survey_starts.yaml"
CHUNK_SIZE = 50
PAPER = {"reached": 4423, "cases": 4536, "success_rate": 0.975}
ERROR = "error"  # a case whose simulation raised (a bug, not a verdict); counts as a failure

_ID = re.compile(r"^s(\d)-t(\d{1,2})-o(\d{1,2})$")


class SurveyCase(NamedTuple):
    """One movement of the survey, without the robot: what :func:`case` turns into a Scene."""

    id: str
    index: int
    start: int  # s
    target: int  # t
    obstacle: int  # o
    ijk: tuple[int, int, int]  # the obstacle's grid position
    start_position: tuple[float, float, float]  # m, the tool point at the start
    target_position: tuple[float, float, float]  # m
    obstacle_center: tuple[float, float, float]  # m


# ---------------------------------------------------------------------------- geometry


def start_position(s: int, forward_distance_m: float = FORWARD_DISTANCE_M) -> np.ndarray:
    """The tool point of start ``s`` (m, world)."""
    return np.array([forward_distance_m, START_Y_M[s // 2], START_Z_M[s % 2]])


def grid_frame(p0, g) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(e1, e2, e3, L) of the obstacle grid of the pair (p0, g)."""
    p0, g = np.asarray(p0, dtype=float), np.asarray(g, dtype=float)
    d = g - p0
    dist = float(np.linalg.norm(d))
    e1 = d / dist
    z = np.array([0.0, 0.0, 1.0])
    e3 = z - (z @ e1) * e1
    e3 /= np.linalg.norm(e3)
    e2 = np.cross(e3, e1)
    return e1, e2, e3, dist / 6.0


def obstacle_centres(p0, g) -> np.ndarray:
    """The 27 obstacle centres (27, 3) of the pair (p0, g), in obstacle-number order."""
    p0, g = np.asarray(p0, dtype=float), np.asarray(g, dtype=float)
    e1, e2, e3, L = grid_frame(p0, g)
    mid = 0.5 * (p0 + g)
    return np.array([mid + 0.5 * L * (i * e1 + j * e2 + k * e3) for i, j, k in GRID])


def obstacle(center) -> robots.Cylinder:
    return robots.Cylinder(center, TARGET_AXIS, OBSTACLE_RADIUS_M, OBSTACLE_LENGTH_M)


# ---------------------------------------------------------------------------- ids and cases


def case_id(s: int, t: int, o: int) -> str:
    return f"s{s}-t{t}-o{o}"


def parse_id(key: str | int) -> tuple[int, int, int]:
    """(s, t, o) of a case id ("s2-t17-o13") or index (0..4535)."""
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        index = int(key)
        if not 0 <= index < N_CASES:
            raise ValueError(f"survey case index must be in 0..{N_CASES - 1}, got {index}")
        return index // (N_TARGETS * N_OBSTACLES), (index // N_OBSTACLES) % N_TARGETS, index % N_OBSTACLES
    m = _ID.match(str(key))
    if m is None:
        raise ValueError(f"not a survey case id: {key!r} (expected e.g. 's2-t17-o13')")
    s, t, o = (int(v) for v in m.groups())
    if not (s < N_STARTS and t < N_TARGETS and o < N_OBSTACLES) or str(key) != case_id(s, t, o):
        raise ValueError(f"not a survey case id: {key!r} (s 0..5, t 0..27, o 0..26, no leading zeros)")
    return s, t, o


@cache
def _centres(s: int, t: int) -> np.ndarray:
    return obstacle_centres(start_position(s), TARGETS[t])


def case_record(key: str | int) -> SurveyCase:
    """The lightweight record of a case, by id or index."""
    s, t, o = parse_id(key)
    c = _centres(s, t)[o]
    return SurveyCase(case_id(s, t, o), (s * N_TARGETS + t) * N_OBSTACLES + o, s, t, o, GRID[o],
                      tuple(float(v) for v in start_position(s)), TARGETS[t], tuple(float(v) for v in c))


def cases() -> Iterator[SurveyCase]:
    """All 4536 cases in index order."""
    for index in range(N_CASES):
        yield case_record(index)


def select(limit: int | None = None, sample: int | None = None, seed: int = 0) -> list[SurveyCase]:
    """All cases, the first ``limit`` (index order), or a random ``sample`` of them (numpy
    ``default_rng(seed)``, without replacement, returned in index order)."""
    if limit is not None and sample is not None:
        raise ValueError("give limit or sample, not both")
    if limit is not None:
        if limit < 0:
            raise ValueError(f"limit must be at least 0, got {limit}")
        return [case_record(i) for i in range(min(limit, N_CASES))]
    if sample is not None:
        if not 0 <= sample <= N_CASES:
            raise ValueError(f"sample must be in 0..{N_CASES}, got {sample}")
        chosen = np.random.default_rng(seed).choice(N_CASES, size=sample, replace=False)
        return [case_record(int(i)) for i in np.sort(chosen)]
    return list(cases())


@lru_cache(maxsize=1)
def starts_data() -> dict:
    """The starts file (scenes/data/survey_starts.yaml), parsed once per process."""
    return yaml.safe_load(STARTS_PATH.read_text())


def start_configurations() -> tuple[tuple[float, ...], ...]:
    """The six start postures (rad), in start order."""
    data = starts_data()
    return tuple(tuple(float(v) for v in rec["q_rad"]) for rec in sorted(data["starts"], key=lambda r: r["index"]))


def case(key: str | int | SurveyCase):
    """The full scene of a case (a :class:`scenes.Scene`: default gains and switches, 60 s, dt 0.025)."""
    from scenes.scene import Scene

    rec = key if isinstance(key, SurveyCase) else case_record(key)
    return Scene(robot="cora", start=start_configurations()[rec.start], target_position=rec.target_position,
                 target_axis=TARGET_AXIS, obstacles=(obstacle(rec.obstacle_center),), duration_s=DURATION_S,
                 dt_s=DT_S, name=f"survey {rec.id}",
                 description=(f"Systematic survey case {rec.id} (index {rec.index}): start s{rec.start} "
                              f"({START_NAMES[rec.start]}), target t{rec.target}, obstacle o{rec.obstacle} "
                              f"at grid (i, j, k) = {rec.ijk}."))


# ---------------------------------------------------------------------------- running


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def simulate_case(key: str | int | SurveyCase) -> dict:
    """Simulate one case in this process and return its small result record."""
    from scenes.simulation import simulate

    rec = key if isinstance(key, SurveyCase) else case_record(key)
    t0 = time.perf_counter()
    out = {"id": rec.id, "index": rec.index}
    try:
        scene = case(rec)
        robot = scene.load_robot()  # cached per worker (scenes.simulation)
        start = robots.CollisionReferee(robot, scene.obstacles).check(np.array(scene.start))
        if start.in_collision:
            out.update(outcome="collision", time_s=0.0, reached=False, clamp_events=0,
                       min_clearance_m=_finite(start.clearance_m), collision_link=start.link,
                       start_in_collision=True, final_distance_m=None, steps=0)
        else:
            v = simulate(scene).verdict
            out.update(outcome=v.outcome, time_s=float(v.time_s), reached=bool(v.reached),
                       clamp_events=int(v.clamp_events), min_clearance_m=_finite(v.min_clearance_m),
                       collision_link=v.collision_link, start_in_collision=False,
                       final_distance_m=_finite(v.final_distance_m), steps=int(v.steps))
    except Exception as exc:  # a bug, not a verdict: reported as its own class
        out.update(outcome=ERROR, time_s=0.0, reached=False, clamp_events=0, min_clearance_m=None,
                   collision_link="", start_in_collision=False, final_distance_m=None, steps=0,
                   error=f"{type(exc).__name__}: {exc}")
    out["wall_s"] = round(time.perf_counter() - t0, 4)
    return out


def simulate_chunk(keys: Sequence[str | int]) -> list[dict]:
    """One task of the runner: simulate a chunk of cases (given by id or index)."""
    return [simulate_case(k) for k in keys]


def run_survey(selection: Iterable[SurveyCase | str | int], executor: Executor | None = None, *,
               workers: int | None = None, chunk_size: int = CHUNK_SIZE,
               progress: Callable[[int], object] | None = None) -> list[dict]:
    """Simulate every case of ``selection`` and return their results in the selection's order.

    ``executor``: any ``concurrent.futures.Executor`` (e.g. ``distributed.Client(addr).get_executor()``);
    None makes a local process pool of ``workers`` processes (default: the CPU count) for the call.
    Each task is a chunk of ``chunk_size`` case ids. ``progress(n)`` is called with the number of
    cases each finished chunk held (e.g. a tqdm bar's ``update``).
    """
    ids = [c.id if isinstance(c, SurveyCase) else case_record(c).id for c in selection]
    if chunk_size < 1:
        raise ValueError(f"chunk_size must be at least 1, got {chunk_size}")
    chunks = [ids[i:i + chunk_size] for i in range(0, len(ids), chunk_size)]
    own = executor is None
    if own:
        import multiprocessing

        executor = ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1,
                                       mp_context=multiprocessing.get_context("spawn"))
    results: dict[str, dict] = {}
    futures = []
    try:
        futures = {executor.submit(simulate_chunk, chunk): len(chunk) for chunk in chunks}
        for future in as_completed(futures):
            for r in future.result():
                results[r["id"]] = r
            if progress is not None:
                progress(futures[future])
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    return [results[i] for i in ids]


# ---------------------------------------------------------------------------- the report


def _git_commit() -> dict:
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                                timeout=10).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                                capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": "", "dirty": None, "modified": []}
    modified = [line[3:] for line in status.splitlines() if line.strip()]
    return {"commit": commit, "dirty": bool(modified), "modified": modified}


def _machine() -> dict:
    return {"hostname": platform.node(), "platform": platform.platform(), "processor": platform.machine(),
            "cpu_count": os.cpu_count(), "python": sys.version.split()[0], "numpy": np.__version__}


def _rate(rows: list[dict]) -> dict:
    n = len(rows)
    ok = sum(r["outcome"] == "reached" for r in rows)
    return {"cases": n, "reached": ok, "success_rate": (ok / n) if n else None}


def summarize(results: Sequence[dict], *, elapsed_s: float | None = None, workers: int | None = None,
              scheduler: str = "", selection: dict | None = None, chunk_size: int | None = None) -> dict:
    """The survey's summary (survey.json): counts, rates by start, target and grid position, setup."""
    outcomes = Counter(r["outcome"] for r in results)
    classes = list(forcelets.OUTCOMES) + ([ERROR] if outcomes.get(ERROR) else [])
    classes += sorted(k for k in outcomes if k not in classes)
    n = len(results)
    reached = outcomes.get("reached", 0)
    recs = [case_record(r["id"]) for r in results]
    by = lambda key, keys: {  # noqa: E731
        k: _rate([r for r, c in zip(results, recs) if key(c) == k]) for k in keys}
    sample_scene = case(recs[0]) if recs else case(0)
    starts = starts_data()
    return {
        "title": "Systematic survey (Reimann, Iossifidis, Schöner, ICRA 2011, section III.A)",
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
        "by_target": {f"t{t}": by(lambda c: c.target, [t])[t] | {"position_m": list(TARGETS[t])}
                      for t in range(N_TARGETS)},
        "by_obstacle": {f"o{o}": by(lambda c: c.obstacle, [o])[o] | {"ijk": list(GRID[o])}
                        for o in range(N_OBSTACLES)},
        "paper": PAPER,
        "selection": selection or {"kind": "given"},
        "machine": _machine(),
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "git": _git_commit(),
        "elapsed_s": None if elapsed_s is None else round(float(elapsed_s), 2),
        "workers": workers,
        "scheduler": scheduler or "local process pool",
        "chunk_size": chunk_size,
        "setup": {
            "forward_distance_m": starts.get("forward_distance_m", FORWARD_DISTANCE_M),
            "starts_file": "scenes/data/survey_starts.yaml",
            "duration_s": DURATION_S,
            "dt_s": DT_S,
            "obstacle": {"shape": "cylinder", "axis": list(TARGET_AXIS), "radius_m": OBSTACLE_RADIUS_M,
                         "length_m": OBSTACLE_LENGTH_M},
            "gains": sample_scene.gains().flat(),
            "switches": sample_scene.switches.as_dict(),
            "criteria": forcelets.Criteria()._asdict(),
        },
        "case_fields": ["id", "outcome", "time_s", "reached", "clamp_events", "min_clearance_m",
                        "collision_link", "start_in_collision"],
        "case_results": [[r["id"], r["outcome"], r["time_s"], r["reached"], r["clamp_events"],
                          None if r["min_clearance_m"] is None else round(r["min_clearance_m"], 5),
                          r["collision_link"], r["start_in_collision"]] for r in results],
    }


def headline(summary: dict) -> str:
    """E.g. ``4423/4536 reached with all constraints met (97.5%)``."""
    n, ok = summary["cases"], summary["reached"]
    rate = f"{100.0 * ok / n:.1f}%" if n else "n/a"
    return f"{ok}/{n} reached with all constraints met ({rate})"


def failure_lines(summary: dict) -> list[str]:
    lines = []
    for k, v in summary["failures"].items():
        extra = ""
        if k == "collision" and summary["start_in_collision"]:
            extra = f" ({summary['start_in_collision']} already at the start)"
        lines.append(f"  {k:<12} {v:5d}{extra}")
    return lines or ["  (no failures)"]


def write_figure(summary: dict, path: str | Path) -> Path:
    """The survey figure (matplotlib Agg): success by grid position, by target, by start; failures by class."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.gridspec import GridSpec

    path = Path(path)
    cmap = plt.get_cmap("RdYlGn").with_extremes(bad="#dddddd")
    fig = plt.figure(figsize=(16, 12.5), layout="constrained")
    gs = GridSpec(3, 6, figure=fig, height_ratios=[1.0, 1.0, 0.9])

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
    rows = [(x, z) for x in TARGET_X_M for z in TARGET_Z_M[::-1]]
    m = np.full((len(rows), len(TARGET_Y_M)), math.nan)
    text = np.full(m.shape, "", dtype=object)
    for t, (x, y, z) in enumerate(TARGETS):
        m[rows.index((x, z)), TARGET_Y_M.index(y)], text[rows.index((x, z)), TARGET_Y_M.index(y)] = \
            label(summary["by_target"][f"t{t}"])
    cell(ax, m, text, [f"y={y:+.1f}" for y in TARGET_Y_M], [f"x={x:.1f} z={z:.1f}" for x, z in rows],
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
    colours = plt.get_cmap("tab10")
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
    fig.suptitle(f"CoRA systematic survey: {headline(summary)}  —  paper: 4423/4536 (97.5%)\n"
                 f"{sel_text}; {summary['date']}; commit {summary['git'].get('commit', '')[:10]}"
                 f"{' (modified)' if summary['git'].get('dirty') else ''}; "
                 f"{summary['elapsed_s']} s on {summary['machine']['cpu_count']} CPUs", fontsize=12)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_report(out_dir: str | Path, summary: dict) -> tuple[Path, Path]:
    """Write ``survey.json`` and ``survey.png`` into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    json_path = out / "survey.json"
    tmp = json_path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    os.replace(tmp, json_path)
    return json_path, write_figure(summary, out / "survey.png")


# ---------------------------------------------------------------------------- python -m scenes.survey


def main(argv: list[str] | None = None) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m scenes.survey",
                                description="The survey's start postures (run the survey with `workbench survey`).")
    p.add_argument("--regenerate-starts", action="store_true",
                   help="solve the six start postures again and rewrite scenes/data/survey_starts.yaml")
    p.add_argument("--out", type=Path, default=None, help="write the starts file here instead")
    p.add_argument("--restarts", type=int, default=None, help="inverse-kinematics restarts per start")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    if not args.regenerate_starts:
        p.print_help()
        return 2
    from scenes import survey_starts

    survey_starts.regenerate(args.out, restarts=args.restarts or survey_starts.RESTARTS, workers=args.workers)
    return 0


if __name__ == "__main__":
    sys.exit(main())
