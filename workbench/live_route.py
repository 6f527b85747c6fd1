"""The global route in live mode (beyond the paper; issue 29, point 4): the route of the movement shown,
followed by the running movement, carried across edits, and replanned in a background thread when an
obstacle (moved by its motion, or dragged) comes onto what remains of it
(:class:`forcelets.planning.replan.Replanner`, not simulated: the new route is taken at the first check
after the thread is done; the live step never waits for it). docs/EQUATIONS.md § Replanning.
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import robots
from forcelets.planning.replan import Replanner, ReplanParams, describe_replans, reanchored
from forcelets.planning.route import Route
from forcelets.trajectory import Run, Task

__all__ = ["LiveRoute"]


class LiveRoute:
    """One live movement's route: :meth:`attach` puts the route followed now into a task, :meth:`anchor`
    and :meth:`carry` place its attractor in a new Run, :meth:`tick` (every ``params.check_steps`` steps)
    checks and adopts; ``version`` counts the routes adopted (the view redraws when it changes)."""

    def __init__(self, robot: robots.Robot, task: Task, route: Route, params: ReplanParams = ReplanParams()):
        self.params = params
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="live-replan")
        self.replanner = Replanner(robot, task, route, self._pool.submit, params, simulated=False)
        self.version = 0
        self._steps = 0

    @classmethod
    def restart(cls, old: LiveRoute | None, robot: robots.Robot | None = None, scene=None, route: Route | None = None):
        """``old`` closed; a new one for ``scene``'s movement (``robot``'s) along ``route`` when there is a
        route and the scene has the global route on, else None."""
        if old is not None:
            old.close()
        if robot is None or scene is None or route is None or not route.found or not scene.switches.global_route:
            return None
        return cls(robot, scene.task(), route)

    @property
    def route(self) -> Route:
        """The route followed now."""
        return self.replanner.route

    def attach(self, task: Task) -> Task:
        """``task`` (a scene's, no route) carrying the route followed now; its obstacles are the planner's
        from now on (their number changed: every obstacle is watched)."""
        old = self.replanner.task
        if len(old.obstacles) != len(task.obstacles):
            self.replanner.watch.reference_m = np.full((len(task.obstacles), 3), np.nan)
        self.replanner.task = task
        return dataclasses.replace(task, route_rad=self.route.waypoints_rad)

    def anchor(self, run: Run) -> None:
        """The attractor of ``run``'s route at the arm's nearest point on it, at rest."""
        if run.task.route is not None:
            run.task.route.state[:] = reanchored(self.route.waypoints_rad, run.kin.q, 0.0).state

    def carry(self, old: Run, new: Run) -> None:
        """An edit's new Run goes on along the route where the old one was (the same route), else
        from the arm's nearest point on it."""
        if new.task.route is None:
            return
        if old.task.route is not None and np.array_equal(old.task.route.waypoints_rad, new.task.route.waypoints_rad):
            new.task.route.state[:] = old.task.route.state
        else:
            self.anchor(new)

    def tick(self, t_s: float, stepper) -> None:
        """Every ``check_steps`` calls: the replanner's check of ``stepper.run`` at live time ``t_s``; a
        route adopted replaces the Run's (the attractor re-anchored) from this step on."""
        self._steps += 1
        if self._steps % max(1, int(self.params.check_steps)) != 0:
            return
        arrays = self.replanner.check(t_s, stepper.run)
        if arrays is not None and stepper.run.task.route is not None:  # (an edit may have turned the route off)
            stepper.run = stepper.run._replace(task=stepper.run.task._replace(route=arrays))
            self.version += 1

    def describe(self) -> str:
        """The replans so far in one line (forcelets.planning.replan.describe_replans), and one pending."""
        line = describe_replans(self.replanner.replans)
        return line + (" · replanning…" if self.replanner.pending is not None else "")

    def close(self) -> None:
        """No more checks; a plan under way is dropped (its thread ends with its budget)."""
        self._pool.shutdown(wait=False, cancel_futures=True)
