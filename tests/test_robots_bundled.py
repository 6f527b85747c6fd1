"""The bundled real arms (Panda, xArm7, UR5 from example-robot-data), capsules fitted from any
collision geometry, the referee on the URDF's own geometry, and descriptions of your own arm."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh

import forcelets
import robots
import scenes
from robots import capsule_fit
from robots.collision_geometry import support_points_element, to_link
from robots.description import srdf_group_state
from robots.robot_data import erd_share_dir, resolve_uri
from scenes import survey

ARMS = ("panda", "xarm7", "ur5")


@pytest.fixture(scope="module", params=ARMS)
def arm(request) -> robots.Robot:
    return robots.load(request.param)


@pytest.fixture(scope="module")
def panda() -> robots.Robot:
    return robots.load("panda")


# --- the data and the descriptions ------------------------------------------------------------

def test_example_robot_data_is_found_from_its_distribution():
    import importlib.metadata

    share = erd_share_dir()
    assert (share / "example-robot-data" / "robots" / "panda_description" / "urdf" / "panda.urdf").is_file()
    dist = importlib.metadata.distribution("example-robot-data")
    assert Path(dist.locate_file("cmeel.prefix/share")).resolve() == share
    uri = "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    assert resolve_uri(uri, Path("/nonexistent")) == share / "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"


@pytest.mark.parametrize("name, n, tool, n_segments, n_elements", [
    ("panda", 7, "panda_hand_tcp", 10, 16), ("xarm7", 7, "link_eef", 7, 7), ("ur5", 6, "tool0", 6, 6)])
def test_bundled_arm_loads(name, n, tool, n_segments, n_elements):
    robot = robots.load(name)
    assert robot.name == name and robot.n_joints == n and robot.tool_frame == tool
    assert len(robot.segments) == n_segments
    assert len(robot.collision_elements) == len(robot.element_segment) == n_elements
    assert robot.urdf_path.is_relative_to(erd_share_dir())
    assert robot.within_limits(robot.start_posture_rad)
    # no segment sits on the base: each is moved by a joint
    for seg in robot.segments:
        assert robot.model.frames[robot.model.getFrameId(seg.link)].parentJoint > 0


def test_panda_fingers_locked_open_and_start_from_the_srdf(panda):
    assert panda.joint_names == tuple(f"panda_joint{k}" for k in range(1, 8))
    assert panda.locked_joints == {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}
    srdf = erd_share_dir() / "example-robot-data/robots/panda_description/srdf/panda.srdf"
    state = srdf_group_state(srdf, "default")
    np.testing.assert_allclose(panda.start_posture_rad, [state[j] for j in panda.joint_names])
    # the fingers stand 0.04 m either side of the hand's centre plane at any arm posture
    q = panda.start_posture_rad
    poses = panda.link_placements(q)
    hand = poses["panda_hand"]
    for finger, sign in (("panda_leftfinger", 1), ("panda_rightfinger", -1)):
        offset = hand[:3, :3].T @ (poses[finger][:3, 3] - hand[:3, 3])
        np.testing.assert_allclose(offset, [0, sign * 0.04, 0.0584], atol=1e-9)
    # the tool point is the SRDF's end effector: between the fingertips, 0.1034 m beyond the hand
    p, axis = panda.tool_pose(q)
    np.testing.assert_allclose(p, hand[:3, :3] @ [0, 0, 0.1034] + hand[:3, 3], atol=1e-9)
    np.testing.assert_allclose(axis, hand[:3, 0], atol=1e-12)


def test_xarm_starts_at_the_srdf_home():
    robot = robots.load("xarm7")
    srdf = erd_share_dir() / "example-robot-data/robots/xarm_description/srdf/xarm7.srdf"
    state = srdf_group_state(srdf, "home")
    np.testing.assert_allclose(robot.start_posture_rad, [state[j] for j in robot.joint_names])


# --- capsules enclose every collision element -------------------------------------------------

def _element_points_link(element, n=360) -> np.ndarray:
    """Points of the element's surface whose hull is the element: vertices, corners, rims, sphere."""
    if element.kind in ("box", "mesh"):
        return to_link(element, support_points_element(element))
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = element.radius_m
    if element.kind == "cylinder":
        pts = [np.column_stack([r * np.cos(phi), r * np.sin(phi), np.full(n, z)])
               for z in (-element.length_m / 2, element.length_m / 2)]
        return to_link(element, np.vstack(pts))
    u = np.random.default_rng(1).normal(size=(4000, 3))
    return to_link(element, r * u / np.linalg.norm(u, axis=1, keepdims=True))


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_every_collision_vertex_lies_inside_its_capsule(name):
    robot = robots.load(name)
    assert len(robot.collision_elements) == len(robot.element_segment) > 0
    assert sorted(set(robot.element_segment)) == list(range(len(robot.segments)))  # each segment encloses some
    for k, element in zip(robot.element_segment, robot.collision_elements):
        seg, slack = robot.segments[k], robot.segment_slack_m[k]
        assert seg.link == element.link and slack == 0.0
        cap = capsule_fit.CapsuleFit(seg.a_link_m, seg.b_link_m, seg.radius_m)
        pts = _element_points_link(element)
        assert capsule_fit.outside_m(pts, cap).max() <= 1e-9, seg.name


