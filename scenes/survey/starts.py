"""How the survey's six initial configurations are found: the posture programme solved at each start.

``python -m scenes.survey --regenerate-starts`` (:mod:`scenes.survey.regenerate`) solves them again and
rewrites ``scenes/data/survey_starts.yaml``; the survey itself (:mod:`scenes.survey.design`) only reads
that file. The programme (objective and rows) is scenes/survey/posture.py's, its obstacle clearance
scenes/survey/clearance.py's.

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

**The solve** (:func:`solve_start`). SLSQP on the programme, bounded to the joint ranges and T_BOUNDS
(the min-margin variable t), from RESTARTS seeded random starts in the middle 90 % of each joint's range,
each first brought to the start position by least squares; the best feasible optimum is kept (the shared
posture search, :func:`scenes.posture_search.search`). Where none is feasible, more restarts, up to
MAX_RESTARTS_FACTOR × RESTARTS. On a robot other than CoRA, the design is its own, scaled
(:func:`robot_design`: the shoulder point and the reach measured here, :func:`shoulder_point`,
:func:`reach`); the arm that half-turns its last joint takes the twin (:func:`half_turn_twin`).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares, minimize

import robots
from robots.segments import point_cylinder_distance
from scenes.posture_search import draw_middle_of_ranges, search
from scenes.survey import design
from scenes.survey.clearance import CapsuleClearance, CoraClearance, ExactClearance, start_obstacles
from scenes.survey.posture import (
    ARMS,
    FORWARD,
    MIN_CLEARANCE_M,
    UP,
    W_APPROACH,
    W_GRASP,
    ArmPosture,
    hand_off_front_cos,
    joint_margins,
    posture,
    posture_constraints,
)

FORWARD_DISTANCE_M = 0.30
FORWARD_DISTANCE_GRID_M = (0.25, 0.30, 0.35, 0.40, 0.45)
HAND_RADIUS_M = 0.06  # docs/CORA.md: the hand segment's collision radius
RESTARTS = 40
MAX_RESTARTS_FACTOR = 4  # restarts go on, up to this many times RESTARTS, until one is feasible
T_BOUNDS = (-1.0, 2.0)  # rad, the bounds of the min-margin variable t (every margin is ≤ π/2 or π)
T_INIT = -0.5  # rad, below every margin of the seed, so the margin rows start satisfied
SEED = 2011
SEED_DRAW_FRACTION = 0.9  # restarts' seeds: the middle 90 % of each joint's range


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


# ---------------------------------------------------------------------------- any robot: its design measured


def shoulder_point(robot: robots.Robot) -> tuple[float, float, float]:
    """c: the base axis (x = y = 0) at the height of the first joint whose axis is horizontal, in the
    description's start posture (CoRA: the shoulder roll at 0.4205 m)."""
    q = robot.start_posture_rad if robot.start_posture_rad is not None else np.zeros(robot.n_joints)
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, np.asarray(q, dtype=float))
    for j in range(1, robot.model.njoints):
        axis = pin.getJointJacobian(robot.model, data, j, pin.ReferenceFrame.WORLD)[3:, robot.model.joints[j].idx_v]
        if abs(float(axis @ UP)) < 1e-3 * float(np.linalg.norm(axis)):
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


def solve_start(p0, restarts: int = RESTARTS, seed: int = SEED, robot: robots.Robot | None = None,
                d: design.Design | None = None, optimum=None) -> dict:
    """The posture for the tool point at ``p0``: the best feasible optimum of the posture programme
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
        clearances = {"": lambda: CoraClearance(robot, obstacles, cap=cap)}
        posture_of = lambda q: posture(robot, q)  # noqa: E731
        constraints_of = lambda q: posture_constraints(robot, q)  # noqa: E731
    else:
        arm = ArmPosture(robot, ARMS[robot.name], d)
        # the clearance kinds to try in turn, each from the same seeds (Arm.exact_clearance, .exact_fallback)
        clearances = ({"exact referee": lambda: ExactClearance(robot, obstacles, cap=cap)} if arm.arm.exact_clearance
                      else {"capsule bound": lambda: CapsuleClearance(robot, obstacles, cap=cap)})
        if arm.arm.exact_fallback and not arm.arm.exact_clearance:
            clearances["exact referee"] = lambda: ExactClearance(robot, obstacles, cap=cap)
        posture_of, constraints_of = arm.posture, arm.constraints

    def objective(x):
        P = posture_of(x[:n])
        return -(x[n] + W_APPROACH * float(P["approach"] @ FORWARD) + W_GRASP * float(P["grasp"] @ UP))

    # Bounds keep SLSQP inside the joint ranges and t finite: without them its line search
    # could leave the box (t and θ ran off to 1e5–1e10 in most restarts) and lose feasible optima.
    bounds = [(float(a), float(b)) for a, b in zip(lo, hi)] + [T_BOUNDS]
    draw = draw_middle_of_ranges(robot, SEED_DRAW_FRACTION)  # CoRA's ranges are symmetric: 0.9 × the limits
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

        def local(q_init, constraints=constraints):
            q_init = least_squares(lambda q: robot.tool_pose(q)[0] - p0, q_init, bounds=(lo, hi)).x
            return minimize(objective, np.append(q_init, T_INIT), method="SLSQP", bounds=bounds,
                            constraints=constraints, options={"maxiter": 300, "ftol": 1e-9})

        def feasible_optimum(res, inequalities=inequalities) -> bool:
            return bool(res.success and res.x[n] > 0.0 and np.abs(robot.tool_pose(res.x[:n])[0] - p0).max() < 1e-6
                        and inequalities(res.x).min() > -1e-6)

        # ``restarts`` restarts; where none of them is feasible, more, up to MAX_RESTARTS_FACTOR times as many
        searched = search(local, draw, restarts=restarts, seed=seed, accept=feasible_optimum,
                          max_restarts=MAX_RESTARTS_FACTOR * restarts)
        best, feasible, tried_all = searched.best, feasible + searched.accepted, tried_all + searched.restarts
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
        arm = ArmPosture(robot, ARMS[robot.name], d)
        P, trunk_rad = arm.posture(q), arm.trunk(q)
    margins = joint_margins(robot, q)
    per_target = []
    worst = (math.inf, "", -1)
    for t in range(design.N_TARGETS):
        sub = robots.CollisionReferee(robot, obstacles[27 * t: 27 * (t + 1)]).check(q)
        per_target.append(round(float(sub.clearance_m), 5))
        if sub.clearance_m < worst[0]:
            worst = (float(sub.clearance_m), sub.link, 27 * t + sub.obstacle_index)
    tilt = math.degrees(math.acos(float(np.clip(P["grasp"] @ UP, -1.0, 1.0))))
    off_forward = math.degrees(math.acos(float(np.clip(P["approach"] @ FORWARD, -1.0, 1.0))))
    down = math.degrees(math.asin(float(np.clip(-P["upper_arm"] @ UP, -1.0, 1.0))))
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


