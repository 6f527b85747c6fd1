"""Descriptions of your own arm (robots/description.py, docs/ROBOTS.md): a URDF alone takes the defaults, a
robot.yaml overrides them; every bad key or value, and bad collision geometry, is an error naming it; a
description's defaults are its scenes'; the bundled descriptions and README's example name known keys."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from arms import ARMS, write_arm

import forcelets
import robots
import scenes
from robots.robot_data import resolve_uri


def test_own_arm_without_a_description_takes_the_defaults(tmp_path):
    robot = robots.load(write_arm(tmp_path))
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
    write_arm(tmp_path)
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
    ("urdf: myarm.urdf\nlocked_joints: {j1: 0.0}\nlocked_beyond_limits: yes please\n",
     "locked_beyond_limits must be true or false"),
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
    write_arm(tmp_path)
    (tmp_path / "robot.yaml").write_text(text)
    with pytest.raises(robots.RobotError, match=message):
        robots.load(tmp_path / "robot.yaml")


def test_a_locked_joint_beyond_its_limits_only_where_the_description_says_so(tmp_path):
    write_arm(tmp_path)
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nlocked_joints: {j3: 0.0}\nlocked_beyond_limits: true\n")
    robot = robots.load(tmp_path / "robot.yaml")
    assert robot.locked_joints == {"j3": 0.0} and robot.joint_names == ("j1", "j2")


def test_a_descriptions_defaults_are_its_scenes_defaults(tmp_path):
    """``defaults`` (docs/ROBOTS.md): a scene of the robot starts from its switches and gains; what a
    scene names is its own; the engine's names are checked when a scene of the robot is built."""
    write_arm(tmp_path)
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


def test_srdf_group_state_that_does_not_exist(tmp_path):
    write_arm(tmp_path)
    (tmp_path / "arm.srdf").write_text("<robot name='myarm'><group_state name='up' group='arm'>"
                                       "<joint name='j2' value='0.3'/></group_state></robot>")
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nsrdf: arm.srdf\nstart_group_state: down\n")
    with pytest.raises(robots.RobotError, match="no group state 'down' .*up"):
        robots.load(tmp_path / "robot.yaml")
    (tmp_path / "robot.yaml").write_text("urdf: myarm.urdf\nsrdf: arm.srdf\nstart_group_state: up\n")
    np.testing.assert_allclose(robots.load(tmp_path / "robot.yaml").start_posture_rad, [0.0, 0.3, 1.25])


def test_collision_geometry_errors_name_the_element(tmp_path):
    path = write_arm(tmp_path)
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


def test_readme_example_description_uses_known_keys():
    import re

    import yaml

    from robots.description import KEYS

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## Your own robot"):]
    block = re.search(r"```yaml\n(.*?)```", section, flags=re.S).group(1)
    desc = yaml.safe_load(block)
    assert set(desc) <= set(KEYS) and desc["tool_frame"] == "gripper_tcp"