def test_fitted_capsule_is_tight_along_its_axis(rng):
    """Each fit touches its points: on the side (the radius) and at both end caps (the length)."""
    for _ in range(20):
        pts = rng.normal(size=(300, 3)) * rng.uniform(0.01, 0.3, 3) + rng.normal(size=3)
        cap = capsule_fit.fit_points(pts)
        out = capsule_fit.outside_m(pts, cap)
        assert out.max() <= 1e-9
        a, b = cap.a_link_m, cap.b_link_m
        if np.linalg.norm(b - a) > 0:
            u = (b - a) / np.linalg.norm(b - a)
            t = (pts - a) @ u
            assert np.min(np.abs(out[t >= np.linalg.norm(b - a) - 1e-12])) < 1e-9  # touches the b cap
            assert np.min(np.abs(out[t <= 1e-12])) < 1e-9  # and the a cap


def test_fit_of_a_sampled_cylinder_recovers_it():
    mesh = trimesh.creation.cylinder(radius=0.05, height=0.4, sections=256)
    cap = capsule_fit.fit_points(np.asarray(mesh.vertices))
    assert cap.radius_m == pytest.approx(0.05, abs=1e-6)
    assert abs(cap.b_link_m[2] - cap.a_link_m[2]) == pytest.approx(0.4, abs=1e-6)  # the caps hold the rims


def test_capsule_volume_is_within_a_factor_of_the_mesh(arm):
    from robots.collision_geometry import element_volume_m3, mesh_is_closed

    closed = [(arm.segments[k], e) for k, e in zip(arm.element_segment, arm.collision_elements)
              if e.kind == "mesh" and mesh_is_closed(e)]
    assert len(closed) >= 5
    for seg, element in closed:
        cap = capsule_fit.CapsuleFit(seg.a_link_m, seg.b_link_m, seg.radius_m)
        assert 1.0 <= cap.volume_m3 / element_volume_m3(element) < 4.0, seg.name


# --- the referee on the real geometry ---------------------------------------------------------

def test_referee_measures_the_mesh_not_the_capsule(panda):
    """A sphere beside link4: the referee's clearance is the distance to the mesh (trimesh's own
    closest point), larger than the capsule's."""
    q = panda.start_posture_rad
    k = [s.name for s in panda.segments].index("panda_link4")
    R, p = panda.segment_link_poses(q)[k]
    element = panda.collision_elements[panda.element_segment.index(k)]
    mesh = element.mesh().copy()
    mesh.apply_transform(np.block([[R @ element.R_link_element, (R @ element.p_link_element + p)[:, None]],
                                   [np.zeros((1, 3)), np.ones((1, 1))]]))
    seg = panda.segments[k]
    a, b = R @ seg.a_link_m + p, R @ seg.b_link_m + p
    for gap in (0.01, 0.03):
        # a point 'gap + radius' out from the capsule's side, normal to its axis
        mid = 0.5 * (a + b)
        normal = np.cross(b - a, [0.0, 0.0, 1.0])
        normal /= np.linalg.norm(normal)
        centre = mid + normal * (seg.radius_m + gap + 0.02)
        report = robots.CollisionReferee(panda, [robots.Sphere(centre, 0.02)]).check(q, segments=[k])
        _, dist, _ = trimesh.proximity.closest_point(mesh, centre[None, :])
        assert report.clearance_m == pytest.approx(dist[0] - 0.02, abs=1e-6)
        assert report.clearance_m > gap  # the mesh lies inside its capsule
        assert report.link == "panda_link4" and not report.in_collision


def test_referee_mesh_in_contact(panda):
    q = panda.start_posture_rad
    k = [s.name for s in panda.segments].index("panda_link4")
    R, p = panda.segment_link_poses(q)[k]
    e = panda.collision_elements[panda.element_segment.index(k)]
    vertex = R @ (e.R_link_element @ e.mesh().vertices[0] + e.p_link_element) + p
    report = robots.CollisionReferee(panda, [robots.Sphere(vertex, 0.01)]).check(q)
    assert report.in_collision and report.clearance_m == 0.0


# --- the engine on the real arms --------------------------------------------------------------

