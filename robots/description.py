"""A robot description (``robot.yaml``): what the URDF cannot say. Read and checked here.

Every key, with its default (docs/ROBOTS.md has the worked meaning of each):

=====================  ==========================================================================
``urdf``               the URDF: a path relative to the description, or ``package://PKG/...``
                       (required in a description file; a bare URDF path supplies it)
``name``               the robot's name (default: the URDF's ``<robot name>``)
``package_dirs``       extra folders for ``package://`` URIs, relative to the description ([])
``srdf``               an SRDF beside the URDF, for ``start_group_state`` (none)
``tool_frame``         the tool link or frame (default: the last link of the longest chain)
``grasp_axis_in_tool`` the grasp axis a_eef in the tool frame ([0, 0, 1])
``locked_joints``      {joint: value} joints held fixed, rad or m ({}); the rest move
``locked_beyond_limits``  true: a locked value may lie outside the URDF's limits, for a model of
                       another project's (MotionBenchMaker's Panda opens its fingers 0.065 m, the
                       URDF's 0.04) (false: a locked value outside them is an error)
``start_group_state``  the SRDF group state that is the start posture (none)
``start_posture``      {joint: rad} start posture, over ``start_group_state`` (default: 0 for
                       every joint whose range holds 0, else the middle of its range)
``segment_links``      links whose collision elements carry segments (default: every link
                       with collision geometry that a joint moves)
``capsule_fit``        cylinders: ``enclosing`` (the default) or ``inscribed``
``capsules``           {segment: {a: [x, y, z], b: [x, y, z], radius: r}}: a capsule given in
                       the link frame (m) in place of the fitted one, where a fit is poor ({})
``merged_links``       links whose collision elements share one segment, a capsule fitted around
                       all of them, named after the link ([]: one segment per element)
``defaults``           the robot's own defaults for its scenes: ``forcelets: {switch: value}``
                       and ``gains: {gain: value}``, over the engine's ({}: the engine's own);
                       read here as data, checked against the engine's names by scenes/scene.py
``rate_limits``        the arm's joint rate limits: ``velocity_rad_s``, ``acceleration_rad_s2`` and
                       ``jerk_rad_s3``, each ``{joint: value}``, one positive finite value for every
                       moving joint (none: the arm's rates are not judged); its source in a comment
=====================  ==========================================================================
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from robots.robot_data import RobotDataError, resolve_uri

KEYS = (
    "urdf",
    "name",
    "package_dirs",
    "srdf",
    "tool_frame",
    "grasp_axis_in_tool",
    "locked_joints",
    "locked_beyond_limits",
    "start_group_state",
    "start_posture",
    "segment_links",
    "capsule_fit",
    "capsules",
    "merged_links",
    "defaults",
    "rate_limits",
)
RATE_LIMIT_KEYS = ("velocity_rad_s", "acceleration_rad_s2", "jerk_rad_s3")
CAPSULE_KEYS = ("a", "b", "radius")
DEFAULTS_KEYS = ("forcelets", "gains")
DESCRIPTIONS_DIR = Path(__file__).resolve().parent / "descriptions"


class DescriptionError(ValueError):
    """A robot description is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class CapsuleOverride:
    a_link_m: np.ndarray
    b_link_m: np.ndarray
    radius_m: float


@dataclass(frozen=True)
class Description:
    """A checked description; joint and link names are checked against the URDF by :func:`robots.load`."""

    source: Path | None  # the description file, None for a bare URDF without one
    urdf_path: Path
    name: str | None = None
    package_dirs: tuple[Path, ...] = ()
    srdf_path: Path | None = None
    tool_frame: str | None = None
    grasp_axis_in_tool: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    locked_joints: dict[str, float] = field(default_factory=dict)
    locked_beyond_limits: bool = False
    start_group_state: str | None = None
    start_posture: dict[str, float] = field(default_factory=dict)
    segment_links: tuple[str, ...] | None = None
    capsule_fit: str = "enclosing"
    capsules: dict[str, CapsuleOverride] = field(default_factory=dict)
    merged_links: tuple[str, ...] = ()
    default_switches: dict[str, bool | str | float] = field(default_factory=dict)
    default_gains: dict[str, float] = field(default_factory=dict)
    # {quantity: {joint: value}} for every quantity of RATE_LIMIT_KEYS; the joints are checked
    # against the model's moving joints by robots.load
    rate_limits: dict[str, dict[str, float]] | None = None


