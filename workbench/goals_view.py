"""Intermediate goals in the workbench: markers in the 3D view, their drag as a scene edit, the
switch moments for the plots, and the verdict panel's line (forcelets/goals.py, forcelets/planning/detour.py).

- :class:`GoalMarkers` draws the goals of the drawn movement (the scene's own, or the planner's)
  as small spheres on transform gizmos (translation only), like the target. Dragging one makes the
  goals the user's: the scene gets every drawn goal as its ``intermediate_goals`` (the dragged one
  moved) with the switch on, and the planner leaves them alone from then on
  (:func:`place_goal`).
- :func:`goal_stage_column` is the plots' mark of the switch: the current goal's number over
  time, k / G (0 while the first goal is current, 1 once the target is), NaN without goals.
- :func:`verdict_line` is what the verdict panel adds: how many goals were used, whose, when they
  switched, and what the planner spent.

Nothing here integrates; :mod:`workbench.app` wires it (a handful of lines).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import viser

import forcelets
import scenes

__all__ = ["GoalMarkers", "add_goal", "clear_goals", "goal_stage_column", "new_goal_position", "place_goal",
           "verdict_line"]

PLANNER_COLOR = (150, 60, 200)  # the planner's goals
USER_COLOR = (240, 140, 20)  # the scene's own (placed by hand)
MARKER_RADIUS_M = 0.015
NODE = "/intermediate_goals"


def place_goal(scene: scenes.Scene, shown_goals, index: int, position) -> scenes.Scene:
    """The scene with the drawn goals ``shown_goals`` ((G, 3) m) as its own, goal ``index`` moved to
    ``position``, and intermediate goals switched on (a pure edit)."""
    goals = [tuple(float(x) for x in g) for g in np.asarray(shown_goals, dtype=float).reshape(-1, 3)]
    if not 0 <= index < len(goals):
        raise IndexError(f"no intermediate goal {index} (the movement has {len(goals)})")
    goals[index] = tuple(float(x) for x in position)
    return scene.with_changes(intermediate_goals=tuple(goals),
                              switches=dataclasses.replace(scene.switches, intermediate_goals=True))


def add_goal(scene: scenes.Scene, shown_goals, position) -> scenes.Scene:
    """The scene with the drawn goals ``shown_goals`` ((G, 3) m) as its own and one more at
    ``position`` after them (the last before the target), intermediate goals switched on."""
    goals = [tuple(float(x) for x in g) for g in np.asarray(shown_goals, dtype=float).reshape(-1, 3)]
    goals.append(tuple(float(x) for x in position))
    return scene.with_changes(intermediate_goals=tuple(goals),
                              switches=dataclasses.replace(scene.switches, intermediate_goals=True))


def clear_goals(scene: scenes.Scene) -> scenes.Scene:
    """The scene without goals of its own: with the switch on, the planner chooses again."""
    return scene.with_changes(intermediate_goals=())


NEW_GOAL_LIFT_M = 0.15  # a new goal: this far above the midpoint of the tool's start and the target


def new_goal_position(p_world_tool_start, p_world_target) -> tuple[float, float, float]:
    """Where a goal placed by hand first appears (m, world): above the middle of the straight route,
    for the user to drag where the arm should pass."""
    mid = 0.5 * (np.asarray(p_world_tool_start, dtype=float) + np.asarray(p_world_target, dtype=float))
    return (float(mid[0]), float(mid[1]), float(mid[2] + NEW_GOAL_LIFT_M))


def goal_stage_column(traj: forcelets.Trajectory) -> np.ndarray:
    """k(t) / G per recorded step: the plots' mark of each switch (NaN when there are no goals)."""
    n_goals = int(traj.goals.shape[0])
    if n_goals == 0:
        return np.full(len(traj), np.nan)
    stage = np.zeros(len(traj))
    dt = float(traj.t[1] - traj.t[0]) if len(traj) > 1 else 1.0
    for t_switch in traj.goal_switch_t:
        stage[int(round(t_switch / dt)) + 1:] += 1.0
    return stage / n_goals


def verdict_line(traj: forcelets.Trajectory) -> str:
    """The verdict panel's line on intermediate goals ("" when the switch is off)."""
    plan = traj.plan
    if plan is None:
        return ""
    whose = {"direct": "none needed", "none": "none found", "planner": "the planner's",
             "scene": "placed by hand"}.get(plan.source, plan.source)
    n = int(traj.goals.shape[0])
    switched = ", ".join(f"{t:.2f} s" for t in traj.goal_switch_t)
    when = f", switched at {switched}" if switched else ""
    spent = f"planner {1000.0 * plan.compute_s:.0f} ms over {plan.rollouts} rollout{'s' if plan.rollouts != 1 else ''}"
    return f"intermediate goals: **{n}** ({whose}{when}) · {spent}"


@dataclasses.dataclass
class GoalMarkers:
    """The goal markers of the drawn movement; ``on_drag(index, position)`` is called when the
    user lets go of one."""

    server: viser.ViserServer
    on_drag: Callable[[int, tuple[float, float, float]], None]
    gizmos: list = dataclasses.field(default_factory=list)
    goals: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))
    source: str = ""
    updating: bool = False  # the app's own moves, not the user's

    def show(self, traj: forcelets.Trajectory) -> None:
        """Draw the goals of ``traj`` (none: the markers go)."""
        goals = np.asarray(traj.goals, dtype=float).reshape(-1, 3) if traj.plan is not None else np.zeros((0, 3))
        source = traj.plan.source if traj.plan is not None else ""
        self.updating = True
        try:
            if goals.shape[0] != len(self.gizmos) or source != self.source:
                self._rebuild(goals.shape[0], source)
            for gizmo, g in zip(self.gizmos, goals):
                gizmo.position = tuple(float(x) for x in g)
        finally:
            self.updating = False
        self.goals = goals
        self.source = source

    def _rebuild(self, count: int, source: str) -> None:
        for gizmo in self.gizmos:
            gizmo.remove()
        self.gizmos = []
        color = USER_COLOR if source == "scene" else PLANNER_COLOR
        s = self.server.scene
        for i in range(count):
            gizmo = s.add_transform_controls(f"{NODE}/{i}", scale=0.1, line_width=2.0, depth_test=False,
                                             disable_rotations=True)
            s.add_icosphere(f"{NODE}/{i}/ball", radius=MARKER_RADIUS_M, color=color, cast_shadow=False)
            gizmo.on_update(lambda event, i=i: self._dragged(i) if getattr(event, "phase", "end") == "end" else None)
            self.gizmos.append(gizmo)

    def _dragged(self, index: int) -> None:
        if self.updating or index >= len(self.gizmos):
            return
        self.on_drag(index, tuple(float(x) for x in self.gizmos[index].position))