FREE_TARGETS = {"panda": (0.5, 0.15, 0.35), "xarm7": (0.45, 0.15, 0.3), "ur5": (0.5, 0.2, 0.3)}
# a vertical cylinder (r 0.04 m) beside the start–target line, offset sideways from its middle (m)
BESIDE = {"panda": 0.08, "xarm7": 0.06, "ur5": -0.08}


def test_free_movement_reaches(arm):
    task = forcelets.Task(target_position=FREE_TARGETS[arm.name], target_axis=(0, 0, 1))
    verdict = forcelets.integrate(arm, task, q0=arm.start_posture_rad).verdict
    assert verdict.outcome == "reached", verdict
    assert verdict.clamp_events == 0


def _beside(robot):
    p0, _ = robot.tool_pose(robot.start_posture_rad)
    target = np.array(FREE_TARGETS[robot.name])
    side = np.cross([0.0, 0.0, 1.0], target - p0)
    centre = 0.5 * (p0 + target) + BESIDE[robot.name] * side / np.linalg.norm(side)
    return target, robots.Cylinder(center=[centre[0], centre[1], 0.3], axis=[0, 0, 1], radius=0.04, length=0.6)


def test_movement_past_an_obstacle_reaches_judged_on_the_meshes(arm):
    target, obstacle = _beside(arm)
    traj = forcelets.integrate(arm, forcelets.Task(target, (0, 0, 1), [obstacle]), q0=arm.start_posture_rad)
    verdict = traj.verdict
    assert verdict.outcome == "reached", verdict
    capsule_min = float(np.min(traj.clearance))
    assert capsule_min < 0.03  # the obstacle came close
    # the referee measured the meshes, which lie inside the capsules
    assert verdict.min_clearance_m > 0.0 and verdict.min_clearance_m >= capsule_min - 1e-9
    if arm.name in ("panda", "ur5"):
        assert capsule_min < 0.0  # the capsules overlapped it: the meshes' referee let the arm pass


def test_collision_is_what_the_meshes_say(arm):
    target, _ = _beside(arm)
    p0, _ = arm.tool_pose(arm.start_posture_rad)
    on_path = robots.Sphere(center=0.5 * (p0 + target), radius=0.05)
    traj = forcelets.integrate(arm, forcelets.Task(target, (0, 0, 1), [on_path]), q0=arm.start_posture_rad,
                               switches=forcelets.Switches(obstacles=False))
    assert traj.verdict.outcome == "collision"
    assert traj.verdict.collision_link in [s.name for s in arm.segments]
    assert robots.CollisionReferee(arm, [on_path]).check(traj.q[-1]).in_collision
    assert not robots.CollisionReferee(arm, [on_path]).check(traj.q[-2]).in_collision


# --- your own arm -----------------------------------------------------------------------------

def _write_arm(folder: Path) -> Path:
    """A 3-DoF arm with a box, a sphere, a mesh and a cylinder, and a base with geometry."""
    trimesh.creation.box(extents=[0.06, 0.05, 0.3]).export(folder / "upper.stl")
    urdf = """<?xml version="1.0"?>
<robot name="myarm">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.05"/></geometry></collision></link>
  <link name="l1"><collision><origin xyz="0 0 0.15"/><geometry><box size="0.08 0.08 0.3"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/><geometry><mesh filename="upper.stl"/></geometry></collision>
                  <collision><origin xyz="0.3 0 0"/><geometry><sphere radius="0.04"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.2"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="0.5" upper="2" effort="1" velocity="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.2 0 0"/></joint>
</robot>
"""
    path = folder / "myarm.urdf"
    path.write_text(urdf)
    return path


def test_own_arm_without_a_description_takes_the_defaults(tmp_path):
    robot = robots.load(_write_arm(tmp_path))
    assert robot.name == "myarm" and robot.tool_frame == "tip"
    np.testing.assert_allclose(robot.grasp_axis_in_tool, [0, 0, 1])
    # every moved link with geometry carries segments (the base, fixed to the world, none)
    assert [s.name for s in robot.segments] == ["l1", "l2", "l2_1", "l3"]
    assert [e.kind for e in robot.collision_elements] == ["box", "mesh", "sphere", "cylinder"]
    # start: 0 where the range holds it, else its middle
    np.testing.assert_allclose(robot.start_posture_rad, [0.0, 0.0, 1.25])
    sphere = robot.segments[2]
    np.testing.assert_allclose(sphere.a_link_m, [0.3, 0, 0], atol=1e-12)
    np.testing.assert_allclose(sphere.b_link_m, [0.3, 0, 0], atol=1e-12)
    assert sphere.radius_m == 0.04
    box = robot.segments[0]  # 0.08 × 0.08 × 0.3: radius the half diagonal, caps through the corners
    assert box.radius_m == pytest.approx(0.04 * math.sqrt(2), abs=1e-9)
    task = forcelets.Task([0.35, 0.1, 0.3], [1, 0, 0])
    verdict = forcelets.integrate(robot, task, robot.start_posture_rad,
                                  switches=forcelets.Switches(orientation=False)).verdict
    assert verdict.outcome == "reached", verdict


