"""The robot model: CoRA's URDF, pinocchio kinematics against finite differences, the referee."""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import robots
from robots.cora import generate_urdf

H = 1e-6
CORA_DIR = Path(robots.__file__).parent / "cora"


def random_state(robot, rng, scale=0.8):
    q = rng.uniform(robot.lower_rad, robot.upper_rad) * scale
    dq = rng.uniform(-1.0, 1.0, robot.n_joints)
    return q, dq


def poses(cora, rng, n=5):
    return [random_state(cora, rng) for _ in range(n)]


# --- the asset -----------------------------------------------------------------------------

def test_committed_urdf_is_the_generated_one():
    assert (CORA_DIR / "cora.urdf").read_text() == generate_urdf.generate()


def test_urdf_loads_in_yourdfpy_pinocchio_and_viser():
    import viser
    import yourdfpy
    from viser.extras import ViserUrdf

    urdf = yourdfpy.URDF.load(str(CORA_DIR / "cora.urdf"))
    assert urdf.num_actuated_joints == 8
    model = pin.buildModelFromUrdf(str(CORA_DIR / "cora.urdf"))
    assert model.nq == 8
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        viser_urdf = ViserUrdf(server, urdf)
        viser_urdf.update_cfg(np.zeros(8))
        assert len(viser_urdf.get_actuated_joint_names()) == 8
    finally:
        server.stop()


def test_joint_table_matches_cora_md(cora):
    # joint: (axis in the zero pose, a point on it, limit)
    table = [
        ((0, 0, 1), (0, 0, 0.4205), math.pi),
        ((0, -1, 0), (0, 0, 0.4205), math.pi),
        ((0, 0, 1), (0, -0.2250, 0.4205), math.pi / 2),
        ((0, -1, 0), (0, -0.4270, 0.4205), math.pi),
        ((0, 0, 1), (0, -0.5500, 0.4205), math.pi / 2),
        ((0, -1, 0), (0, -0.7225, 0.4205), math.pi),
        ((0, 0, 1), (0, -0.8600, 0.4205), math.pi / 2),
        ((0, -1, 0), (0, -0.9445, 0.4205), math.pi),
    ]
    data = cora.model.createData()
    pin.forwardKinematics(cora.model, data, np.zeros(8))
    for i, (axis, point, limit) in enumerate(table, start=1):
        placement = data.oMi[i]
        # the joint's world axis (its angular Jacobian column) is the table's axis, sign included
        J = pin.computeJointJacobians(cora.model, data, np.zeros(8))[3:, i - 1]
        np.testing.assert_allclose(J, axis, atol=1e-12)
        # the table's point lies on the joint's axis
        offset = np.asarray(point) - placement.translation
        np.testing.assert_allclose(np.cross(offset, J), 0.0, atol=1e-9)
        assert cora.lower_rad[i - 1] == pytest.approx(-limit)
        assert cora.upper_rad[i - 1] == pytest.approx(limit)


def test_zero_pose_tool_and_grasp_axis(cora):
    p, axis = cora.tool_pose(np.zeros(8))
    np.testing.assert_allclose(p, [0.0, -1.2022, 0.4205], atol=1e-12)
    np.testing.assert_allclose(axis, [0.0, 0.0, 1.0], atol=1e-12)


@pytest.mark.parametrize(
    "joint, angle, tool, axis",
    [
        (0, math.pi / 2, (1.2022, 0.0, 0.4205), (0, 0, 1)),  # trunk: the arm swings forward
        (1, math.pi / 2, (0.0, -1.2022, 0.4205), (-1, 0, 0)),  # shoulder roll about -y tilts a_eef
        (2, math.pi / 2, (0.9772, -0.2250, 0.4205), (0, 0, 1)),  # shoulder pivot about +z
        (4, math.pi / 2, (0.6522, -0.5500, 0.4205), (0, 0, 1)),  # elbow about +z
        (6, -math.pi / 2, (-0.3422, -0.8600, 0.4205), (0, 0, 1)),  # wrist pivot about +z
    ],
)
def test_single_joint_poses(cora, joint, angle, tool, axis):
    q = np.zeros(8)
    q[joint] = angle
    p, a = cora.tool_pose(q)
    np.testing.assert_allclose(p, tool, atol=1e-9)
    np.testing.assert_allclose(a, axis, atol=1e-9)


def test_reach_from_shoulder(cora):
    p, _ = cora.tool_pose(np.zeros(8))
    assert np.linalg.norm(p - [0, -0.225, 0.4205]) == pytest.approx(0.9772, abs=1e-9)


# --- segments ------------------------------------------------------------------------------

