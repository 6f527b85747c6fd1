"""How the survey's six initial configurations were found: inverse kinematics with a posture.

``python -m scenes.survey --regenerate-starts`` runs :func:`regenerate` and rewrites
``scenes/data/survey_starts.yaml``; the survey itself (:mod:`scenes.survey.design`) only reads that file.

**The forward distance** (docs/SURVEY.md leaves it open). The obstacle grid of a pair
(p0, g) reaches |g − p0|/12 to either side of the midpoint, so its first layer sits only
(5/12)|g − p0| from the start, and the hand (a 0.06 m-radius cylinder ending at the tool
point) is thick. :func:`tool_ball_contacts` counts the cases whose tool point, taken as a
ball of the hand's radius, touches one of its obstacles at the start; the grid is point
symmetric about the midpoint, so the count at the target is the same number. The chosen
distance, :data:`FORWARD_DISTANCE_M` = 0.30 m, is the largest on a 0.05 m grid with no such
case (the ball still clears every obstacle by 4.2 mm; at 0.35 m, 24 starts and 24 targets
touch). The start postures found at that distance are then checked with the exact referee
against all 27 obstacles of every target. It was never chosen by a success rate.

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
min-margin term is made smooth with an extra variable t ≤ margin_j (every j). SLSQP, bounded to the
joint ranges and T_BOUNDS, from RESTARTS seeded random starts (each first brought to the start
position by least squares); the best feasible optimum is kept.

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
the shoulder point and the reach are measured here, :func:`shoulder_point`, :func:`reach`, and stored
in the file's ``design`` block). What it needs of the arm is robot data, :data:`ARMS`: the tool frame's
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

import datetime as _dt
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin
import yaml
from scipy.optimize import least_squares, minimize

import robots
from scenes.survey import design

FORWARD_DISTANCE_M = 0.30
FORWARD_DISTANCE_GRID_M = (0.25, 0.30, 0.35, 0.40, 0.45)
HAND_RADIUS_M = 0.06  # docs/CORA.md: the hand segment's collision radius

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
RESTARTS = 40
MAX_RESTARTS_FACTOR = 4  # restarts go on, up to this many times RESTARTS, until one is feasible
T_BOUNDS = (-1.0, 2.0)  # rad, the bounds of the min-margin variable t (every margin is ≤ π/2 or π)
T_INIT = -0.5  # rad, below every margin of the seed, so the margin rows start satisfied
SEED = 2011

# The arm as cylinders between joint frames (docs/CORA.md radii): name, from frame, to frame, radius.
CHAIN = (("trunk", "trunk_link", "shoulder_link", 0.08),
         ("shoulder", "shoulder_link", "upper_arm_link", 0.08),
         ("upper_arm", "upper_arm_link", "forearm_link", 0.06),
         ("forearm", "forearm_link", "wrist_link", 0.06),
         ("hand", "wrist_link", "tool", 0.06))
SELF_PAIRS = ((0, 2), (0, 3), (0, 4), (1, 3), (1, 4), (2, 4))  # non-adjacent segments

_EX = np.array([1.0, 0.0, 0.0])
_EZ = np.array([0.0, 0.0, 1.0])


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
    # twin q_last ± π with q_last at or above this (rad), polished by the programme (:func:`half_turn_twin`)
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


def point_cylinder_distance(p, center, radius: float, length: float) -> float:
    """Signed distance from point ``p`` to a vertical cylinder's surface (negative inside)."""
    r = math.hypot(p[0] - center[0], p[1] - center[1]) - radius
    h = abs(p[2] - center[2]) - 0.5 * length
    if r <= 0.0 and h <= 0.0:
        return max(r, h)
    return math.hypot(max(r, 0.0), max(h, 0.0))


def tool_ball_contacts(forward_distance_m: float) -> dict:
    """Cases whose tool point, as a ball of the hand's radius, touches an obstacle at its start or target."""
    at_start = at_target = either = 0
    worst = math.inf
    for s in range(design.N_STARTS):
        p0 = design.start_position(s, forward_distance_m)
        for t in range(design.N_TARGETS):
            g = np.array(design.TARGETS[t])
            for c in design.obstacle_centres(p0, g):
                d0 = point_cylinder_distance(p0, c, design.OBSTACLE_RADIUS_M, design.OBSTACLE_LENGTH_M)
                dg = point_cylinder_distance(g, c, design.OBSTACLE_RADIUS_M, design.OBSTACLE_LENGTH_M)
                worst = min(worst, d0 - HAND_RADIUS_M, dg - HAND_RADIUS_M)
                touch0, touchg = d0 <= HAND_RADIUS_M + 1e-9, dg <= HAND_RADIUS_M + 1e-9  # contact counts
                at_start += touch0
                at_target += touchg
                either += touch0 or touchg
    return {"forward_distance_m": forward_distance_m, "touching_at_start": int(at_start),
            "touching_at_target": int(at_target), "touching_cases": int(either),
            "min_ball_clearance_m": round(float(worst), 5)}