def test_own_arm_with_a_description_and_an_override(tmp_path):
    _write_arm(tmp_path)
    (tmp_path / "robot.yaml").write_text(
        "urdf: myarm.urdf\nname: mine\ntool_frame: l3\ngrasp_axis_in_tool: [1, 0, 0]\n"
        "locked_joints: {j1: 0.2}\nstart_posture: {j3: 1.0}\nsegment_links: [l2, l3]\n"
        "capsules: {l2: {a: [0, 0, 0], b: [0.28, 0, 0], radius: 0.03}}\n")
    robot = robots.load(tmp_path / "robot.yaml")
    assert robot.name == "mine" and robot.tool_frame == "l3" and robot.joint_names == ("j2", "j3")
    np.testing.assert_allclose(robot.start_posture_rad, [0.0, 1.0])
    assert [s.name for s in robot.segments] == ["l2", "l2_1", "l3"]
    assert robot.segments[0].radius_m == 0.03
    # the given capsule is thinner and shorter than the mesh (a 0.06 × 0.05 × 0.3 box from x 0 to
    # 0.3): its slack is how far the mesh sticks out of it (the far corners, 0.02 m beyond b), so
    # the referee is asked before the mesh can touch
    assert robot.segment_slack_m[0] == pytest.approx(math.sqrt(0.02 ** 2 + 0.03 ** 2 + 0.025 ** 2) - 0.03, abs=1e-7)  # STL: float32
    assert list(robot.segment_slack_m[1:]) == [0.0, 0.0]
    # the same URDF by path reads the sidecar
    assert robots.load(tmp_path / "myarm.urdf").name == "mine"


@pytest.mark.parametrize("text, message", [
    ("urdf: myarm.urdf\ntool_frme: tip\n", "unknown key.*'tool_frme'"),
    ("name: x\n", "'urdf' key is missing"),
    ("urdf: nowhere.urdf\n", "urdf: file not found: .*nowhere.urdf"),
    ("urdf: package://nopkg/arm.urdf\n", "cannot resolve 'package://nopkg/arm.urdf'"),
    ("urdf: myarm.urdf\ntool_frame: gripper\n", "tool frame 'gripper'"),
    ("urdf: myarm.urdf\nlocked_joints: {j9: 0.0}\n", "locked_joints: joint 'j9'"),
    ("urdf: myarm.urdf\nlocked_joints: {j3: 0.0}\n", r"locked_joints: j3 = 0.0 is outside its limits"),
    ("urdf: myarm.urdf\nlocked_joints: {j1: open}\n", "locked_joints.j1 must be a finite number"),
    ("urdf: myarm.urdf\nlocked_joints: [j1]\n", "locked_joints must be a mapping"),
    ("urdf: myarm.urdf\ngrasp_axis_in_tool: [0, 0]\n", "grasp_axis_in_tool must be 3"),
    ("urdf: myarm.urdf\ngrasp_axis_in_tool: [0, 0, 0]\n", "grasp_axis_in_tool must be a non-zero"),
    ("urdf: myarm.urdf\nstart_posture: {j2: 5.0}\n", "start posture: j2 = 5.0 is outside"),
    ("urdf: myarm.urdf\nstart_posture: {elbow: 0.1}\n", "start posture: 'elbow' is not a moving joint"),
    ("urdf: myarm.urdf\nstart_group_state: home\n", "start_group_state 'home' needs an 'srdf'"),
    ("urdf: myarm.urdf\nsegment_links: [tip]\n", "segment_links: link 'tip' has no collision geometry"),
    ("urdf: myarm.urdf\nsegment_links: [base]\n", "segment_links: link 'base' is not moved by any joint"),
    ("urdf: myarm.urdf\ncapsules: {l9: {a: [0, 0, 0], b: [0, 0, 1], radius: 0.1}}\n", "capsules: 'l9' is not a segment"),
    ("urdf: myarm.urdf\ncapsules: {l1: {a: [0, 0, 0], radius: 0.1}}\n", "capsules.l1 must have exactly the keys"),
    ("urdf: myarm.urdf\ncapsules: {l1: {a: [0, 0, 0], b: [0, 0, 1], radius: -1}}\n", "capsules.l1.radius must be positive"),
    ("urdf: myarm.urdf\ncapsule_fit: snug\n", "capsule_fit must be"),
    ("urdf: myarm.urdf\ndefaults: [goals]\n", "defaults must be a mapping"),
    ("urdf: myarm.urdf\ndefaults: {switches: {}}\n", "defaults: unknown key.*'switches'.*forcelets, gains"),
    ("urdf: myarm.urdf\ndefaults: {forcelets: [obstacles]}\n", "defaults.forcelets must be a mapping"),
    ("urdf: myarm.urdf\ndefaults: {forcelets: {obstacles: [1]}}\n", "defaults.forcelets.obstacles must be"),
    ("urdf: myarm.urdf\ndefaults: {gains: {v_des: fast}}\n", "defaults.gains.v_des must be a finite number"),
    ("- urdf: myarm.urdf\n", "must be a mapping"),
])
def test_description_errors_name_the_problem(tmp_path, text, message):
    _write_arm(tmp_path)
    (tmp_path / "robot.yaml").write_text(text)
    with pytest.raises(robots.RobotError, match=message):
        robots.load(tmp_path / "robot.yaml")


