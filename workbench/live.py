"""Live mode: the arm moves in real time from its current state, and a drag changes the running task.

:class:`LiveEngine` takes the engine's step (forcelets/stepper.py) every Δt of wall time, with the
task as it is now (an edit reaches the next step). Unlike a movement: the record is a ring of the
last :data:`WINDOW_S` s, there is no time limit, reaching or resting does not stop it, a contact or
a divergence does; live time is i Δt at step i. Intermediate goals are the scene's own, or, with
the switch on and none of its own, those the planner found for the movement shown when live mode
began (live mode cannot plan: a plan is whole rollouts); an edit that keeps their number keeps
those done. The global route shown is followed and replanned beside it (workbench/live_route.py).
docs/MEASUREMENTS.md § live-drag-to-step, § live-drag-moving-obstacle (a dragged obstacle's motion moves
by the drag, :func:`reference_for`; held, it stands under the hand).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable

import numpy as np

import robots
import scenes
from forcelets.breakdown import goals_done_at_row
from forcelets.goals import G_INDEX
from forcelets.stepper import Stepper, new_run
from forcelets.trajectory import (
    C_CHECKED,
    C_LIMIT_PENDING,
    COLLISION,
    DIVERGED,
    JOINT_LIMIT,
    P_REF_D,
    P_REF_GAMMA,
    REACHED,
    STUCK,
    Criteria,
    Run,
    Task,
    Trajectory,
)
from workbench.live_route import LiveRoute

__all__ = ["LiveEngine", "LiveMode", "WINDOW_S", "attach", "goals_done_at", "reference_for"]

WINDOW_S = 20.0  # s of history the plots show
NO_TIME_LIMIT = 2**62  # Run.i_max of live mode: a step it never reaches
MAX_CATCH_UP_STEPS = 4  # a late tick integrates at most this many steps (then the clock slips)
RENDER_HZ = 30.0
PLOTS_HZ = 4.0


def reference_for(scene: scenes.Scene, index: int, p_world_m, t_s: float) -> np.ndarray:
    """The centre at t = 0 (m, world) that puts obstacle ``index`` of ``scene`` at ``p_world_m`` at
    time ``t_s`` with its own motion: the reference shifted by where it was dropped less where its
    motion has it. For an obstacle without a motion that is ``p_world_m`` itself."""
    p = np.asarray(p_world_m, dtype=float).reshape(3)
    motions = scene.obstacle_motions
    motion = motions[index] if motions else None
    if motion is None:
        return p.copy()
    center = np.asarray(scene.obstacles[index].center, dtype=float)
    return center + (p - motion.center_at(center, t_s))


def goals_done_at(traj: Trajectory, k: int) -> int:
    """How many intermediate goals were done when ``traj`` recorded row k
    (:func:`forcelets.breakdown.goals_done_at_row`)."""
    dt_s = float(traj.t[1] - traj.t[0]) if len(traj) > 1 else 1.0
    return goals_done_at_row(traj.goal_switch_t, dt_s, k)


class LiveEngine:
    """One movement stepped in real time, its task changeable between steps. Thread-safe:
    :meth:`set_scene` may come from any thread, :meth:`step` from one. ``criteria``: the verdict's
    (as :func:`scenes.simulate` takes them); ``planned_goals``, ``goals_done``, ``route`` (the global
    route of the movement shown, forcelets.planning.route.Route): see the module docstring."""

    def __init__(self, scene: scenes.Scene, q=None, dq=None, t_s: float = 0.0, window_s: float = WINDOW_S,
                 criteria: Criteria = Criteria(), planned_goals=None, goals_done: int = 0, route=None):
        self._lock = threading.Lock()
        self.window_rows = max(2, int(round(window_s / scene.dt_s)))
        self.criteria = criteria
        self.planned_goals = None if planned_goals is None else np.asarray(planned_goals, dtype=float).reshape(-1, 3)
        self.latencies_s: list[float] = []
        self._pending: tuple[scenes.Scene, float] | None = None
        self.held: dict[int, np.ndarray] = {}  # obstacles held by a drag: index -> where (m, world)
        self.route, self.live_route = route, None
        self.scene = scene
        self.reset(q, dq, t_s, goals_done)

    # ---- the task -----------------------------------------------------------------------------

    def _task(self, scene: scenes.Scene) -> Task:
        task = scene.task()
        if scene.switches.intermediate_goals and not len(task.intermediate_goals) and self.planned_goals is not None:
            task = task.with_goals(self.planned_goals)
        if self.live_route is not None and scene.switches.global_route:
            task = self.live_route.attach(task)
        return task

    def _new_run(self, scene: scenes.Scene, robot: robots.Robot, task: Task, q, dq, rows: int) -> Run:
        run = new_run(robot, task, q, dq, scene.gains(), scene.switches, self.criteria, scene.dt_s, NO_TIME_LIMIT,
                      rows)
        run.progress[P_REF_D] = run.progress[P_REF_GAMMA] = np.inf  # the next state starts the progress memory
        return run

    def _set_goals_done(self, done: int, switch_steps=None) -> None:
        goals = self.stepper.run.goals
        if goals.points_m.shape[0] == 0:
            return
        done = min(max(int(done), 0), goals.points_m.shape[0])
        goals.state[G_INDEX] = done
        for j in range(done):
            goals.state[1 + j] = -1 if switch_steps is None else switch_steps[j]
        target = goals.points_m[done] if done < goals.points_m.shape[0] else goals.final_target_m
        self.stepper.run.task.target_position[:] = target

    def _build(self, scene: scenes.Scene) -> None:
        """The running movement's task becomes ``scene``'s; its state, record, counters and the goals
        done (when there are as many goals) are kept. ``scenes.load_robot`` gives each thread its own
        copy of an arm, so an edit built on the live thread is the same robot under another object."""
        old = self.stepper.run
        robot = scene.load_robot()
        task = self._task(scene)
        run = self._new_run(scene, robot, task, old.kin.q, old.kin.dq, 1)
        run = run._replace(record=old.record, counters=old.counters)
        if robot is self.stepper.robot:
            run = run._replace(kin=old.kin, ddq=old.ddq, scratch=old.scratch)
        self.i = int(round(self.t_s / scene.dt_s))  # the live clock in the edit's Δt
        run.counters[C_CHECKED] = min(run.counters[C_CHECKED], self.i - 1)
        self.scene = scene
        self.stepper = Stepper(robot, task, run)
        if self.live_route is not None:
            self.live_route.carry(old, run)
        if old.goals.points_m.shape[0] == run.goals.points_m.shape[0]:
            self._set_goals_done(old.goals.state[G_INDEX], old.goals.state[1:])

    def set_scene(self, scene: scenes.Scene) -> None:
        """The running movement's task becomes ``scene``'s from the next step on (its start is not used)."""
        with self._lock:
            self._pending = (scene, time.perf_counter())

    def drag_obstacle(self, scene: scenes.Scene, index: int, p_world_m, held: bool) -> scenes.Scene:
        """Obstacle ``index`` dragged to ``p_world_m`` (where it is shown now, m, world) in ``scene``:
        the scene with its reference moved (:func:`reference_for` at the next step's time), which the
        running movement takes at its next step. ``held``: the drag goes on (the obstacle stands
        still there until released); False: released, it moves on with its motion from there."""
        p = np.asarray(p_world_m, dtype=float).reshape(3)
        with self._lock:  # the hold and the scene reach the same step
            obstacles = list(scene.obstacles)
            obstacles[index] = dataclasses.replace(obstacles[index], center=reference_for(scene, index, p, self.t_s))
            moved = scene.with_changes(obstacles=tuple(obstacles))
            if held:
                self.held[index] = p.copy()
            else:
                self.held.pop(index, None)
            self._pending = (moved, time.perf_counter())
        return moved

    def reset(self, q=None, dq=None, t_s: float = 0.0, goals_done: int = 0) -> None:
        """Back to ``q``, ``dq`` (default: the scene's start, at rest) at live time ``t_s`` (rounded to
        a step) with ``goals_done`` intermediate goals done."""
        scene = self.scene
        robot = scene.load_robot()
        q = np.asarray(scene.start if q is None else q, dtype=float)
        start_dq = scene.start_velocity if dq is None and scene.start_velocity is not None else dq
        dq = np.zeros(robot.n_joints) if start_dq is None else np.asarray(start_dq, dtype=float)
        self.live_route = LiveRoute.restart(self.live_route, robot, scene, self.route)
        task = self._task(scene)
        self.stepper = Stepper(robot, task, self._new_run(scene, robot, task, q, dq, self.window_rows))
        if self.live_route is not None:
            self.live_route.anchor(self.stepper.run)
        self.i = int(round(t_s / scene.dt_s))
        self.stepper.run.counters[C_CHECKED] = self.i - 1
        self._set_goals_done(goals_done)
        self.steps = 0
        self.contact = ""
        self.diverged = False
        self.reached = False
        self.stuck = False
        with self._lock:
            self.held.clear()  # a drag whose release never came (a closed tab) holds nothing after a reset
        self.times = np.full(self.window_rows, np.nan)
        self.p_tool = self.kin.p_world_tool.copy()

    # ---- what the step works on -----------------------------------------------------------------

    @property
    def robot(self) -> robots.Robot:
        return self.stepper.robot

    @property
    def run(self) -> Run:
        return self.stepper.run

    @property
    def kin(self):
        return self.stepper.run.kin

    @property
    def task(self):
        """The running task's arrays (forcelets.compose.TaskArrays): the obstacles where they are now."""
        return self.stepper.run.task

    @property
    def motion(self):
        return self.stepper.run.motion

    @property
    def record(self):
        return self.stepper.run.record

    @property
    def final_target(self) -> np.ndarray:
        return self.stepper.run.goals.final_target_m

    @property
    def t_s(self) -> float:
        """The live time of the next step (s)."""
        return self.i * self.scene.dt_s

    @property
    def stopped(self) -> bool:
        """A contact or a divergence stopped the movement (until a reset)."""
        return bool(self.contact) or self.diverged

    # ---- one step -----------------------------------------------------------------------------

    def step(self) -> bool:
        """One engine step from the current state; False when a contact or a divergence stopped it."""
        with self._lock:
            pending, self._pending = self._pending, None
            held = dict(self.held) if self.held else {}
        if pending is not None:
            robot_before = self.scene.robot_ref
            if pending[0].robot_ref != robot_before:  # another robot: its own start (and no planned goals)
                self.scene = pending[0]
                self.planned_goals = self.route = None
                self.reset()
            else:
                self._build(pending[0])
        if self.stopped:
            return False
        if self.live_route is not None:  # the route replanned beside the movement, adopted when done
            self.live_route.tick(self.t_s, self.stepper)
        stepper = self.stepper
        stepper.held = held
        i, k = self.i, self.steps % self.window_rows
        row = stepper.row(k)
        stepper.compose(i, row)
        if pending is not None:  # the first step that uses the edit
            self.latencies_s.append(time.perf_counter() - pending[1])
        self.times[k] = self.t_s
        status = stepper.judge(i, row, k)
        self.p_tool = self.kin.p_world_tool.copy()
        if status == COLLISION:
            self.contact = stepper.collision_link
            return False
        if status == DIVERGED:
            self.diverged = True
            return False
        self.reached = status == REACHED  # live mode goes on: the arm holds the target
        self.stuck = status == STUCK
        if status == JOINT_LIMIT:  # the clamp acted: shown by the margins, not an end in live mode
            stepper.run.counters[C_LIMIT_PENDING] = 0
        stepper.advance()
        self.i += 1
        self.steps += 1
        return True

    def close(self) -> None:
        """The route's replanning thread let go (live mode off)."""
        self.live_route = LiveRoute.restart(self.live_route)

    # ---- what is shown ------------------------------------------------------------------------

    def obstacle_centers(self) -> np.ndarray:
        """Every obstacle's centre now (M, 3)."""
        return self.task.obstacles.center.copy()

    def window(self) -> Trajectory:
        """The last :data:`WINDOW_S` seconds as a Trajectory (oldest first; no verdict)."""
        n = min(self.steps, self.window_rows)
        if n == 0:
            idx = np.zeros(0, dtype=np.int64)
        else:
            idx = (np.arange(self.steps - n, self.steps) % self.window_rows)
        rec = self.record
        return Trajectory(self.times[idx], rec.q[idx], rec.dq[idx], rec.p_tool[idx], rec.scalars[idx],
                          rec.margin_upper[idx], rec.margin_lower[idx], rec.clearance[idx], None,
                          tuple(s.name for s in self.robot.segments), self.robot.joint_names)


class LiveMode:
    """The *Live* panel of the workbench (its folder, switch and buttons) and the real-time thread.

    ``pose(q)`` poses the arm, ``draw(traj)`` the plots (a window with the playhead at its end),
    ``show_obstacles(centers, held)`` moves the obstacles' nodes (not the ``held`` ones, being
    dragged), ``state()`` gives (scene, q, dq, t, planned_goals, goals_done, route) to start from
    (:class:`LiveEngine`'s arguments); ``on_change(on)``: live mode went on or off; ``show_route(route)``
    draws a route adopted while live."""

    def __init__(self, server, state: Callable[[], tuple], pose: Callable[[np.ndarray], None],
                 draw: Callable[[Trajectory], None], show_obstacles: Callable[[np.ndarray, tuple], None],
                 on_change: Callable[[bool], None], show_route: Callable[[object], None] | None = None):
        self._state, self._pose, self._draw, self._show_obstacles, self._on_change = \
            state, pose, draw, show_obstacles, on_change
        self._show_route, self._route_version = show_route, 0
        self.engine: LiveEngine | None = None
        self.paused = False
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._engine_lock = threading.Lock()
        with server.gui.add_folder("Live"):
            self.switch = server.gui.add_checkbox("Live", False, hint="the arm moves in real time from where it is; "
                                                  "drags change the running movement")
            self.pause_button = server.gui.add_button("Pause", disabled=True)
            self.step_button = server.gui.add_button("Step", disabled=True)
            self.reset_button = server.gui.add_button("Reset", disabled=True)
            self.status_md = server.gui.add_markdown("")
        self.switch.on_update(lambda _: self.set_on(bool(self.switch.value)))
        self.pause_button.on_click(lambda _: self.toggle_pause())
        self.step_button.on_click(lambda _: self.step_once())
        self.reset_button.on_click(lambda _: self.reset())

    @property
    def on(self) -> bool:
        return self.engine is not None

    def set_on(self, on: bool) -> None:
        if on == self.on:
            return
        if on:
            scene, q, dq, t, planned_goals, goals_done, route = self._state()
            with self._engine_lock:
                self.engine = LiveEngine(scene, q, dq, t, planned_goals=planned_goals, goals_done=goals_done,
                                         route=route)
                self._route_version = 0
            self.paused = False
            self._stop.clear()
            self._thread = threading.Thread(target=self._loop, name="workbench-live", daemon=True)
            self._thread.start()
        else:
            self._stop.set()
            if self._thread is not None:
                self._thread.join(2.0)
            with self._engine_lock:
                if self.engine is not None:
                    self.engine.close()
                self.engine = None
        for b in (self.pause_button, self.step_button, self.reset_button):
            b.disabled = not on
        self.pause_button.label = "Pause"
        if self.switch.value != on:
            self.switch.value = on
        self._on_change(on)

    def set_scene(self, scene) -> None:
        """An edit while live: the running movement takes it at its next step."""
        engine = self.engine
        if engine is not None:
            engine.set_scene(scene)

    def drag_obstacle(self, scene, index: int, p_world_m, phase: str):
        """A drag of obstacle ``index``'s gizmo (``phase``: viser's "start", "update" or "end") to
        ``p_world_m``, where it is shown now: the scene with the obstacle's reference moved
        (:meth:`LiveEngine.drag_obstacle`), or ``scene`` when live mode is off."""
        engine = self.engine
        if engine is None:
            return scene
        return engine.drag_obstacle(scene, index, p_world_m, held=phase != "end")

    def toggle_pause(self) -> None:
        self.paused = not self.paused
        self.pause_button.label = "Resume" if self.paused else "Pause"

    def step_once(self) -> None:
        """One step (pauses first)."""
        if not self.paused:
            self.toggle_pause()
        with self._engine_lock:
            if self.engine is not None:
                self.engine.step()
                self._render(force_plots=True)

    def reset(self) -> None:
        with self._engine_lock:
            if self.engine is not None:
                self.engine.reset()
                self._render(force_plots=True)

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)

    def _render(self, force_plots: bool = False) -> None:
        e = self.engine
        if e is None:
            return
        self._pose(e.kin.q.copy())
        if e.motion.moving:
            self._show_obstacles(e.obstacle_centers(), tuple(e.held))  # a held one stays under the pointer
        live_route = e.live_route
        if live_route is not None and live_route.version != self._route_version and self._show_route is not None:
            self._route_version = live_route.version  # a route adopted: drawn
            self._show_route(live_route.route)
        now = time.monotonic()
        if force_plots or now - getattr(self, "_plots_at", 0.0) >= 1.0 / PLOTS_HZ:
            self._plots_at = now
            self._draw(e.window())
            state = f"contact ({e.contact}): paused" if e.contact else "diverged: paused" if e.diverged else \
                "reached" if e.reached else "stuck" if e.stuck else "moving"
            self.status_md.content = (f"t = {e.t_s:.2f} s · {state} · d = {np.linalg.norm(e.p_tool - e.final_target):.3f} m"
                                      + (f" · drag→step {1000 * e.latencies_s[-1]:.1f} ms" if e.latencies_s else "")
                                      + (f" · {live_route.describe()}" if live_route is not None else ""))

    def _loop(self) -> None:
        last_render = 0.0
        next_step = time.monotonic()
        while not self._stop.is_set():
            with self._engine_lock:
                e = self.engine
                if e is None:
                    return
                dt = e.scene.dt_s
                now = time.monotonic()
                if self.paused or e.stopped:
                    next_step = now + dt
                else:
                    n = 0
                    while now >= next_step and n < MAX_CATCH_UP_STEPS:
                        e.step()
                        next_step += dt
                        n += 1
                    if now >= next_step:  # too late: the clock slips rather than racing
                        next_step = now + dt
                if now - last_render >= 1.0 / RENDER_HZ:
                    last_render = now
                    try:
                        self._render()
                    except Exception:  # noqa: BLE001 - a handle removed while shutting down
                        if self._stop.is_set():
                            return
                        raise
            wait = max(0.0, next_step - time.monotonic())
            self._stop.wait(min(wait, 1.0 / RENDER_HZ))


