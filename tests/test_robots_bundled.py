"""The bundled real arms (Panda, xArm7, UR5 from example-robot-data): found in the installed data, loaded as
their descriptions say (the Panda's fingers locked open, the SRDFs' start postures); the engine on them
(reaching, passing an obstacle judged on the meshes, colliding where the meshes do; the compiled
kinematics pinocchio's, both integration paths alike); the Panda's scenes with intermediate goals on."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import forcelets
import robots
import scenes
from robots.description import srdf_group_state
from robots.robot_data import erd_share_dir, resolve_uri
from scenes import survey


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


def test_mbm_s_panda_opens_its_fingers_as_motionbenchmaker_does(panda):
    """robots/descriptions/panda_mbm.yaml: the Panda but for its fingers, 0.065 m either side (MBM's requests'
    start states, VAMP's model), beyond the URDF's 0.04 m by ``locked_beyond_limits``."""
    from scenes.mbm.problems import ROBOT_DESCRIPTION

    mbm = robots.load(ROBOT_DESCRIPTION)
    assert mbm.name == "panda" and mbm.joint_names == panda.joint_names
    assert mbm.locked_joints == {"panda_finger_joint1": 0.065, "panda_finger_joint2": 0.065}
    np.testing.assert_array_equal(mbm.lower_rad, panda.lower_rad)
    np.testing.assert_array_equal(mbm.upper_rad, panda.upper_rad)
    q = panda.start_posture_rad
    poses, ours = mbm.link_placements(q), panda.link_placements(q)
    hand = poses["panda_hand"]
    for finger, sign in (("panda_leftfinger", 1), ("panda_rightfinger", -1)):
        offset = hand[:3, :3].T @ (poses[finger][:3, 3] - hand[:3, 3])
        np.testing.assert_allclose(offset, [0, sign * 0.065, 0.0584], atol=1e-9)
    np.testing.assert_allclose(poses["panda_hand"], ours["panda_hand"], atol=1e-12)  # the arm is the Panda's
    np.testing.assert_allclose(mbm.tool_pose(q)[0], panda.tool_pose(q)[0], atol=1e-12)