def test_a_descriptions_defaults_are_its_scenes_defaults(tmp_path):
    """``defaults`` (docs/ROBOTS.md): a scene of the robot starts from its switches and gains; what a
    scene names is its own; the engine's names are checked when a scene of the robot is built."""
    _write_arm(tmp_path)
    path = tmp_path / "robot.yaml"
    path.write_text("urdf: myarm.urdf\ndefaults:\n  forcelets: {intermediate_goals: true, damping: \"off\"}\n"
                    "  gains: {v_des: 0.15}\n")
    where = dict(start=(0.0, 0.0, 1.25), target_position=(0.35, 0.1, 0.3))
    scene = scenes.Scene(robot=str(path), **where)
    assert scene.switches.intermediate_goals and scene.switches.damping == "off"
    assert scene.switches.obstacles  # a switch the robot leaves alone is the engine's
    assert scene.gains().flat()["v_des"] == 0.15 and scene.gains().flat()["b_d"] == forcelets.Gains().flat()["b_d"]
    own = scenes.Scene(robot=str(path), **where, switches={"damping": "state"}, gain_overrides={"v_des": 0.3})
    assert own.switches.intermediate_goals and own.switches.damping == "state" and own.gains().flat()["v_des"] == 0.3
    text = f"robot: {path}\nstart: [0, 0, 1.25]\ntarget: {{position: [0.35, 0.1, 0.3]}}\nforcelets: {{damping: state}}\n"
    assert scenes.loads(text).switches == own.switches  # a file the same
    assert scenes.loads(scenes.dumps(own)).switches == own.switches  # saved, every switch is written out
    assert scenes.load_bundled("default").switches == forcelets.Switches()  # CoRA has none: the paper's engine
    (tmp_path / "bad1.yaml").write_text("urdf: myarm.urdf\ndefaults: {forcelets: {goals: true}}\n")
    with pytest.raises(scenes.SceneError, match=r"robot: the description of robot 'myarm': defaults.forcelets.goals"):
        scenes.Scene(robot=str(tmp_path / "bad1.yaml"), **where)
    (tmp_path / "bad2.yaml").write_text("urdf: myarm.urdf\ndefaults: {gains: {v_fast: 1.0}}\n")
    with pytest.raises(scenes.SceneError, match=r"defaults.gains.v_fast: unknown gain"):
        scenes.Scene(robot=str(tmp_path / "bad2.yaml"), **where)


def test_the_pandas_scenes_have_intermediate_goals_on():
    """The Panda's description turns them on (docs/MEASUREMENTS.md § survey-panda-default-goals), its
    survey's cases and its default scene with it; a scene can switch them off."""
    assert robots.load("panda").default_switches == {"intermediate_goals": True}
    panda = scenes.load_bundled("default-panda")
    assert panda.switches.intermediate_goals
    off = panda.with_changes(switches=dataclasses.replace(panda.switches, intermediate_goals=False))
    assert scenes.loads(scenes.dumps(off)) == off  # saved with the switch off, it reads back off
    assert scenes.loads(scenes.dumps(panda)) == panda
    assert survey.case("s2-t17-o13", "panda").switches.intermediate_goals
    assert not survey.case("s2-t17-o13").switches.intermediate_goals  # CoRA: the paper's engine
    off = survey.simulate_case("s2-t17-o13", "panda", intermediate_goals=False)
    assert "planner_ms" not in off and "planner_ms" in survey.simulate_case("s2-t17-o13", "panda")


