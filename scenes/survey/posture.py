"""The survey's posture programme: what a start posture must be, on CoRA and on any robot (:data:`ARMS`).

:func:`scenes.survey.starts.solve_start` solves it (the shared posture search, scenes/posture_search.py);
the obstacle clearance row is scenes/survey/clearance.py's.

**The posture** ("how a human would hold the right arm when manipulating something on a
table"). Over the 8 joints, maximise

    J(θ) = min_j margin_j(θ) + W_APPROACH · (a_app · x̂) + W_GRASP · (a_eef · ẑ)

(margin_j: the distance of joint j to its nearer limit, rad; a_app: the tool frame's
approach axis; a_eef: the grasp axis), subject to: the tool point at the start position;
the approach axis within MAX_APPROACH_DEG of forward (+x); the grasp axis within
MAX_GRASP_TILT_DEG of vertical (+z); the upper arm (shoulder pivot → elbow) at least
MIN_UPPER_ARM_DOWN_DEG below horizontal; the elbow bent by at least MIN_ELBOW_BEND_DEG;
the forearm not pointing backward; the elbow and wrist MIN_JOINT_HEIGHT_M above the table;
the trunk turned at most MAX_TRUNK_TURN_DEG; the hand in front of the torso (at most
MAX_HAND_OFF_FRONT_DEG between the torso's front, (cos θ₁, sin θ₁, 0), and the horizontal direction
from the trunk axis to the tool point: a person does not hold the hand behind the back to work at a
table); the arm's segments (cylinders of docs/CORA.md's radii between the joints) at least
MIN_SELF_DISTANCE_M from the trunk, the shoulder and each other (no self-contact); and the
exact referee's clearance to the obstacles near the start at least MIN_CLEARANCE_M. The
min-margin term is made smooth with an extra variable t ≤ margin_j (every j).

CoRA's segments are long for a start only 0.3 m in front of the trunk (forearm 0.31 m,
wrist to tool point 0.342 m) and its pivots bend at most π/2, so the margin and a forward
hand compete, and the trunk turns to the right to pull the shoulder back. On the right the hand
stays near forward with a wide margin; in front of the trunk a forward hand would leave almost no
margin, and the optimum turns the hand to the robot's left (as a person holds a tool in front of the
belly); on the left the trunk turns left and the shoulder pivot and elbow are folded almost to their
limits. The starts file records what each start got (README.md quotes it, generated from the file).

Why the hand-in-front bound and the bounded SLSQP (the left starts' earlier behind-the-back basin,
and what it cost the survey) is measured in docs/MEASUREMENTS.md.

**Any robot** (``--regenerate-starts --robot NAME``, the file ``scenes/data/survey_starts_NAME.yaml``).
The same programme, the same objective and bounds, on the scaled design (:func:`design.make_design`:
the shoulder point and the reach are measured by scenes/survey/starts.py, ``shoulder_point`` and
``reach``, and stored in the file's ``design`` block). What it needs of the arm is robot data, :data:`ARMS`: the tool frame's
approach axis, the frames at the shoulder, elbow and wrist (for the upper arm's and forearm's
directions, the elbow's bend and the joints' height above the mapped table, k · 0.09 m), and the joint
that turns the whole arm about the vertical base axis (the "trunk": at most 90°, and the hand in front
of the arm's front, (cos θ, sin θ, 0) at that joint's angle θ). Self-contact is judged on the robot's
own capsules instead of CoRA's cylinders: every pair of segments on links that are neither one rigid
body nor joined by one joint, less the pairs whose fitted capsules already touch in the description's
start posture (a posture the robot holds without self-contact, so such a contact is the fit's, not the
arm's). The clearance to the obstacles is the capsules' (less how far the geometry can stick out
of them), a lower bound of the exact one, or, where ``Arm.exact_clearance`` says so, the exact
referee's on all of the robot's links, asked where that bound comes near; where ``Arm.exact_fallback`` says
so, the capsules' first and the exact referee's only for a start that they leave without a feasible posture. CoRA's human-arm bounds
(upper arm down, forearm forward) apply where ``Arm.human_arm`` says so (CoRA only: see ARMS), the grasp
axis's tilt bound where ``Arm.grasp_tilt_bound`` does (all but the Panda and the UR5: see ARMS; ``Arm.max_grasp_tilt_deg``,
on the grasp line where the arm half-turns its last joint), the approach
axis's bound where ``Arm.approach_bound`` does (all but the UR5). Where the exact referee
reads contact (0 all through it, for a mesh) the optimiser takes the capsule bound, which has a slope out of it.
CoRA's programme is exactly the one above (its starts file does not change).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

import robots
from robots.segments import segments_distance
from scenes.survey import design

W_APPROACH = 0.3
W_GRASP = 0.1
MAX_APPROACH_DEG = 80.0
MAX_GRASP_TILT_DEG = 30.0
MIN_UPPER_ARM_DOWN_DEG = 15.0
MIN_ELBOW_BEND_DEG = 30.0
MIN_JOINT_HEIGHT_M = 0.09
MIN_SELF_DISTANCE_M = 0.02
MIN_CLEARANCE_M = 0.01
MAX_TRUNK_TURN_DEG = 90.0
MAX_HAND_OFF_FRONT_DEG = 90.0

# The arm as cylinders between joint frames (docs/CORA.md radii): name, from frame, to frame, radius.
CHAIN = (("trunk", "trunk_link", "shoulder_link", 0.08),
         ("shoulder", "shoulder_link", "upper_arm_link", 0.08),
         ("upper_arm", "upper_arm_link", "forearm_link", 0.06),
         ("forearm", "forearm_link", "wrist_link", 0.06),
         ("hand", "wrist_link", "tool", 0.06))
SELF_PAIRS = ((0, 2), (0, 3), (0, 4), (1, 3), (1, 4), (2, 4))  # non-adjacent segments

FORWARD = np.array([1.0, 0.0, 0.0])  # world +x: the torso's front at trunk angle 0
UP = np.array([0.0, 0.0, 1.0])  # world +z


class Arm(NamedTuple):
    """What the posture programme needs to know of a robot's arm (robot data, :data:`ARMS`)."""

    approach_axis_in_tool: tuple[float, float, float]  # the hand's approach axis, tool frame
    shoulder: str  # the frame at the shoulder joint the upper arm turns about
    elbow: str
    wrist: str
    trunk_joint: int | None  # the joint that turns the whole arm about the vertical base axis
    human_arm: bool = True  # a human's arm: the upper arm hangs down, the forearm points forward
    exact_clearance: bool = False  # the optimiser asks the exact referee (else the capsules' lower bound)
    grasp_tilt_bound: bool = True  # the grasp axis within max_grasp_tilt_deg of vertical (else only W_GRASP pulls)
    max_grasp_tilt_deg: float = MAX_GRASP_TILT_DEG  # the tilt bound, where it applies
    approach_bound: bool = True  # the approach axis within MAX_APPROACH_DEG of forward (else only W_APPROACH pulls)
    exact_fallback: bool = False  # where the capsule bound leaves a start no feasible posture, the exact referee
    # the hand is the same under a half turn of the last joint (its grasp axis has no sign): the start takes the
    # twin q_last ± π with q_last at or above this (rad), polished (scenes/survey/starts.py ``half_turn_twin``)
    last_joint_half_turn_from_rad: float | None = None