def _vector3(value, what: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise DescriptionError(f"{what} must be 3 numbers, got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise DescriptionError(f"{what} must be 3 finite numbers, got {value!r}")
    return v


def _number(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise DescriptionError(f"{what} must be a finite number, got {value!r}")
    return float(value)


def _flag(value, what: str) -> bool:
    if not isinstance(value, bool):
        raise DescriptionError(f"{what} must be true or false, got {value!r}")
    return value


def _joint_values(value, what: str) -> dict[str, float]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise DescriptionError(f"{what} must be a mapping joint: value, got {value!r}")
    return {str(k): _number(v, f"{what}.{k}") for k, v in value.items()}


def _known_keys(mapping: dict, known: tuple[str, ...], prefix: str) -> None:
    unknown = [k for k in mapping if k not in known]
    if unknown:
        raise DescriptionError(
            f"{prefix}unknown key(s) {', '.join(map(repr, unknown))}; known keys: {', '.join(known)}"
        )


def _defaults(value, where: str) -> tuple[dict, dict]:
    """The ``defaults`` block: its shape only (the names are the engine's, checked by scenes/scene.py)."""
    if value is None:
        return {}, {}
    if not isinstance(value, dict):
        raise DescriptionError(f"{where}: defaults must be a mapping with 'forcelets' and/or 'gains', got {value!r}")
    _known_keys(value, DEFAULTS_KEYS, f"{where}: defaults: ")
    switches = value.get("forcelets") or {}
    if not isinstance(switches, dict) or not all(isinstance(k, str) for k in switches):
        raise DescriptionError(f"{where}: defaults.forcelets must be a mapping switch: value, got {switches!r}")
    for k, v in switches.items():
        if not isinstance(v, bool | str) and not (isinstance(v, int | float) and math.isfinite(v)):
            raise DescriptionError(f"{where}: defaults.forcelets.{k} must be true/false, a mode or a number, got {v!r}")
    gains = value.get("gains") or {}
    if not isinstance(gains, dict) or not all(isinstance(k, str) for k in gains):
        raise DescriptionError(f"{where}: defaults.gains must be a mapping gain: value, got {gains!r}")
    return dict(switches), {k: _number(v, f"{where}: defaults.gains.{k}") for k, v in gains.items()}


def _rate_limits(value, where: str) -> dict[str, dict[str, float]] | None:
    """The ``rate_limits`` block: every quantity given, a positive finite value per joint named."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise DescriptionError(
            f"{where}: rate_limits must be a mapping with {', '.join(RATE_LIMIT_KEYS)}, got {value!r}"
        )
    _known_keys(value, RATE_LIMIT_KEYS, f"{where}: rate_limits: ")
    missing = [k for k in RATE_LIMIT_KEYS if k not in value]
    if missing:
        raise DescriptionError(f"{where}: rate_limits: missing {', '.join(missing)} (each a mapping joint: value)")
    out = {}
    for quantity in RATE_LIMIT_KEYS:
        what = f"{where}: rate_limits.{quantity}"
        per_joint = value[quantity]
        if not isinstance(per_joint, dict) or not per_joint:
            raise DescriptionError(f"{what} must be a mapping joint: value, got {per_joint!r}")
        values = {str(k): _number(v, f"{what}.{k}") for k, v in per_joint.items()}
        for joint, v in values.items():
            if v <= 0:
                raise DescriptionError(f"{what}.{joint} must be positive, got {v}")
        out[quantity] = values
    return out


def _resolve(uri, base: Path, package_dirs, what: str) -> Path:
    if not isinstance(uri, str) or not uri:
        raise DescriptionError(f"{what} must be a file path or package:// URI, got {uri!r}")
    try:
        path = resolve_uri(uri, base, package_dirs)
    except RobotDataError as exc:
        raise DescriptionError(f"{what}: {exc}") from None
    if not path.is_file():
        raise DescriptionError(f"{what}: file not found: {path}")
    return path


def parse(desc: dict, source: Path | None, urdf_path: Path | None = None) -> Description:
    """Check a description mapping; ``urdf_path`` given for a bare URDF (then ``urdf`` may be absent)."""
    where = str(source) if source is not None else "robot description"
    if not isinstance(desc, dict):
        raise DescriptionError(f"{where}: a robot description must be a mapping, got {type(desc).__name__}")
    _known_keys(desc, KEYS, f"{where}: ")
    origin = source if source is not None else urdf_path
    if origin is None:
        raise DescriptionError("a robot description needs its file or its URDF's path (both are None)")
    base = origin.parent
    dirs = desc.get("package_dirs") or []
    if not isinstance(dirs, list) or not all(isinstance(d, str) for d in dirs):
        raise DescriptionError(f"{where}: package_dirs must be a list of folders, got {dirs!r}")
    package_dirs = tuple((base / d) for d in dirs)
    if urdf_path is None:
        if "urdf" not in desc:
            raise DescriptionError(f"{where}: the 'urdf' key is missing (the robot's URDF file)")
        urdf_path = _resolve(desc["urdf"], base, package_dirs, f"{where}: urdf")
    srdf_path = _resolve(desc["srdf"], base, package_dirs, f"{where}: srdf") if desc.get("srdf") else None
    name = desc.get("name")
    if name is not None and (not isinstance(name, str) or not name):
        raise DescriptionError(f"{where}: name must be a non-empty string, got {name!r}")
    tool = desc.get("tool_frame")
    if tool is not None and (not isinstance(tool, str) or not tool):
        raise DescriptionError(f"{where}: tool_frame must be a link or frame name, got {tool!r}")
    grasp = _vector3(desc.get("grasp_axis_in_tool", [0.0, 0.0, 1.0]), f"{where}: grasp_axis_in_tool")
    if np.linalg.norm(grasp) < 1e-9:
        raise DescriptionError(f"{where}: grasp_axis_in_tool must be a non-zero 3-vector, got {grasp.tolist()}")
    group_state = desc.get("start_group_state")
    if group_state is not None:
        if srdf_path is None:
            raise DescriptionError(f"{where}: start_group_state '{group_state}' needs an 'srdf' key")
        group_state = str(group_state)
    links = desc.get("segment_links")
    if links is not None and (not isinstance(links, list) or not all(isinstance(x, str) for x in links)):
        raise DescriptionError(f"{where}: segment_links must be a list of link names, got {links!r}")
    fit = desc.get("capsule_fit", "enclosing")
    if fit not in ("enclosing", "inscribed"):
        raise DescriptionError(f"{where}: capsule_fit must be 'enclosing' or 'inscribed', got {fit!r}")
    capsules = {}
    raw = desc.get("capsules") or {}
    if not isinstance(raw, dict):
        raise DescriptionError(f"{where}: capsules must be a mapping segment: {{a, b, radius}}, got {raw!r}")
    for seg, spec in raw.items():
        what = f"{where}: capsules.{seg}"
        if not isinstance(spec, dict) or sorted(spec) != sorted(CAPSULE_KEYS):
            raise DescriptionError(f"{what} must have exactly the keys a, b, radius, got {spec!r}")
        radius = _number(spec["radius"], f"{what}.radius")
        if radius <= 0:
            raise DescriptionError(f"{what}.radius must be positive, got {radius}")
        capsules[str(seg)] = CapsuleOverride(_vector3(spec["a"], f"{what}.a"), _vector3(spec["b"], f"{what}.b"), radius)
    merged = desc.get("merged_links") or []
    if not isinstance(merged, list) or not all(isinstance(x, str) for x in merged):
        raise DescriptionError(f"{where}: merged_links must be a list of link names, got {merged!r}")
    default_switches, default_gains = _defaults(desc.get("defaults"), where)
    return Description(
        source=source,
        urdf_path=urdf_path,
        name=name,
        package_dirs=package_dirs,
        srdf_path=srdf_path,
        tool_frame=tool,
        grasp_axis_in_tool=grasp,
        locked_joints=_joint_values(desc.get("locked_joints"), f"{where}: locked_joints"),
        locked_beyond_limits=_flag(desc.get("locked_beyond_limits", False), f"{where}: locked_beyond_limits"),
        start_group_state=group_state,
        start_posture=_joint_values(desc.get("start_posture"), f"{where}: start_posture"),
        segment_links=tuple(links) if links is not None else None,
        capsule_fit=fit,
        capsules=capsules,
        merged_links=tuple(merged),
        default_switches=default_switches,
        default_gains=default_gains,
        rate_limits=_rate_limits(desc.get("rate_limits"), where),
    )


def read_yaml(path: Path) -> dict:
    try:
        desc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise DescriptionError(f"cannot read robot description {path}: {exc}") from None
    if not isinstance(desc, dict):
        raise DescriptionError(f"robot description {path} must be a mapping with a 'urdf' key")
    return desc


def srdf_group_state(srdf_path: Path, name: str) -> dict[str, float]:
    """Joint values of the SRDF's group state ``name``."""
    try:
        root = ET.parse(srdf_path).getroot()
    except ET.ParseError as exc:
        raise DescriptionError(f"malformed SRDF {srdf_path}: {exc}") from None
    states = {state_name: s for s in root.iter("group_state") if (state_name := s.get("name")) is not None}
    if name not in states:
        raise DescriptionError(f"{srdf_path}: no group state '{name}' (there are: {', '.join(states) or 'none'})")
    out: dict[str, float] = {}
    for joint in states[name].iter("joint"):
        joint_name, value = joint.get("name"), joint.get("value")
        if joint_name is None:
            raise DescriptionError(f"{srdf_path}: group state '{name}' has a joint without a name")
        try:
            if value is None:
                raise ValueError("no value")
            out[joint_name] = float(value)
        except (TypeError, ValueError):
            raise DescriptionError(
                f"{srdf_path}: group state '{name}', joint '{joint.get('name')}' has no numeric value"
            ) from None
    return out


def default_tool_link(urdf_path: Path) -> str:
    """The last link of the longest chain of the URDF (ties: the later in the file)."""
    root = ET.parse(urdf_path).getroot()
    links = [link_name for link in root.iter("link") if (link_name := link.get("name")) is not None]
    parent_of: dict[str, str] = {}
    for joint in root.iter("joint"):
        p, c = joint.find("parent"), joint.find("child")
        child, parent = (c.get("link") if c is not None else None), (p.get("link") if p is not None else None)
        if child is not None and parent is not None:
            parent_of[child] = parent
    best, best_depth = links[-1] if links else "", -1
    for name in links:
        depth, cur, seen = 0, name, set()
        while cur in parent_of and cur not in seen:
            seen.add(cur)
            cur = parent_of[cur]
            depth += 1
        if depth >= best_depth:
            best, best_depth = name, depth
    return best