def test_srdf_group_state_that_does_not_exist(tmp_path):
    _write_arm(tmp_path)
    (tmp_path / "arm.srdf").write_text("<robot name='myarm'><group_state name='up' group='arm'>"
                                       "<joint name='j2' value='0.3'/></group_state></robot>")
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nsrdf: arm.srdf\nstart_group_state: down\n")
    with pytest.raises(robots.RobotError, match="no group state 'down' .*up"):
        robots.load(tmp_path / "robot.yaml")
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nsrdf: arm.srdf\nstart_group_state: up\n")
    np.testing.assert_allclose(robots.load(tmp_path / "robot.yaml").start_posture_rad, [0.0, 0.3, 1.25])


def test_collision_geometry_errors_name_the_element(tmp_path):
    path = _write_arm(tmp_path)
    text = path.read_text()
    path.write_text(text.replace('filename="upper.stl"', 'filename="missing.stl"'))
    with pytest.raises(robots.RobotError, match="link 'l2', collision element 0: .*missing.stl"):
        robots.load(path)
    path.write_text(text.replace('<sphere radius="0.04"/>', '<capsule radius="0.04" length="0.1"/>'))
    with pytest.raises(robots.RobotError, match="link 'l2', collision element 1: geometry must be one of"):
        robots.load(path)
    path.write_text(text.replace('<box size="0.08 0.08 0.3"/>', '<box size="0.08 0.3"/>'))
    with pytest.raises(robots.RobotError, match="link 'l1'.*box size must be 3"):
        robots.load(path)


def test_bundled_descriptions_name_only_known_keys():
    from robots.description import DESCRIPTIONS_DIR, KEYS

    for name in ARMS:
        import yaml

        desc = yaml.safe_load((DESCRIPTIONS_DIR / f"{name}.yaml").read_text())
        assert set(desc) <= set(KEYS)
        urdf = resolve_uri(desc["urdf"], DESCRIPTIONS_DIR)
        links = {link.get("name") for link in ET.parse(urdf).getroot().iter("link")}
        assert desc["tool_frame"] in links and set(desc["segment_links"]) <= links


def test_referee_shortcut_gives_the_full_answer(arm, rng):
    """Skipping pairs and triangle clusters by their bounds changes no report."""
    obstacles = [robots.Sphere([0.4, 0.1, 0.4], 0.06), robots.Cylinder([0.3, -0.3, 0.3], [0, 0, 1], 0.04, 0.6)]
    pruned = robots.CollisionReferee(arm, obstacles)
    full = robots.CollisionReferee(arm, obstacles, cull=False)  # every pair computed on the whole geometry
    collisions = 0
    for q in rng.uniform(arm.lower_rad, arm.upper_rad, (60, arm.n_joints)):
        a, b = pruned.check(q), full.check(q)
        assert a == b
        collisions += a.in_collision
    assert 0 < collisions < 60


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_culled_referee_is_the_plain_check_near_the_arm(name, rng):
    """Obstacles of every shape placed within a few cm of the arm (many in contact, many just
    apart): the culled referee reports what the plain check on the whole geometry reports, the
    same contact decisions, links and clearances, also for a few segments only."""
    robot = robots.load(name)
    outcomes = {True: 0, False: 0}
    for trial in range(45):
        q = rng.uniform(robot.lower_rad, robot.upper_rad)
        points = robot.segment_points(q)
        centre = points[rng.integers(len(points))] + rng.normal(size=3) * 0.06
        obstacles = [(robots.Sphere(centre, 0.04), robots.Cylinder(centre, rng.normal(size=3), 0.03, 0.3),
                      robots.Box(centre, [0.08, 0.04, 0.2], rng.normal(size=3)))[trial % 3]]
        if trial % 5 == 0:
            obstacles.append(robots.Sphere(points[rng.integers(len(points))] + [0.0, 0.0, 0.1], 0.05))
        culled = robots.CollisionReferee(robot, obstacles)
        plain = robots.CollisionReferee(robot, obstacles, cull=False)
        a, b = culled.check(q), plain.check(q)
        assert a == b, (q, obstacles)
        outcomes[a.in_collision] += 1
        some = sorted(rng.choice(len(robot.segments), size=2, replace=False).tolist())
        assert culled.check(q, segments=some) == plain.check(q, segments=some)
    assert min(outcomes.values()) >= 8, outcomes  # both kinds of answer were tested