def _segment_distance(p0, p1, q0, q1) -> float:
    """Distance between segments p0–p1 and q0–q1."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    den = a * e - b * b
    s = float(np.clip((b * f - c * e) / den, 0.0, 1.0)) if den > 1e-12 else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, float(np.clip(-c / a, 0.0, 1.0))
    elif t > 1.0:
        t, s = 1.0, float(np.clip((b - c) / a, 0.0, 1.0))
    return float(np.linalg.norm(p0 + s * d1 - (q0 + t * d2)))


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
    q = np.asarray(q, dtype=float)
    return np.minimum(q - robot.lower_rad, robot.upper_rad - q)


def _posture_constraints(robot: robots.Robot, q) -> np.ndarray:
    """Every posture constraint as a value that must be ≥ 0."""
    P = posture(robot, q)
    seg = P["segments"]
    self_gap = [_segment_distance(*seg[i], *seg[j]) - CHAIN[i][3] - CHAIN[j][3] - MIN_SELF_DISTANCE_M
                for i, j in SELF_PAIRS]
    bend = math.acos(float(np.clip(P["upper_arm"] @ P["forearm"], -1.0, 1.0)))
    return np.array([
        P["approach"] @ _EX - math.cos(math.radians(MAX_APPROACH_DEG)),
        P["grasp"] @ _EZ - math.cos(math.radians(MAX_GRASP_TILT_DEG)),
        -(P["upper_arm"] @ _EZ) - math.sin(math.radians(MIN_UPPER_ARM_DOWN_DEG)),
        bend - math.radians(MIN_ELBOW_BEND_DEG),
        P["forearm"] @ _EX,
        P["points"]["forearm_link"][2] - MIN_JOINT_HEIGHT_M,
        P["points"]["wrist_link"][2] - MIN_JOINT_HEIGHT_M,
        math.radians(MAX_TRUNK_TURN_DEG) - float(q[0]),
        math.radians(MAX_TRUNK_TURN_DEG) + float(q[0]),
        hand_off_front_cos(q[0], P["tool"]) - math.cos(math.radians(MAX_HAND_OFF_FRONT_DEG)),
        *self_gap,
    ])


def start_obstacles(p0: np.ndarray, d: design.Design | None = None) -> list[robots.Cylinder]:
    """The 27 obstacles of every target for the start at ``p0`` (28 · 27 = 756), target-major."""
    d = d if d is not None else design.survey_design()
    return [robots.Cylinder(c, design.TARGET_AXIS, d.obstacle_radius_m, d.obstacle_length_m)
            for g in d.targets for c in design.obstacle_centres(p0, np.array(g))]


def _segments_distance(a0, a1, b0, b1) -> np.ndarray:
    """Distances between segment a0–a1 and each segment b0[m]–b1[m] (arrays (M, 3)), vectorised."""
    d1 = a1 - a0
    d2 = b1 - b0
    r = a0 - b0
    a = float(d1 @ d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = r @ d1
    b = d2 @ d1
    den = a * e - b * b
    s = np.where(den > 1e-12, np.clip((b * f - c * e) / np.where(den > 1e-12, den, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / e
    s = np.where(t < 0.0, np.clip(-c / a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(a0 + s[:, None] * d1 - (b0 + t[:, None] * d2), axis=1)


def _referee_for(cache: dict, robot: robots.Robot, obstacles, key: tuple[int, ...]) -> robots.CollisionReferee:
    """The exact referee of ``obstacles[m] for m in key``, kept in ``cache`` (emptied past 512)."""
    referee = cache.get(key)
    if referee is None:
        if len(cache) > 512:
            cache.clear()
        referee = cache[key] = robots.CollisionReferee(robot, [obstacles[m] for m in key])
    return referee


class _Clearance:
    """min(cap, exact clearance of the arm to the obstacles), cheaply: the exact referee is asked
    only about obstacles whose capsule distance to an arm segment (a lower bound) is below ``cap``
    (the others cannot be nearer than ``cap``, so the value is exact and continuous)."""

    ARM = (("upper_arm", ("upper_arm_roll_link",)), ("forearm", ("forearm_roll_link",)),
           ("hand", ("wrist_link", "hand_link")))

    def __init__(self, robot: robots.Robot, obstacles, cap: float):
        self.robot, self.obstacles, self.cap = robot, list(obstacles), cap
        centres = np.array([o.center for o in self.obstacles])
        half = np.array([0.5 * o.length * o.axis for o in self.obstacles])
        self.b0, self.b1 = centres - half, centres + half
        self.radius = np.array([o.radius for o in self.obstacles])
        seg_names = [s.link for s in robot.segments]
        chain = [name for name, *_ in CHAIN]
        self.arm = [chain.index(name) for name, _ in self.ARM]
        self.robot_segments = [seg_names.index(link) for _, links in self.ARM for link in links]
        self._referees: dict[tuple[int, ...], robots.CollisionReferee] = {}

    def __call__(self, q) -> float:
        seg = posture(self.robot, q)["segments"]
        near = np.zeros(len(self.obstacles), dtype=bool)
        for c in self.arm:
            near |= _segments_distance(*seg[c], self.b0, self.b1) - CHAIN[c][3] - self.radius < self.cap
        key = tuple(np.flatnonzero(near).tolist())
        if not key:
            return self.cap
        referee = _referee_for(self._referees, self.robot, self.obstacles, key)
        return min(self.cap, referee.check(q, segments=self.robot_segments).clearance_m)


# ---------------------------------------------------------------------------- any robot: geometry and posture


def shoulder_point(robot: robots.Robot) -> tuple[float, float, float]:
    """c: the base axis (x = y = 0) at the height of the first joint whose axis is horizontal, in the
    description's start posture (CoRA: the shoulder roll at 0.4205 m)."""
    q = robot.start_posture_rad if robot.start_posture_rad is not None else np.zeros(robot.n_joints)
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, np.asarray(q, dtype=float))
    for j in range(1, robot.model.njoints):
        axis = pin.getJointJacobian(robot.model, data, j, pin.ReferenceFrame.WORLD)[3:, robot.model.joints[j].idx_v]
        if abs(float(axis @ _EZ)) < 1e-3 * float(np.linalg.norm(axis)):
            return (0.0, 0.0, round(float(data.oMi[j].translation[2]), 6))
    raise ValueError(f"robot {robot.name}: no joint with a horizontal axis (no shoulder)")


