"""The showcases by name: found, not listed. Every module of this package that defines ``SHOWCASE``
(a :class:`~scenes.showcases.common.Showcase`) is one; they are ordered by the paper's figure."""

from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path

from scenes.io import load_bundled
from scenes.scene import Scene
from scenes.showcases.common import (
    SHIFTS_MM,
    Result,
    Showcase,
    obstacle_shifts,
    shifted_obstacles,
    write_figure,
    write_json,
)
from scenes.simulation import simulate

__all__ = ["SHIFTS_MM", "SHOWCASES", "base_scene", "evaluate", "get", "names", "reproduce", "robustness", "run",
           "variant_scenes"]

_PACKAGE = "scenes.showcases"


def _figure_number(sc: Showcase) -> float:
    m = re.search(r"\d+", sc.figure)
    return float(m.group()) if m else float("inf")


def discover() -> dict[str, Showcase]:
    """Import every module of the package and collect the ``SHOWCASE`` each defines, in the paper's order."""
    found: list[Showcase] = []
    for info in pkgutil.iter_modules([str(Path(__file__).resolve().parent)]):
        module = importlib.import_module(f"{_PACKAGE}.{info.name}")
        sc = getattr(module, "SHOWCASE", None)
        if isinstance(sc, Showcase):
            found.append(sc)
    found.sort(key=lambda sc: (_figure_number(sc), sc.name))
    registry: dict[str, Showcase] = {}
    for sc in found:
        if sc.name in registry:
            raise RuntimeError(f"two showcases are named {sc.name!r}")
        registry[sc.name] = sc
    return registry


SHOWCASES: dict[str, Showcase] = discover()


def names() -> list[str]:
    """The showcases, in the paper's order."""
    return list(SHOWCASES)


def get(name: str) -> Showcase:
    try:
        return SHOWCASES[name]
    except KeyError:
        raise KeyError(f"no showcase {name!r} (there are: {', '.join(SHOWCASES)})") from None


def base_scene(name: str) -> Scene:
    """The showcase's bundled base scene (``scenes/bundled/showcase-NAME.yaml``)."""
    return load_bundled(get(name).scene)


def variant_scenes(name: str, scene: Scene | None = None) -> dict[str, Scene]:
    """Variant name → the base scene (or ``scene``) with that variant's switch changes."""
    return get(name).variant_scenes(base_scene(name) if scene is None else scene)


def evaluate(name: str, runs: dict, scene: Scene) -> Result:
    """Judge the claims of showcase ``name`` on already simulated ``runs`` (variant → Trajectory)."""
    sc = get(name)
    measured, claims, summary = sc.judge(runs)
    return Result(sc, scene, runs, measured, claims, summary)


def run(name: str, scene: Scene | None = None) -> Result:
    """Simulate every variant of showcase ``name`` (on its bundled scene, or on ``scene``) and judge
    its claims."""
    scene = base_scene(name) if scene is None else scene
    runs = {variant: simulate(vscene) for variant, vscene in variant_scenes(name, scene).items()}
    return evaluate(name, runs, scene)


def robustness(name: str, scene: Scene | None = None, shifts_mm=SHIFTS_MM) -> list[tuple[tuple, Result]]:
    """Showcase ``name`` re-run with its obstacles moved by ± ``shifts_mm`` along x, y and z:
    [(shift in mm, result)], so that a claim that holds only at a knife edge shows."""
    scene = base_scene(name) if scene is None else scene
    out = []
    for delta in obstacle_shifts(shifts_mm):
        out.append((tuple(float(round(x * 1e3, 3)) + 0.0 for x in delta), run(name, shifted_obstacles(scene, delta))))
    return out


def reproduce(name: str, out_dir: str | Path, scene: Scene | None = None) -> tuple[Result, Path, Path]:
    """Run showcase ``name`` and write ``OUT/NAME.png`` and ``OUT/NAME.json``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = run(name, scene)
    png = write_figure(result, out / f"{name}.png")
    js = write_json(result, out / f"{name}.json")
    return result, png, js