def attach(app) -> LiveMode:
    """The *Live* panel wired to a :class:`workbench.app.App`: live mode starts from the state the
    arm is shown in (the playback's time of the drawn movement), poses the app's arm and plots, and
    moves its obstacles' nodes; switched off, the scene is run again from its start as usual."""
    from forcelets.planning.replan import route_at
    from workbench import plots, stage

    def state():
        scene, shown = app.scene, app.shown
        if shown is None or shown.scene.robot_ref != scene.robot_ref:
            return scene, None, None, 0.0, None, 0, None
        traj = shown.traj
        k = int(np.clip(round(app.playback.t_s / shown.scene.dt_s), 0, len(traj) - 1))
        planned = traj.goals if getattr(traj.plan, "source", None) == "planner" else None
        route = route_at(traj, float(traj.t[k])) if scene.switches.global_route else None
        return scene, traj.q[k], traj.dq[k], float(traj.t[k]), planned, goals_done_at(traj, k), route

    def pose(q):
        poser = app.stage.arm.poser
        with app.server.atomic():
            if poser.fast:
                poser.apply(poser.quaternions(q[None])[0])
            else:
                poser.apply(q=q)

    def draw(traj):
        if len(traj) < 2:
            return
        data = plots.plot_data(traj, rate_limits=app.scene.load_robot().rate_limits)
        with app.server.atomic():
            for key, handle in app.controls.plots.items():
                handle.data = plots.with_playhead(data[key], float(traj.t[-1]))

    def show_obstacles(centers, held=()):
        with app.queue.quietly():
            for i, (nodes, c) in enumerate(zip(app.stage.obstacles, centers)):
                if i not in held:
                    nodes.gizmo.position = tuple(float(v) for v in c)

    def on_change(on: bool):
        if on:
            app.playback.toggle(False)
        else:
            app.runner.submit(app.scene)  # the movement from its start again, as every edit does

    def show_route(route):
        stage.draw_route(app.stage, app.scene.load_robot(), route)

    return LiveMode(app.server, state, pose, draw, show_obstacles, on_change, show_route)
