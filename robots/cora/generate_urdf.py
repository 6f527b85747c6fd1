"""Generate ``cora.urdf`` from the kinematic table of CoRA (docs/CORA.md).

The URDF is the asset; this script is how it was made, kept so that a change
of a length or a colour is one edit here and one run::

    python -m robots.cora.generate_urdf > robots/cora/cora.urdf

``tests/test_robots.py`` checks that the committed URDF equals this output.

Kinematics (REP-103 world frame, z = 0 the table, zero pose = arm stretched
to the robot's right along -y): the joint origins and axes of docs/CORA.md.
Visual geometry is made of primitives in the look of the real robot: a
column trunk, grey/blue cubic joint modules joined by tubes, a two-finger
gripper and a pan-tilt head with two cameras. Collision geometry is one
cylinder per segment with the radii of docs/CORA.md (0.08 m trunk/shoulder,
0.06 m upper arm, forearm, wrist, hand).
"""

from __future__ import annotations

import math

SHOULDER_Z_M = 0.4205

# (joint name, parent, child, origin xyz in parent frame, axis, lower, upper)
# Every link frame is parallel to the world frame in the zero pose.
_HALF_PI = math.pi / 2
JOINTS = [
    ("trunk", "base_link", "trunk_link", (0.0, 0.0, 0.0), (0, 0, 1), -math.pi, math.pi),
    ("shoulder_roll", "trunk_link", "shoulder_link", (0.0, 0.0, SHOULDER_Z_M), (0, -1, 0), -math.pi, math.pi),
    ("shoulder_pivot", "shoulder_link", "upper_arm_link", (0.0, -0.2250, 0.0), (0, 0, 1), -_HALF_PI, _HALF_PI),
    ("upper_arm_roll", "upper_arm_link", "upper_arm_roll_link", (0.0, -0.2020, 0.0), (0, -1, 0), -math.pi, math.pi),
    ("elbow", "upper_arm_roll_link", "forearm_link", (0.0, -0.1230, 0.0), (0, 0, 1), -_HALF_PI, _HALF_PI),
    ("forearm_roll", "forearm_link", "forearm_roll_link", (0.0, -0.1725, 0.0), (0, -1, 0), -math.pi, math.pi),
    ("wrist_pivot", "forearm_roll_link", "wrist_link", (0.0, -0.1375, 0.0), (0, 0, 1), -_HALF_PI, _HALF_PI),
    ("gripper_roll", "wrist_link", "hand_link", (0.0, -0.0845, 0.0), (0, -1, 0), -math.pi, math.pi),
]
TOOL_OFFSET_M = (0.0, -0.2577, 0.0)  # gripper roll axis -> tool point
VELOCITY_LIMIT_RAD_S = math.pi
EFFORT_LIMIT = 100.0

MATERIALS = {
    "cora_blue": (0.18, 0.36, 0.62, 1.0),
    "cora_grey": (0.72, 0.74, 0.77, 1.0),
    "cora_dark": (0.20, 0.21, 0.23, 1.0),
    "cora_black": (0.06, 0.06, 0.07, 1.0),
    "cora_lens": (0.10, 0.30, 0.45, 1.0),
}

# Collision cylinders: link -> (start, end in link frame, radius). One per segment.
COLLISION = {
    "trunk_link": ((0.0, 0.0, 0.0), (0.0, 0.0, SHOULDER_Z_M), 0.08),
    "shoulder_link": ((0.0, 0.0, 0.0), (0.0, -0.2250, 0.0), 0.08),
    "upper_arm_roll_link": ((0.0, 0.2020, 0.0), (0.0, -0.1230, 0.0), 0.06),
    "forearm_roll_link": ((0.0, 0.1725, 0.0), (0.0, -0.1375, 0.0), 0.06),
    "wrist_link": ((0.0, 0.0, 0.0), (0.0, -0.0845, 0.0), 0.06),
    "hand_link": ((0.0, 0.0, 0.0), TOOL_OFFSET_M, 0.06),
}


def _f(values) -> str:
    return " ".join(f"{v:.12g}" for v in values)


def _origin(xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    return f'<origin xyz="{_f(xyz)}" rpy="{_f(rpy)}"/>'


def _box(xyz, size, material, rpy=(0, 0, 0)) -> str:
    return (
        f'    <visual>{_origin(xyz, rpy)}<geometry><box size="{_f(size)}"/></geometry>'
        f'<material name="{material}"/></visual>'
    )


def _cyl(xyz, radius, length, material, rpy=(0, 0, 0)) -> str:
    return (
        f'    <visual>{_origin(xyz, rpy)}<geometry><cylinder radius="{radius:.6g}" '
        f'length="{length:.6g}"/></geometry><material name="{material}"/></visual>'
    )


_ALONG_Y = (math.pi / 2, 0.0, 0.0)  # rotates a URDF cylinder (along z) onto the y axis


def _tube_y(y0: float, y1: float, radius: float, material: str) -> str:
    return _cyl((0.0, (y0 + y1) / 2, 0.0), radius, abs(y1 - y0), material, _ALONG_Y)


def _collision(start, end, radius) -> str:
    (x0, y0, z0), (x1, y1, z1) = start, end
    length = math.dist(start, end)
    mid = ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2)
    rpy = (0.0, 0.0, 0.0) if abs(z1 - z0) > 1e-9 else _ALONG_Y
    return (
        f'    <collision>{_origin(mid, rpy)}<geometry><cylinder radius="{radius:.6g}" '
        f'length="{length:.6g}"/></geometry></collision>'
    )


