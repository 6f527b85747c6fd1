"""The viser workbench: a robot arm in the browser, a scene to edit, the movement re-run live.

:class:`App` is the wiring. It owns the scene and connects the parts:

- :mod:`workbench.gui` builds the panels (:class:`workbench.gui.Controls`) and
  :mod:`workbench.stage` the 3D view (:class:`workbench.stage.Stage`); both mirror a scene
  into their handles for the parts a :class:`workbench.sync.Sync` flag names;
- :class:`workbench.edit_queue.EditQueue` turns the user's changes into edits, in the order
  they arrived; each callback (:mod:`workbench.wiring`) turns a GUI value into a scene edit (a
  pure function of :mod:`workbench.edits`) and :meth:`App.edit` stores the new scene, saves it
  (:class:`workbench.saver.Saver`) and submits it to the background
  :class:`workbench.runner.Runner`; nothing integrates in a viser callback;
- the runner's result is drawn by :meth:`App._on_result` (plot arrays from
  :mod:`workbench.plots`, the verdict from :mod:`workbench.verdict`) and handed to
  :class:`workbench.playback.Playback`, which animates it.

Every handle is a server-level one (``server.gui`` / ``server.scene``), which viser shares
across browser tabs, so several tabs see one scene.

Which control makes which edit is :mod:`workbench.wiring`; robots, bundled scenes, survey cases,
uploads, downloads and the served file (the edits that replace the whole scene, and its files)
are :class:`workbench.whole_scenes.WholeScenes`, part of the App.

Test mode (``light=True`` or ``WORKBENCH_TEST_MODE=1``): no shadows and no environment map,
for software WebGL in headless browsers.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import viser

import forcelets
import scenes
from forcelets.planning.replan import describe_replans
from workbench import arrows, edits, goals_view, gui, live, plot_seek, plots, stage, verdict, wiring
from workbench.compare_view import CompareView
from workbench.edit_queue import EditQueue
from workbench.failure_view import FailureView
from workbench.phase import PhaseView
from workbench.playback import Playback, Shown
from workbench.runner import Runner
from workbench.saver import Saver
from workbench.sync import Sync
from workbench.whole_scenes import WholeScenes

__all__ = ["App", "Shown", "Sync", "light_mode_from_env"]

TEST_MODE_ENV = "WORKBENCH_TEST_MODE"
MAX_UPLOAD_BYTES = scenes.MAX_FILE_BYTES  # the scene reader's limit, which every upload is held to


def light_mode_from_env() -> bool:
    return os.environ.get(TEST_MODE_ENV, "").strip().lower() not in ("", "0", "false", "no")


class App(WholeScenes):
    def __init__(self, scene: scenes.Scene | None = None, scene_path: str | Path | None = None,
                 host: str = "127.0.0.1", port: int = 8080, light: bool | None = None, verbose: bool = False,
                 save_debounce_s: float = 0.2, autoplay: bool = True, mbm_problems: str | Path | None = None):
        self.light = light_mode_from_env() if light is None else bool(light)
        self.scene_path = Path(scene_path) if scene_path is not None else None
        self.mbm_problems = mbm_problems  # where mbm: ids are read (None: the user cache; workbench/scene_refs.py)
        if scene is None:
            scene = scenes.load(self.scene_path) if self.scene_path is not None and self.scene_path.exists() \
                else scenes.load_bundled("default")
        self.scene = scene
        self._lock = threading.RLock()  # the scene and the GUI's mirror of it
        self._draw_lock = threading.Lock()
        self._result_cond = threading.Condition()
        self.results = 0  # results drawn
        self.drawn_generation = 0  # the newest run whose result is drawn, all of it
        self.edits = 0
        self.last_error = ""
        self._obstacle_version = 0  # callbacks of removed obstacles' handles carry an older one
        self._closed = False
        self.scenes_by_robot: dict[str, scenes.Scene] = {}  # the scene last shown per robot (Scene.robot)
        self.file_robot = scene.robot_ref  # the served file holds (and follows) scenes of this robot

        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.host = host
        self.port = self.server.get_port()

        # before any handle exists, so that an early browser edit finds them
        self.saver = Saver(self.scene_path, scenes.save, save_debounce_s, on_error=self._on_save_error) \
            if self.scene_path is not None else None
        self.runner = Runner(self._work, self._on_result, self._on_run_error)
        self.queue = EditQueue(self.show_error)

        stage.setup_look(self.server, self.light)
        self.stage = stage.build_stage(self.server, scene, self.light)
        stage.frame_camera(self.server, stage.camera_view(self.stage.arm, scene), move_clients=False)
        self.controls = gui.build_controls(self.server, scene, self.scene_path)
        self.goal_markers = goals_view.GoalMarkers(self.server, self._on_goal_drag)
        self.arrows = arrows.ArrowView(self.server, arrows.build_controls(self.server))
        self.playback = Playback(self.server, self.controls.playback, self.controls.plots, self._pose, playing=autoplay)
        self.failure = FailureView(self.server, self.controls.verdict_md, self.controls.error_md, self.playback,
                                   self.arrows, lambda: [nodes.shape for nodes in self.stage.obstacles])
        self.phase = PhaseView(self.server)
        self.compare = CompareView(self.server, lambda: self.runner.generation)  # pink beside the engine
        plot_seek.install(self.server)
        wiring.wire_controls(self)
        self.live = live.attach(self)  # the Live panel: edits go to the running movement while it is on
        self._mirror(scene, Sync.WHOLE_SCENE)

        self.playback.start()
        self.runner.submit(scene)
        if self.saver is not None and not self.scene_path.exists():
            self.saver.mark(scene)

    # ---- lifecycle ----------------------------------------------------------------------------

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "::", "") else self.host
        return f"http://{host}:{self.port}"

    @property
    def shown(self) -> Shown | None:
        """The drawn result."""
        return self.playback.shown

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self.live.close()
        self.runner.close()
        if self.saver is not None:
            self.saver.close()
        self.playback.close()
        self.failure.close()
        self.phase.close()
        self.compare.close()
        self.server.stop()

    def __enter__(self) -> App:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def wait_results(self, count: int, timeout: float = 20.0) -> bool:
        """Block until ``count`` results in all have been drawn (for tests and benchmarks)."""
        deadline = time.monotonic() + timeout
        with self._result_cond:
            while self.results < count:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._result_cond.wait(remaining)
            return True

    def wait_current(self, timeout: float = 20.0) -> bool:
        """Block until the newest edit's result is drawn: all of it, not only handed to playback."""
        deadline = time.monotonic() + timeout
        with self._result_cond:
            while self.drawn_generation < self.runner.generation:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._result_cond.wait(min(remaining, 0.05))
            return True

    def _mirror(self, scene: scenes.Scene, parts: Sync) -> None:
        """Show ``scene`` in the GUI parts ``parts`` (the app's updates, not edits)."""
        with self.queue.quietly():
            if Sync.OBSTACLES_REBUILD in parts:
                self._obstacle_version += 1  # callbacks of the old handles go stale
                stage.build_obstacle_nodes(self.server, self.stage, scene, self.light)
                gui.build_obstacle_controls(self.server, self.controls, scene)
                wiring.wire_obstacles(self, self._obstacle_version)
            gui.show_scene(self.controls, scene, parts)
            stage.show_scene(self.stage, scene, parts)

    # ---- edits ---------------------------------------------------------------------------------

    def edit(self, fn: Callable[[scenes.Scene], scenes.Scene], sync: Sync = Sync.NONE) -> int | None:
        """Apply a scene edit ``fn(scene) -> scene`` and re-run; returns the run's generation.

        ``sync`` names the GUI parts that show what changed, besides the control that made the
        edit. A failed edit (a ValueError: e.g. a zero axis) leaves the scene as it was and puts
        every input (and the parts of ``sync``) back to it.
        """
        with self._lock:
            old = self.scene
            try:
                new = fn(old)
            except (ValueError, IndexError, KeyError) as exc:
                self.show_error(str(exc))
                self._mirror(old, (sync | Sync.INPUTS) & ~Sync.OBSTACLES_REBUILD)
                return None
            if new is old:
                return None
            return self._commit(new, sync)

    def _commit(self, new: scenes.Scene, sync: Sync = Sync.NONE) -> int:
        self.scene = new
        self.edits += 1
        if sync:
            self._mirror(new, sync)
        self._save(new)
        self._clear_error()
        if self.live.on:  # live mode: the running movement takes the edit at its next step
            self.live.set_scene(new)
            return self.runner.generation
        return self.runner.submit(new)

    def add_obstacle(self, kind: str = "cylinder") -> int | None:
        return self.edit(lambda s: edits.add_obstacle(s, kind), Sync.OBSTACLES_REBUILD)

    def remove_obstacle(self, index: int) -> int | None:
        return self.edit(lambda s: edits.remove_obstacle(s, index), Sync.OBSTACLES_REBUILD)

    def set_gain(self, name: str, value: float) -> int | None:
        return self.edit(lambda s: edits.set_gain(s, name, value), Sync.GAINS)

    def set_all_gains(self, gains: forcelets.Gains) -> int | None:
        return self.edit(lambda s: edits.set_all_gains(s, gains), Sync.GAINS)

    def move_target(self, position=None, axis=None) -> int | None:
        return self.edit(lambda s: edits.move_target(s, position, axis), Sync.TARGET | Sync.TARGET_GIZMO)

    def move_obstacle(self, index: int, position=None, wxyz=None) -> int | None:
        return self.edit(lambda s: edits.move_obstacle(s, index, position, wxyz),
                         Sync.OBSTACLE_INPUTS | Sync.OBSTACLE_GIZMOS)

    # ---- callbacks (thin) ----------------------------------------------------------------------

    def _on_target_gizmo(self, event, pose=None) -> None:
        if self.queue.syncing():
            return
        position, wxyz = pose if pose is not None else wiring.gizmo_pose(self.stage.target_gizmo)
        self.edit(lambda s: edits.move_target(s, position=position, axis=edits.axis_from_wxyz(wxyz)), Sync.TARGET)

    def _on_obstacle_gizmo(self, i: int, version: int, event, pose=None) -> None:
        if self.queue.syncing() or version != self._obstacle_version:
            return
        with self._lock:
            if i >= len(self.stage.obstacles) or version != self._obstacle_version:
                return
            gizmo = self.stage.obstacles[i].gizmo
            position, wxyz = pose if pose is not None else wiring.gizmo_pose(gizmo)
            if self.live.on:  # the gizmo shows the obstacle now: its motion's reference moves (live.py)
                position = self.live.drag_obstacle(self.scene, i, position, getattr(event, "phase", "end")) \
                    .obstacles[i].center
            self.edit(lambda s: edits.move_obstacle(s, i, position, wxyz), Sync.OBSTACLE_INPUTS)
            if getattr(event, "phase", "") == "end":  # a cylinder by its axis keeps only that: snap to it
                obs = self.scene.obstacles[i]
                with self.queue.quietly():
                    gizmo.wxyz = tuple(edits.obstacle_wxyz(obs))

    def add_goal(self) -> None:
        """A goal of the user's own, above the middle of the drawn movement's straight route."""
        shown = self.shown
        p_start = shown.traj.p_tool[0] if shown is not None else self.scene.target_position
        position = goals_view.new_goal_position(p_start, self.scene.target_position)
        self.edit(lambda s: goals_view.add_goal(s, self.goal_markers.goals, position), Sync.SWITCHES)

    def _on_goal_drag(self, i: int, position) -> None:
        self.edit(lambda s: goals_view.place_goal(s, self.goal_markers.goals, i, position), Sync.SWITCHES)

    def _obstacle_input(self, event, i: int, version: int, fn: Callable[[scenes.Scene], scenes.Scene],
                        sync: Sync) -> None:
        if self.queue.syncing() or version != self._obstacle_version:
            return
        with self._lock:
            if version == self._obstacle_version:
                self.queue.user(event, self.edit, fn, sync)

    # ---- messages ------------------------------------------------------------------------------

    def show_error(self, message: str, client: viser.ClientHandle | None = None) -> None:
        """Show an error in the page (an error field, and a notification to the client that caused it).

        The message holds a file name and values from the file: the error field, which every tab
        shows, puts it in a code span (shown as text, never as markup); a notification is text."""
        self.last_error = message
        error_md = self.controls.error_md
        error_md.content = f"**Error:** {verdict.literal(message)}"
        error_md.visible = True
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            try:
                c.add_notification("Workbench", message, color="red", auto_close_seconds=8.0)
            except Exception:  # noqa: BLE001 - a closing tab
                pass

    def _clear_error(self) -> None:
        if self.controls.error_md.visible:
            self.controls.error_md.visible = False
            self.last_error = ""

    # ---- running and drawing -------------------------------------------------------------------

    def _work(self, scene: scenes.Scene, should_stop: Callable[[], bool]) -> forcelets.Trajectory:
        return scenes.simulate(scene, should_stop=should_stop)

    def _pose(self, shown: Shown, k: int) -> None:
        """Row ``k`` of the drawn movement: the arm, and the forcelets' arrows (workbench/arrows.py)."""
        stage.pose(self.stage.arm, shown, k)
        if shown.traj.replans:  # the route followed then (beyond the paper: replanned under a moving obstacle)
            stage.draw_route_at(self.stage, shown.scene.load_robot(), shown.traj, float(shown.traj.t[k]))
        try:
            self.arrows.show(shown, k)
        except Exception as exc:  # noqa: BLE001 - the arrows never stop playback; the page says why
            self.arrows.failed(exc)

    def _on_run_error(self, generation: int, scene: scenes.Scene, exc: BaseException) -> None:
        self.controls.verdict_md.content = verdict.error_markdown(f"{type(exc).__name__}: {exc}")
        with self._result_cond:
            self.results += 1
            self._result_cond.notify_all()

    def _on_result(self, generation: int, scene: scenes.Scene, traj: forcelets.Trajectory, elapsed_s: float) -> None:
        """Draw a finished run (the runner's thread): plots first, then the rest."""
        c = self.controls
        with self._draw_lock:
            shown = self.shown
            if shown is not None and generation < shown.generation:
                return
            rate_limits = scene.load_robot().rate_limits
            peaks = plots.movement_peaks(traj) if rate_limits is not None else None
            data = plots.plot_data(traj, rate_limits=rate_limits, peaks=peaks)
            t_play = min(self.playback.t_s, float(traj.t[-1]))
            with self.server.atomic():
                for key, handle in c.plots.items():
                    handle.data = plots.with_playhead(data[key], t_play)
            c.plots["clearance"].visible = plots.has_obstacle_data(data)
            for key in plots.RATE_PLOT_KEYS:
                c.plots[key].visible = plots.has_rate_data(data)
            rate_line = verdict.rate_line(traj, rate_limits, peaks)
            c.verdict_md.content = verdict.markdown(traj.verdict, 1000.0 * elapsed_s, scene.name) + (
                "\n\n" + goals_view.verdict_line(traj) if traj.plan is not None else "") + (
                "\n\n" + rate_line if rate_line else "") + (
                "\n\n" + describe_replans(traj.replans) if traj.replans else "")
            self.goal_markers.show(traj)
            stage.draw_path(self.stage, traj.p_tool)
            stage.draw_route_at(self.stage, scene.load_robot(), traj, t_play)  # after its replans, at the playhead
            poser = self.stage.arm.poser
            quats = poser.quaternions(traj.q) if poser.fast else np.zeros((len(traj), 0, 4))
            shown = Shown(generation, scene, traj, quats, data, elapsed_s)
            self.failure.show(shown)  # explained on a thread of its own (first: wait_current then sees it pending)
            self.playback.show(shown)
            self.phase.show(shown)  # drawn on a thread of its own
            self.compare.show(shown)  # planned by pink on a thread of its own, when the box is ticked
        with self._result_cond:
            self.results += 1
            self.drawn_generation = max(self.drawn_generation, generation)
            self._result_cond.notify_all()
