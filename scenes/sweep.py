"""Gain sweeps: the survey (or a sample of it) at every point of a grid of engine gains.

``workbench sweep --gain alpha_obs=10:40:4 --gain b_delta=0.05:0.2:4 --sample 500 --seed 1`` runs
16 surveys of the same 500 cases. Every finished point is kept in ``DIR/points/`` (one JSON file,
written atomically), so a sweep killed and started again with the same arguments computes only the
points it lacks; ``DIR/sweep.json`` (per point: gains, reached, failure classes, the outcome of every
case) and ``DIR/sweep.png`` (success against the gain for one gain, a heat map for two; the
defaults marked) are written from the points at the end, and hold nothing that depends on when or
where a point ran, so a resumed sweep's ``sweep.json`` is that of an uninterrupted one.

>>> axes = [parse_gain_axis("alpha_obs=10:40:4")]
>>> [p for p in grid(axes)]   # doctest: +SKIP
[{'alpha_obs': 10.0}, {'alpha_obs': 20.0}, {'alpha_obs': 30.0}, {'alpha_obs': 40.0}]
"""

from __future__ import annotations

import hashlib
import io
import itertools
import json
import math
from collections import Counter
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from pathlib import Path
from typing import NamedTuple

import numpy as np

import forcelets
from scenes import provenance
from scenes.io import atomic_write
from scenes.survey import design
from scenes.survey.run import CHUNK_SIZE, run_survey

__all__ = ["GainAxis", "grid", "parse_gain_axis", "run_sweep", "sweep_lines", "write_sweep_figure"]

MAX_POINTS = 10_000


class GainAxis(NamedTuple):
    """One swept gain: ``n`` values from ``lo`` to ``hi`` (both included, evenly spaced)."""

    name: str
    lo: float
    hi: float
    n: int

    def values(self) -> list[float]:
        return [float(v) for v in np.linspace(self.lo, self.hi, self.n)]


