"""What every showcase shares: :class:`Claim`, :class:`Showcase`, :class:`Result`, the measurements
the judges use, the obstacle moves of the robustness check, and writing a result (JSON, PNG)."""

from __future__ import annotations

import dataclasses
import io
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import forcelets
from scenes import provenance
from scenes.io import atomic_write
from scenes.scene import Scene

__all__ = ["SHIFTS_MM", "Claim", "Result", "Showcase", "obstacle_shifts", "plain", "reached", "reaches",
           "shifted_obstacles", "time_s", "write_figure", "write_json"]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, as measured: ``holds`` and the number(s) it was judged on."""

    name: str
    text: str
    holds: bool
    measured: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"name": self.name, "text": self.text, "holds": bool(self.holds), "measured": plain(self.measured)}


@dataclass(frozen=True)
class Showcase:
    """A showcase: its base scene, its variants (switch changes), how its claims are judged and drawn,
    and the words README.md's table gives it (``variants_text``, ``claims_text``, ``measured_text``)."""

    name: str
    scene: str  # bundled scene name
    figure: str  # the paper's figure, e.g. "Fig. 4" (the registry orders the showcases by it)
    title: str
    variants: dict  # variant name → {Switches field: value}
    judge: Callable[[dict], tuple[dict, list[Claim], str]]  # runs → (measured, claims, summary)
    plot: Callable[[Any, Result], None]  # (matplotlib Figure, result) → draws
    variants_text: str = ""
    claims_text: str = ""
    measured_text: Callable[[dict], str] = lambda measured: ""  # the measured numbers (plain) → one line
    vary: Callable[[Scene, str], Scene] | None = None  # (scene, variant) → the variant's scene, beyond switches

    def variant_scenes(self, scene: Scene) -> dict[str, Scene]:
        """Variant name → ``scene`` with that variant's switch changes (and ``vary``'s, when given)."""
        out = {v: scene.with_changes(switches=dataclasses.replace(scene.switches, **changes))
               for v, changes in self.variants.items()}
        return out if self.vary is None else {v: self.vary(s, v) for v, s in out.items()}


@dataclass
class Result:
    """One showcase run: the trajectories of its variants, the measured numbers and the claims."""

    showcase: Showcase
    scene: Scene
    runs: dict  # variant name → forcelets.Trajectory
    measured: dict
    claims: list
    summary_text: str

    @property
    def ok(self) -> bool:
        """Every claim holds."""
        return all(c.holds for c in self.claims)

    def summary(self) -> str:
        return self.summary_text

    def to_dict(self) -> dict:
        """Everything the JSON file holds (plain types; inf and NaN as None)."""
        sc = self.showcase
        switches = sc.variant_scenes(self.scene)
        return plain({
            "showcase": sc.name,
            "title": sc.title,
            "paper_figure": sc.figure,
            "scene": self.scene.name or sc.scene,
            "summary": self.summary_text,
            "all_claims_hold": self.ok,
            "variants": {name: {"switches": switches[name].switches.as_dict(),
                                "verdict": self.runs[name].verdict.as_dict()} for name in self.runs},
            "measured": self.measured,
            "claims": [c.as_dict() for c in self.claims],
            "gains": self.scene.gains().flat(),
            "dt_s": self.scene.dt_s,
            "duration_s": self.scene.duration_s,
        })


def plain(value: Any) -> Any:
    """JSON-ready: numpy scalars to Python, inf and NaN to None, tuples to lists."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    return value


# ---------------------------------------------------------------------------- measurements every judge uses


def reached(traj: forcelets.Trajectory) -> bool:
    return traj.verdict.outcome == "reached"


def time_s(traj: forcelets.Trajectory) -> float:
    return float(traj.verdict.time_s)


def reaches(name: str, text: str, traj: forcelets.Trajectory) -> Claim:
    """The claim that a variant reaches the target, judged on its verdict."""
    return Claim(name, text, reached(traj), {"outcome": traj.verdict.outcome, "time_s": time_s(traj)})


def mark_end(ax, traj: forcelets.Trajectory, color) -> None:
    """A dotted vertical line where a variant reached the target."""
    if reached(traj):
        ax.axvline(time_s(traj), color=color, lw=0.8, ls=":")


def fmt(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.2f}"


# ---------------------------------------------------------------------------- the robustness check's moves

SHIFTS_MM = (3.0, 6.0)  # the robustness check moves the obstacles by ± these along x, y and z


def shifted_obstacles(scene: Scene, delta_m) -> Scene:
    """The scene with every obstacle moved by ``delta_m`` (3 numbers, m): for robustness checks."""
    delta = np.asarray(delta_m, dtype=float)
    moved = [dataclasses.replace(o, center=np.asarray(o.center, dtype=float) + delta) for o in scene.obstacles]
    return scene.with_changes(obstacles=moved)


def obstacle_shifts(shifts_mm=SHIFTS_MM) -> list[np.ndarray]:
    """The obstacle displacements (m) of the robustness check: ± each of ``shifts_mm`` along x, y, z."""
    return [sign * mm * 1e-3 * axis for axis in np.eye(3) for mm in shifts_mm for sign in (1.0, -1.0)]


# ---------------------------------------------------------------------------- writing a result


def write_json(result: Result, path: str | Path) -> Path:
    """NAME.json: :meth:`Result.to_dict`, with the date and the git commit of the run."""
    path = Path(path)
    data = {**result.to_dict(), "date": provenance.utc_now(), "git": provenance.git_commit()}
    atomic_write(path, (json.dumps(data, indent=2, allow_nan=False) + "\n").encode("utf-8"))
    return path


def write_figure(result: Result, path: str | Path) -> Path:
    """The figure in the manner of the paper's (PNG), drawn on a ``matplotlib.figure.Figure`` of its
    own: no pyplot, no change of the backend."""
    # imported here, not at the top: matplotlib takes a while to import and only drawing needs it
    from matplotlib.figure import Figure

    path = Path(path)
    fig = Figure(figsize=(8.0, 6.4), dpi=110, layout="constrained")
    result.showcase.plot(fig, result)
    verdict = "every claim holds" if result.ok else "NOT every claim holds"
    source = result.showcase.figure if result.showcase.figure.startswith("beyond") else f"{result.showcase.figure} of the paper"
    fig.suptitle(f"{result.showcase.title} ({source}): {verdict}", fontsize=10)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    atomic_write(path, buf.getvalue())
    return path