def test_segments_from_collision_cylinders(cora):
    names = [s.name for s in cora.segments]
    assert names == ["trunk_link", "shoulder_link", "upper_arm_roll_link", "forearm_roll_link",
                     "wrist_link", "hand_link"]
    np.testing.assert_allclose(cora.segment_radii_m, [0.08, 0.08, 0.06, 0.06, 0.06, 0.06])
    # the URDF cylinders span the docs/CORA.md segments (zero pose, along -y at shoulder height)
    expected_y = [(-0.0, -0.225), (-0.225, -0.55), (-0.55, -0.86), (-0.86, -0.9445), (-0.9445, -1.2022)]
    poses_ = cora.segment_link_poses(np.zeros(8))
    pts = cora.segment_points(np.zeros(8))
    for k, (ya, yb) in enumerate(expected_y, start=1):
        cap = cora.segments[k]
        R, p = poses_[k]
        center = R @ cap.cylinder_center_link_m + p
        np.testing.assert_allclose(center, [0, (ya + yb) / 2, 0.4205], atol=1e-9)
        assert cap.cylinder_length_m == pytest.approx(abs(yb - ya))
        # CoRA's capsules enclose the cylinders: their axes are the cylinders' axes
        np.testing.assert_allclose(pts[2 * k], [0, ya, 0.4205], atol=1e-9)
        np.testing.assert_allclose(pts[2 * k + 1], [0, yb, 0.4205], atol=1e-9)
    assert np.all(cora.segment_slack_m == 0.0)


def test_inscribed_capsules_span_the_cylinders_length(tmp_path):
    (tmp_path / "cora.urdf").write_text((CORA_DIR / "cora.urdf").read_text())
    (tmp_path / "robot.yaml").write_text("urdf: cora.urdf\ntool_frame: tool\ncapsule_fit: inscribed\n")
    robot = robots.load(tmp_path / "robot.yaml")
    pts = robot.segment_points(np.zeros(8))
    for k, cap in enumerate(robot.segments):
        a, b = pts[2 * k], pts[2 * k + 1]
        assert np.linalg.norm(b - a) == pytest.approx(max(0.0, cap.cylinder_length_m - 2 * cap.radius_m), abs=1e-9)
    np.testing.assert_allclose(pts[-1], [0, -1.2022 + 0.06, 0.4205], atol=1e-9)  # the cap ends at the tool point
    np.testing.assert_allclose(robot.segment_slack_m, robot.segment_radii_m * (np.sqrt(2) - 1), rtol=1e-9)
    with pytest.raises(robots.RobotError, match="capsule_fit"):
        (tmp_path / "robot.yaml").write_text("urdf: cora.urdf\ncapsule_fit: snug\n")
        robots.load(tmp_path / "robot.yaml")


# --- Jacobians and drifts against finite differences ----------------------------------------

def _fd_jacobian(f, q, h=H):
    cols = []
    for i in range(q.size):
        e = np.zeros_like(q)
        e[i] = h
        cols.append((f(q + e) - f(q - e)) / (2 * h))
    return np.stack(cols, axis=-1)


def test_tool_jacobian_and_velocity(cora, rng):
    for q, dq in poses(cora, rng):
        st = cora.kinematics(q, dq)
        J_fd = _fd_jacobian(lambda x: cora.tool_pose(x)[0], q)
        np.testing.assert_allclose(st.J_tool, J_fd, atol=1e-7)
        np.testing.assert_allclose(st.v_world_tool, J_fd @ dq, atol=1e-7)


def test_point_jacobians(cora, rng):
    for q, dq in poses(cora, rng, 3):
        st = cora.kinematics(q, dq)
        J_fd = _fd_jacobian(lambda x: cora.segment_points(x), q)  # (P, 3, n)
        np.testing.assert_allclose(st.J_points, J_fd, atol=1e-7)
        np.testing.assert_allclose(st.points_world, cora.segment_points(q), atol=1e-12)


def test_angular_jacobian_and_grasp_axis_rate(cora, rng):
    for q, dq in poses(cora, rng):
        st = cora.kinematics(q, dq)
        # ω from the finite-difference rotation along θ̇: log(R(q + h θ̇) R(q - h θ̇)ᵀ) / 2h
        def rot(x):
            pin.framesForwardKinematics(cora.model, cora._data, x)
            return cora._data.oMf[cora._tool_id].rotation.copy()
        omega_fd = pin.log3(rot(q + H * dq) @ rot(q - H * dq).T) / (2 * H)
        np.testing.assert_allclose(st.J_omega_tool @ dq, omega_fd, atol=1e-6)
        axis_rate_fd = (cora.tool_pose(q + H * dq)[1] - cora.tool_pose(q - H * dq)[1]) / (2 * H)
        np.testing.assert_allclose(np.cross(st.omega_world_tool, st.axis_world_grasp),
                                   axis_rate_fd, atol=1e-6)