def _visuals() -> dict[str, list[str]]:
    z = SHOULDER_Z_M
    return {
        "base_link": [
            _box((0.0, 0.0, 0.015), (0.30, 0.30, 0.03), "cora_dark"),
        ],
        "trunk_link": [
            _cyl((0.0, 0.0, 0.20), 0.075, 0.34, "cora_grey"),
            _box((0.0, 0.0, 0.05), (0.20, 0.20, 0.04), "cora_blue"),
            _box((0.0, 0.0, z), (0.12, 0.14, 0.12), "cora_blue"),  # shoulder housing
            # pan-tilt head with a stereo camera pair
            _cyl((0.0, 0.0, z + 0.10), 0.03, 0.08, "cora_dark"),
            _box((0.0, 0.0, z + 0.16), (0.09, 0.09, 0.06), "cora_blue"),
            _box((0.03, 0.0, z + 0.215), (0.07, 0.22, 0.05), "cora_grey"),
            _cyl((0.075, 0.065, z + 0.215), 0.018, 0.03, "cora_lens", (0.0, math.pi / 2, 0.0)),
            _cyl((0.075, -0.065, z + 0.215), 0.018, 0.03, "cora_lens", (0.0, math.pi / 2, 0.0)),
        ],
        "shoulder_link": [
            _tube_y(-0.06, -0.17, 0.05, "cora_grey"),
            _box((0.0, -0.2250, 0.0), (0.10, 0.10, 0.10), "cora_blue"),
        ],
        "upper_arm_link": [
            _tube_y(0.0, -0.17, 0.045, "cora_grey"),
        ],
        "upper_arm_roll_link": [
            _box((0.0, 0.0, 0.0), (0.09, 0.06, 0.09), "cora_blue"),
            _tube_y(-0.03, -0.08, 0.042, "cora_grey"),
            _box((0.0, -0.1230, 0.0), (0.09, 0.09, 0.09), "cora_blue"),
        ],
        "forearm_link": [
            _tube_y(-0.04, -0.15, 0.04, "cora_grey"),
        ],
        "forearm_roll_link": [
            _box((0.0, 0.0, 0.0), (0.08, 0.05, 0.08), "cora_blue"),
            _tube_y(-0.025, -0.10, 0.038, "cora_grey"),
            _box((0.0, -0.1375, 0.0), (0.08, 0.08, 0.08), "cora_blue"),
        ],
        "wrist_link": [
            _tube_y(-0.035, -0.06, 0.035, "cora_grey"),
            _box((0.0, -0.0845, 0.0), (0.07, 0.05, 0.07), "cora_blue"),
        ],
        "hand_link": [
            # gripper body, then two fingers either side of the grasp axis
            _box((0.0, -0.07, 0.0), (0.10, 0.09, 0.07), "cora_dark"),
            _box((0.0, -0.125, 0.0), (0.12, 0.02, 0.05), "cora_grey"),
            _box((0.045, -0.19, 0.0), (0.015, 0.11, 0.04), "cora_grey"),
            _box((-0.045, -0.19, 0.0), (0.015, 0.11, 0.04), "cora_grey"),
            _box((0.035, -0.2445, 0.0), (0.012, 0.025, 0.035), "cora_black"),
            _box((-0.035, -0.2445, 0.0), (0.012, 0.025, 0.035), "cora_black"),
        ],
    }


def _inertial() -> str:
    return (
        '    <inertial><mass value="1.0"/><origin xyz="0 0 0"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    )


def generate() -> str:
    lines = [
        '<?xml version="1.0"?>',
        "<!-- CoRA (Cooperative Robotic Assistant, Bochum). Generated by robots/cora/generate_urdf.py; edit that. -->",
        '<robot name="cora">',
    ]
    for name, rgba in MATERIALS.items():
        lines.append(f'  <material name="{name}"><color rgba="{_f(rgba)}"/></material>')
    visuals = _visuals()
    links = ["base_link"] + [j[2] for j in JOINTS]
    for link in links:
        lines.append(f'  <link name="{link}">')
        if link != "base_link":
            lines.append(_inertial())
        lines.extend(visuals.get(link, []))
        if link in COLLISION:
            lines.append(_collision(*COLLISION[link]))
        lines.append("  </link>")
    lines.append('  <link name="tool"/>')
    for name, parent, child, xyz, axis, lower, upper in JOINTS:
        lines.append(
            f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'{_origin(xyz)}<axis xyz="{_f(axis)}"/>'
            f'<limit lower="{lower:.9f}" upper="{upper:.9f}" velocity="{VELOCITY_LIMIT_RAD_S:.6f}" '
            f'effort="{EFFORT_LIMIT:g}"/></joint>'
        )
    # Tool frame: x = approach direction (along the arm, -y in the zero pose),
    # z = grasp axis a_eef (vertical in the zero pose).
    lines.append(
        f'  <joint name="tool_joint" type="fixed"><parent link="hand_link"/><child link="tool"/>'
        f"{_origin(TOOL_OFFSET_M, (0.0, 0.0, -math.pi / 2))}</joint>"
    )
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(generate(), end="")
