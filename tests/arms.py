"""The arms the robot tests run on: the bundled real arms, each loaded once per test process (the
``arm`` and ``panda`` fixtures of tests/conftest.py: the files that test them share one Robot each, as
the one module they were split from did), and a small arm of one's own, written to a folder."""

from __future__ import annotations

import functools
from pathlib import Path

import trimesh

import robots

ARMS = ("panda", "xarm7", "ur5")


@functools.cache
def bundled_arm(name: str) -> robots.Robot:
    """``robots.load(name)``, once per test process."""
    return robots.load(name)


def write_arm(folder: Path) -> Path:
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
