"""A robot model: one URDF, its pinocchio model, and the quantities the forcelets need.

``Robot.kinematics(q, dq)`` fills a :class:`KinematicState` with everything the
forcelets read: the tool point's position, velocity, Jacobian and drift J̇θ̇;
the grasp axis with the tool's angular Jacobian and angular drift; and for
every link segment (a capsule enclosing one URDF collision element) its two
end points with their Jacobians and drifts. All of it comes from pinocchio,
in the world frame (``LOCAL_WORLD_ALIGNED``), metres and radians.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from robots import capsule_fit, description
from robots.collision_geometry import CollisionElement, CollisionGeometryError, parse_collision_elements
from robots.records import record_eq, record_hash

ROBOTS_DIR = Path(__file__).resolve().parent
BUNDLED = {
    "cora": ROBOTS_DIR / "cora" / "robot.yaml",
    **{name: description.DESCRIPTIONS_DIR / f"{name}.yaml" for name in ("panda", "xarm7", "ur5")},
}


class RobotError(ValueError):
    """A robot could not be loaded: unknown name, missing or malformed URDF or description."""


@dataclass(frozen=True, eq=False)
class Capsule:
    """A link segment: the axis from ``a_link_m`` to ``b_link_m`` (link frame, m), and a radius (m).

    Compares and hashes by value (robots/records.py).
    """

    name: str
    link: str
    a_link_m: np.ndarray
    b_link_m: np.ndarray
    radius_m: float
    cylinder_length_m: float  # the URDF cylinder's length; |b − a| when the capsule encloses it
    cylinder_center_link_m: np.ndarray  # the URDF cylinder's centre, link frame
    cylinder_axis_link: np.ndarray  # its unit axis, link frame

    __eq__ = record_eq
    __hash__ = record_hash


class KinematicState(NamedTuple):
    """What the forcelets read for one state (θ, θ̇); world frame, SI units.

    The arrays are filled in place (:meth:`Robot.kinematics`,
    :func:`robots.chain.chain_kinematics`); a NamedTuple, so that compiled code
    takes it as one argument. ``points_*`` hold the end points of every segment:
    segment ``k`` runs from point ``2k`` to point ``2k + 1``.
    """

    q: np.ndarray
    dq: np.ndarray
    p_world_tool: np.ndarray  # (3,) m
    v_world_tool: np.ndarray  # (3,) m/s
    J_tool: np.ndarray  # (3, n) linear Jacobian of the tool point
    dJdq_tool: np.ndarray  # (3,) m/s², J̇θ̇ of the tool point
    axis_world_grasp: np.ndarray  # (3,) unit grasp axis a_eef
    omega_world_tool: np.ndarray  # (3,) rad/s
    J_omega_tool: np.ndarray  # (3, n) angular Jacobian of the tool frame
    dJdq_omega_tool: np.ndarray  # (3,) rad/s², J̇_ω θ̇
    points_world: np.ndarray  # (2S, 3) m
    J_points: np.ndarray  # (2S, 3, n)
    dJdq_points: np.ndarray  # (2S, 3)

    @classmethod
    def empty(cls, n_joints: int, n_segments: int) -> KinematicState:
        z = np.zeros
        return cls(
            z(n_joints),
            z(n_joints),
            z(3),
            z(3),
            z((3, n_joints)),
            z(3),
            z(3),
            z(3),
            z((3, n_joints)),
            z(3),
            z((2 * n_segments, 3)),
            z((2 * n_segments, 3, n_joints)),
            z((2 * n_segments, 3)),
        )


class RateLimits(NamedTuple):
    """The arm's joint rate limits (docs/ROBOTS.md § Rate limits), one value per joint in the model's
    joint order: the largest |θ̇| (rad/s), |θ̈| (rad/s²) and |dθ̈/dt| (rad/s³) its controller accepts."""

    velocity_rad_s: np.ndarray  # (n,)
    acceleration_rad_s2: np.ndarray  # (n,)
    jerk_rad_s3: np.ndarray  # (n,)


@dataclass(eq=False)
class Robot:
    """A loaded robot. Build one with :func:`load`."""

    name: str
    urdf_path: Path
    model: pin.Model
    joint_names: tuple[str, ...]
    lower_rad: np.ndarray
    upper_rad: np.ndarray
    tool_frame: str
    grasp_axis_in_tool: np.ndarray
    segments: tuple[Capsule, ...]
    _data: pin.Data = field(repr=False)
    _tool_id: int = field(repr=False)
    _point_ids: tuple[int, ...] = field(repr=False)
    _segment_link_ids: tuple[int, ...] = field(repr=False)
    start_posture_rad: np.ndarray | None = None  # the description's start posture (docs/ROBOTS.md)
    locked_joints: dict[str, float] = field(default_factory=dict)  # held at these values, out of the model
    collision_elements: tuple[CollisionElement, ...] = ()  # the URDF geometry of the segments, for the referee
    element_segment: tuple[int, ...] = ()  # the segment whose capsule encloses each collision element
    package_dirs: tuple[Path, ...] = ()  # folders for the URDF's package:// URIs
    # the description's ``defaults`` (docs/ROBOTS.md): switches and gains its scenes start from, over
    # the engine's own; names and values are checked where a scene is built (scenes/scene.py)
    default_switches: dict[str, bool | str | float] = field(default_factory=dict)
    default_gains: dict[str, float] = field(default_factory=dict)
    _segment_slack: tuple[float, ...] = field(default=(), repr=False)
    # the description's ``rate_limits`` in joint order; None when it gives none (the rates are not judged)
    rate_limits: RateLimits | None = None

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def segment_radii_m(self) -> np.ndarray:
        return np.array([s.radius_m for s in self.segments])

    @property
    def segment_slack_m(self) -> np.ndarray:
        """How far each segment's collision element can stick out of its capsule (0 when enclosed)."""
        return np.array(self._segment_slack, dtype=float)

    def new_state(self) -> KinematicState:
        return KinematicState.empty(self.n_joints, len(self.segments))

    def kinematics(self, q, dq, out: KinematicState | None = None) -> KinematicState:
        """Fill ``out`` (or a new state) for joint angles ``q`` (rad) and rates ``dq`` (rad/s)."""
        model, data = self.model, self._data
        st = out if out is not None else self.new_state()
        st.q[:] = q
        st.dq[:] = dq
        pin.forwardKinematics(model, data, st.q, st.dq, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, st.q)
        pin.updateFramePlacements(model, data)
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

        fid = self._tool_id
        oMf = data.oMf[fid]
        J6 = pin.getFrameJacobian(model, data, fid, lwa)
        acc = pin.getFrameClassicalAcceleration(model, data, fid, lwa)
        st.p_world_tool[:] = oMf.translation
        st.J_tool[:] = J6[:3]
        st.J_omega_tool[:] = J6[3:]
        st.v_world_tool[:] = J6[:3] @ st.dq
        st.omega_world_tool[:] = J6[3:] @ st.dq
        st.dJdq_tool[:] = acc.linear
        st.dJdq_omega_tool[:] = acc.angular
        st.axis_world_grasp[:] = oMf.rotation @ self.grasp_axis_in_tool

        for k, pid in enumerate(self._point_ids):
            st.points_world[k] = data.oMf[pid].translation
            st.J_points[k] = pin.getFrameJacobian(model, data, pid, lwa)[:3]
            st.dJdq_points[k] = pin.getFrameClassicalAcceleration(model, data, pid, lwa).linear
        return st

    def link_placements(self, q) -> dict[str, np.ndarray]:
        """World 4×4 pose of every link for joint angles ``q``."""
        pin.framesForwardKinematics(self.model, self._data, np.asarray(q, dtype=float))
        out = {}
        for frame in self.model.frames:
            if frame.type == pin.FrameType.BODY:
                out[frame.name] = self._data.oMf[self.model.getFrameId(frame.name)].homogeneous.copy()
        return out

    def tool_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(tool point position, grasp axis) in the world frame for joint angles ``q``."""
        pin.framesForwardKinematics(self.model, self._data, np.asarray(q, dtype=float))
        oMf = self._data.oMf[self._tool_id]
        return oMf.translation.copy(), oMf.rotation @ self.grasp_axis_in_tool

    def segment_points(self, q) -> np.ndarray:
        """End points (2S, 3) of every segment for joint angles ``q``."""
        pin.framesForwardKinematics(self.model, self._data, np.asarray(q, dtype=float))
        return np.array([self._data.oMf[i].translation for i in self._point_ids])

    def segment_link_poses(self, q) -> list[tuple[np.ndarray, np.ndarray]]:
        """World (rotation, translation) of the link carrying each segment, for joint angles ``q``."""
        pin.framesForwardKinematics(self.model, self._data, np.asarray(q, dtype=float))
        out = []
        for fid in self._segment_link_ids:
            M = self._data.oMf[fid]
            out.append((M.rotation.copy(), M.translation.copy()))
        return out

    def within_limits(self, q) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.lower_rad) and np.all(q <= self.upper_rad))


def _read(name_or_path: str | Path) -> description.Description:
    """The checked description of a bundled name, a description YAML, or a URDF (sidecar robot.yaml)."""
    key = str(name_or_path)
    if key in BUNDLED:
        path = BUNDLED[key]
        return description.parse(description.read_yaml(path), path)
    path = Path(key)
    if path.suffix.lower() not in (".urdf", ".yaml", ".yml"):
        raise RobotError(
            f"unknown robot '{key}': not a bundled robot ({', '.join(BUNDLED)}) "
            "and not a path to a .urdf or robot .yaml file"
        )
    if not path.is_file():
        raise RobotError(f"robot file not found: {path}")
    if path.suffix.lower() != ".urdf":
        return description.parse(description.read_yaml(path), path)
    sidecar = path.parent / "robot.yaml"
    if not sidecar.is_file():
        return description.parse({}, None, urdf_path=path)
    desc = description.read_yaml(sidecar)
    desc.pop("urdf", None)  # the URDF named in the call wins over the sidecar's
    return description.parse(desc, sidecar, urdf_path=path)


def _segments(desc: description.Description, urdf_path: Path, model: pin.Model):
    """Capsules, their collision elements (with the segment of each) and slack, for the links that
    carry segments: one segment per element, or per link for the description's ``merged_links``."""
    elements = parse_collision_elements(urdf_path, desc.package_dirs)
    links_with_geometry = list(dict.fromkeys(e.link for e in elements))
    for link in links_with_geometry:
        if not model.existFrame(link):
            raise RobotError(f"{urdf_path}: collision link '{link}' is not in the kinematic tree")
    if desc.segment_links is None:  # every link with collision geometry that a joint moves
        chosen = [ln for ln in links_with_geometry if model.frames[model.getFrameId(ln)].parentJoint > 0]
    else:
        chosen = list(desc.segment_links)
        for link in chosen:
            if link not in links_with_geometry:
                raise RobotError(
                    f"segment_links: link '{link}' has no collision geometry in {urdf_path} "
                    f"(links with geometry: {', '.join(links_with_geometry)})"
                )
            if model.frames[model.getFrameId(link)].parentJoint == 0:
                raise RobotError(f"segment_links: link '{link}' is not moved by any joint; it cannot carry a segment")
    for link in desc.merged_links:
        if link not in chosen:
            raise RobotError(
                f"merged_links: link '{link}' carries no segments (links with segments: {', '.join(chosen)})"
            )
    # one segment per element, or per link for merged links (named after the link)
    groups: dict[str, list[CollisionElement]] = {}
    for e in elements:
        if e.link in chosen:
            groups.setdefault(e.link if e.link in desc.merged_links else e.name, []).append(e)
    names = list(groups)
    for seg in desc.capsules:
        if seg not in names:
            raise RobotError(f"capsules: '{seg}' is not a segment (segments: {', '.join(names)})")
    capsules, used, owner, slack = [], [], [], []
    for k, (name, group) in enumerate(groups.items()):
        e = group[0]
        override = desc.capsules.get(name)
        if override is not None:  # its slack measured: how far any of its elements sticks out
            fit = capsule_fit.CapsuleFit(override.a_link_m, override.b_link_m, override.radius_m)
            slack.append(max(capsule_fit.slack_m(g, fit, fitted=False) for g in group))
        elif len(group) == 1 and e.link not in desc.merged_links:
            fit = capsule_fit.fit_element(e, desc.capsule_fit)
            slack.append(capsule_fit.slack_m(e, fit, desc.capsule_fit))
        else:  # a merged fit encloses every element
            fit = capsule_fit.fit_merged(group)
            slack.append(0.0)
        if e.kind == "cylinder" and len(group) == 1:
            length, centre, axis = e.length_m, e.p_link_element, e.R_link_element[:, 2].copy()
        else:  # the capsule's own axis stands in for the cylinder fields
            length = float(np.linalg.norm(fit.b_link_m - fit.a_link_m))
            centre = 0.5 * (fit.a_link_m + fit.b_link_m)
            axis = (fit.b_link_m - fit.a_link_m) / length if length > 0 else e.R_link_element[:, 2].copy()
        capsules.append(Capsule(name, e.link, fit.a_link_m, fit.b_link_m, fit.radius_m, length, centre, axis))
        used += group
        owner += [k] * len(group)
    return capsules, tuple(used), tuple(owner), tuple(slack)