def reach(robot: robots.Robot, shoulder_m, samples: int = 2000, seed: int = SEED) -> float:
    """The farthest the tool point gets from the shoulder point within the joint limits (m): the best of
    ``samples`` seeded random postures, each of the best 8 then climbed by bounded L-BFGS-B."""
    c = np.asarray(shoulder_m, dtype=float)
    lo, hi = robot.lower_rad, robot.upper_rad
    rng = np.random.default_rng(seed)
    qs = rng.uniform(lo, hi, size=(samples, robot.n_joints))
    dist = np.array([np.linalg.norm(robot.tool_pose(q)[0] - c) for q in qs])
    best = 0.0
    for q in qs[np.argsort(-dist)[:8]]:
        res = minimize(lambda x: -float(np.linalg.norm(robot.tool_pose(x)[0] - c)), q, method="L-BFGS-B",
                       bounds=list(zip(lo, hi)))
        best = max(best, -float(res.fun))
    return round(best, 4)


def robot_design(robot: robots.Robot, name: str) -> design.Design:
    """The scaled design of ``robot`` from its measured shoulder point and reach (CoRA: the constants)."""
    if name == design.DEFAULT_ROBOT:
        return design.survey_design(name)
    c = shoulder_point(robot)
    return design.make_design(name, c, reach(robot, c))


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
            gap = _segment_distance(pts[2 * i], pts[2 * i + 1], pts[2 * j], pts[2 * j + 1]) - radii[i] - radii[j]
            if gap >= MIN_SELF_DISTANCE_M:
                out.append((i, j))
    return tuple(out)


class _ArmPosture:
    """The posture of any robot's arm (:data:`ARMS`), the counterpart of :func:`posture` for CoRA."""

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
        return (_pairwise_segments_distance(pts[2 * i], pts[2 * i + 1], pts[2 * j], pts[2 * j + 1])
                - self.radii[i] - self.radii[j] - MIN_SELF_DISTANCE_M)

    def constraints(self, q) -> np.ndarray:
        P = self.posture(q)
        bend = math.acos(float(np.clip(P["upper_arm"] @ P["forearm"], -1.0, 1.0)))
        rows = [P["approach"] @ _EX - math.cos(math.radians(MAX_APPROACH_DEG))] if self.arm.approach_bound else []
        rows += [
            bend - math.radians(MIN_ELBOW_BEND_DEG),
            P["points"][self.arm.elbow][2] - self.min_height_m,
            P["points"][self.arm.wrist][2] - self.min_height_m,
        ]
        if self.arm.grasp_tilt_bound:
            up = float(P["grasp"] @ _EZ)
            # where the hand is the same under the last joint's half turn, the grasp axis is a line (no sign)
            up = abs(up) if self.arm.last_joint_half_turn_from_rad is not None else up
            rows.append(up - math.cos(math.radians(self.arm.max_grasp_tilt_deg)))
        if self.arm.human_arm:
            rows += [-(P["upper_arm"] @ _EZ) - math.sin(math.radians(MIN_UPPER_ARM_DOWN_DEG)), P["forearm"] @ _EX]
        if self.arm.trunk_joint is not None:
            rows += [math.radians(MAX_TRUNK_TURN_DEG) - self.trunk(q), math.radians(MAX_TRUNK_TURN_DEG) + self.trunk(q),
                     hand_off_front_cos(self.trunk(q), P["tool"]) - math.cos(math.radians(MAX_HAND_OFF_FRONT_DEG))]
        return np.concatenate([np.array(rows, dtype=float), self.self_gaps(q)])