# CoRA: the tool frame's x is the approach (docs/CORA.md); its self-contact is judged on CHAIN.
# Panda, xArm7, UR5: the flange's z is the approach (robots/descriptions/NAME.yaml); shoulder, elbow
# and wrist are the frames of the joints that bend the arm (Panda/xArm7: 2, 4, 6; UR5: 2, 3, 4).
ARMS = {
    "cora": Arm((1.0, 0.0, 0.0), "upper_arm_link", "forearm_link", "wrist_link", 0),
    # Panda, xArm7: their forearm and hand are long against the scaled front start (0.24 and 0.19 m before
    # the base): with the upper arm down and the forearm forward the Panda's front-low start has no feasible
    # posture (0 of 40 restarts; docs/MEASUREMENTS.md § survey-robots-starts), so they drop those two bounds;
    # the Panda's hand capsule is fat for its mesh (front-high: no feasible posture on the capsules' clearance).
    # The Panda's hand is 0.2 m wide across the fingers' travel and 0.21 m from the wrist flange to the tool
    # point: held with the grasp axis within 30° of vertical at the front-high start (0.24 m before the base,
    # the wrist pulled off the base column), it cannot clear the obstacles by MIN_CLEARANCE_M (no feasible
    # posture in 24 restarts on the exact referee; the bound and the clearance bind together, and without the
    # bound the clearance is 0.04 m), so the Panda drops that bound and W_GRASP alone keeps the grasp axis up
    # (docs/MEASUREMENTS.md § survey-panda-starts); a looser bound, 60° on the grasp line, holds front-low's joints 5
    # and 6 0.27 rad from their limits, where the movements from the front take the wrist, and gained nothing
    # (docs/MEASUREMENTS.md § survey-panda-front-starts)
    # The Panda's hand and fingers are the same under a half turn of joint 7 (the grasp axis has no sign, the
    # tool point lies on the joint's axis), and joint 7 spans only ±2.9 rad: the survey's movements from the
    # front and left starts turn it down by up to 3 rad and held it at its lower limit in half of their failures,
    # so the start takes the twin with joint 7 at or above 0 (docs/MEASUREMENTS.md § survey-panda-half-turn)
    "panda": Arm((0.0, 0.0, 1.0), "panda_link2", "panda_link4", "panda_link6", 0, human_arm=False,
                 exact_clearance=True, grasp_tilt_bound=False, last_joint_half_turn_from_rad=0.0),
    "xarm7": Arm((0.0, 0.0, 1.0), "link2", "link4", "link6", 0, human_arm=False),
    # the UR5 is no human arm either (its upper and forearm are 0.86 of its reach, CoRA's 0.53; it works elbow up).
    # Its front-high start (0.24 m before the base, 0.06 m below the shoulder) had no feasible posture with the two
    # hand bounds as constraints (24 restarts on the exact referee): with 6 joints for the tool point and both hand
    # axes, SLSQP rarely gets from a seed to where the wrist offsets fit; as for the Panda's grasp tilt, they are
    # posture preferences, so the UR5 keeps only W_APPROACH and W_GRASP pulling (every optimum is recorded with
    # its axes). The optimiser takes the capsule bound, as the xArm7's does (the exact clearance is recorded), and
    # the exact referee only where the fat capsules leave a start no feasible posture (front-low, left-low: none in 24
    # restarts): docs/MEASUREMENTS.md § survey-ur5-starts-rule
    "ur5": Arm((0.0, 0.0, 1.0), "upper_arm_link", "forearm_link", "wrist_1_link", 0, human_arm=False,
               grasp_tilt_bound=False, approach_bound=False, exact_fallback=True),
}


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def posture(robot: robots.Robot, q) -> dict:
    """The posture's geometry: joint points, tool position, approach and grasp axes, segment directions."""
    frames = robot.link_placements(q)
    names = {name for _, a, b, _ in CHAIN for name in (a, b)}
    pts = {name: frames[name][:3, 3] for name in names}
    R_tool = frames["tool"][:3, :3]
    seg = [(pts[a], pts[b]) for _, a, b, _ in CHAIN]
    upper = _unit(pts["forearm_link"] - pts["upper_arm_link"])
    fore = _unit(pts["wrist_link"] - pts["forearm_link"])
    return {"points": pts, "segments": seg, "tool": pts["tool"], "approach": R_tool[:, 0],
            "grasp": R_tool @ robot.grasp_axis_in_tool, "upper_arm": upper, "forearm": fore}


