"""The viser workbench: CoRA in the browser, a scene to edit, the movement re-run live.

:class:`App` holds the viser server and its handles. Every handle is a
server-level one (``server.gui`` / ``server.scene``), which viser shares
across browser tabs, so several tabs see one scene. The callbacks are thin:
each turns a GUI value into a scene edit (a pure function of
:mod:`workbench.edits`), stores the new scene and submits it to the
background :class:`workbench.runner.Runner`; the runner's result is drawn by
:meth:`App._on_result` (plot arrays from :mod:`workbench.plots`, the verdict
text from :mod:`workbench.verdict`). Nothing integrates in a viser callback.

Test mode (``light=True`` or ``WORKBENCH_TEST_MODE=1``): no shadows and no
environment map, for software WebGL in headless browsers.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import viser
import yourdfpy
from viser.extras import ViserUrdf

import forcelets
import robots
from workbench import edits, engine, plots, verdict
from workbench.engine import MAX_FILE_BYTES
from workbench.poser import Poser
from workbench.runner import Runner
from workbench.saver import Saver
from workbench.uploads import limit_uploads

TEST_MODE_ENV = "WORKBENCH_TEST_MODE"
MAX_UPLOAD_BYTES = MAX_FILE_BYTES  # the scene reader's limit (scenes.MAX_FILE_BYTES), by its older name here
PLAYBACK_HZ = 30.0
PLAYHEAD_HZ = 8.0  # plot marker updates while playing (each resends the plot arrays)

TABLE_COLOR = (205, 185, 150)
OBSTACLE_COLOR = (110, 125, 150)
TARGET_COLOR = (220, 40, 40)
AXIS_COLOR = (255, 150, 0)
GRASP_COLOR = (30, 170, 60)
PATH_COLOR = (30, 110, 220)

GROUP_TITLES = {"reaching": "Reaching", "orientation": "Orientation", "obstacles": "Obstacles",
                "damping": "Damping", "joint_limits": "Joint limits"}

HELP = f"""\
**Drag** the red target (its gizmo moves it; the rings turn the orange object axis, which the
gripper's green grasp axis aligns with) and every obstacle. Add and remove obstacles and change
their sizes in *Scene*; tune gains and switch forcelets in *Gains*. Every edit re-runs the
integration in the background (a newer edit cancels an older run) and redraws.

The blue line is the tool's path. *Playback* animates the arm along the movement.

**Plots** (the dashed line marks the playback time):
- *d, γ*: distance of the tool point to the target (m) and angle between grasp and object axis (rad).
- *w_γ*: the coupling weight that lets orientation act as the distance shrinks.
- *joint-limit margin*: min over joints of min(δ⁺, δ⁻), the distance to the nearest joint limit.
- *clearance*: min over the arm's segments of the distance to the nearest obstacle (capsules).
- *forcelet magnitudes*: ‖F‖ of each forcelet's share of θ̈ (obstacles: Σ f_obs).

**Verdict**: reached / collision (with the link) / joint limit / timeout / stuck / diverged, with
the minimum exact clearance, minimum joint margin, clamp events, final distance and γ.

Scene files: *Download* saves the scene as YAML, *Open* loads one (at most {MAX_FILE_BYTES} bytes). When
the workbench serves a file, that file follows every edit.
"""


def light_mode_from_env() -> bool:
    return os.environ.get(TEST_MODE_ENV, "").strip().lower() not in ("", "0", "false", "no")


def _step_for(lo: float, hi: float) -> float:
    span = max(hi - lo, 1e-9)
    return 10.0 ** math.floor(math.log10(span / 400.0))


@dataclasses.dataclass
class Shown:
    """What is drawn: the result of one run."""

    generation: int
    scene: Any
    traj: forcelets.Trajectory
    quats: np.ndarray  # (N, M, 4) joint frame quaternions
    plot_data: dict[str, tuple[np.ndarray, ...]]
    elapsed_s: float


def _gizmo_pose(gizmo) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(position, wxyz) of a transform-controls handle, as plain tuples."""
    return tuple(float(v) for v in gizmo.position), tuple(float(v) for v in gizmo.wxyz)


class App:
    def __init__(self, scene=None, scene_path: str | Path | None = None, host: str = "127.0.0.1",
                 port: int = 8080, light: bool | None = None, verbose: bool = False,
                 save_debounce_s: float = 0.2, autoplay: bool = True):
        self.light = light_mode_from_env() if light is None else bool(light)
        self.scene_path = Path(scene_path) if scene_path is not None else None
        if scene is None:
            scene = engine.load(self.scene_path) if self.scene_path is not None and self.scene_path.exists() \
                else engine.default_scene()
        self.scene = scene
        self._lock = threading.RLock()  # the scene and the GUI's mirror of it
        self._draw_lock = threading.Lock()
        self._local = threading.local()  # .syncing: programmatic GUI updates, not edits
        self._arrived: collections.deque = collections.deque()  # user edits in arrival order, see _on_change
        self._arrived_lock = threading.Lock()
        self._result_cond = threading.Condition()
        self.results = 0  # results drawn
        self.edits = 0
        self.shown: Shown | None = None
        self.last_error = ""
        self._obstacle_version = 0
        self._closed = False

        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.host = host
        self.port = self.server.get_port()

        # before any handle exists, so that an early browser edit finds them
        self.saver = Saver(self.scene_path, engine.save, save_debounce_s, on_error=self._on_save_error) \
            if self.scene_path is not None else None
        self.runner = Runner(self._work, self._on_result, self._on_run_error)
        self._t_play = 0.0
        self._last_playhead = 0.0
        self._playhead_pending: float | None = None

        self._setup_look()
        self._build_scene_nodes()
        self._build_gui()
        self._sync_all()

        self._playing = autoplay
        if not autoplay:
            self.play_button.label, self.play_button.icon = "Play", viser.Icon.PLAYER_PLAY
        self._stop = threading.Event()
        self._player = threading.Thread(target=self._play_loop, name="workbench-playback", daemon=True)
        self._player.start()
        self.runner.submit(self.scene)
        if self.saver is not None and not self.scene_path.exists():
            self.saver.mark(self.scene)

    # ---- lifecycle ----------------------------------------------------------------------------

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "::", "") else self.host
        return f"http://{host}:{self.port}"

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._stop.set()
        self.runner.close()
        if self.saver is not None:
            self.saver.close()
        self._player.join(2.0)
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
        """Block until the drawn result is that of the newest edit."""
        deadline = time.monotonic() + timeout
        with self._result_cond:
            while self.shown is None or self.shown.generation < self.runner.generation:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                self._result_cond.wait(min(remaining, 0.05))
            return True

    # ---- the look -----------------------------------------------------------------------------

    def _setup_look(self) -> None:
        s = self.server
        s.gui.configure_theme(control_width="large", dark_mode=False, show_logo=False)
        s.initial_camera.position = (0.95, -1.25, 0.85)
        s.initial_camera.look_at = (0.3, -0.1, 0.2)
        if self.light:
            s.scene.configure_environment_map(hdri=None)
            s.scene.configure_default_lights(enabled=True, cast_shadow=False)
            s.scene.add_light_ambient("/ambient", intensity=1.2)
        else:
            s.scene.configure_default_lights(enabled=True, cast_shadow=True)

    def _build_scene_nodes(self) -> None:
        s = self.server.scene
        shadows = not self.light
        s.add_box("/table", color=TABLE_COLOR, dimensions=(1.6, 2.2, 0.02), position=(0.45, -0.25, -0.01),
                  cast_shadow=False, receive_shadow=shadows)
        s.add_grid("/table_grid", width=1.6, height=2.2, cell_size=0.1, position=(0.45, -0.25, 0.0005),
                   plane="xy", cell_color=(170, 150, 120), section_color=(140, 120, 95), shadow_opacity=0.0)
        self._build_robot(self.scene)
        # the target: a gizmo with a ball and the object axis along its local z
        self.target_gizmo = s.add_transform_controls("/target", scale=0.18, line_width=2.0, depth_test=False)
        s.add_icosphere("/target/ball", radius=0.018, color=TARGET_COLOR, cast_shadow=shadows)
        s.add_line_segments("/target/axis", np.array([[[0, 0, -0.09], [0, 0, 0.09]]]), AXIS_COLOR,
                            thickness=0.007)
        s.add_arrows("/target/axis_head", np.array([[[0, 0, 0.07], [0, 0, 0.11]]]), AXIS_COLOR,
                     shaft_radius=0.004, head_radius=0.01, head_length=0.025)
        self._on_change(self.target_gizmo, self._on_target_gizmo, _gizmo_pose)
        self.path_line = s.add_line_segments("/path", np.zeros((1, 2, 3)), PATH_COLOR, thickness=0.006)
        self.obstacle_gizmos: list = []
        self.obstacle_shapes: list = []

    def _build_robot(self, scene) -> None:
        """The arm from its URDF, with the grasp axis riding on the tool frame."""
        s = self.server.scene
        self.display_robot = robots.load(scene.robot_ref)  # for drawing; the engine has its own
        self._robot_ref = scene.robot_ref
        urdf = yourdfpy.URDF.load(str(self.display_robot.urdf_path))
        self.urdf_view = ViserUrdf(self.server, urdf, root_node_name="/robot")
        self.poser = Poser(self.urdf_view, self.display_robot.joint_names)
        self.poser.apply(q=np.asarray(scene.start, dtype=float))
        tool_frame = self.poser.frame_of_link.get(self.display_robot.tool_frame)
        axis = self.display_robot.grasp_axis_in_tool
        grasp_pts = np.array([[-0.07 * axis, 0.07 * axis]])
        if tool_frame is not None:  # rides along with the arm, no per-frame work
            self.grasp_axis = s.add_line_segments(f"{tool_frame.name}/grasp_axis", grasp_pts, GRASP_COLOR,
                                                  thickness=0.006)
        else:  # pragma: no cover - a robot whose tool is not a link
            self.grasp_axis = s.add_line_segments("/grasp_axis", grasp_pts, GRASP_COLOR, thickness=0.006)

    def _obstacle_nodes(self, scene) -> None:
        """(Re)build the obstacles' gizmos and shapes."""
        s = self.server.scene
        for g in self.obstacle_gizmos:
            g.remove()
        self.obstacle_gizmos, self.obstacle_shapes = [], []
        version = self._obstacle_version
        shadows = not self.light
        for i, obs in enumerate(scene.obstacles):
            gizmo = s.add_transform_controls(f"/obstacles/{i}", scale=0.16, line_width=2.0, depth_test=False,
                                             disable_rotations=isinstance(obs, robots.Sphere),
                                             position=tuple(obs.center), wxyz=tuple(edits.obstacle_wxyz(obs)))
            name = f"/obstacles/{i}/shape"
            if isinstance(obs, robots.Cylinder):
                shape = s.add_cylinder(name, radius=obs.radius, height=obs.length, color=OBSTACLE_COLOR,
                                       cast_shadow=shadows, receive_shadow=shadows)
            elif isinstance(obs, robots.Sphere):
                shape = s.add_icosphere(name, radius=obs.radius, color=OBSTACLE_COLOR, cast_shadow=shadows,
                                        receive_shadow=shadows)
            else:
                shape = s.add_box(name, color=OBSTACLE_COLOR, dimensions=tuple(obs.size), cast_shadow=shadows,
                                  receive_shadow=shadows)
            self._on_change(gizmo, lambda event, pose, i=i, v=version: self._on_obstacle_gizmo(i, v, event, pose),
                            _gizmo_pose)
            self.obstacle_gizmos.append(gizmo)
            self.obstacle_shapes.append(shape)

    # ---- the GUI ------------------------------------------------------------------------------

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.add_markdown("**Attractor Workbench** · CoRA")
        self.verdict_md = gui.add_markdown("### integrating…")
        self.error_md = gui.add_markdown("", visible=False)

        with gui.add_folder("Playback"):
            self.play_button = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE)
            self.play_button.on_click(lambda _: self.toggle_play())
            self.time_slider = gui.add_slider("Time (s)", min=0.0, max=1.0, step=0.025, initial_value=0.0)
            self.time_slider.on_update(lambda _: self._on_time_slider())
            self.speed_slider = gui.add_slider("Speed (×)", min=0.1, max=4.0, step=0.1, initial_value=1.0)
            self.loop_box = gui.add_checkbox("Loop", True)

        tabs = gui.add_tab_group()
        with tabs.add_tab("Scene", viser.Icon.CUBE):
            self._build_scene_tab()
        with tabs.add_tab("Gains", viser.Icon.ADJUSTMENTS):
            self._build_gains_tab()
        with tabs.add_tab("Help", viser.Icon.HELP):
            gui.add_markdown(HELP)

        self.plot_panel = gui.add_panel()
        self.plot_handles: dict[str, Any] = {}
        with self.plot_panel.add_tab("Plots", viser.Icon.CHART_LINE):
            for plot in plots.PLOTS:
                self.plot_handles[plot.key] = gui.add_uplot(
                    plots.with_playhead(plots.empty_data(plot), 0.0), plot.uplot_series(), title=plot.title,
                    scales=plot.uplot_scales(), axes=plot.uplot_axes(), aspect=2.0)
        self.plot_panel.dock_left()
        self.plot_panel.set_width(440)
        gui.main_panel.dock_right()  # the 3D view between the two panels

    def _build_scene_tab(self) -> None:
        gui = self.server.gui
        with gui.add_folder("Scene file"):
            names = engine.bundled_names()
            self.scene_dropdown = gui.add_dropdown("Bundled", tuple(names),
                                                   initial_value=self.scene.name if self.scene.name in names
                                                   else names[0])
            self._on_change(self.scene_dropdown, lambda ev, value: self._user(ev, self.load_bundled, value))
            self.reload_button = gui.add_button("Load bundled scene", icon=viser.Icon.REFRESH,
                                                hint="load the selected bundled scene again (drops your edits)")
            self.reload_button.on_click(lambda ev: self._user(ev, self.load_bundled, self.scene_dropdown.value))
            self.case_text = gui.add_text("Survey case id", "",
                                          hint="a case of the systematic survey, e.g. s2-t17-o13 "
                                               "(start s0..5, target t0..27, obstacle o0..26)")
            self.case_button = gui.add_button("Load survey case", icon=viser.Icon.LIST_SEARCH)
            self.case_button.on_click(lambda ev: self._user(ev, self.load_case, self.case_text.value))
            self.upload_button = gui.add_upload_button("Open scene file…", icon=viser.Icon.UPLOAD,
                                                       mime_type=".yaml,.yml,.json,text/yaml,application/json",
                                                       hint=f"a YAML scene file, at most {MAX_FILE_BYTES} bytes")
            self.upload_button.on_upload(self._on_upload)
            # refused as it arrives, not once viser holds all of it
            limit_uploads(self.server, self.upload_button, MAX_FILE_BYTES, self._on_upload_refused)
            self.download_button = gui.add_button("Download scene", icon=viser.Icon.DOWNLOAD)
            self.download_button.on_click(lambda ev: self.download(ev.client))
            where = f"editing {verdict.literal(self.scene_path)} (saved as you edit)" if self.scene_path else \
                "not saved to a file: download to keep it"
            self.file_md = gui.add_markdown(f"<small>{where}</small>")
            self.duration_slider = gui.add_slider("Time limit (s)", min=1.0,
                                                  max=max(120.0, float(self.scene.duration_s)), step=1.0,
                                                  initial_value=float(self.scene.duration_s))
            self._on_change(self.duration_slider, lambda ev, value: self._user(
                ev, self.edit, lambda s: edits.set_duration(s, value)))

        with gui.add_folder("Target"):
            self.target_pos = gui.add_vector3("Position (m)", tuple(self.scene.target_position), step=0.01)
            self._on_change(self.target_pos, lambda ev, value: self._user(
                ev, self.edit, lambda s: edits.move_target(s, position=value), "target", "target_gizmo"))
            self.target_axis = gui.add_vector3("Object axis", tuple(self.scene.target_axis), step=0.01)
            self._on_change(self.target_axis, lambda ev, value: self._user(
                ev, self.edit, lambda s: edits.move_target(s, axis=value), "target", "target_gizmo"))

        self.obstacles_folder = gui.add_folder("Obstacles")
        with self.obstacles_folder:
            self.add_kind = gui.add_dropdown("New obstacle", edits.OBSTACLE_KINDS, initial_value="cylinder")
            self.add_button = gui.add_button("Add obstacle", icon=viser.Icon.PLUS)
            self.add_button.on_click(lambda ev: self._user(ev, self.add_obstacle, self.add_kind.value))
        self.obstacle_folders: list = []
        self.obstacle_inputs: list[dict[str, Any]] = []

    def _build_obstacle_gui(self, scene) -> None:
        gui = self.server.gui
        for f in self.obstacle_folders:
            f.remove()
        self.obstacle_folders, self.obstacle_inputs = [], []
        version = self._obstacle_version
        with self.obstacles_folder:
            for i, obs in enumerate(scene.obstacles):
                folder = gui.add_folder(f"Obstacle {edits.obstacle_label(i, obs)}")
                inputs: dict[str, Any] = {}
                with folder:
                    inputs["center"] = gui.add_vector3("Centre (m)", tuple(obs.center), step=0.01)
                    self._on_change(inputs["center"], lambda ev, x, i=i, v=version: self._obstacle_input(
                        ev, i, v, "center", x))
                    if hasattr(obs, "axis"):
                        inputs["axis"] = gui.add_vector3("Axis", tuple(obs.axis), step=0.01)
                        self._on_change(inputs["axis"], lambda ev, x, i=i, v=version: self._obstacle_input(
                            ev, i, v, "axis", x))
                    if hasattr(obs, "radius"):
                        inputs["radius"] = self._slider("Radius (m)", 0.005, 0.4, 0.005, float(obs.radius))
                        self._on_change(inputs["radius"], lambda ev, x, i=i, v=version: self._obstacle_input(
                            ev, i, v, "radius", x))
                    if hasattr(obs, "length"):
                        inputs["length"] = self._slider("Length (m)", 0.01, 1.5, 0.01, float(obs.length))
                        self._on_change(inputs["length"], lambda ev, x, i=i, v=version: self._obstacle_input(
                            ev, i, v, "length", x))
                    if hasattr(obs, "size"):
                        for k, axis_name in enumerate("xyz"):
                            key = f"size_{axis_name}"
                            inputs[key] = self._slider(f"Size {axis_name} (m)", 0.01, 1.5, 0.01,
                                                       float(obs.size[k]))
                            self._on_change(inputs[key], lambda ev, x, i=i, v=version, key=key:
                                            self._obstacle_input(ev, i, v, key, x))
                    inputs["remove"] = remove = gui.add_button("Remove", icon=viser.Icon.TRASH, color="red")
                    remove.on_click(lambda ev, i=i, v=version: self._user(
                        ev, self.remove_obstacle, i) if v == self._obstacle_version else None)
                self.obstacle_folders.append(folder)
                self.obstacle_inputs.append(inputs)

    def _slider(self, label: str, lo: float, hi: float, step: float, value: float):
        """A slider whose range takes in ``value`` (a scene file may hold any positive size)."""
        return self.server.gui.add_slider(label, min(lo, value), max(hi, value), step, value)

    def _build_gains_tab(self) -> None:
        gui = self.server.gui
        with gui.add_folder("Forcelets"):
            self.switch_boxes = {}
            for name, label in (("reaching", "Reaching"), ("orientation", "Orientation"),
                                ("coupling", "Coupling (orientation waits for reaching)"),
                                ("obstacles", "Obstacle avoidance")):
                box = gui.add_checkbox(label, bool(getattr(self.scene.switches, name)))
                self._on_change(box, lambda ev, value, name=name: self._user(
                    ev, self.edit, lambda s: edits.set_switch(s, name, bool(value))))
                self.switch_boxes[name] = box
            self.damping_dropdown = gui.add_dropdown("Damping", tuple(forcelets.DAMPING_MODES),
                                                     initial_value=self.scene.switches.damping)
            self._on_change(self.damping_dropdown, lambda ev, value: self._user(
                ev, self.edit, lambda s: edits.set_switch(s, "damping", value)))
            self.limits_dropdown = gui.add_dropdown("Joint limits", ("combined", "simple", "clip"),
                                                    initial_value=self.scene.switches.joint_limits)
            self._on_change(self.limits_dropdown, lambda ev, value: self._user(
                ev, self.edit, lambda s: edits.set_switch(s, "joint_limits", value)))
        self.presets = presets = gui.add_button_group("Gains", ("Defaults", "Paper values"))
        presets.on_click(lambda ev: self._user(
            ev, self.set_all_gains, forcelets.Gains() if ev.target.value == "Defaults" else forcelets.PAPER))
        self.gain_sliders: dict[str, Any] = {}
        gains = engine.scene_gains(self.scene).flat()
        for group, cls in forcelets.GAIN_GROUPS.items():
            with gui.add_folder(GROUP_TITLES.get(group, group), expand_by_default=group == "reaching"):
                for name in cls._fields:
                    unit, lo, hi = forcelets.gain_meta(name)
                    value = gains[name]
                    label = f"{name} ({unit})" if unit else name
                    slider = gui.add_slider(label, min=min(lo, value), max=max(hi, value), step=_step_for(lo, hi),
                                            initial_value=value, hint=f"{group}: {name}" + (f" in {unit}" if unit
                                                                                             else ""))
                    self._on_change(slider, lambda ev, value, name=name: self._user(
                        ev, self.edit, lambda s: edits.set_gain(s, name, value)))
                    self.gain_sliders[name] = slider

    # ---- GUI mirror of the scene ---------------------------------------------------------------

    def _syncing(self) -> bool:
        return getattr(self._local, "syncing", False)

    def _quietly(self, fn: Callable[[], None]) -> None:
        """Run GUI updates whose own callbacks must not count as edits."""
        previous = self._syncing()
        self._local.syncing = True
        try:
            fn()
        finally:
            self._local.syncing = previous

    def _sync_all(self) -> None:
        self._quietly(lambda: self._sync(self.scene, ("gains", "switches", "target", "target_gizmo",
                                                      "file", "obstacles_rebuild")))

    def _sync(self, scene, parts) -> None:
        if "gains" in parts:
            for name, value in engine.scene_gains(scene).flat().items():
                slider = self.gain_sliders[name]
                if value < slider.min:
                    slider.min = value
                if value > slider.max:
                    slider.max = value
                slider.value = value
        if "switches" in parts:
            for name, box in self.switch_boxes.items():
                box.value = bool(getattr(scene.switches, name))
            self.damping_dropdown.value = scene.switches.damping
            self.limits_dropdown.value = scene.switches.joint_limits
        if "target" in parts:
            self.target_pos.value = tuple(float(v) for v in scene.target_position)
            axis = np.asarray(scene.target_axis, dtype=float)
            self.target_axis.value = tuple(float(v) for v in axis / np.linalg.norm(axis))
        if "target_gizmo" in parts:
            self.target_gizmo.position = tuple(float(v) for v in scene.target_position)
            self.target_gizmo.wxyz = tuple(edits.wxyz_from_axis(scene.target_axis))
        if "file" in parts:
            if scene.name in self.scene_dropdown.options:
                self.scene_dropdown.value = scene.name
            if float(scene.duration_s) > self.duration_slider.max:
                self.duration_slider.max = float(scene.duration_s)
            self.duration_slider.value = float(scene.duration_s)
        if "obstacles_rebuild" in parts:
            self._obstacle_version += 1  # callbacks of the old handles go stale
            self._obstacle_nodes(scene)
            self._build_obstacle_gui(scene)
        else:
            for i, obs in enumerate(scene.obstacles):
                if "obstacle_inputs" in parts:
                    self._sync_obstacle_inputs(i, obs)
                if "obstacle_gizmos" in parts:
                    self.obstacle_gizmos[i].position = tuple(obs.center)
                    self.obstacle_gizmos[i].wxyz = tuple(edits.obstacle_wxyz(obs))
                if "obstacle_shapes" in parts:
                    self._sync_obstacle_shape(i, obs)

    def _sync_obstacle_inputs(self, i: int, obs) -> None:
        inputs = self.obstacle_inputs[i]
        inputs["center"].value = tuple(float(v) for v in obs.center)
        if "axis" in inputs:
            inputs["axis"].value = tuple(float(v) for v in obs.axis)
        for key in ("radius", "length"):
            if key in inputs:
                inputs[key].value = float(getattr(obs, key))
        if hasattr(obs, "size"):
            for k, axis_name in enumerate("xyz"):
                inputs[f"size_{axis_name}"].value = float(obs.size[k])

    def _sync_obstacle_shape(self, i: int, obs) -> None:
        shape = self.obstacle_shapes[i]
        if isinstance(obs, robots.Cylinder):
            shape.radius = float(obs.radius)
            shape.height = float(obs.length)
        elif isinstance(obs, robots.Sphere):
            shape.radius = float(obs.radius)
        else:
            shape.dimensions = tuple(float(v) for v in obs.size)

    # ---- edits ---------------------------------------------------------------------------------

    def _on_change(self, handle, apply: Callable[[Any, Any], None],
                   snapshot: Callable[[Any], Any] = lambda handle: handle.value) -> None:
        """Call ``apply(event, value)`` when the user changes ``handle``, in the order the changes
        arrived and each with its own value.

        viser runs plain callbacks on a 32-thread pool, so two edits in quick succession (a dragged
        slider, a burst over the websocket) may run in either order, and a callback that reads
        ``handle.value`` sees the newest value, not its own. The scene could then hold, for a while,
        a mix that the user never had (one control's newest value, another's older one), and a
        SIGKILL could leave that mix in the file. So an ``async`` recorder, which viser awaits on
        its event loop as each message arrives, notes (apply, event, value) in a queue; the pooled
        callback then applies everything queued so far, oldest first, under one lock. A value set
        by the app or a test (``client_id`` None: viser calls the callbacks at once in the setting
        thread) is applied at once.
        """

        async def record(event) -> None:
            if event.client_id is not None:
                self._arrived.append((apply, event, snapshot(handle)))

        def run(event) -> None:
            if event.client_id is None:
                apply(event, snapshot(handle))
                return
            with self._arrived_lock:
                while self._arrived:
                    fn, ev, value = self._arrived.popleft()
                    try:
                        fn(ev, value)
                    except Exception as exc:  # noqa: BLE001 - shown; the edits queued after it still apply
                        self.show_error(str(exc), getattr(ev, "client", None))

        handle.on_update(record)  # first: viser awaits it before it hands `run` to the pool
        handle.on_update(run)

    def _user(self, event, fn, *args):
        """A GUI callback: ignored while the app itself is updating the GUI."""
        if self._syncing():
            return None
        try:
            return fn(*args)
        except Exception as exc:  # noqa: BLE001 - shown, never crashes the callback thread
            self.show_error(str(exc), getattr(event, "client", None))
            return None

    def edit(self, fn: Callable[[Any], Any], *sync_parts: str) -> int | None:
        """Apply a scene edit ``fn(scene) -> scene`` and re-run; returns the run's generation.

        ``sync_parts`` name the GUI parts mirroring what changed (see :meth:`_sync`).
        A failed edit (a ValueError: e.g. a zero axis) leaves the scene as it was.
        """
        with self._lock:
            old = self.scene
            try:
                new = fn(old)
            except (ValueError, IndexError, KeyError) as exc:
                self.show_error(str(exc))
                self._quietly(lambda: self._sync(old, sync_parts or ("target",)))
                return None
            if new is old:
                return None
            return self._commit(new, sync_parts)

    def _commit(self, new, sync_parts=()) -> int:
        self.scene = new
        self.edits += 1
        if sync_parts:
            self._quietly(lambda: self._sync(new, sync_parts))
        if self.saver is not None:
            self.saver.mark(new)
        self._clear_error()
        return self.runner.submit(new)

    def replace_scene(self, scene) -> int:
        """Replace the whole scene (loaded or bundled) and mirror it in the GUI."""
        with self._lock:
            if scene.robot_ref != self._robot_ref:  # another robot: redraw the arm
                with self._draw_lock:
                    self.shown = None
                    self.server.scene.remove_by_name("/robot")
                    self._build_robot(scene)
            self.scene = scene
            self._sync_all()
            return self._commit(scene)

    def load_bundled(self, name: str) -> int | None:
        return self.replace_scene(engine.load_bundled(name))

    def load_case(self, case_id: str) -> int | None:
        case_id = str(case_id).strip()
        if not case_id:
            raise ValueError("type a survey case id first")
        try:
            scene = engine.survey_case(case_id)
        except (KeyError, ValueError) as exc:
            raise ValueError(f"no survey case '{case_id}': {exc}") from None
        return self.replace_scene(scene)

    def upload(self, name: str, content: bytes, client=None) -> int | None:
        """Load an uploaded scene file; a bad one shows its error and changes nothing.

        The bytes go to the scene reader as they are: it refuses a file over MAX_FILE_BYTES and
        one that is not UTF-8 text, in the words `workbench run` uses too."""
        fmt = "json" if name.lower().endswith(".json") else "yaml"
        try:
            scene = engine.loads(content, fmt)
        except engine.SceneError as exc:
            self.show_error(f"{name}: {exc}", client)
            return None
        except Exception as exc:  # noqa: BLE001 - any parser failure is a bad file
            self.show_error(f"{name}: {type(exc).__name__}: {exc}", client)
            return None
        return self.replace_scene(scene)

    def download(self, client=None) -> bytes:
        """Send the scene as a YAML file to a client (every client when None); returns the bytes."""
        with self._lock:
            scene = self.scene
        content = engine.dumps(scene).encode("utf-8")
        filename = f"{scene.name or 'scene'}.yaml"
        if client is not None:
            client.send_file_download(filename, content, save_immediately=True)
        else:
            self.server.send_file_download(filename, content, save_immediately=True)
        return content

    def add_obstacle(self, kind: str = "cylinder") -> int | None:
        return self.edit(lambda s: edits.add_obstacle(s, kind), "obstacles_rebuild")

    def remove_obstacle(self, index: int) -> int | None:
        return self.edit(lambda s: edits.remove_obstacle(s, index), "obstacles_rebuild")

    def set_gain(self, name: str, value: float) -> int | None:
        return self.edit(lambda s: edits.set_gain(s, name, value), "gains")

    def set_all_gains(self, gains: forcelets.Gains) -> int | None:
        return self.edit(lambda s: edits.set_all_gains(s, gains), "gains")

    def move_target(self, position=None, axis=None) -> int | None:
        return self.edit(lambda s: edits.move_target(s, position, axis), "target", "target_gizmo")

    def move_obstacle(self, index: int, position=None, wxyz=None) -> int | None:
        return self.edit(lambda s: edits.move_obstacle(s, index, position, wxyz),
                         "obstacle_inputs", "obstacle_gizmos")

    # ---- callbacks (thin) ----------------------------------------------------------------------

    def _on_target_gizmo(self, event, pose=None) -> None:
        if self._syncing():
            return
        position, wxyz = pose if pose is not None else _gizmo_pose(self.target_gizmo)
        with self._lock:
            self.edit(lambda s: edits.move_target(s, position=position, axis=edits.axis_from_wxyz(wxyz)),
                      "target")

    def _on_obstacle_gizmo(self, i: int, version: int, event, pose=None) -> None:
        if self._syncing() or version != self._obstacle_version:
            return
        with self._lock:
            if i >= len(self.obstacle_gizmos) or version != self._obstacle_version:
                return
            g = self.obstacle_gizmos[i]
            position, wxyz = pose if pose is not None else _gizmo_pose(g)
            self.edit(lambda s: edits.move_obstacle(s, i, position, wxyz), "obstacle_inputs")
            if getattr(event, "phase", "") == "end":  # a box or cylinder keeps only its axis: snap to it
                obs = self.scene.obstacles[i]
                self._quietly(lambda: setattr(g, "wxyz", tuple(edits.obstacle_wxyz(obs))))

    def _obstacle_input(self, event, i: int, version: int, key: str, value) -> None:
        if self._syncing() or version != self._obstacle_version:
            return

        def fn(s):
            if key == "center":
                return edits.move_obstacle(s, i, position=value)
            if key == "axis":
                axis = np.asarray(value, dtype=float)
                return edits.move_obstacle(s, i, wxyz=edits.wxyz_from_axis(axis))
            if key.startswith("size_"):  # this side's new value, the others as the scene has them
                size = np.array(s.obstacles[i].size, dtype=float)
                size["xyz".index(key[-1])] = float(value)
                return edits.resize_obstacle(s, i, size=size)
            return edits.resize_obstacle(s, i, **{key: float(value)})

        with self._lock:
            if version != self._obstacle_version:
                return
            parts = ("obstacle_shapes",) if key in ("radius", "length") or key.startswith("size_") \
                else ("obstacle_gizmos", "obstacle_inputs")
            self._user(event, self.edit, fn, *parts)

    def _on_upload(self, event) -> None:
        f = self.upload_button.value
        self.upload(f.name, f.content, getattr(event, "client", None))

    def _on_upload_refused(self, client_id, name: str, size_bytes: int | None) -> None:
        """An upload over MAX_FILE_BYTES, refused by :func:`limit_uploads` before it all arrived."""
        self.show_error(f"{name}: {engine.file_too_large(size_bytes)}", self.server.get_clients().get(client_id))

    # ---- messages ------------------------------------------------------------------------------

    def show_error(self, message: str, client=None) -> None:
        """Show an error in the page (an error field, and a notification to the client that caused it).

        The message holds a file name and values from the file: the error field, which every tab
        shows, puts it in a code span (shown as text, never as markup); a notification is text."""
        self.last_error = message
        self.error_md.content = f"**Error:** {verdict.literal(message)}"
        self.error_md.visible = True
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            try:
                c.add_notification("Workbench", message, color="red", auto_close_seconds=8.0)
            except Exception:  # noqa: BLE001 - a closing tab
                pass

    def _clear_error(self) -> None:
        if self.error_md.visible:
            self.error_md.visible = False
            self.last_error = ""

    def _on_save_error(self, exc: BaseException) -> None:
        self.file_md.content = f"<small>could not save {verdict.literal(f'{self.scene_path}: {exc}')}</small>"

    # ---- running and drawing -------------------------------------------------------------------

    def _work(self, scene, should_stop):
        return engine.simulate(scene, should_stop=should_stop)

    def _on_run_error(self, generation: int, scene, exc: BaseException) -> None:
        self.verdict_md.content = verdict.error_markdown(f"{type(exc).__name__}: {exc}")
        with self._result_cond:
            self.results += 1
            self._result_cond.notify_all()

    def _on_result(self, generation: int, scene, traj: forcelets.Trajectory, elapsed_s: float) -> None:
        """Draw a finished run (the runner's thread): plots first, then the rest."""
        with self._draw_lock:
            if self.shown is not None and generation < self.shown.generation:
                return
            data = plots.plot_data(traj)
            t_play = min(self._t_play, float(traj.t[-1]))
            with self.server.atomic():
                for key, handle in self.plot_handles.items():
                    handle.data = plots.with_playhead(data[key], t_play)
            self.plot_handles["clearance"].visible = plots.has_obstacle_data(data)
            self.verdict_md.content = verdict.markdown(traj.verdict, 1000.0 * elapsed_s, scene.name)
            idx = plots.downsample_index(len(traj), 400)
            p = traj.p_tool[idx]
            self.path_line.points = np.stack([p[:-1], p[1:]], axis=1) if len(p) > 1 else np.zeros((1, 2, 3))
            quats = self.poser.quaternions(traj.q) if self.poser.fast else np.zeros((len(traj), 0, 4))
            self.shown = Shown(generation, scene, traj, quats, data, elapsed_s)
            self._t_play = t_play
            self.time_slider.max = max(float(traj.t[-1]), float(scene.dt_s))
            self.time_slider.step = float(scene.dt_s)
            if self.time_slider.value > t_play:
                self._local.playing = True  # not a user's scrub: drawn below
                try:
                    self.time_slider.value = t_play
                finally:
                    self._local.playing = False
            self._show_time(t_play, force_plots=False)
        with self._result_cond:
            self.results += 1
            self._result_cond.notify_all()

    # ---- playback ------------------------------------------------------------------------------

    def toggle_play(self, playing: bool | None = None) -> None:
        self._playing = (not self._playing) if playing is None else bool(playing)
        if self._playing:
            shown = self.shown
            if shown is not None and self._t_play >= float(shown.traj.t[-1]):
                self._t_play = 0.0
            self.play_button.label = "Pause"
            self.play_button.icon = viser.Icon.PLAYER_PAUSE
        else:
            self.play_button.label = "Play"
            self.play_button.icon = viser.Icon.PLAYER_PLAY
            self._show_time(self._t_play, force_plots=True)

    def _on_time_slider(self) -> None:
        if getattr(self._local, "playing", False):
            return
        self._t_play = float(self.time_slider.value)
        self._show_time(self._t_play, force_plots=False)  # a scrub: the plots follow at PLAYHEAD_HZ

    def _show_time(self, t: float, force_plots: bool) -> None:
        shown = self.shown
        if shown is None:
            return
        traj = shown.traj
        k = int(np.clip(round(t / float(shown.scene.dt_s)), 0, len(traj) - 1))
        with self.server.atomic():
            if self.poser.fast:
                self.poser.apply(shown.quats[k])
            else:
                self.poser.apply(q=traj.q[k])
        now = time.monotonic()
        if force_plots or now - self._last_playhead >= 1.0 / PLAYHEAD_HZ:
            self._last_playhead = now
            self._playhead_pending = None
            for key, handle in self.plot_handles.items():
                handle.data = plots.with_playhead(shown.plot_data[key], t)
        else:
            self._playhead_pending = t  # the play loop draws it when the throttle allows

    def _play_loop(self) -> None:
        period = 1.0 / PLAYBACK_HZ
        last = time.monotonic()
        while not self._stop.wait(period):  # a render clock, not a synchronisation
            now = time.monotonic()
            dt, last = now - last, now
            shown = self.shown
            if not self._playing or shown is None:
                pending = self._playhead_pending
                if shown is not None and pending is not None and now - self._last_playhead >= 1.0 / PLAYHEAD_HZ:
                    self._show_time(pending, force_plots=True)
                continue
            end = float(shown.traj.t[-1])
            t = self._t_play + dt * float(self.speed_slider.value)
            if t > end:
                if self.loop_box.value:
                    t = 0.0
                else:
                    t = end
                    self.toggle_play(False)
            self._t_play = t
            self._local.playing = True
            try:
                step = float(shown.scene.dt_s)
                self.time_slider.value = round(t / step) * step
            finally:
                self._local.playing = False
            try:
                self._show_time(t, force_plots=False)
            except Exception:  # noqa: BLE001 - a handle removed while shutting down
                if self._stop.is_set():
                    return
                raise


def serve(scene_path: str | None = None, host: str = "127.0.0.1", port: int = 8080,
          light: bool | None = None) -> int:
    """``workbench serve``: start the app, print its URL, run until Ctrl-C."""
    path = Path(scene_path) if scene_path else None
    if path is not None and path.exists():
        try:
            engine.load(path)
        except Exception as exc:  # noqa: BLE001 - a bad file is the user's to fix
            print(f"workbench: cannot open {path}: {exc}", flush=True)
            return 2
    app = App(scene_path=path, host=host, port=port, light=light)
    if threading.current_thread() is threading.main_thread():
        import signal

        def _terminate(signum, frame):  # a kill writes the pending edit too
            raise KeyboardInterrupt

        signal.signal(signal.SIGTERM, _terminate)
    print(f"workbench: {app.url}", flush=True)
    if path is not None:
        print(f"workbench: editing {path} (saved as you edit)", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        app.close()
    return 0
