"""A robot model: one URDF, its pinocchio model, and the quantities the forcelets need.

``Robot.kinematics(q, dq)`` fills a :class:`KinematicState` with everything the
forcelets read: the tool point's position, velocity, Jacobian and drift J̇θ̇;
the grasp axis with the tool's angular Jacobian and angular drift; and for
every link segment (a capsule derived from a URDF collision cylinder) its two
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
import yaml

from robots.records import record_eq, record_hash

ROBOTS_DIR = Path(__file__).resolve().parent
BUNDLED = {"cora": ROBOTS_DIR / "cora" / "robot.yaml"}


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
        return cls(z(n_joints), z(n_joints), z(3), z(3), z((3, n_joints)), z(3), z(3), z(3),
                   z((3, n_joints)), z(3), z((2 * n_segments, 3)),
                   z((2 * n_segments, 3, n_joints)), z((2 * n_segments, 3)))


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

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def segment_radii_m(self) -> np.ndarray:
        return np.array([s.radius_m for s in self.segments])

    @property
    def segment_slack_m(self) -> np.ndarray:
        """How far each URDF cylinder can stick out of its capsule (0 when enclosed)."""
        out = []
        for s in self.segments:
            axis_len = float(np.linalg.norm(s.b_link_m - s.a_link_m))
            out.append(0.0 if axis_len >= s.cylinder_length_m - 1e-12 else s.radius_m * (np.sqrt(2.0) - 1.0))
        return np.array(out)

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


def _parse_capsules(urdf_path: Path, fit: str = "enclosing") -> list[Capsule]:
    """One capsule per URDF collision cylinder: its axis end points and radius.

    ``fit="enclosing"``: the capsule's axis is the cylinder's (the capsule contains
    it, and reaches r beyond each flat end). ``fit="inscribed"``: the axis is
    shortened by r at each end, so the capsule spans the cylinder's length and its
    rims stick out by at most r(√2 − 1). CoRA uses enclosing capsules
    (docs/MEASUREMENTS.md § capsule-fit).
    """
    root = ET.parse(urdf_path).getroot()
    capsules = []
    for link in root.iter("link"):
        for k, col in enumerate(link.findall("collision")):
            cyl = col.find("geometry/cylinder")
            if cyl is None:
                raise RobotError(f"{urdf_path}: link '{link.get('name')}' has a collision element "
                                 "that is not a cylinder; segments are derived from cylinders")
            origin = col.find("origin")
            xyz = np.array([float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()])
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
            R = pin.rpy.rpyToMatrix(*rpy)
            length = float(cyl.get("length"))
            radius = float(cyl.get("radius"))
            half_axis = 0.5 * length
            if fit == "inscribed":
                half_axis = max(0.0, half_axis - radius)
            half = half_axis * R[:, 2]
            name = link.get("name") if k == 0 else f"{link.get('name')}_{k}"
            capsules.append(Capsule(name, link.get("name"), xyz - half, xyz + half, radius, length,
                                    xyz, R[:, 2].copy()))
    return capsules


def _read_description(path: Path) -> dict:
    try:
        desc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise RobotError(f"cannot read robot description {path}: {exc}") from None
    if not isinstance(desc, dict) or "urdf" not in desc:
        raise RobotError(f"robot description {path} must be a mapping with a 'urdf' key")
    return desc


def load(name_or_path: str | Path) -> Robot:
    """Load a robot by bundled name (``"cora"``), by a description YAML, or by a URDF path.

    For a bare URDF the tool frame is read from a ``robot.yaml`` next to it if there is
    one, else the last link of the chain is the tool and its z axis the grasp axis.
    """
    key = str(name_or_path)
    if key in BUNDLED:
        desc_path = BUNDLED[key]
        desc = _read_description(desc_path)
        urdf_path = desc_path.parent / desc["urdf"]
    else:
        path = Path(key)
        if path.suffix.lower() not in (".urdf", ".yaml", ".yml"):
            raise RobotError(f"unknown robot '{key}': not a bundled robot ({', '.join(BUNDLED)}) "
                             "and not a path to a .urdf or robot .yaml file")
        if not path.is_file():
            raise RobotError(f"robot file not found: {path}")
        if path.suffix.lower() == ".urdf":
            urdf_path = path
            sidecar = path.parent / "robot.yaml"
            desc = _read_description(sidecar) if sidecar.is_file() else {}
        else:
            desc = _read_description(path)
            urdf_path = path.parent / desc["urdf"]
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
    if model.nq != model.nv:
        raise RobotError(f"{urdf_path}: only revolute and prismatic joints are supported "
                         f"(nq={model.nq}, nv={model.nv})")
    if model.nq == 0:
        raise RobotError(f"{urdf_path}: the robot has no movable joints")

    tool_frame = desc.get("tool_frame") or model.frames[len(model.frames) - 1].name
    if not model.existFrame(tool_frame):
        raise RobotError(f"{urdf_path}: tool frame '{tool_frame}' is not a link or frame of the URDF")
    grasp = np.asarray(desc.get("grasp_axis_in_tool", [0.0, 0.0, 1.0]), dtype=float)
    if grasp.shape != (3,) or not np.all(np.isfinite(grasp)) or np.linalg.norm(grasp) < 1e-9:
        raise RobotError(f"grasp_axis_in_tool must be a non-zero 3-vector, got {grasp.tolist()}")

    fit = desc.get("capsule_fit", "enclosing")
    if fit not in ("enclosing", "inscribed"):
        raise RobotError(f"capsule_fit must be 'enclosing' or 'inscribed', got {fit!r}")
    capsules = _parse_capsules(urdf_path, fit)
    point_ids = []
    for cap in capsules:
        if not model.existFrame(cap.link):
            raise RobotError(f"{urdf_path}: collision link '{cap.link}' is not in the kinematic tree")
        parent = model.frames[model.getFrameId(cap.link)]
        for end, p_link in (("a", cap.a_link_m), ("b", cap.b_link_m)):
            placement = parent.placement * pin.SE3(np.eye(3), p_link)
            frame = pin.Frame(f"{cap.name}__{end}", parent.parentJoint, model.getFrameId(cap.link),
                              placement, pin.FrameType.OP_FRAME)
            point_ids.append(model.addFrame(frame))

    joint_names = tuple(model.names[1:])
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower < upper)):
        raise RobotError(f"{urdf_path}: every joint needs finite limits with lower < upper")
    return Robot(
        name=str(desc.get("name", model.name)),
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
    )
