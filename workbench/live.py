"""Live mode: the arm moves in real time from its current state, and a drag changes the running task.

The workbench otherwise re-integrates a movement from its start after every edit. In live mode
(the *Live* switch) :class:`LiveEngine` integrates one Euler step every Δt of wall time from the
state the arm is in, with the task as it is *now*: an edit (a drag of the target or an obstacle,
a gain, a switch) reaches the next step (:meth:`LiveEngine.set_scene`), nothing is re-run from
the start. An obstacle with a ``motion`` moves on its own on the live clock. The plots show the
last :data:`WINDOW_S` seconds and scroll. *Pause*, *Step* and *Reset* (to the scene's start) act
on the live clock. The time from an edit's arrival to the first step that uses it is recorded
(:attr:`LiveEngine.latencies_s`; docs/MEASUREMENTS.md § live-drag-to-step).

Dragging an obstacle that has its own ``motion`` (:meth:`LiveEngine.drag_obstacle`): the gizmo
shows where the obstacle is *now*, so a drag moves the motion's reference, not the motion's
shape: the centre at t = 0 (a velocity motion's, or every waypoint) is shifted by the drag
(:func:`reference_for`), and released the obstacle moves on with its own motion from where it was
dropped. While held it stands still where the hand holds it (its velocity 0 for the obstacle
forcelet). A resting obstacle is simply moved (its reference is where it stands);
docs/MEASUREMENTS.md § live-drag-moving-obstacle.

A step is the engine's: the compiled kinematics (or pinocchio's), :func:`forcelets.compose.compose`
(eq. 25), the semi-implicit Euler step and the clamp, the moving obstacles placed by
:func:`forcelets.motion.place`, and the referee asked when a capsule comes within contact range.
A contact pauses the live clock (the state it was found in stays shown).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable

import numpy as np

import robots
import scenes
from forcelets.compose import S_D, S_GAMMA, S_SPEED, RecordRow, RobotArrays, Scratch, TaskArrays, compose
from forcelets.integrate import Criteria, Record, Trajectory
from forcelets.joint_limits import clamp
from forcelets.motion import place
from robots.chain import ChainScratch, UnsupportedChain, chain_kinematics, robot_chain
from robots.distance import obstacle_arrays

__all__ = ["LiveEngine", "LiveMode", "WINDOW_S", "attach", "reference_for"]

WINDOW_S = 20.0  # s of history the plots show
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


class LiveEngine:
    """One movement stepped in real time, its task changeable between steps. Thread-safe:
    :meth:`set_scene` may come from any thread, :meth:`step` from one."""

    def __init__(self, scene: scenes.Scene, q=None, dq=None, t_s: float = 0.0, window_s: float = WINDOW_S):
        self._lock = threading.Lock()
        self.window_rows = max(2, int(round(window_s / scene.dt_s)))
        self.latencies_s: list[float] = []
        self._pending: tuple[scenes.Scene, float] | None = None
        self.held: dict[int, np.ndarray] = {}  # obstacles held by a drag: index -> where (m, world)
        self._build(scene)
        self.reset(q, dq, t_s)

    # ---- the task -----------------------------------------------------------------------------

    def _build(self, scene: scenes.Scene) -> None:
        """Arrays for ``scene`` (the state is kept while the robot is the same: ``scenes.load_robot``
        gives each thread its own copy of an arm, so an edit built on the live thread is the same robot
        under another object)."""
        same_arm = getattr(self, "scene", None) is not None and self.scene.robot_ref == scene.robot_ref
        self.scene = scene
        robot = scene.load_robot()
        if getattr(self, "robot", None) is not robot:
            old_kin = self.kin if same_arm else None
            self.robot = robot
            self.kin = robot.new_state()
            if old_kin is not None:
                self.kin.q[:] = old_kin.q
                self.kin.dq[:] = old_kin.dq
            try:
                self.chain = robot_chain(robot)
            except UnsupportedChain:
                self.chain = None
            self.chain_scratch = ChainScratch.new(robot.n_joints)
            self.arm = RobotArrays.of(robot)
            self.scratch = Scratch.new(robot.n_joints)
            self.ddq = np.zeros(robot.n_joints)
        task = scene.task()
        self.task = TaskArrays(task.target_position.copy(), task.target_axis.copy(), obstacle_arrays(task.obstacles))
        self.motion = task.motion_arrays(scene.dt_s)
        self.final_target = task.target_position.copy()
        self.gains = scene.gains()
        self.codes = scene.switches.codes()
        self.referee = robots.CollisionReferee(robot, task.obstacles)
        self.obstacle_task = task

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

    def reset(self, q=None, dq=None, t_s: float = 0.0) -> None:
        """Back to ``q``, ``dq`` (default: the scene's start, at rest) at live time ``t_s``."""
        n = self.robot.n_joints
        self.kin.q[:] = np.asarray(self.scene.start if q is None else q, dtype=float)
        start_dq = self.scene.start_velocity if dq is None and self.scene.start_velocity is not None else dq
        self.kin.dq[:] = 0.0 if start_dq is None else np.asarray(start_dq, dtype=float)
        self.t_s = float(t_s)
        self.steps = 0
        self.contact = ""
        with self._lock:
            self.held.clear()  # a drag whose release never came (a closed tab) holds nothing after a reset
        rows = self.window_rows
        self.record = Record.new(rows, n, len(self.robot.segments))
        self.times = np.full(rows, np.nan)
        self.p_tool = np.zeros(3)
        self.reached = False

    # ---- one step -----------------------------------------------------------------------------

    def step(self) -> bool:
        """Integrate one Euler step from the current state; False when a contact stopped it."""
        with self._lock:
            pending, self._pending = self._pending, None
            held = dict(self.held) if self.held else None
        if pending is not None:
            robot_before = self.scene.robot_ref
            self._build(pending[0])
            if self.scene.robot_ref != robot_before:  # another robot: its own start
                self.reset()
        if self.contact:
            return False
        dt = self.scene.dt_s
        if self.motion.moving:
            if place(self.motion, self.task.obstacles, self.final_target, self.t_s):
                self.task.target_position[:] = self.final_target
        if held:  # a drag holds these where the hand is, at rest
            self._hold(held)
        kin = self.kin
        if self.chain is not None:
            chain_kinematics(self.chain, kin, self.chain_scratch)
        else:
            self.robot.kinematics(kin.q, kin.dq, out=kin)
        k = self.steps % self.window_rows
        rec = self.record
        row = RecordRow(rec.scalars[k], rec.margin_upper[k], rec.margin_lower[k], rec.clearance[k])
        compose(kin, self.arm, self.task, self.gains, self.codes, self.ddq, row, self.scratch, dt)
        if pending is not None:  # the first step that uses the edit
            self.latencies_s.append(time.perf_counter() - pending[1])
        rec.q[k] = kin.q
        rec.dq[k] = kin.dq
        rec.p_tool[k] = kin.p_world_tool
        self.times[k] = self.t_s
        self.p_tool = kin.p_world_tool.copy()
        crit = Criteria()
        s = row.scalars
        self.reached = bool(s[S_D] <= crit.reach_tol_m and s[S_SPEED] <= crit.speed_tol_m_s
                            and (not self.codes.orientation or s[S_GAMMA] <= crit.gamma_tol_rad))
        close = [i for i in range(row.clearance.shape[0])
                 if row.clearance[i] <= crit.referee_margin_m + self.arm.segment_slack_m[i]]
        if close:
            if held:
                self.referee.place_obstacles(self.task.obstacles.center.copy())
            elif self.motion.moving:
                self.referee.place_obstacles(self.obstacle_task.obstacle_centers(self.t_s)[0])
            report = self.referee.check(kin.q, segments=close)
            if report.in_collision:
                self.contact = report.link
                return False
        dq, q = kin.dq, kin.q
        dq += dt * self.ddq
        q += dt * dq
        clamp(kin.q, kin.dq, self.arm.lower_rad, self.arm.upper_rad)
        self.t_s += dt
        self.steps += 1
        return True

    def _hold(self, held: dict[int, np.ndarray]) -> None:
        obs = self.task.obstacles
        for i, p in held.items():
            if i >= obs.center.shape[0]:
                continue
            shift = p - obs.center[i]
            obs.p0[i] += shift
            obs.p1[i] += shift
            obs.center[i] = p
            obs.velocity[i] = 0.0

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
    dragged), ``state()`` gives (scene, q, dq, t) to start from; ``on_change(on)`` tells the app
    that live mode went on or off.
    """

    def __init__(self, server, state: Callable[[], tuple], pose: Callable[[np.ndarray], None],
                 draw: Callable[[Trajectory], None], show_obstacles: Callable[[np.ndarray, tuple], None],
                 on_change: Callable[[bool], None]):
        self._state, self._pose, self._draw, self._show_obstacles, self._on_change = \
            state, pose, draw, show_obstacles, on_change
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
            scene, q, dq, t = self._state()
            with self._engine_lock:
                self.engine = LiveEngine(scene, q, dq, t)
            self.paused = False
            self._stop.clear()
            self._thread = threading.Thread(target=self._loop, name="workbench-live", daemon=True)
            self._thread.start()
        else:
            self._stop.set()
            if self._thread is not None:
                self._thread.join(2.0)
            with self._engine_lock:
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
        now = time.monotonic()
        if force_plots or now - getattr(self, "_plots_at", 0.0) >= 1.0 / PLOTS_HZ:
            self._plots_at = now
            self._draw(e.window())
            state = f"contact ({e.contact}): paused" if e.contact else ("reached" if e.reached else "moving")
            self.status_md.content = (f"t = {e.t_s:.2f} s · {state} · d = {np.linalg.norm(e.p_tool - e.final_target):.3f} m"
                                      + (f" · drag→step {1000 * e.latencies_s[-1]:.1f} ms" if e.latencies_s else ""))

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
                if self.paused or e.contact:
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
    from workbench import plots

    def state():
        scene, shown = app.scene, app.shown
        if shown is None or shown.scene.robot_ref != scene.robot_ref:
            return scene, None, None, 0.0
        k = int(np.clip(round(app.playback.t_s / shown.scene.dt_s), 0, len(shown.traj) - 1))
        return scene, shown.traj.q[k], shown.traj.dq[k], float(shown.traj.t[k])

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
        data = plots.plot_data(traj)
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

    return LiveMode(app.server, state, pose, draw, show_obstacles, on_change)