def hand_off_front_cos(trunk_rad: float, p_world_tool) -> float:
    """cos of the horizontal angle between the torso's front and the direction from the trunk axis to
    the tool point. The torso faces +x at trunk angle 0 (docs/CORA.md: the arm stretches to −y), so its
    front is (cos θ₁, sin θ₁, 0)."""
    h = np.array([p_world_tool[0], p_world_tool[1]], dtype=float)
    return float((math.cos(trunk_rad) * h[0] + math.sin(trunk_rad) * h[1]) / np.linalg.norm(h))


def joint_margins(robot: robots.Robot, q) -> np.ndarray:
    """Each joint's distance to its nearer limit (rad)."""
    q = np.asarray(q, dtype=float)
    return np.minimum(q - robot.lower_rad, robot.upper_rad - q)


def posture_constraints(robot: robots.Robot, q) -> np.ndarray:
    """Every posture row of CoRA's programme as a value that must be ≥ 0 (the obstacle clearance's row is
    scenes/survey/clearance.py's)."""
    P = posture(robot, q)
    seg = P["segments"]
    self_gap = [float(segments_distance(*seg[i], *seg[j])) - CHAIN[i][3] - CHAIN[j][3] - MIN_SELF_DISTANCE_M
                for i, j in SELF_PAIRS]
    bend = math.acos(float(np.clip(P["upper_arm"] @ P["forearm"], -1.0, 1.0)))
    return np.array([
        P["approach"] @ FORWARD - math.cos(math.radians(MAX_APPROACH_DEG)),
        P["grasp"] @ UP - math.cos(math.radians(MAX_GRASP_TILT_DEG)),
        -(P["upper_arm"] @ UP) - math.sin(math.radians(MIN_UPPER_ARM_DOWN_DEG)),
        bend - math.radians(MIN_ELBOW_BEND_DEG),
        P["forearm"] @ FORWARD,
        P["points"]["forearm_link"][2] - MIN_JOINT_HEIGHT_M,
        P["points"]["wrist_link"][2] - MIN_JOINT_HEIGHT_M,
        math.radians(MAX_TRUNK_TURN_DEG) - float(q[0]),
        math.radians(MAX_TRUNK_TURN_DEG) + float(q[0]),
        hand_off_front_cos(q[0], P["tool"]) - math.cos(math.radians(MAX_HAND_OFF_FRONT_DEG)),
        *self_gap,
    ])


def _rigid_body(robot: robots.Robot, link: str) -> int:
    return robot.model.frames[robot.model.getFrameId(link)].parentJoint


