"""The 3D view: table, arm, target, obstacles, the tool's path and the global route, built from a scene.

:func:`build_stage` adds the scene nodes and returns their handles in :class:`Stage`;
:func:`build_arm` (re)draws the arm from its URDF's visual geometry (``package://`` meshes
resolved as robots/robot_data.py does: into the installed example-robot-data, or beside the
URDF) with a :class:`workbench.poser.Poser` for fast playback, locked joints at their values;
:func:`camera_view` frames the whole arm (the camera is set per robot); :func:`build_obstacle_nodes` (re)builds one gizmo and shape per obstacle.
:func:`show_scene` moves the gizmos and resizes the shapes named by a
:class:`workbench.sync.Sync` flag. Nothing here reacts to the user: :mod:`workbench.app`
wires the gizmos' callbacks.

:func:`draw_route` draws the global route a movement followed (``traj.route``, beyond the paper:
docs/MEASUREMENTS.md § global-route-following): its tool path (the tool point along the route's
straight joint-space segments) and a ghost of the arm at each waypoint after the start (the axes of
its collision capsules, one line each: meshes per waypoint would cost seconds for the Panda);
:func:`draw_route_at` the route followed at a time of a movement whose route was replanned
(docs/EQUATIONS.md § Replanning), redrawn in playback when it changes.

Light mode (``light=True``): no shadows and no environment map, for software WebGL.
"""

from __future__ import annotations

import dataclasses
import logging
import threading
from collections import OrderedDict
from pathlib import Path
from typing import NamedTuple

import numpy as np
import viser
import yourdfpy
from viser.extras import ViserUrdf

import robots
import scenes
from forcelets.planning.replan import route_at
from robots import robot_data
from workbench import edits, plots
from workbench.playback import Shown
from workbench.poser import Poser
from workbench.sync import Sync

__all__ = ["Arm", "CameraView", "ObstacleNodes", "Stage", "build_arm", "build_obstacle_nodes", "build_stage",
           "camera_view", "draw_path", "draw_route", "draw_route_at", "frame_camera", "pose", "route_ghost_segments",
           "route_tool_path", "setup_look", "show_scene", "visual_urdf"]

TABLE_COLOR = (205, 185, 150)
OBSTACLE_COLOR = (110, 125, 150)
TARGET_COLOR = (220, 40, 40)
AXIS_COLOR = (255, 150, 0)
GRASP_COLOR = (30, 170, 60)
PATH_COLOR = (30, 110, 220)
PATH_POINTS = 400  # the tool's path is drawn through at most this many points
ROUTE_COLOR = (150, 60, 200)
GHOST_COLOR = (185, 150, 225)
ROUTE_STEP_RAD = 0.05  # the route's tool path: a point at least every this much of joint-space length
ROBOT_NODE = "/robot"

ObstacleShape = viser.CylinderHandle | viser.IcosphereHandle | viser.BoxHandle
_log = logging.getLogger(__name__)


class CameraView(NamedTuple):
    """Where the camera stands and what it looks at (world frame, m)."""

    position: tuple[float, float, float]
    look_at: tuple[float, float, float]


# Hand-set views of the bundled robots, each showing the whole arm at its start and the space in
# front of it where its default scene's target is (tests/test_workbench_robots_views.py checks that the
# arm's visual geometry at the start and the default target lie inside the view). A robot of
# your own gets one from its size: camera_view.
VIEWS = {
    "cora": CameraView((0.95, -1.25, 0.85), (0.3, -0.1, 0.2)),
    "panda": CameraView((1.1, -1.2, 0.95), (0.25, -0.1, 0.35)),
    "xarm7": CameraView((0.95, -1.1, 0.8), (0.22, -0.1, 0.25)),
    "ur5": CameraView((1.1, -1.2, 0.95), (0.25, -0.05, 0.3)),
}


@dataclasses.dataclass(frozen=True)
class Arm:
    robot: robots.Robot  # for drawing; the engine loads its own
    robot_ref: str
    urdf: yourdfpy.URDF  # its visual model (shared, see visual_urdf)
    urdf_view: ViserUrdf
    poser: Poser
    grasp_axis: viser.LineSegmentsHandle


@dataclasses.dataclass(frozen=True)
class ObstacleNodes:
    gizmo: viser.TransformControlsHandle
    shape: ObstacleShape


@dataclasses.dataclass
class Stage:
    target_gizmo: viser.TransformControlsHandle
    path_line: viser.LineSegmentsHandle
    arm: Arm
    obstacles: list[ObstacleNodes] = dataclasses.field(default_factory=list)
    route_line: viser.LineSegmentsHandle | None = None  # the global route's tool path (hidden: none)
    route_ghost: viser.LineSegmentsHandle | None = None  # the arm's capsule axes at the route's waypoints
    route_drawn: object = None  # the route drawn now (a replanned movement's changes in playback)