def _drift_fd(cora, q, dq, get, h=1e-6):
    """J̇θ̇ = d/dt (J(θ) θ̇) along θ̇, θ̇ held fixed: central difference in time."""
    return (get(cora.kinematics(q + h * dq, dq)) - get(cora.kinematics(q - h * dq, dq))) / (2 * h)


def test_drift_terms(cora, rng):
    for q, dq in poses(cora, rng):
        st = cora.kinematics(q, dq)
        dJdq_tool = st.dJdq_tool.copy()
        dJdq_omega = st.dJdq_omega_tool.copy()
        dJdq_points = st.dJdq_points.copy()
        np.testing.assert_allclose(dJdq_tool, _drift_fd(cora, q, dq, lambda s, dq=dq: s.J_tool @ dq), atol=1e-6)
        np.testing.assert_allclose(dJdq_omega, _drift_fd(cora, q, dq, lambda s, dq=dq: s.J_omega_tool @ dq),
                                   atol=1e-6)
        np.testing.assert_allclose(dJdq_points, _drift_fd(cora, q, dq, lambda s, dq=dq: s.J_points @ dq),
                                   atol=1e-6)


def test_kinematics_fills_a_given_state_in_place(cora, rng):
    state = cora.new_state()
    q, dq = random_state(cora, rng)
    out = cora.kinematics(q, dq, out=state)
    assert out is state
    np.testing.assert_allclose(state.p_world_tool, cora.tool_pose(q)[0])


# --- loading errors ------------------------------------------------------------------------

def test_unknown_robot_name():
    with pytest.raises(robots.RobotError, match="unknown robot 'cobra'"):
        robots.load("cobra")


def test_missing_urdf(tmp_path):
    with pytest.raises(robots.RobotError, match="not found"):
        robots.load(tmp_path / "nope.urdf")


def test_malformed_urdf(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(robots.RobotError, match="malformed URDF .*bad.urdf"):
        robots.load(bad)


def test_urdf_with_dangling_joint(tmp_path):
    bad = tmp_path / "dangling.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>"
                   "<parent link='a'/><child link='missing'/><axis xyz='0 0 1'/>"
                   "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>")
    with pytest.raises(robots.RobotError, match="dangling.urdf"):
        robots.load(bad)


def test_bad_tool_frame(tmp_path):
    (tmp_path / "cora.urdf").write_text((CORA_DIR / "cora.urdf").read_text())
    (tmp_path / "robot.yaml").write_text("urdf: cora.urdf\ntool_frame: nowhere\n")
    with pytest.raises(robots.RobotError, match="tool frame 'nowhere'"):
        robots.load(tmp_path / "robot.yaml")


def test_load_by_urdf_path_reads_sidecar(tmp_path):
    robot = robots.load(CORA_DIR / "cora.urdf")
    assert robot.tool_frame == "tool"
    assert robot.n_joints == 8


# --- the referee ---------------------------------------------------------------------------
# Zero pose: the hand cylinder (radius 0.06) lies along y from -0.9445 to -1.2022 at z = 0.4205.
HAND_TOP_Z = 0.4205 + 0.06


def _referee(cora, obstacle):
    return robots.CollisionReferee(cora, [obstacle])


@pytest.mark.parametrize("gap", [0.01, 0.05])
def test_referee_apart(cora, gap):
    obstacle = robots.Cylinder(center=[0, -1.1, HAND_TOP_Z + 0.04 + gap], axis=[1, 0, 0], radius=0.04,
                               length=0.3)
    report = _referee(cora, obstacle).check(np.zeros(8))
    assert report.clearance_m == pytest.approx(gap, abs=1e-6)
    assert report.link == "hand_link"
    assert not report.in_collision


def test_referee_touching(cora):
    sphere = robots.Sphere(center=[0, -1.1, HAND_TOP_Z + 0.05], radius=0.05)
    report = _referee(cora, sphere).check(np.zeros(8))
    assert report.clearance_m == pytest.approx(0.0, abs=1e-6)
    just_apart = _referee(cora, robots.Sphere(center=[0, -1.1, HAND_TOP_Z + 0.0502], radius=0.05))
    assert not just_apart.check(np.zeros(8)).in_collision
    overlapping = _referee(cora, robots.Sphere(center=[0, -1.1, HAND_TOP_Z + 0.0498], radius=0.05))
    assert overlapping.check(np.zeros(8)).in_collision