def self_pairs(robot: robots.Robot) -> tuple[tuple[int, int], ...]:
    """The segment pairs whose distance the programme bounds (docs: the module's 'any robot'): links
    neither one rigid body nor joined by one joint, less the pairs already touching in the description's
    start posture."""
    body = [_rigid_body(robot, seg.link) for seg in robot.segments]
    parents = robot.model.parents
    q_home = robot.start_posture_rad if robot.start_posture_rad is not None else np.zeros(robot.n_joints)
    pts = robot.segment_points(q_home)
    radii = robot.segment_radii_m
    out = []
    for i in range(len(body)):
        for j in range(i + 1, len(body)):
            if body[i] == body[j] or parents[body[i]] == body[j] or parents[body[j]] == body[i]:
                continue
            gap = float(segments_distance(pts[2 * i], pts[2 * i + 1], pts[2 * j], pts[2 * j + 1])) - radii[i] - radii[j]
            if gap >= MIN_SELF_DISTANCE_M:
                out.append((i, j))
    return tuple(out)


class ArmPosture:
    """The posture and the posture rows of any robot's arm (:data:`ARMS`), the counterpart of :func:`posture`
    and :func:`posture_constraints` for CoRA."""

    def __init__(self, robot: robots.Robot, arm: Arm, d: design.Design):
        self.robot, self.arm, self.d = robot, arm, d
        self.approach_in_tool = np.array(arm.approach_axis_in_tool, dtype=float)
        self.pairs = self_pairs(robot)
        self.pair_i = np.array([i for i, _ in self.pairs], dtype=int)
        self.pair_j = np.array([j for _, j in self.pairs], dtype=int)
        self.radii = robot.segment_radii_m
        self.min_height_m = d.table_z_m + d.scale * MIN_JOINT_HEIGHT_M
        self.frame_ids = {name: robot.model.getFrameId(name) for name in (arm.shoulder, arm.elbow, arm.wrist)}
        self.tool_id = robot.model.getFrameId(robot.tool_frame)

    def posture(self, q) -> dict:
        robot = self.robot
        pin.framesForwardKinematics(robot.model, robot._data, np.asarray(q, dtype=float))
        pts = {name: robot._data.oMf[fid].translation.copy() for name, fid in self.frame_ids.items()}
        tool = robot._data.oMf[self.tool_id]
        p_tool, R_tool = tool.translation.copy(), tool.rotation
        return {"points": pts, "tool": p_tool, "approach": R_tool @ self.approach_in_tool,
                "grasp": R_tool @ self.robot.grasp_axis_in_tool,
                "upper_arm": _unit(pts[self.arm.elbow] - pts[self.arm.shoulder]),
                "forearm": _unit(pts[self.arm.wrist] - pts[self.arm.elbow])}

    def trunk(self, q) -> float:
        return float(q[self.arm.trunk_joint]) if self.arm.trunk_joint is not None else 0.0

    def self_gaps(self, q) -> np.ndarray:
        pts = self.robot.segment_points(q)
        i, j = self.pair_i, self.pair_j
        return (segments_distance(pts[2 * i], pts[2 * i + 1], pts[2 * j], pts[2 * j + 1])
                - self.radii[i] - self.radii[j] - MIN_SELF_DISTANCE_M)

    def constraints(self, q) -> np.ndarray:
        P = self.posture(q)
        bend = math.acos(float(np.clip(P["upper_arm"] @ P["forearm"], -1.0, 1.0)))
        rows = [P["approach"] @ FORWARD - math.cos(math.radians(MAX_APPROACH_DEG))] if self.arm.approach_bound else []
        rows += [
            bend - math.radians(MIN_ELBOW_BEND_DEG),
            P["points"][self.arm.elbow][2] - self.min_height_m,
            P["points"][self.arm.wrist][2] - self.min_height_m,
        ]
        if self.arm.grasp_tilt_bound:
            up = float(P["grasp"] @ UP)
            # where the hand is the same under the last joint's half turn, the grasp axis is a line (no sign)
            up = abs(up) if self.arm.last_joint_half_turn_from_rad is not None else up
            rows.append(up - math.cos(math.radians(self.arm.max_grasp_tilt_deg)))
        if self.arm.human_arm:
            rows += [-(P["upper_arm"] @ UP) - math.sin(math.radians(MIN_UPPER_ARM_DOWN_DEG)), P["forearm"] @ FORWARD]
        if self.arm.trunk_joint is not None:
            rows += [math.radians(MAX_TRUNK_TURN_DEG) - self.trunk(q), math.radians(MAX_TRUNK_TURN_DEG) + self.trunk(q),
                     hand_off_front_cos(self.trunk(q), P["tool"]) - math.cos(math.radians(MAX_HAND_OFF_FRONT_DEG))]
        return np.concatenate([np.array(rows, dtype=float), self.self_gaps(q)])


