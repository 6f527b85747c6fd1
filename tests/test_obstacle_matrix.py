"""Every obstacle shape (cylinder, sphere, box; with and without an orientation) × planner (the attractor
engine with intermediate goals off and on; pink, when installed) on a scene whose direct movement fails:
each gives a verdict (one of forcelets.OUTCOMES), never an exception. CoRA on the showcase
intermediate-goals scene with its cylinder replaced, and the Panda for one shape; short time limits."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import forcelets
import robots
import scenes
from forcelets.planning import pink
from scenes.planners import simulate_with

DURATION_S = 20.0  # s: past the direct movement's stuck time (10.7 s on the showcase cylinder) and its detour's reaching (18.6 s)
TILT = [math.sin(0.5 * 0.35), 0.0, 0.0, math.cos(0.5 * 0.35)]  # 20° about x
TURN = [0.0, 0.0, math.sin(math.pi / 8), math.cos(math.pi / 8)]  # 45° about z

SHAPES = {
    "cylinder": lambda c: robots.Cylinder(c, (0.0, 0.0, 1.0), 0.04, 0.3),
    "cylinder, tilted": lambda c: robots.Cylinder(c, radius=0.04, length=0.3, orientation=TILT),
    "sphere": lambda c: robots.Sphere(c + [0.0, 0.0, 0.06], 0.09),
    "box": lambda c: robots.Box(c, (0.08, 0.08, 0.3)),
    "box, turned": lambda c: robots.Box(c, (0.08, 0.16, 0.3), orientation=TURN),
}
PLANNERS = [
    pytest.param(("attractor", False), id="attractor"),
    pytest.param(("attractor", True), id="attractor+goals"),
    pytest.param(("pink", False), id="pink",
                 marks=pytest.mark.skipif(not pink.available(), reason="pink is not installed (extra 'baselines')")),
]


def _scene(base: scenes.Scene, obstacle, goals_on: bool) -> scenes.Scene:
    return base.with_changes(obstacles=(obstacle,), intermediate_goals=(), duration_s=DURATION_S,
                             switches=dataclasses.replace(base.switches, intermediate_goals=goals_on))


def _cora_scene(shape: str, goals_on: bool) -> scenes.Scene:
    base = scenes.load_bundled("showcase-intermediate-goals")
    return _scene(base, SHAPES[shape](np.asarray(base.obstacles[0].center, dtype=float)), goals_on)


def _panda_scene(goals_on: bool) -> scenes.Scene:
    """The Panda's default scene with the turned box across the straight line from its tool to the target."""
    base = scenes.load_bundled("default-panda")
    tool, _ = base.load_robot().tool_pose(np.asarray(base.start, dtype=float))
    mid = 0.5 * (tool + np.asarray(base.target_position, dtype=float))
    return _scene(base, SHAPES["box, turned"](mid), goals_on)


def _judged(scene: scenes.Scene, planner: tuple[str, bool]) -> forcelets.Trajectory:
    """The movement by ``planner``, with a verdict; the direct one (goals off) does not reach."""
    name, goals_on = planner
    traj = simulate_with(scene, name)
    assert traj.verdict.outcome in forcelets.OUTCOMES
    assert len(traj.t) >= 1 and np.all(np.isfinite(traj.q))
    if name == "attractor" and goals_on:
        assert traj.plan is not None and traj.plan.source in ("direct", "planner", "none")
    if name == "attractor" and not goals_on:
        assert traj.verdict.outcome != "reached"  # the scene is one the direct movement fails
    return traj


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("shape", list(SHAPES))
def test_cora_every_shape_and_planner_gives_a_verdict(shape, planner):
    _judged(_cora_scene(shape, planner[1]), planner)


@pytest.mark.parametrize("planner", PLANNERS)
def test_panda_turned_box_and_every_planner_give_a_verdict(planner):
    _judged(_panda_scene(planner[1]), planner)
