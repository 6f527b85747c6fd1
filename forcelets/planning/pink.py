"""A baseline to compare with (``--planner pink``), not the attractor dynamics approach: differential
inverse kinematics by pink (a QP on pinocchio), as a pink user sets it up for a reach with a grasp
axis, judged state by state by the engine's own judge (forcelets/stepper.py). The set-up and how it is
judged: docs/EQUATIONS.md § The pink baseline; its gain sets: docs/MEASUREMENTS.md
§ pink-baseline-gains. It needs the optional extra ``baselines`` (pin-pink and the QP solver daqp),
imported only when a movement is planned.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import pinocchio as pin

import robots
from forcelets._jit import njit
from forcelets.compose import (
    S_DAMP_W,
    S_IOTA_D,
    S_IOTA_GAMMA,
    S_MAG_DAMP,
    S_MAG_LIM,
    S_MAG_OBS,
    S_MAG_ORI,
    S_MAG_POS,
    S_RHO,
    S_W_GAMMA,
    Gains,
    Switches,
)
from forcelets.stepper import Stepper, new_run
from forcelets.trajectory import CONTINUE, Cancelled, Criteria, Task, Trajectory, check_duration
from robots.geometry import Box, Cylinder, Sphere, rotation_from_z

__all__ = ["GAIN_SETS", "NATURAL", "SPEED_MATCHED", "PinkGains", "PinkUnavailable", "available", "integrate_pink"]

GRASP_FRAME = "pink_grasp"  # the frame the FrameTask moves: at the tool point, z along the grasp axis
QP_SOLVER = "daqp"


class PinkUnavailable(ImportError):
    """pink or daqp is not installed (the optional extra ``baselines``)."""


class PinkGains(NamedTuple):
    """The baseline's set-up (units in the names; costs in pink's [cost]/[unit])."""

    frame_gain: float = 1.0  # FrameTask gain α in (0, 1]: 1 is dead-beat (pink's default)
    position_cost: float = 1.0  # per m
    tilt_cost: float = 1.0  # per rad, about the two axes normal to the grasp axis (0 about it)
    posture_cost: float = 1e-3  # per rad, towards the start posture
    velocity_limit_rad_s: float | None = None  # every joint; None: the URDF's limits (pink's default)
    config_limit_gain: float = 0.5  # ConfigurationLimit's gain in (0, 1]
    barrier_gain: float = 5.0  # SelfCollisionBarrier gain
    barrier_d_min_m: float = 0.02  # the barrier's margin
    safe_displacement_gain: float = 1.0
    barriers: bool = True  # False: no collision barrier (the QP does not know the obstacles)

    def flat(self) -> dict:
        return self._asdict()


# The two gain sets the comparison runs (chosen on the survey's even case indices:
# docs/MEASUREMENTS.md § pink-baseline-gains).
NATURAL = PinkGains()
SPEED_MATCHED = PinkGains(velocity_limit_rad_s=0.1)
GAIN_SETS = {"natural": NATURAL, "speed-matched": SPEED_MATCHED}


def available() -> bool:
    """Whether pink and daqp can be imported."""
    try:
        _import_pink()
    except PinkUnavailable:
        return False
    return True


def _import_pink():
    try:
        import daqp  # noqa: F401  (qpsolvers finds it by name)
        import pink
        from pink import barriers, limits, tasks
    except ImportError as exc:
        raise PinkUnavailable(
            f"the pink baseline needs the optional extra 'baselines' "
            f"(pip install 'attractor-workbench[baselines]'): {exc}"
        ) from None
    return pink, tasks, limits, barriers


def _shape(kind: str, element) -> object:
    import coal

    if kind == "cylinder":
        return coal.Cylinder(element.radius_m, element.length_m)
    if kind == "sphere":
        return coal.Sphere(element.radius_m)
    if kind == "box":
        return coal.Box(*(float(s) for s in element.size_m))
    mesh = element.mesh().convex_hull  # a mesh as its convex hull (the barrier wants convex shapes)
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(len(mesh.faces), len(mesh.vertices))
    bvh.addVertices(np.asarray(mesh.vertices, dtype=float))
    bvh.addTriangles(np.asarray(mesh.faces, dtype=np.int64))
    bvh.endModel()
    bvh.buildConvexRepresentation(False)
    return bvh.convex


def _obstacle_object(k: int, obstacle) -> pin.GeometryObject:
    import coal

    if isinstance(obstacle, Cylinder):
        shape, placement = (
            coal.Cylinder(obstacle.radius, obstacle.length),
            pin.SE3(obstacle.rotation, np.asarray(obstacle.center, dtype=float)),
        )
    elif isinstance(obstacle, Sphere):
        shape, placement = coal.Sphere(obstacle.radius), pin.SE3(np.eye(3), np.asarray(obstacle.center, dtype=float))
    elif isinstance(obstacle, Box):
        shape, placement = (
            coal.Box(*(float(s) for s in obstacle.size)),
            pin.SE3(obstacle.rotation, np.asarray(obstacle.center, dtype=float)),
        )
    else:
        raise TypeError(f"the pink baseline cannot model an obstacle of type {type(obstacle).__name__}")
    return pin.GeometryObject(f"obstacle_{k}", 0, 0, placement, shape)


def collision_model(robot: robots.Robot, model: pin.Model, obstacles) -> pin.GeometryModel:
    """A geometry model of the robot's URDF collision elements (on ``model``'s frames) and the
    obstacles (fixed in the world), with one collision pair per moving element and obstacle."""
    geom = pin.GeometryModel()
    element_ids = []
    for element in robot.collision_elements:
        frame_id = model.getFrameId(element.link)
        frame = model.frames[frame_id]
        if frame.parentJoint == 0:  # fixed to the base: no velocity can change its distance
            continue
        placement = frame.placement * pin.SE3(
            np.asarray(element.R_link_element, dtype=float), np.asarray(element.p_link_element, dtype=float)
        )
        obj = pin.GeometryObject(element.name, frame.parentJoint, frame_id, placement, _shape(element.kind, element))
        element_ids.append(geom.addGeometryObject(obj))
    for k, obstacle in enumerate(obstacles):
        o = geom.addGeometryObject(_obstacle_object(k, obstacle))
        for e in element_ids:
            geom.addCollisionPair(pin.CollisionPair(e, o))
    return geom


def _grasp_model(robot: robots.Robot) -> pin.Model:
    """A copy of the robot's model with the grasp frame added and the robot's joint limits."""
    model = pin.Model(robot.model)
    tool_id = model.getFrameId(robot.tool_frame)
    tool = model.frames[tool_id]
    placement = tool.placement * pin.SE3(rotation_from_z(robot.grasp_axis_in_tool), np.zeros(3))
    model.addFrame(pin.Frame(GRASP_FRAME, tool.parentJoint, tool_id, placement, pin.FrameType.OP_FRAME))
    model.lowerPositionLimit[:] = robot.lower_rad
    model.upperPositionLimit[:] = robot.upper_rad
    return model


def _tilt_target(R_world_grasp: np.ndarray, axis_world_obj: np.ndarray) -> np.ndarray:
    """The orientation that tilts the grasp axis (R's z) onto ±the object axis by the shortest rotation."""
    z = R_world_grasp[:, 2]
    a = axis_world_obj if float(z @ axis_world_obj) >= 0.0 else -axis_world_obj
    u = np.cross(z, a)
    s = float(np.linalg.norm(u))
    c = min(1.0, max(-1.0, float(z @ a)))
    if s < 1e-12:
        return R_world_grasp.copy()
    return pin.exp3(u / s * math.atan2(s, c)) @ R_world_grasp


@njit
def set_velocity(run, row, v):
    """θ̈ = (v − θ̇)/Δt for pink's velocity v (so that the engine's Euler step is q ← q + v Δt), and
    the forcelet-only variables of ``row`` (composed for the state's d, γ, speed, clearances and
    margins) set to zero: no forcelet acted."""
    s = row.scalars
    for k in (
        S_RHO,
        S_W_GAMMA,
        S_IOTA_D,
        S_IOTA_GAMMA,
        S_DAMP_W,
        S_MAG_POS,
        S_MAG_ORI,
        S_MAG_OBS,
        S_MAG_DAMP,
        S_MAG_LIM,
    ):
        s[k] = 0.0
    for j in range(v.shape[0]):
        run.ddq[j] = (v[j] - run.kin.dq[j]) / run.dt


def integrate_pink(
    robot: robots.Robot,
    task: Task,
    q0,
    pink_gains: PinkGains = NATURAL,
    duration_s: float = 60.0,
    dt_s: float = 0.025,
    criteria: Criteria = Criteria(),
    should_stop: Callable[[], bool] | None = None,
    chunk_steps: int = 200,
) -> Trajectory:
    """Plan the movement of ``task`` from rest at ``q0`` by pink and judge it as the engine judges its
    own (module docstring). ``should_stop``: polled every ``chunk_steps`` steps; True raises
    :class:`forcelets.Cancelled`. Intermediate goals of the task are not followed."""
    pink, tasks, limits, barriers = _import_pink()
    n = robot.n_joints
    check_duration(duration_s, dt_s)
    q = np.array(q0, dtype=float).reshape(-1)
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise ValueError(f"start state needs {n} finite joint values")
    if len(task.intermediate_goals):
        raise ValueError("the pink baseline does not follow intermediate goals")
    if task.moving:  # its barriers are built once, on the obstacles where they stand
        raise ValueError("the pink baseline does not follow moving obstacles or a moving target")

    model = _grasp_model(robot)
    geom = collision_model(robot, model, task.obstacles) if pink_gains.barriers else None
    n_pairs = len(geom.collisionPairs) if geom is not None else 0
    has_pairs = n_pairs > 0
    configuration = pink.Configuration(model, model.createData(), q, collision_model=geom if has_pairs else None)
    frame_task = tasks.FrameTask(
        GRASP_FRAME,
        position_cost=pink_gains.position_cost,
        orientation_cost=[pink_gains.tilt_cost, pink_gains.tilt_cost, 0.0],
        gain=pink_gains.frame_gain,
    )
    posture_task = tasks.PostureTask(cost=pink_gains.posture_cost)
    posture_task.set_target(q.copy())
    ik_limits = [
        limits.ConfigurationLimit(model, config_limit_gain=pink_gains.config_limit_gain),
        limits.VelocityLimit(
            model,
            None if pink_gains.velocity_limit_rad_s is None else np.full(model.nv, pink_gains.velocity_limit_rad_s),
        ),
    ]
    ik_barriers = (
        [
            barriers.SelfCollisionBarrier(
                n_pairs,
                gain=pink_gains.barrier_gain,
                safe_displacement_gain=pink_gains.safe_displacement_gain,
                d_min=pink_gains.barrier_d_min_m,
            )
        ]
        if has_pairs
        else []
    )
    p_target = np.asarray(task.target_position, dtype=float)
    axis_obj = np.asarray(task.target_axis, dtype=float)
    from pink.exceptions import NoSolutionFound

    i_max = int(round(duration_s / dt_s))
    run = new_run(robot, task, q, np.zeros(n), Gains(), Switches(), criteria, dt_s, i_max, i_max + 1)
    stepper = Stepper(robot, task, run, path="reference")  # pinocchio's kinematics, as pink's own
    v = np.zeros(n)
    i = 0
    while True:
        if should_stop is not None and i % chunk_steps == 0 and i and should_stop():
            raise Cancelled()
        configuration.update(run.kin.q)
        R = configuration.get_transform_frame_to_world(GRASP_FRAME).rotation
        frame_task.set_target(pin.SE3(_tilt_target(R, axis_obj), p_target))
        try:
            v[:] = pink.solve_ik(
                configuration,
                [frame_task, posture_task],
                dt_s,
                solver=QP_SOLVER,
                limits=ik_limits,
                barriers=ik_barriers,
                safety_break=False,
            )
        except NoSolutionFound:
            v[:] = 0.0
        row = stepper.row(i)
        stepper.compose(i, row)
        set_velocity(run, row, v)
        status = stepper.judge(i, row)
        if status != CONTINUE:
            return stepper.trajectory(i, status)
        stepper.advance()
        i += 1