def test_merged_links_give_one_capsule_per_link(panda, tmp_path):
    """The Panda's fingers: four boxes each, one capsule around them (enclosure: the test above)."""
    names = [s.name for s in panda.segments]
    assert names[-2:] == ["panda_leftfinger", "panda_rightfinger"] and len(names) == 10
    finger = names.index("panda_leftfinger")
    assert [panda.collision_elements[i].kind for i, k in enumerate(panda.element_segment) if k == finger] == ["box"] * 4
    _write_arm(tmp_path)
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nmerged_links: [l2]\n")
    robot = robots.load(tmp_path / "robot.yaml")
    assert [s.name for s in robot.segments] == ["l1", "l2", "l3"] and robot.element_segment == (0, 1, 1, 2)
    # the capsule holds the mesh (a 0.3 m box along x) and the sphere (r 0.04 at x 0.3)
    cap = robot.segments[1]
    mesh, sphere = robot.collision_elements[1], robot.collision_elements[2]
    pts = np.vstack([to_link(mesh, support_points_element(mesh)), _element_points_link(sphere)])
    assert capsule_fit.outside_m(pts, capsule_fit.CapsuleFit(cap.a_link_m, cap.b_link_m, cap.radius_m)).max() <= 1e-9
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nmerged_links: [tip]\n")
    with pytest.raises(robots.RobotError, match="merged_links: link 'tip' carries no segments"):
        robots.load(tmp_path / "robot.yaml")
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nmerged_links: l2\n")
    with pytest.raises(robots.RobotError, match="merged_links must be a list"):
        robots.load(tmp_path / "robot.yaml")


def test_readme_example_description_uses_known_keys():
    import re

    import yaml

    from robots.description import KEYS

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## Your own robot"):]
    block = re.search(r"```yaml\n(.*?)```", section, flags=re.S).group(1)
    desc = yaml.safe_load(block)
    assert set(desc) <= set(KEYS) and desc["tool_frame"] == "gripper_tcp"


def test_compiled_kinematics_is_pinocchios_on_each_arm(arm, rng):
    """The compiled chain on the real arms (the Panda's reduced model, segments on its fingers)."""
    from robots.chain import CompiledKinematics

    compiled = CompiledKinematics(arm)
    for _ in range(5):
        q = rng.uniform(arm.lower_rad, arm.upper_rad)
        dq = rng.uniform(-1.0, 1.0, arm.n_joints)
        ref, fast = arm.kinematics(q, dq), compiled(q, dq)
        for name in ("p_world_tool", "J_tool", "dJdq_tool", "axis_world_grasp", "J_omega_tool",
                     "dJdq_omega_tool", "points_world", "J_points", "dJdq_points"):
            np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), atol=1e-12, err_msg=name)


def test_both_paths_integrate_the_panda_alike(panda):
    target, obstacle = _beside(panda)
    task = forcelets.Task(target, (0, 0, 1), [obstacle])
    a = forcelets.integrate(panda, task, panda.start_posture_rad, duration_s=3.0)
    b = forcelets.integrate(panda, task, panda.start_posture_rad, duration_s=3.0, path="reference")
    assert len(a) == len(b) == 121
    np.testing.assert_allclose(a.q, b.q, atol=1e-9)


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_referee_link_poses_are_pinocchios(name, rng):
    """The referee places the segment links by the compiled chain (robots.chain.link_poses): the
    frame placements pinocchio computes, to 1e-12."""
    from robots.chain import ChainScratch, link_arrays, link_poses, robot_chain

    robot = robots.load(name)
    chain, links = robot_chain(robot), link_arrays(robot, robot._segment_link_ids)
    scratch = ChainScratch.new(robot.n_joints)
    R = np.zeros((len(robot.segments), 3, 3))
    p = np.zeros((len(robot.segments), 3))
    for q in rng.uniform(robot.lower_rad, robot.upper_rad, (20, robot.n_joints)):
        link_poses(chain.parent, chain.placement_R, chain.placement_p, chain.axis, links.joint, links.R_joint_link,
                   links.p_joint_link, q, scratch.R, scratch.o, scratch.M, R, p)
        expected = robot.segment_link_poses(q)
        np.testing.assert_allclose(R, [r for r, _ in expected], atol=1e-12)
        np.testing.assert_allclose(p, [t for _, t in expected], atol=1e-12)


def test_referee_without_a_compiled_chain_places_the_links_by_pinocchio(rng):
    """A robot the compiled chain refuses (here a segment point on the base) is judged all the same:
    its referee places the links by pinocchio and reports what the compiled placement reports."""
    from robots.chain import UnsupportedChain, chain_arrays

    cora = robots.load("cora")
    base_point = dataclasses.replace(cora, _point_ids=(0,) + tuple(cora._point_ids[1:]))
    with pytest.raises(UnsupportedChain):
        chain_arrays(base_point)
    obstacles = [robots.Sphere([0.45, 0.0, 0.25], 0.05), robots.Cylinder([0.5, -0.2, 0.2], [0, 0, 1], 0.04, 0.3)]
    by_pinocchio = robots.CollisionReferee(base_point, obstacles)
    compiled = robots.CollisionReferee(cora, obstacles)
    assert by_pinocchio._side.chain is None and compiled._side.chain is not None
    for q in rng.uniform(cora.lower_rad, cora.upper_rad, (30, cora.n_joints)):
        a, b = by_pinocchio.check(q), compiled.check(q)
        assert (a.link, a.obstacle_index, a.in_collision) == (b.link, b.obstacle_index, b.in_collision)
        assert a.clearance_m == pytest.approx(b.clearance_m, abs=1e-9)