def parse_gain_axis(text: str) -> GainAxis:
    """``NAME=LO:HI:N`` (a gain of ``forcelets.Gains.names()``), with a clear error on anything else."""
    name, sep, rng = text.partition("=")
    name = name.strip()
    if not sep:
        raise ValueError(f"--gain {text!r}: write NAME=LO:HI:N, e.g. alpha_obs=10:40:4")
    names = forcelets.Gains.names()
    if name not in names:
        raise ValueError(f"--gain {text!r}: unknown gain {name!r} (the names are forcelets.Gains.names(): "
                         f"{', '.join(sorted(names))})")
    parts = rng.split(":")
    if len(parts) != 3:
        raise ValueError(f"--gain {text!r}: the range is LO:HI:N, got {rng!r}")
    try:
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2])
    except ValueError:
        raise ValueError(f"--gain {text!r}: LO and HI must be numbers and N a whole number, got {rng!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"--gain {text!r}: LO and HI must be finite")
    if n < 1 or (n == 1 and lo != hi):
        raise ValueError(f"--gain {text!r}: N must be at least 1 (and 1 only when LO = HI), got {n}")
    return GainAxis(name, lo, hi, n)


def grid(axes: Sequence[GainAxis]) -> list[dict[str, float]]:
    """Every point of the grid, the last axis fastest."""
    if len({a.name for a in axes}) != len(axes):
        raise ValueError("each gain may be swept once")
    points = [dict(zip([a.name for a in axes], values)) for values in itertools.product(*(a.values() for a in axes))]
    if len(points) > MAX_POINTS:
        raise ValueError(f"the grid has {len(points)} points, more than {MAX_POINTS}")
    return points


def _point_key(point: dict[str, float], ids: Sequence[str], robot: str) -> str:
    """What a point's result depends on: its gains, the cases, the robot (a stored point is reused
    only when all three agree)."""
    text = json.dumps({"gains": point, "ids": list(ids), "robot": robot}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _point_record(point: dict[str, float], results: list[dict]) -> dict:
    outcomes = Counter(r["outcome"] for r in results)
    reached = outcomes.get("reached", 0)
    return {"gains": point, "cases": len(results), "reached": reached,
            "success_rate": reached / len(results) if results else None,
            "failures": {k: v for k, v in sorted(outcomes.items()) if k != "reached"},
            "outcomes": [r["outcome"] for r in results]}


def run_sweep(axes: Sequence[GainAxis], selection: Sequence[design.SurveyCase], out_dir: str | Path, *,
              executor: Executor | None = None, workers: int | None = None, chunk_size: int = CHUNK_SIZE,
              progress: Callable[[int], object] | None = None, robot: str = design.DEFAULT_ROBOT,
              on_point: Callable[[int, dict, bool], object] | None = None, selection_text: dict | None = None,
              command: str = "") -> dict:
    """Run the survey of ``selection`` at every grid point not yet in ``DIR/points/`` and return the
    sweep record (also written to DIR/sweep.json, with DIR/sweep.png). ``progress(n)``: called with
    the movements done (a stored point counts all of its movements at once); ``on_point(k, record,
    reused)`` after each point. ``selection_text`` (e.g. ``{"kind": "sample", "n": 500, "seed": 2}``) and
    ``command`` (the command line that regenerates it) are stored as they are."""
    out = Path(out_dir)
    points_dir = out / "points"
    points_dir.mkdir(parents=True, exist_ok=True)
    ids = [c.id for c in selection]
    points = grid(axes)
    records = []
    for k, point in enumerate(points):
        path = points_dir / f"{_point_key(point, ids, robot)}.json"
        reused = path.is_file()
        if reused:
            record = json.loads(path.read_text())
            if progress is not None:
                progress(len(ids))
        else:
            results = run_survey(selection, executor, workers=workers, chunk_size=chunk_size, progress=progress,
                                 robot=robot, gains=point)
            record = _point_record(point, results)
            atomic_write(path, (json.dumps(record) + "\n").encode())
        records.append(record)
        if on_point is not None:
            on_point(k, record, reused)
    defaults = forcelets.Gains().flat()
    sweep = {
        "title": "Gain sweep of the systematic survey",
        "robot": robot,
        "axes": [a._asdict() for a in axes],
        "defaults": {a.name: defaults[a.name] for a in axes},
        "selection": selection_text or {"kind": "given", "n": len(ids)},
        "command": command,
        "case_ids": ids,
        "points": records,
        "git": provenance.git_commit(),
    }
    atomic_write(out / "sweep.json", (json.dumps(sweep, indent=1) + "\n").encode())
    write_sweep_figure(sweep, out / "sweep.png")
    return sweep


def sweep_lines(sweep: dict) -> list[str]:
    """One printed line per point: its gains, reached, failure classes."""
    lines = []
    for p in sweep["points"]:
        gains = ", ".join(f"{k} {v:g}" for k, v in p["gains"].items())
        fails = ", ".join(f"{k} {v}" for k, v in p["failures"].items()) or "none"
        lines.append(f"  {gains}: {p['reached']}/{p['cases']} reached; failures: {fails}")
    return lines


def write_sweep_figure(sweep: dict, path: str | Path) -> Path:
    """Success against the gain (one axis; the default as a dashed line), a heat map of success
    (two axes; the default as a white cross), or for more axes success over the points in order."""
    from matplotlib.figure import Figure

    axes = [GainAxis(**a) for a in sweep["axes"]]
    rates = np.array([np.nan if p["success_rate"] is None else 100.0 * p["success_rate"] for p in sweep["points"]])
    fig = Figure(figsize=(7.5, 5.5), layout="constrained")
    ax = fig.subplots()
    n_cases = sweep["points"][0]["cases"] if sweep["points"] else 0
    if len(axes) == 1:
        a = axes[0]
        ax.plot(a.values(), rates, "o-")
        ax.axvline(sweep["defaults"][a.name], color="k", ls="--", lw=1, label=f"default {sweep['defaults'][a.name]:g}")
        ax.set_xlabel(a.name)
        ax.set_ylabel("reached (%)")
        ax.legend()
    elif len(axes) == 2:
        a, b = axes
        m = rates.reshape(a.n, b.n)
        image = ax.imshow(m, origin="lower", aspect="auto", cmap="viridis",
                          extent=_extent(b.values()) + _extent(a.values()))
        middle = (np.nanmin(m) + np.nanmax(m)) / 2.0 if np.isfinite(m).any() else 0.0
        for i, va in enumerate(a.values()):
            for j, vb in enumerate(b.values()):  # dark text on the bright cells, white on the dark ones
                ax.text(vb, va, f"{m[i, j]:.1f} %", ha="center", va="center", fontsize=9,
                        color="k" if m[i, j] > middle else "w")
        # the defaults: a frame around their cell (its number stays readable)
        ax.plot([sweep["defaults"][b.name]], [sweep["defaults"][a.name]], "s", mfc="none", mec="#d62728", ms=34,
                mew=2.5, label="defaults")
        ax.set_xlabel(b.name)
        ax.set_ylabel(a.name)
        ax.legend(loc="upper right", fontsize=8, markerscale=0.35)
        fig.colorbar(image, ax=ax, label="reached (%)")
    else:
        ax.plot(rates, "o-")
        ax.set_xlabel("grid point")
        ax.set_ylabel("reached (%)")
    ax.set_title(f"{sweep['title']}: {n_cases} cases per point")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    atomic_write(Path(path), buf.getvalue())
    return Path(path)


def _extent(values: list[float]) -> list[float]:
    if len(values) == 1:
        return [values[0] - 0.5, values[0] + 0.5]
    step = (values[-1] - values[0]) / (len(values) - 1)
    return [values[0] - step / 2, values[-1] + step / 2]