class _CapsuleClearance:
    """The clearance of the robot's capsules to the obstacles, less how far each link's geometry can
    stick out of its capsule (0 where the capsules enclose it): a lower bound of the exact clearance,
    capped at ``cap``. The programme holds it above MIN_CLEARANCE_M, so the exact clearance is too
    (:func:`describe` records the exact referee's); the referee itself, on meshes, is too slow to ask
    at every function evaluation of the optimiser."""

    def __init__(self, robot: robots.Robot, obstacles, cap: float):
        self.robot, self.cap = robot, cap
        centres = np.array([o.center for o in obstacles])
        half = np.array([0.5 * o.length * o.axis for o in obstacles])
        n_seg, n_obs = len(robot.segments), len(centres)
        self.seg = np.repeat(np.arange(n_seg), n_obs)
        self.b0, self.b1 = np.tile(centres - half, (n_seg, 1)), np.tile(centres + half, (n_seg, 1))
        self.gap = np.tile(np.array([o.radius for o in obstacles]), n_seg) \
            + np.repeat(robot.segment_radii_m + robot.segment_slack_m, n_obs)

    def __call__(self, q) -> float:
        pts = self.robot.segment_points(q)
        a0, a1 = pts[0::2][self.seg], pts[1::2][self.seg]
        return min(self.cap, float((_pairwise_segments_distance(a0, a1, self.b0, self.b1) - self.gap).min()))


class _ExactClearance(_CapsuleClearance):
    """min(cap, the exact referee's clearance), the referee asked only about the obstacles that the
    capsule bound of :class:`_CapsuleClearance` puts within ``cap`` (the others cannot be nearer).

    Where the referee reads contact, the capsule bound instead (≤ 0 there, being a lower bound): fcl gives
    a mesh in contact no penetration depth, so the exact clearance is 0 all through a contact, a flat
    violated constraint that SLSQP cannot leave (a seed in contact stayed there); the bound has a slope out
    of it. Where the exact clearance is positive the value is exactly it, so the feasible set is the exact
    referee's (docs/MEASUREMENTS.md § survey-panda-starts)."""

    def __init__(self, robot: robots.Robot, obstacles, cap: float):
        super().__init__(robot, obstacles, cap)
        self.obstacles = list(obstacles)
        self._referees: dict[tuple[int, ...], robots.CollisionReferee] = {}

    def __call__(self, q) -> float:
        pts = self.robot.segment_points(q)
        a0, a1 = pts[0::2][self.seg], pts[1::2][self.seg]
        bound = (_pairwise_segments_distance(a0, a1, self.b0, self.b1) - self.gap).reshape(len(self.robot.segments), -1)
        key = tuple(np.flatnonzero(bound.min(axis=0) < self.cap).tolist())
        if not key:
            return self.cap
        exact = min(self.cap, _referee_for(self._referees, self.robot, self.obstacles, key).check(q).clearance_m)
        return exact if exact > 0.0 else min(0.0, float(bound.min()))