def _lock(desc: description.Description, urdf_path: Path, model: pin.Model) -> pin.Model:
    if not desc.locked_joints:
        return model
    q_ref = pin.neutral(model)
    ids = []
    for joint, value in desc.locked_joints.items():
        if not model.existJointName(joint):
            raise RobotError(f"locked_joints: joint '{joint}' is not a joint of {urdf_path}")
        jid = model.getJointId(joint)
        if model.joints[jid].nq != 1:
            raise RobotError(
                f"locked_joints: joint '{joint}' has {model.joints[jid].nq} variables; "
                "only one-variable joints can be locked at a value"
            )
        iq = model.joints[jid].idx_q
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        if not lo <= value <= hi and not desc.locked_beyond_limits:
            raise RobotError(
                f"locked_joints: {joint} = {value} is outside its limits [{lo}, {hi}] "
                "(locked_beyond_limits: true allows it, for a model of another project's)"
            )
        q_ref[iq] = value
        ids.append(jid)
    return pin.buildReducedModel(model, ids, q_ref)


def _start_posture(desc: description.Description, joint_names, lower, upper) -> np.ndarray:
    q = np.where((lower <= 0.0) & (upper >= 0.0), 0.0, 0.5 * (lower + upper))
    values = {}
    if desc.start_group_state is not None and desc.srdf_path is not None:  # parse: a group state needs its SRDF
        state = description.srdf_group_state(desc.srdf_path, desc.start_group_state)
        values.update({k: v for k, v in state.items() if k not in desc.locked_joints})
    values.update(desc.start_posture)
    for joint, value in values.items():
        if joint not in joint_names:
            raise RobotError(f"start posture: '{joint}' is not a moving joint (joints: {', '.join(joint_names)})")
        j = joint_names.index(joint)
        if not lower[j] <= value <= upper[j]:
            raise RobotError(f"start posture: {joint} = {value} is outside its limits [{lower[j]}, {upper[j]}]")
        q[j] = value
    return q