def test_referee_inside(cora):
    box = robots.Box(center=[0, -1.1, 0.4205], size=[0.05, 0.05, 0.05])
    report = _referee(cora, box).check(np.zeros(8))
    assert report.in_collision
    assert report.clearance_m < 0


def test_referee_box_distance(cora):
    # a box 2 cm in front (+x) of the hand's side
    box = robots.Box(center=[0.06 + 0.02 + 0.05, -1.1, 0.4205], size=[0.1, 0.1, 0.1])
    report = _referee(cora, box).check(np.zeros(8))
    assert report.clearance_m == pytest.approx(0.02, abs=1e-6)


def test_referee_follows_the_configuration(cora):
    obstacle = robots.Cylinder(center=[1.0, 0.0, 0.4205], axis=[0, 0, 1], radius=0.04, length=0.3)
    referee = _referee(cora, obstacle)
    assert not referee.check(np.zeros(8)).in_collision
    q = np.zeros(8)
    q[0] = math.pi / 2  # the arm swings through x = 1.0
    report = referee.check(q)
    assert report.in_collision
    assert report.link in ("hand_link", "wrist_link")


def test_referee_no_obstacles(cora):
    report = robots.CollisionReferee(cora, []).check(np.zeros(8))
    assert report.clearance_m == math.inf and not report.in_collision


def test_shapes_reject_bad_values():
    with pytest.raises(ValueError, match="axis must not be zero"):
        robots.Cylinder(center=[0, 0, 0], axis=[0, 0, 0], radius=0.1, length=0.1)
    with pytest.raises(ValueError, match="radius"):
        robots.Sphere(center=[0, 0, 0], radius=-1)
    with pytest.raises(ValueError, match="center"):
        robots.Sphere(center=[0, float("nan"), 0], radius=1)


def test_rotation_from_z_is_a_rotation_with_that_axis(rng):
    from robots.geometry import rotation_from_z

    for axis in [*rng.normal(size=(200, 3)), (1, 0, 0), (0, 0, -2), (0.95, 0.1, 0)]:
        R = rotation_from_z(axis)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R[:, 2], np.asarray(axis) / np.linalg.norm(axis), atol=1e-12)


def test_capsules_chain_arrays_and_shapes_compare_and_hash_by_value(cora):
    """Frozen records with array fields: equal (and of equal hash) when every field holds the same
    value, unequal when one number differs; never the ValueError / TypeError of the generated ones."""
    import dataclasses

    from robots.chain import chain_arrays, robot_chain

    cap = cora.segments[0]
    same = dataclasses.replace(cap, a_link_m=cap.a_link_m.copy())
    moved = dataclasses.replace(cap, a_link_m=cap.a_link_m + [0.0, 0.0, 1e-9])
    assert cap == same and hash(cap) == hash(same) and not (cap != same)
    assert cap != moved and len({cap, same, moved}) == 2
    assert cora.segments == tuple(dataclasses.replace(c) for c in cora.segments)

    a, b = chain_arrays(cora), chain_arrays(cora)
    assert a is not b and a == b and hash(a) == hash(b) and not (a != b)
    assert robot_chain(cora) is robot_chain(cora) and robot_chain(cora) == a  # built once per robot, shared
    tilted = a._replace(axis=a.axis + 1e-12)
    assert a != tilted
    assert len({a, b, tilted}) == 2

    for make, change in ((lambda: robots.Cylinder([0.5, 0, 0.2], [0, 0, 1], 0.04, 0.3), {"radius": 0.05}),
                         (lambda: robots.Sphere([0.5, 0, 0.2], 0.04), {"center": [0.5, 0, 0.21]}),
                         (lambda: robots.Box([0.5, 0, 0.2], [0.1, 0.2, 0.3]), {"axis": [0, 1, 1]})):
        first, second = make(), make()
        assert first == second and hash(first) == hash(second)
        assert first != dataclasses.replace(first, **change)
    assert robots.Sphere([0.5, 0, 0.2], 0.04) != robots.Cylinder([0.5, 0, 0.2], [0, 0, 1], 0.04, 0.3)


