"""``python -m scenes.survey --regenerate-starts [--robot NAME]``: the survey's six starts solved again, the
starts file written (``scenes/data/survey_starts.yaml``, ``survey_starts_NAME.yaml``).

How a start is solved is scenes/survey/starts.py's (the programme: scenes/survey/posture.py); here, the six
solved in a process pool, and the file: what each start got, and how it was found (the programme's
constants, the design of a robot other than CoRA, the forward distance's reason).
"""

from __future__ import annotations

import datetime as _dt
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import yaml

import robots
from scenes.survey import design
from scenes.survey.posture import (
    ARMS,
    MAX_APPROACH_DEG,
    MAX_GRASP_TILT_DEG,
    MAX_HAND_OFF_FRONT_DEG,
    MAX_TRUNK_TURN_DEG,
    MIN_CLEARANCE_M,
    MIN_ELBOW_BEND_DEG,
    MIN_JOINT_HEIGHT_M,
    MIN_SELF_DISTANCE_M,
    MIN_UPPER_ARM_DOWN_DEG,
    W_APPROACH,
    W_GRASP,
    Arm,
    self_pairs,
)
from scenes.survey.starts import (
    FORWARD_DISTANCE_GRID_M,
    FORWARD_DISTANCE_M,
    HAND_RADIUS_M,
    RESTARTS,
    SEED,
    T_BOUNDS,
    robot_design,
    solve_start,
    tool_ball_contacts,
)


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
        raise ValueError(f"no arm data for robot {name!r} (scenes/survey/posture.py ARMS knows {', '.join(ARMS)})")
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
    half_turn = {} if arm.last_joint_half_turn_from_rad is None else {"last_joint_half_turn": (
        f"{robot.joint_names[-1]} at or above {arm.last_joint_half_turn_from_rad} rad: where the restarts' best "
        f"optimum has it below, its half turn (joint {robot.n_joints} + pi: the same tool point, the same hand, the "
        "grasp axis reversed: the same line), moved to the nearest posture that meets every row (half_turn_twin); "
        "half_turn_of_q_rad is the optimum before. The grasp_axis and its tilt below are the tool frame's x, so a "
        "twin's tilt reads 180 deg minus the line's")}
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
                **half_turn,
            },
            "solver": (f"scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and "
                       f"t in {list(T_BOUNDS)}; {restarts} restarts from numpy default_rng({seed}) uniform in "
                       "the middle 90 % of each joint's range, each first brought to the start position by "
                       "scipy.optimize.least_squares; best feasible optimum kept"
                       + ("; then the half turn of the last joint (last_joint_half_turn)" if half_turn else "")),
        },
        "starts": starts,
    }
    write_starts_file(path, data)
    log(f"wrote {path}")
    return data