def _pairwise_segments_distance(a0, a1, b0, b1) -> np.ndarray:
    """Distances between segments a0[m]–a1[m] and b0[m]–b1[m] (arrays (M, 3)), vectorised."""
    d1, d2, r = a1 - a0, b1 - b0, a0 - b0
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    den = a * e - b * b
    ok = den > 1e-12
    s = np.where(ok, np.clip((b * f - c * e) / np.where(ok, den, 1.0), 0.0, 1.0), 0.0)
    e_safe = np.where(e > 1e-18, e, 1.0)
    a_safe = np.where(a > 1e-18, a, 1.0)
    t = (b * s + f) / e_safe
    s = np.where(t < 0.0, np.clip(-c / a_safe, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a_safe, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(a0 + s[:, None] * d1 - (b0 + t[:, None] * d2), axis=1)


def solve_start(p0, restarts: int = RESTARTS, seed: int = SEED, robot: robots.Robot | None = None,
                d: design.Design | None = None, optimum=None) -> dict:
    """The posture for the tool point at ``p0``: the best feasible optimum of the module's programme
    (on CoRA by default; on another robot, in its scaled design ``d``, measured when not given).
    ``optimum``: the restarts' best feasible optimum, known (a starts file's ``q_rad``): only the steps after
    the restarts run (the half turn of :func:`half_turn_twin`), and the record has no restart counts."""
    robot = robot if robot is not None else robots.load("cora")
    cora = robot.name == design.DEFAULT_ROBOT
    d = d if d is not None else robot_design(robot, robot.name)
    p0 = np.asarray(p0, dtype=float)
    lo, hi = robot.lower_rad, robot.upper_rad
    n = robot.n_joints
    obstacles = start_obstacles(p0, d)
    cap = MIN_CLEARANCE_M + 0.03
    if cora:
        clearances = {"": lambda: _Clearance(robot, obstacles, cap=cap)}
        posture_of = lambda q: posture(robot, q)  # noqa: E731
        constraints_of = lambda q: _posture_constraints(robot, q)  # noqa: E731
    else:
        arm = _ArmPosture(robot, ARMS[robot.name], d)
        # the clearance kinds to try in turn, each from the same seeds (Arm.exact_clearance, .exact_fallback)
        clearances = ({"exact referee": lambda: _ExactClearance(robot, obstacles, cap=cap)} if arm.arm.exact_clearance
                      else {"capsule bound": lambda: _CapsuleClearance(robot, obstacles, cap=cap)})
        if arm.arm.exact_fallback and not arm.arm.exact_clearance:
            clearances["exact referee"] = lambda: _ExactClearance(robot, obstacles, cap=cap)
        posture_of, constraints_of = arm.posture, arm.constraints

    def objective(x):
        P = posture_of(x[:n])
        return -(x[n] + W_APPROACH * float(P["approach"] @ _EX) + W_GRASP * float(P["grasp"] @ _EZ))

    # Bounds keep SLSQP inside the joint ranges and t finite: without them its line search
    # could leave the box (t and θ ran off to 1e5–1e10 in most restarts) and lose feasible optima.
    bounds = [(float(a), float(b)) for a, b in zip(lo, hi)] + [T_BOUNDS]
    mid = 0.5 * (lo + hi)
    best, feasible, tried_all = None, 0, 0
    for kind, make_clearance in clearances.items():
        clearance = make_clearance()

        def inequalities(x, clearance=clearance):
            q, t = x[:n], x[n]
            return np.concatenate([q - lo - t, hi - q - t, constraints_of(q),
                                   [clearance(q) - MIN_CLEARANCE_M]])

        constraints = [{"type": "eq", "fun": lambda x: robot.tool_pose(x[:n])[0] - p0},
                       {"type": "ineq", "fun": inequalities}]
        if optimum is not None:  # known: only the steps after the restarts, on the first clearance kind
            break
        rng = np.random.default_rng(seed)
        tried = 0
        # ``restarts`` restarts; where none of them is feasible, more, up to MAX_RESTARTS_FACTOR times as many
        while tried < restarts or (best is None and tried < MAX_RESTARTS_FACTOR * restarts):
            tried += 1
            # the middle 90 % of each joint's range (CoRA's ranges are symmetric: 0.9 × the limits)
            q_init = rng.uniform(lo, hi) * 0.9 if cora else mid + 0.9 * (rng.uniform(lo, hi) - mid)
            q_init = least_squares(lambda q: robot.tool_pose(q)[0] - p0, q_init, bounds=(lo, hi)).x
            res = minimize(objective, np.append(q_init, T_INIT), method="SLSQP", bounds=bounds,
                           constraints=constraints, options={"maxiter": 300, "ftol": 1e-9})
            q = res.x[:n]
            ok = (res.success and res.x[n] > 0.0 and np.abs(robot.tool_pose(q)[0] - p0).max() < 1e-6
                  and inequalities(res.x).min() > -1e-6)
            if ok:
                feasible += 1
                if best is None or res.fun < best.fun:
                    best = res
        tried_all += tried
        if best is not None:
            found_with = kind
            break
    if optimum is not None:
        q, found = np.asarray(optimum, dtype=float), {}
    elif best is None:
        raise RuntimeError(f"no feasible posture for the start at {p0.tolist()} on {robot.name}")
    else:
        q, found = best.x[:n], {"restarts": tried_all, "feasible_optima": feasible}
    if not cora and optimum is None:
        found["clearance_in_optimiser"] = found_with
    turn_from = None if cora else ARMS[robot.name].last_joint_half_turn_from_rad
    if turn_from is not None and q[-1] < turn_from:
        twin = half_turn_twin(q, inequalities, constraints, bounds, turn_from, robot)
        found = found | {"half_turn_of_q_rad": [float(v) for v in q]}
        q = twin
    return describe(robot, q, p0, obstacles, d) | found


def half_turn_twin(q, inequalities, constraints, bounds, from_rad: float, robot: robots.Robot):
    """The start ``q`` with its last joint turned by π to at or above ``from_rad`` (the same tool point and
    grasp line where the hand is the same under that turn: :data:`ARMS`), polished by the programme's SLSQP
    with the last joint bounded to [from_rad, its upper limit] (the hand's geometry is not exactly symmetric,
    so the twin may miss the clearance row by a millimetre): the nearest posture that meets every row."""
    n = len(q)
    turned = float(q[-1]) + math.pi
    hi = float(robot.upper_rad[-1])
    if not from_rad <= turned <= hi:
        raise RuntimeError(f"the half turn of {robot.joint_names[-1]} ({turned:.3f} rad) leaves [{from_rad}, {hi}]")
    q_turned = np.append(q[:-1], turned)
    x0 = np.append(q_turned, min(float(joint_margins(robot, q_turned).min()), T_BOUNDS[1]))
    twin_bounds = list(bounds)
    twin_bounds[n - 1] = (from_rad, hi)
    # the nearest posture to the twin that meets every row (the programme's objective would wander off along
    # the clearance's kinks: on the left-low start it left the clearance row 5 mm short)
    res = minimize(lambda x: float((x[:n] - q_turned) @ (x[:n] - q_turned)), x0, method="SLSQP",
                   bounds=twin_bounds, constraints=constraints, options={"maxiter": 300, "ftol": 1e-12})
    p0 = robot.tool_pose(q)[0]

    def feasible(x) -> bool:
        return (x[n] > 0.0 and from_rad <= x[n - 1] and np.abs(robot.tool_pose(x[:n])[0] - p0).max() < 1e-6
                and inequalities(x).min() > -1e-6)

    # SLSQP may stop at the clearance's kinks with a feasible point ("positive directional derivative"):
    # the polished posture where it is feasible, else the plain twin where that is
    kept = [x for x in (res.x, x0) if feasible(x)]
    if not kept:
        raise RuntimeError(f"the half-turned twin of the start at {p0.tolist()} on {robot.name} is not feasible, "
                           f"nor after polishing ({res.message})")
    return kept[0][:n]


def describe(robot: robots.Robot, q, p0, obstacles=None, d: design.Design | None = None) -> dict:
    """What a start posture achieved (the record stored in the starts file)."""
    cora = robot.name == design.DEFAULT_ROBOT
    d = d if d is not None else design.survey_design(robot.name)
    q = np.asarray(q, dtype=float)
    p0 = np.asarray(p0, dtype=float)
    obstacles = obstacles if obstacles is not None else start_obstacles(p0, d)
    if cora:
        P, trunk_rad = posture(robot, q), q[0]
    else:
        arm = _ArmPosture(robot, ARMS[robot.name], d)
        P, trunk_rad = arm.posture(q), arm.trunk(q)
    margins = joint_margins(robot, q)
    per_target = []
    worst = (math.inf, "", -1)
    for t in range(design.N_TARGETS):
        sub = robots.CollisionReferee(robot, obstacles[27 * t: 27 * (t + 1)]).check(q)
        per_target.append(round(float(sub.clearance_m), 5))
        if sub.clearance_m < worst[0]:
            worst = (float(sub.clearance_m), sub.link, 27 * t + sub.obstacle_index)
    tilt = math.degrees(math.acos(float(np.clip(P["grasp"] @ _EZ, -1.0, 1.0))))
    off_forward = math.degrees(math.acos(float(np.clip(P["approach"] @ _EX, -1.0, 1.0))))
    down = math.degrees(math.asin(float(np.clip(-P["upper_arm"] @ _EZ, -1.0, 1.0))))
    bend = math.degrees(math.acos(float(np.clip(P["upper_arm"] @ P["forearm"], -1.0, 1.0))))
    nearest = [robot.joint_names[j] for j in np.flatnonzero(margins <= margins.min() + 1e-3)]
    return {
        "q_rad": [float(v) for v in q],
        "tool_position_m": [round(float(v), 6) for v in p0],
        "achieved_tool_position_m": [round(float(v), 9) for v in P["tool"]],
        "tool_position_error_m": float(np.linalg.norm(P["tool"] - p0)),
        "min_joint_margin_rad": round(float(margins.min()), 6),
        "min_joint_margin_joints": nearest,  # every joint within 1 mrad of the minimum
        "joint_margins_rad": [round(float(v), 4) for v in margins],
        "approach_axis": [round(float(v), 4) for v in P["approach"]],
        "approach_off_forward_deg": round(off_forward, 2),
        "grasp_axis": [round(float(v), 4) for v in P["grasp"]],
        "grasp_axis_tilt_deg": round(tilt, 2),
        "upper_arm_below_horizontal_deg": round(down, 2),
        "hand_off_torso_front_deg": round(math.degrees(math.acos(float(np.clip(
            hand_off_front_cos(trunk_rad, P["tool"]), -1.0, 1.0)))), 2),
        "elbow_bend_deg": round(bend, 2),
        "min_clearance_m": round(worst[0], 5),
        "min_clearance_link": worst[1],
        "min_clearance_case": f"t{worst[2] // 27}-o{worst[2] % 27}",
        "min_clearance_per_target_m": per_target,
    }


def _solve_indexed(args) -> dict:
    s, restarts, seed = args[:3]
    if len(args) == 3:  # CoRA
        return solve_start(design.start_position(s), restarts=restarts, seed=seed)
    name, d = args[3:]
    return solve_start(d.start_positions[s], restarts=restarts, seed=seed, robot=robots.load(name), d=d)


def regenerate(path: Path | None = None, restarts: int = RESTARTS, seed: int = SEED, workers: int = 2,
               log=None, robot: str = design.DEFAULT_ROBOT) -> dict:
    """Solve the six starts again and write the starts file (``path``: default the robot's bundled one)."""
    if robot != design.DEFAULT_ROBOT:
        return _regenerate_robot(robot, path, restarts, seed, workers, log)
    log = log if log is not None else (lambda text: print(text, flush=True))
    path = Path(path) if path is not None else design.STARTS_PATH
    log(f"forward distance: tool-ball contacts per candidate distance (hand radius {HAND_RADIUS_M} m)")
    table = []
    for x in FORWARD_DISTANCE_GRID_M:
        row = tool_ball_contacts(x)
        table.append(row)
        log(f"  x = {x:.2f} m: {row['touching_at_start']} starts, {row['touching_at_target']} targets touch "
            f"(min ball clearance {row['min_ball_clearance_m']:+.4f} m)")
    log(f"inverse kinematics of {design.N_STARTS} starts, {restarts} restarts each ...")
    starts = []
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        for s, rec in enumerate(pool.map(_solve_indexed, [(s, restarts, seed) for s in range(design.N_STARTS)])):
            starts.append({"index": s, "name": design.START_NAMES[s], **rec})
            log(f"  s{s} {design.START_NAMES[s]:<11} margin {rec['min_joint_margin_rad']:.3f} rad "
                f"({', '.join(rec['min_joint_margin_joints'])}), hand {rec['approach_off_forward_deg']:.0f}° off forward, "
                f"clearance {rec['min_clearance_m']:.4f} m")
    data = {
        "robot": "cora",
        "generated": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "regenerate": "python -m scenes.survey --regenerate-starts",
        "forward_distance_m": FORWARD_DISTANCE_M,
        "forward_distance_reason": (
            "The obstacle grid of a pair (p0, g) reaches |g - p0|/12 to either side of the midpoint, so "
            "its first layer is only (5/12)|g - p0| from the start, and the hand is a 0.06 m-radius "
            "cylinder ending at the tool point. 0.30 m is the largest forward distance on a 0.05 m grid at "
            "which the tool point, taken as a ball of the hand's radius, touches none of the 27 obstacles of "
            "any (start, target) pair, at the start nor (the grid being point symmetric about the midpoint) "
            "at the target; see tool_ball_contacts. The postures found there are then checked with the "
            "exact referee (min_clearance_m below). Not chosen by any success rate."),
        "tool_ball_contacts": table,
        "ik": {
            "objective": ("maximise min_j margin_j + W_APPROACH * (approach . x) + W_GRASP * (grasp . z) "
                          "over the 8 joints (margin_j: distance of joint j to its nearer limit, rad)"),
            "W_APPROACH": W_APPROACH,
            "W_GRASP": W_GRASP,
            "constraints": {
                "tool_point": "at the start position",
                "approach_max_off_forward_deg": MAX_APPROACH_DEG,
                "grasp_axis_max_tilt_deg": MAX_GRASP_TILT_DEG,
                "upper_arm_min_below_horizontal_deg": MIN_UPPER_ARM_DOWN_DEG,
                "elbow_min_bend_deg": MIN_ELBOW_BEND_DEG,
                "forearm": "not pointing backward (forearm . x >= 0)",
                "elbow_and_wrist_min_height_m": MIN_JOINT_HEIGHT_M,
                "trunk_max_turn_deg": MAX_TRUNK_TURN_DEG,
                "hand_max_off_torso_front_deg": MAX_HAND_OFF_FRONT_DEG,
                "self_distance_min_m": MIN_SELF_DISTANCE_M,
                "obstacle_clearance_min_m": MIN_CLEARANCE_M,
            },
            "solver": (f"scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and "
                       f"t in {list(T_BOUNDS)}; {restarts} restarts from "
                       f"numpy default_rng({seed}) uniform in 0.9 x the limits, each first brought to the "
                       "start position by scipy.optimize.least_squares; best feasible optimum kept"),
        },
        "starts": starts,
    }
    write_starts_file(path, data)
    log(f"wrote {path}")
    return data


def write_starts_file(path: Path, data: dict) -> None:
    robot = data.get("robot", design.DEFAULT_ROBOT)
    header = ("# The six initial configurations of the systematic survey (scenes/survey/).\n"
              "# Found by inverse kinematics, see scenes/survey/starts.py; regenerate with\n"
              "#   python -m scenes.survey --regenerate-starts\n" if robot == design.DEFAULT_ROBOT else
              f"# The six initial configurations of the systematic survey on {robot} (scenes/survey/),\n"
              "# in the design scaled to its reach (the design block). Found by inverse kinematics, see\n"
              f"# scenes/survey/starts.py; regenerate with\n#   {data['regenerate']}\n")
    header += "# min_clearance_m: exact referee (python-fcl) to the 27 obstacles of every target.\n"
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(header + yaml.safe_dump(data, sort_keys=False, width=100, allow_unicode=True))


def clearance_in_optimiser(arm: Arm) -> str:
    """What the starts file says of the clearance the optimiser of a robot's starts asks (``Arm`` flags)."""
    if arm.exact_clearance:
        return "the exact referee's where the capsules come near (the capsule bound where it reads contact)"
    return "the capsules' lower bound of the exact clearance" + (
        "; where it leaves a start no feasible posture, the exact referee's (the capsule bound where it reads "
        "contact), restarts from the same seeds; each start's clearance_in_optimiser says which"
        if arm.exact_fallback else "")


def _regenerate_robot(name: str, path: Path | None, restarts: int, seed: int, workers: int, log) -> dict:
    """The starts of a robot other than CoRA: its design measured, then the same programme."""
    log = log if log is not None else (lambda text: print(text, flush=True))
    if name not in ARMS:
        raise ValueError(f"no arm data for robot {name!r} (scenes/survey/starts.py ARMS knows {', '.join(ARMS)})")
    path = Path(path) if path is not None else design.starts_path(name)
    robot = robots.load(name)
    d = robot_design(robot, name)
    log(f"{name}: shoulder point {list(d.shoulder_m)} m, reach {d.reach_m} m, scale k = {d.scale:.4f} "
        f"(CoRA's reach {design.CORA_REACH_M} m); forward distance {d.forward_distance_m} m, obstacle "
        f"{2 * d.obstacle_radius_m:.4f} x {d.obstacle_length_m:.4f} m, table at z = {d.table_z_m} m")
    pairs = self_pairs(robot)
    log(f"inverse kinematics of {design.N_STARTS} starts, {restarts} restarts each ...")
    starts = []
    with ProcessPoolExecutor(max_workers=max(1, workers)) as pool:
        jobs = [(s, restarts, seed, name, d) for s in range(design.N_STARTS)]
        for s, rec in enumerate(pool.map(_solve_indexed, jobs)):
            starts.append({"index": s, "name": design.START_NAMES[s], **rec})
            log(f"  s{s} {design.START_NAMES[s]:<11} margin {rec['min_joint_margin_rad']:.3f} rad "
                f"({', '.join(rec['min_joint_margin_joints'])}), hand {rec['approach_off_forward_deg']:.0f}° off "
                f"forward, clearance {rec['min_clearance_m']:.4f} m, {rec['feasible_optima']} feasible optima")
    arm = ARMS[name]
    segs = [seg.name for seg in robot.segments]
    data = {
        "robot": name,
        "generated": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "regenerate": f"python -m scenes.survey --regenerate-starts --robot {name}",
        "design": {
            "shoulder_m": list(d.shoulder_m),
            "reach_m": d.reach_m,
            "scale": round(d.scale, 6),
            "rule": ("CoRA's design mapped about the shoulder point c (the base axis at the height of the first "
                     "horizontal joint axis): p -> c + k (p - c_cora), k = reach / CoRA's reach (the farthest "
                     "the tool point gets from c within the joint limits); the obstacle's radius and length "
                     "times k; see docs/SURVEY.md"),
            "forward_distance_m": d.forward_distance_m,
            "start_positions_m": [list(p) for p in d.start_positions],
            "target_x_m": list(d.target_x_m), "target_y_m": list(d.target_y_m), "target_z_m": list(d.target_z_m),
            "obstacle_radius_m": d.obstacle_radius_m,
            "obstacle_length_m": d.obstacle_length_m,
            "table_z_m": d.table_z_m,
        },
        "forward_distance_m": d.forward_distance_m,
        "forward_distance_reason": ("CoRA's 0.30 m times k (the whole design is scaled; not chosen by any "
                                    "success rate). The postures found there are checked with the exact "
                                    "referee (min_clearance_m below)."),
        "ik": {
            "objective": ("maximise min_j margin_j + W_APPROACH * (approach . x) + W_GRASP * (grasp . z) "
                          f"over the {robot.n_joints} joints (margin_j: distance of joint j to its nearer limit)"),
            "W_APPROACH": W_APPROACH,
            "W_GRASP": W_GRASP,
            "arm": {"approach_axis_in_tool": list(arm.approach_axis_in_tool), "shoulder": arm.shoulder,
                    "elbow": arm.elbow, "wrist": arm.wrist,
                    "trunk_joint": None if arm.trunk_joint is None else robot.joint_names[arm.trunk_joint]},
            "constraints": {
                "tool_point": "at the start position",
                "approach_max_off_forward_deg": MAX_APPROACH_DEG if arm.approach_bound else "not bounded (ARMS)",
                "grasp_axis_max_tilt_deg": (
                    "not bounded (ARMS)" if not arm.grasp_tilt_bound else arm.max_grasp_tilt_deg
                    if arm.last_joint_half_turn_from_rad is None else
                    f"{arm.max_grasp_tilt_deg:g}, of the grasp line (either sign: the hand is the same under the half turn)"),
                "upper_arm_min_below_horizontal_deg": MIN_UPPER_ARM_DOWN_DEG if arm.human_arm else "not bounded (ARMS)",
                "elbow_min_bend_deg": MIN_ELBOW_BEND_DEG,
                "forearm": "not pointing backward (forearm . x >= 0)" if arm.human_arm else "not bounded (ARMS)",
                "elbow_and_wrist_min_height_above_table_m": round(d.scale * MIN_JOINT_HEIGHT_M, 6),
                "trunk_max_turn_deg": MAX_TRUNK_TURN_DEG,
                "hand_max_off_arm_front_deg": MAX_HAND_OFF_FRONT_DEG,
                "self_distance_min_m": MIN_SELF_DISTANCE_M,
                "self_pairs": [f"{segs[i]} / {segs[j]}" for i, j in pairs],
                "obstacle_clearance_min_m": MIN_CLEARANCE_M,
                "obstacle_clearance_in_optimiser": clearance_in_optimiser(arm),
            },
            "solver": (f"scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and "
                       f"t in {list(T_BOUNDS)}; {restarts} restarts from numpy default_rng({seed}) uniform in "
                       "the middle 90 % of each joint's range, each first brought to the start position by "
                       "scipy.optimize.least_squares; best feasible optimum kept"),
        },
        "starts": starts,
    }
    write_starts_file(path, data)
    log(f"wrote {path}")
    return data