def test_referees_of_one_robot_in_threads_answer_as_alone():
    """Referees share their robot's geometry, not what they place: two of them (different obstacles)
    checking in two threads at once, switched every microsecond, answer what each does alone. The
    xArm7's large meshes are judged cluster by cluster, each cluster an fcl object of the referee."""
    import sys
    import threading

    arm = robots.load("xarm7")
    rng = np.random.default_rng(11)
    qs = rng.uniform(arm.lower_rad, arm.upper_rad, (40, arm.n_joints))
    points = arm.segment_points(qs[0])
    referees = [robots.CollisionReferee(arm, [robots.Sphere(points[k] + [0.0, 0.0, 0.06], 0.03)]) for k in (3, 9)]
    alone = [[r.check(q) for q in qs] for r in referees]
    assert any(referees[0]._side.clustered.values()) and len({rep.clearance_m for rep in alone[0] + alone[1]}) > 15
    together: list[list] = [[], []]

    def work(k):
        together[k] = [referees[k].check(q) for q in qs]

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        for _ in range(3):  # shared fcl objects (as before 2026-12-17) gave wrong answers in 3 of 5 such runs
            threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            assert together == alone
    finally:
        sys.setswitchinterval(interval)


def test_triangle_lower_bound_is_below_the_distance_and_exact_for_a_sphere(rng):
    """robots.referee_bounds.triangle_lower_bound against the least distance over a fine grid of points of
    the triangle (at least the true least): never above it; for a sphere equal to it to the grid."""
    from robots.referee_bounds import BOX, CYLINDER, SPHERE, _outside_distance, triangle_lower_bound

    weights = np.array([(i, j, 60 - i - j) for i in range(61) for j in range(61 - i)], dtype=float) / 60
    shapes = ((SPHERE, np.array([0.04, 0.0, 0.0])), (CYLINDER, np.array([0.04, 0.15, 0.0])),
              (BOX, np.array([0.05, 0.03, 0.1])))
    exact_at_a_face = {kind: 0 for kind, _ in shapes}
    for trial in range(900):
        kind, params = shapes[trial % 3]
        v = rng.normal(size=3) * 0.12 + rng.normal(size=(3, 3)) * rng.uniform(0.005, 0.06)
        bound = triangle_lower_bound(v, kind, params)
        least = min(_outside_distance(p[0], p[1], p[2], kind, params) for p in weights @ v)
        assert bound <= least + 1e-12, (kind, v)
        if kind == SPHERE:
            assert bound == pytest.approx(least, abs=2e-3 * np.ptp(v, axis=0).max())
        exact_at_a_face[kind] += bool(least - bound < 1e-9)
    assert min(exact_at_a_face.values()) >= 100, exact_at_a_face  # not a bound that says 0


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_referee_clears_only_what_its_check_puts_beyond(name, rng):
    """CollisionReferee.clears(q, t): True only where check(q) reports a clearance above t (to fcl's
    tolerance; below 0, never: a ball bounds no penetration depth); and it does clear most
    configurations 2 mm short of their clearance, the meshes by their triangles alone."""
    robot = robots.load(name)
    cleared = asked = 0
    for trial in range(36):
        q = rng.uniform(robot.lower_rad, robot.upper_rad)
        points = robot.segment_points(q)
        centre = points[rng.integers(len(points))] + rng.normal(size=3) * 0.08
        obstacle = (robots.Sphere(centre, 0.04), robots.Cylinder(centre, rng.normal(size=3), 0.03, 0.3),
                    robots.Box(centre, [0.08, 0.04, 0.2], rng.normal(size=3)))[trial % 3]
        referee = robots.CollisionReferee(robot, [obstacle])
        report = referee.check(q)
        some = sorted(rng.choice(len(robot.segments), size=2, replace=False).tolist())
        for threshold in report.clearance_m + np.array([-0.01, -0.002, -1e-4, 1e-4, 0.002]):
            if referee.clears(q, threshold):
                assert report.clearance_m > threshold - 1e-5, (q, obstacle, threshold)
            if referee.clears(q, threshold, some):
                assert referee.check(q, segments=some).clearance_m > threshold - 1e-5, (q, obstacle, some)
        if report.clearance_m > 0.005:
            asked += 1
            cleared += referee.clears(q, report.clearance_m - 0.002)
    assert asked >= 8 and cleared >= 0.6 * asked, (cleared, asked)