def _rate_limits(desc: description.Description, joint_names: tuple[str, ...]) -> RateLimits | None:
    """The description's rate limits as arrays in joint order; every moving joint named, no other."""
    if desc.rate_limits is None:
        return None
    arrays = []
    for quantity in description.RATE_LIMIT_KEYS:
        per_joint = desc.rate_limits[quantity]
        unknown = [j for j in per_joint if j not in joint_names]
        if unknown:
            raise RobotError(
                f"rate_limits.{quantity}: {', '.join(map(repr, unknown))} is not a moving joint "
                f"(joints: {', '.join(joint_names)})"
            )
        missing = [j for j in joint_names if j not in per_joint]
        if missing:
            raise RobotError(f"rate_limits.{quantity}: no value for joint(s) {', '.join(missing)}")
        arrays.append(np.array([per_joint[j] for j in joint_names], dtype=float))
    return RateLimits(*arrays)


def load(name_or_path: str | Path) -> Robot:
    """Load a robot by bundled name (``"cora"``, ``"panda"``, ``"xarm7"``, ``"ur5"``), by a
    description YAML, or by a URDF path.

    For a bare URDF the description is a ``robot.yaml`` next to it if there is one, else the
    defaults of docs/ROBOTS.md (the last link of the longest chain is the tool, its z axis the
    grasp axis, every moved link with collision geometry carries segments).
    """
    try:
        return _load(name_or_path)
    except (description.DescriptionError, CollisionGeometryError) as exc:
        raise RobotError(str(exc)) from None