def setup_look(server: viser.ViserServer, light: bool, view: CameraView = VIEWS["cora"]) -> None:
    server.gui.configure_theme(control_width="large", dark_mode=False, show_logo=False)
    frame_camera(server, view, move_clients=False)
    if light:
        server.scene.configure_environment_map(hdri=None)
        server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        server.scene.add_light_ambient("/ambient", intensity=1.2)
    else:
        server.scene.configure_default_lights(enabled=True, cast_shadow=True)


def build_stage(server: viser.ViserServer, scene, light: bool) -> Stage:
    """The table, the arm at the scene's start, the target (a gizmo with a ball and the object axis
    along its local z) and an empty tool path; the obstacles come from :func:`build_obstacle_nodes`."""
    s = server.scene
    shadows = not light
    s.add_box("/table", color=TABLE_COLOR, dimensions=(1.6, 2.2, 0.02), position=(0.45, -0.25, -0.01),
              cast_shadow=False, receive_shadow=shadows)
    s.add_grid("/table_grid", width=1.6, height=2.2, cell_size=0.1, position=(0.45, -0.25, 0.0005),
               plane="xy", cell_color=(170, 150, 120), section_color=(140, 120, 95), shadow_opacity=0.0)
    arm = build_arm(server, scene)
    target_gizmo = s.add_transform_controls("/target", scale=0.18, line_width=2.0, depth_test=False)
    s.add_icosphere("/target/ball", radius=0.018, color=TARGET_COLOR, cast_shadow=shadows)
    s.add_line_segments("/target/axis", np.array([[[0, 0, -0.09], [0, 0, 0.09]]]), AXIS_COLOR, thickness=0.007)
    s.add_arrows("/target/axis_head", np.array([[[0, 0, 0.07], [0, 0, 0.11]]]), AXIS_COLOR,
                 shaft_radius=0.004, head_radius=0.01, head_length=0.025)
    path_line = s.add_line_segments("/path", np.zeros((1, 2, 3)), PATH_COLOR, thickness=0.006)
    route_line = s.add_line_segments("/route/path", np.zeros((1, 2, 3)), ROUTE_COLOR, thickness=0.004, visible=False)
    route_ghost = s.add_line_segments("/route/ghost", np.zeros((1, 2, 3)), GHOST_COLOR, thickness=0.003,
                                      visible=False)
    return Stage(target_gizmo=target_gizmo, path_line=path_line, arm=arm, route_line=route_line,
                 route_ghost=route_ghost)


def build_arm(server: viser.ViserServer, scene, old: Arm | None = None) -> Arm:
    """The arm from its URDF (replacing ``old``), with the grasp axis riding on the tool frame."""
    if old is not None:
        server.scene.remove_by_name(ROBOT_NODE)
    robot = scenes.load_robot(scene.robot_ref)  # the validated scene's, cached
    urdf = visual_urdf(robot)
    view = ViserUrdf(server, urdf, root_node_name=ROBOT_NODE)
    poser = Poser(view, urdf, robot.joint_names, robot.locked_joints)
    poser.apply(q=np.asarray(scene.start, dtype=float))
    tool_frame = poser.frame_of_link.get(robot.tool_frame)
    axis = robot.grasp_axis_in_tool
    grasp_pts = np.array([[-0.07 * axis, 0.07 * axis]])
    # on the tool's frame it rides along with the arm, no per-frame work
    parent = tool_frame.name if tool_frame is not None else ""  # a robot whose tool is not a link: fixed
    grasp_axis = server.scene.add_line_segments(f"{parent}/grasp_axis", grasp_pts, GRASP_COLOR, thickness=0.006)
    return Arm(robot=robot, robot_ref=scene.robot_ref, urdf=urdf, urdf_view=view, poser=poser, grasp_axis=grasp_axis)


# ---- the robot's visual model ------------------------------------------------------------------

_VISUALS_SIZE = 8  # robots whose visual model is kept (loading the Panda's meshes takes seconds)
_visuals: OrderedDict[tuple[str, int], yourdfpy.URDF] = OrderedDict()
_visuals_lock = threading.Lock()


