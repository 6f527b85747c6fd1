"""The paper's showcase experiments (section III.B–D, Figs. 4–6), reproduced and checked, and two beyond it.

Each showcase is one module of this package (:mod:`~scenes.showcases.damping` Fig. 4,
:mod:`~scenes.showcases.coupling` Fig. 5, :mod:`~scenes.showcases.joint_limits` Fig. 6;
beyond the paper :mod:`~scenes.showcases.intermediate_goals` and :mod:`~scenes.showcases.reactive`): a
bundled base scene (``scenes/bundled/showcase-NAME.yaml``), a few *variants* of it (changes of
:class:`forcelets.Switches`), a *judge* that measures the paper's claims on the simulated
trajectories, and a *plot* in the manner of the paper's figure, gathered in its ``SHOWCASE``.
A new showcase is a new module that defines ``SHOWCASE``: :mod:`~scenes.showcases.registry`
finds it (no list to edit). What they share is in :mod:`~scenes.showcases.common`.

How the scenes were found (a seeded search over starts, targets and obstacles, each kept
only where every claim holds with the obstacle moved by ±3 and ±6 mm along x, y and z) is
in :mod:`scenes._showcase_design`; ``python -m scenes._showcase_design NAME`` repeats it.

>>> import scenes.showcases as sc
>>> sc.names()
['damping', 'coupling', 'joint-limits', 'intermediate-goals', 'reactive']
>>> result = sc.run("damping")                          # doctest: +SKIP
>>> result.ok, result.summary()                         # doctest: +SKIP
>>> sc.reproduce("damping", "out/")                     # doctest: +SKIP  (out/damping.png, .json)

From the command line: ``workbench showcase NAME --out DIR`` and ``workbench showcase --list``.
"""

from scenes.showcases.common import (
    SHIFTS_MM,
    Claim,
    Result,
    Showcase,
    obstacle_shifts,
    shifted_obstacles,
    write_figure,
    write_json,
)
from scenes.showcases.registry import (
    SHOWCASES,
    base_scene,
    evaluate,
    get,
    names,
    reproduce,
    robustness,
    run,
    variant_scenes,
)

__all__ = ["SHIFTS_MM", "SHOWCASES", "Claim", "Result", "Showcase", "base_scene", "evaluate", "get", "names",
           "obstacle_shifts", "reproduce", "robustness", "run", "shifted_obstacles", "variant_scenes", "write_figure",
           "write_json"]