def test_an_edit_to_any_hot_path_file_starts_a_fresh_cache(tmp_path):
    """numba checks only a function's own file, so the cache folder is named by every source its
    compiled code can reach: robots' compiled code by robots' files, forcelets' by robots' and its own.
    An edit of code in any of them (or a new file) gives a new folder; an edit above robots leaves robots'
    (an edit of comments leaves both: tests/test_code_limits.py)."""
    import forcelets._jit
    import robots._jit

    assert forcelets._jit.SOURCES[:len(robots._jit.SOURCES)] == robots._jit.SOURCES
    copies = []
    for folder in forcelets._jit.SOURCES:
        copies.append(tmp_path / folder.name)
        shutil.copytree(folder, copies[-1], ignore=lambda d, names: [n for n in names if not n.endswith(".py")])
    robots_copy = copies[:1]
    assert robots._jit.cache_dir(copies) == robots._jit.cache_dir(forcelets._jit.SOURCES)  # a faithful copy
    before_all, before_robots = robots._jit.cache_dir(copies), robots._jit.cache_dir(robots_copy)
    files = sorted(p for c in copies for p in c.glob("*.py"))
    assert {"chain.py", "distance.py", "compose.py", "obstacles.py", "integrate.py"} <= {p.name for p in files}
    for path in files:
        text = path.read_text()
        path.write_text(text + "_an_edit = 1\n")
        assert robots._jit.cache_dir(copies) != before_all, path
        in_robots = path.parent == robots_copy[0]
        assert (robots._jit.cache_dir(robots_copy) != before_robots) == in_robots, path
        path.write_text(text)
    assert robots._jit.cache_dir(copies) == before_all
    (copies[1] / "new_forcelet.py").write_text("x = 1\n")
    assert robots._jit.cache_dir(copies) != before_all


@pytest.mark.skipif(os.environ.get("ATTRACTOR_NO_JIT") == "1" or bool(os.environ.get("NUMBA_CACHE_DIR")),
                    reason="interpreted, or the user chose numba's cache folder")
def test_every_compiled_function_is_cached_in_the_folder_of_its_package_sources():
    import importlib
    import pkgutil

    import numba

    import forcelets
    import forcelets._jit
    import robots._jit

    found = 0
    for package, sources in ((robots, robots._jit.SOURCES), (forcelets, forcelets._jit.SOURCES)):
        expected = robots._jit.cache_dir(sources)
        for info in pkgutil.iter_modules(package.__path__):
            module = importlib.import_module(f"{package.__name__}.{info.name}")
            for obj in vars(module).values():
                if isinstance(obj, numba.core.registry.CPUDispatcher) and obj.__module__ == module.__name__:
                    assert obj.stats.cache_path.startswith(expected + os.sep), (module.__name__, obj.__name__)
                    found += 1
    assert found >= 20


ARM3_URDF = """<?xml version="1.0"?>
<robot name="arm3">
  <link name="base"/>
  <link name="l1"><collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <link name="l2"><collision><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.3"/></geometry></collision></link>
  <link name="l3"><collision><origin xyz="0.125 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.03" length="0.25"/></geometry></collision></link>
  <link name="mount"/>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="mount_joint" type="fixed"><parent link="l2"/><child link="mount"/><origin xyz="0.3 0 0" rpy="0.3 0 0"/></joint>
  <joint name="j3" type="revolute"><parent link="mount"/><child link="l3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.25 0 0"/></joint>
</robot>
"""


def test_any_urdf_loads_and_both_kinematics_paths_agree(tmp_path, rng):
    """A 3-DoF arm without a robot.yaml (the last link is the tool, its z the grasp axis), with a
    rotated fixed joint in the chain: the compiled kinematics equal pinocchio's, and a movement
    integrates the same on both paths."""
    import forcelets
    from robots.chain import CompiledKinematics

    path = tmp_path / "arm3.urdf"
    path.write_text(ARM3_URDF)
    arm = robots.load(path)
    assert arm.joint_names == ("j1", "j2", "j3") and arm.tool_frame == "tip"
    assert [s.name for s in arm.segments] == ["l1", "l2", "l3"]
    compiled = CompiledKinematics(arm)
    for _ in range(10):
        q, dq = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        ref, fast = arm.kinematics(q, dq), compiled(q, dq)
        for name in ("p_world_tool", "J_tool", "dJdq_tool", "axis_world_grasp", "J_omega_tool",
                     "dJdq_omega_tool", "points_world", "J_points", "dJdq_points"):
            np.testing.assert_allclose(getattr(fast, name), getattr(ref, name), atol=1e-12, err_msg=name)
    task = forcelets.Task([0.3, 0.2, 0.4], [0, 0, 1], [robots.Sphere([0.6, 0.4, 0.9], 0.05)])
    switches = forcelets.Switches(orientation=False)
    a = forcelets.integrate(arm, task, [0.1, 0.3, 0.3], switches=switches)
    b = forcelets.integrate(arm, task, [0.1, 0.3, 0.3], switches=switches, path="reference")
    assert a.verdict.outcome == "reached" and len(a) == len(b)
    np.testing.assert_allclose(a.q, b.q, atol=1e-9)