def visual_urdf(robot: robots.Robot) -> yourdfpy.URDF:
    """The robot's URDF with its visual meshes loaded (yourdfpy), cached by file and modification time.

    A mesh's ``package://`` URI is resolved as the engine resolves it (robots/robot_data.py: the
    description's package folders, the URDF's own folders, the installed example-robot-data),
    anything else by yourdfpy's own rules. A mesh that cannot be found is left out (and logged),
    as yourdfpy does. The model is shared: the poser sets its configuration only to place the
    frames, and poses the arm on the viser side.
    """
    path = Path(robot.urdf_path).resolve()
    key = (str(path), path.stat().st_mtime_ns)
    with _visuals_lock:
        urdf = _visuals.get(key)
        if urdf is not None:
            _visuals.move_to_end(key)
            return urdf
    package_dirs = tuple(robot.package_dirs)

    def filename(fname: str) -> str:
        if fname.startswith("package://"):
            try:
                return str(robot_data.resolve_uri(fname, path.parent, package_dirs))
            except robot_data.RobotDataError as exc:
                _log.warning("%s", exc)
        return yourdfpy.filename_handler_magic(fname, dir=str(path.parent))

    urdf = yourdfpy.URDF.load(str(path), filename_handler=filename)
    with _visuals_lock:
        _visuals[key] = urdf
        while len(_visuals) > _VISUALS_SIZE:
            _visuals.popitem(last=False)
    return urdf


# ---- the camera --------------------------------------------------------------------------------

def camera_view(arm: Arm, scene) -> CameraView:
    """A view of the whole arm: a bundled robot's hand-set one (:data:`VIEWS`); for a robot of
    your own, one from the bounding box of its visual geometry (at the zero configuration, where
    yourdfpy's scene stands, which holds the arm's full length) and the scene's target, seen
    from the front right and above as the bundled ones are."""
    if arm.robot_ref in VIEWS:
        return VIEWS[arm.robot_ref]
    return _fitted_view(arm.robot, arm.urdf, scene)


def _fitted_view(robot: robots.Robot, urdf: yourdfpy.URDF | None, scene) -> CameraView:
    lo, hi = np.zeros(3), np.zeros(3)
    if urdf is not None and urdf.scene is not None and len(urdf.scene.geometry):
        bounds = np.asarray(urdf.scene.bounds, dtype=float)
        lo, hi = np.minimum(lo, bounds[0]), np.maximum(hi, bounds[1])
    else:
        pts = np.array([T[:3, 3] for T in robot.link_placements(np.zeros(robot.n_joints)).values()])
        lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
    if scene is not None:
        target = np.asarray(scene.target_position, dtype=float)
        lo, hi = np.minimum(lo, target), np.maximum(hi, target)
    centre = 0.5 * (lo + hi)
    size = max(float(np.linalg.norm(hi - lo)), 0.3)
    direction = np.array([0.62, -0.62, 0.48])  # the bundled views' direction, normalised below
    position = centre + 1.6 * size * direction / np.linalg.norm(direction)
    return CameraView(tuple(float(v) for v in position), tuple(float(v) for v in centre))


def frame_camera(server: viser.ViserServer, view: CameraView, move_clients: bool = True) -> None:
    """Put ``view`` as the camera of new tabs and (``move_clients``) of every open tab."""
    server.initial_camera.position = view.position
    server.initial_camera.look_at = view.look_at
    if not move_clients:
        return
    for client in server.get_clients().values():
        try:
            with client.atomic():
                client.camera.position = view.position
                client.camera.look_at = view.look_at
        except Exception:  # noqa: BLE001 - a closing tab
            pass


def build_obstacle_nodes(server: viser.ViserServer, stage: Stage, scene, light: bool) -> list[ObstacleNodes]:
    """Remove the obstacles' nodes and build a gizmo and shape per obstacle of ``scene`` (into ``stage``)."""
    s = server.scene
    for old in stage.obstacles:
        old.gizmo.remove()  # the shape is its child
    shadows = not light
    built = []
    for i, obs in enumerate(scene.obstacles):
        gizmo = s.add_transform_controls(f"/obstacles/{i}", scale=0.16, line_width=2.0, depth_test=False,
                                         disable_rotations=isinstance(obs, robots.Sphere),
                                         position=tuple(obs.center), wxyz=tuple(edits.obstacle_wxyz(obs)))
        name = f"/obstacles/{i}/shape"
        shape: ObstacleShape
        if isinstance(obs, robots.Cylinder):
            shape = s.add_cylinder(name, radius=obs.radius, height=obs.length, color=OBSTACLE_COLOR,
                                   cast_shadow=shadows, receive_shadow=shadows)
        elif isinstance(obs, robots.Sphere):
            shape = s.add_icosphere(name, radius=obs.radius, color=OBSTACLE_COLOR, cast_shadow=shadows,
                                    receive_shadow=shadows)
        else:
            shape = s.add_box(name, color=OBSTACLE_COLOR, dimensions=tuple(obs.size), cast_shadow=shadows,
                              receive_shadow=shadows)
        built.append(ObstacleNodes(gizmo, shape))
    stage.obstacles = built
    return built