def _load(name_or_path: str | Path) -> Robot:
    desc = _read(name_or_path)
    urdf_path = desc.urdf_path
    if not urdf_path.is_file():
        raise RobotError(f"URDF file not found: {urdf_path}")
    try:
        ET.parse(urdf_path)
    except ET.ParseError as exc:
        raise RobotError(f"malformed URDF {urdf_path}: {exc}") from None
    try:
        model = pin.buildModelFromUrdf(str(urdf_path))
    except Exception as exc:  # pinocchio raises plain exceptions with the parser's message
        raise RobotError(f"malformed URDF {urdf_path}: {exc}") from None
    model = _lock(desc, urdf_path, model)
    if model.nq != model.nv:
        raise RobotError(
            f"{urdf_path}: only revolute and prismatic joints are supported (nq={model.nq}, nv={model.nv})"
        )
    if model.nq == 0:
        raise RobotError(f"{urdf_path}: the robot has no movable joints")

    tool_frame = desc.tool_frame or description.default_tool_link(urdf_path)
    if not model.existFrame(tool_frame):
        raise RobotError(f"{urdf_path}: tool frame '{tool_frame}' is not a link or frame of the URDF")
    grasp = desc.grasp_axis_in_tool

    capsules, elements, element_segment, slack = _segments(desc, urdf_path, model)
    point_ids = []
    for cap in capsules:
        parent = model.frames[model.getFrameId(cap.link)]
        for end, p_link in (("a", cap.a_link_m), ("b", cap.b_link_m)):
            placement = parent.placement * pin.SE3(np.eye(3), p_link)
            frame = pin.Frame(
                f"{cap.name}__{end}", parent.parentJoint, model.getFrameId(cap.link), placement, pin.FrameType.OP_FRAME
            )
            point_ids.append(model.addFrame(frame))

    joint_names = tuple(model.names[1:])
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower < upper)):
        raise RobotError(f"{urdf_path}: every joint needs finite limits with lower < upper")
    return Robot(
        name=str(desc.name or model.name),
        urdf_path=urdf_path,
        model=model,
        joint_names=joint_names,
        lower_rad=lower,
        upper_rad=upper,
        tool_frame=tool_frame,
        grasp_axis_in_tool=grasp / np.linalg.norm(grasp),
        segments=tuple(capsules),
        _data=model.createData(),
        _tool_id=model.getFrameId(tool_frame),
        _point_ids=tuple(point_ids),
        _segment_link_ids=tuple(model.getFrameId(c.link) for c in capsules),
        start_posture_rad=_start_posture(desc, joint_names, lower, upper),
        locked_joints=dict(desc.locked_joints),
        collision_elements=elements,
        element_segment=element_segment,
        package_dirs=desc.package_dirs,
        default_switches=dict(desc.default_switches),
        default_gains=dict(desc.default_gains),
        _segment_slack=slack,
        rate_limits=_rate_limits(desc, joint_names),
    )