def show_scene(stage: Stage, scene, parts: Sync) -> None:
    """Move and resize the nodes of ``parts`` to ``scene`` (the rebuild is :func:`build_obstacle_nodes`)."""
    if Sync.TARGET_GIZMO in parts:
        stage.target_gizmo.position = tuple(float(v) for v in scene.target_position)
        stage.target_gizmo.wxyz = tuple(edits.wxyz_from_axis(scene.target_axis))
    if Sync.OBSTACLES_REBUILD in parts:
        return
    for nodes, obs in zip(stage.obstacles, scene.obstacles):
        if Sync.OBSTACLE_GIZMOS in parts:
            nodes.gizmo.position = tuple(float(v) for v in obs.center)
            nodes.gizmo.wxyz = tuple(edits.obstacle_wxyz(obs))
        if Sync.OBSTACLE_SHAPES in parts:
            shape = nodes.shape
            if isinstance(shape, viser.CylinderHandle):
                shape.radius = float(obs.radius)
                shape.height = float(obs.length)
            elif isinstance(shape, viser.IcosphereHandle):
                shape.radius = float(obs.radius)
            else:
                shape.dimensions = tuple(float(v) for v in obs.size)


def path_segments(p_tool: np.ndarray, max_points: int = PATH_POINTS) -> np.ndarray:
    """A tool path (N, 3) as line segments (M, 2, 3) through at most ``max_points`` of its points."""
    p = np.asarray(p_tool, dtype=float)[plots.downsample_index(len(p_tool), max_points)]
    return np.stack([p[:-1], p[1:]], axis=1) if len(p) > 1 else np.zeros((1, 2, 3))


def draw_path(stage: Stage, p_tool: np.ndarray) -> None:
    """The tool's path (N, 3), downsampled to :data:`PATH_POINTS`, as line segments."""
    stage.path_line.points = path_segments(p_tool)


def route_tool_path(robot: robots.Robot, waypoints_rad, step_rad: float = ROUTE_STEP_RAD) -> np.ndarray:
    """The tool point (N, 3; world, m) along a route's straight joint-space segments (K, n; rad), a
    point at least every ``step_rad`` of joint-space length, the waypoints included."""
    w = np.asarray(waypoints_rad, dtype=float)
    if w.ndim != 2 or len(w) < 2:
        raise ValueError(f"a route needs at least two waypoints (K, n), got shape {w.shape}")
    counts = np.maximum(1, np.ceil(np.linalg.norm(np.diff(w, axis=0), axis=1) / step_rad).astype(int))
    q = np.concatenate([a + np.linspace(0.0, 1.0, c, endpoint=False)[:, None] * (b - a)
                        for a, b, c in zip(w[:-1], w[1:], counts)] + [w[-1:]])
    return np.array([robot.tool_pose(qk)[0] for qk in q])


def route_ghost_segments(robot: robots.Robot, waypoints_rad) -> np.ndarray:
    """The arm's collision capsules' axes (M, 2, 3; world, m) at every waypoint after the start."""
    w = np.asarray(waypoints_rad, dtype=float)
    if len(w) < 2:
        return np.zeros((1, 2, 3))
    return np.concatenate([robot.segment_points(qk).reshape(-1, 2, 3) for qk in w[1:]])


def draw_route(stage: Stage, robot: robots.Robot, route) -> None:
    """The global route ``route`` (a :class:`forcelets.planning.route.Route`, or None) drawn: its tool
    path and the arm's ghost at its waypoints; hidden when there is none or none was found."""
    if stage.route_line is None or stage.route_ghost is None:
        return
    found = route is not None and route.found and len(route.waypoints_rad) >= 2
    if found:
        stage.route_line.points = path_segments(route_tool_path(robot, route.waypoints_rad))
        stage.route_ghost.points = route_ghost_segments(robot, route.waypoints_rad)
    stage.route_line.visible = stage.route_ghost.visible = found
    stage.route_drawn = route


def draw_route_at(stage: Stage, robot: robots.Robot, traj, t_s: float) -> None:
    """The route ``traj`` followed at movement time ``t_s`` (after its replans,
    :func:`forcelets.planning.replan.route_at`) drawn, when it is not the one drawn already."""
    route = route_at(traj, t_s)
    if route is not stage.route_drawn:
        draw_route(stage, robot, route)


def pose(arm: Arm, shown: Shown, k: int) -> None:
    """Put the arm in row ``k`` of a drawn movement (precomputed quaternions when the poser has them)."""
    if arm.poser.fast:
        arm.poser.apply(shown.quats[k])
    else:
        arm.poser.apply(q=shown.traj.q[k])
