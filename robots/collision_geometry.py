"""The URDF's own collision geometry: one :class:`CollisionElement` per ``<collision>``.

Each element is in its link's frame (its ``<origin>`` applied), of one URDF kind:
``cylinder`` (radius, length along its z), ``sphere`` (radius), ``box`` (size), or
``mesh`` (vertices and faces, scaled, loaded with trimesh from the resolved file).
:func:`support_points_link` gives the points whose convex hull contains the geometry
(the capsule fit and the enclosure test read them); :func:`fcl_geometry` the
python-fcl shape the referee checks (meshes as BVH models, primitives as primitives).
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import fcl
import numpy as np
import pinocchio as pin
import trimesh

from robots.robot_data import RobotDataError, resolve_uri

KINDS = ("cylinder", "sphere", "box", "mesh")


class CollisionGeometryError(ValueError):
    """A collision element could not be read (unknown kind, missing mesh, bad numbers)."""


@dataclass(frozen=True, eq=False)
class CollisionElement:
    """One URDF collision element, in its link's frame."""

    name: str  # the segment it becomes: the link's name, ``link_k`` for its k-th element (k ≥ 1)
    link: str
    kind: str  # one of KINDS
    R_link_element: np.ndarray  # (3, 3) the element's frame (its <origin>) in the link frame
    p_link_element: np.ndarray  # (3,)
    radius_m: float = 0.0  # cylinder, sphere
    length_m: float = 0.0  # cylinder
    size_m: np.ndarray | None = None  # box (3,)
    mesh_path: Path | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    @property
    def box_size_m(self) -> np.ndarray:
        """The box's edge lengths (3,) (only for ``kind == "box"``)."""
        if self.size_m is None:
            raise ValueError(f"collision element {self.name}: a {self.kind} has no box size")
        return self.size_m

    def mesh(self) -> trimesh.Trimesh:
        """The mesh, scaled, in the element frame (only for ``kind == "mesh"``)."""
        return _load_mesh(str(self.mesh_path), self.scale)


@functools.cache
def _load_mesh(path: str, scale: tuple[float, float, float]) -> trimesh.Trimesh:
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds on unreadable files
        raise CollisionGeometryError(f"cannot read collision mesh {path}: {exc}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.vertices) == 0:
        raise CollisionGeometryError(f"collision mesh {path} holds no triangles")
    mesh = mesh.copy()
    mesh.vertices = np.asarray(mesh.vertices, dtype=float) * np.asarray(scale, dtype=float)
    return mesh


def _floats(text: str | None, n: int, what: str, default: str | None = None) -> np.ndarray:
    raw = text if text is not None else default
    if raw is None:
        raise CollisionGeometryError(f"{what} is missing")
    try:
        values = np.array([float(v) for v in raw.split()])
    except ValueError:
        raise CollisionGeometryError(f"{what} must be {n} numbers, got '{raw}'") from None
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise CollisionGeometryError(f"{what} must be {n} finite numbers, got '{raw}'")
    return values


def parse_collision_elements(urdf_path: Path, package_dirs: tuple[Path, ...] = ()) -> list[CollisionElement]:
    """Every ``<collision>`` of every link of the URDF, in file order."""
    root = ET.parse(urdf_path).getroot()
    out = []
    for link in root.iter("link"):
        lname = link.get("name")
        for k, col in enumerate(link.findall("collision")):
            where = f"{urdf_path}: link '{lname}', collision element {k}"
            origin = col.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, 3, f"{where}: origin xyz", "0 0 0")
            rpy = _floats(origin.get("rpy") if origin is not None else None, 3, f"{where}: origin rpy", "0 0 0")
            R = pin.rpy.rpyToMatrix(*rpy)
            geometry = col.find("geometry")
            shape = None if geometry is None or len(geometry) == 0 else geometry[0]
            name = lname if k == 0 else f"{lname}_{k}"
            if shape is None or shape.tag not in KINDS:
                raise CollisionGeometryError(
                    f"{where}: geometry must be one of {', '.join(KINDS)}, "
                    f"got {shape.tag if shape is not None else 'nothing'}"
                )
            common = dict(name=name, link=lname, kind=shape.tag, R_link_element=R, p_link_element=xyz)
            if shape.tag == "cylinder":
                r = _floats(shape.get("radius"), 1, f"{where}: cylinder radius")[0]
                length = _floats(shape.get("length"), 1, f"{where}: cylinder length")[0]
                element = CollisionElement(**common, radius_m=float(r), length_m=float(length))
            elif shape.tag == "sphere":
                r = _floats(shape.get("radius"), 1, f"{where}: sphere radius")[0]
                element = CollisionElement(**common, radius_m=float(r))
            elif shape.tag == "box":
                element = CollisionElement(**common, size_m=_floats(shape.get("size"), 3, f"{where}: box size"))
            else:
                filename = shape.get("filename")
                if not filename:
                    raise CollisionGeometryError(f"{where}: mesh without a filename")
                try:
                    path = resolve_uri(filename, urdf_path.parent, package_dirs)
                except RobotDataError as exc:
                    raise CollisionGeometryError(f"{where}: {exc}") from None
                if not path.is_file():
                    raise CollisionGeometryError(f"{where}: mesh file not found: {path}")
                sx, sy, sz = (float(v) for v in _floats(shape.get("scale"), 3, f"{where}: mesh scale", "1 1 1"))
                scale = (sx, sy, sz)
                element = CollisionElement(**common, mesh_path=path, scale=scale)
            if element.kind in ("cylinder", "sphere") and not element.radius_m > 0:
                raise CollisionGeometryError(f"{where}: radius must be positive")
            if element.kind == "cylinder" and not element.length_m > 0:
                raise CollisionGeometryError(f"{where}: length must be positive")
            if element.kind == "box" and not np.all(element.box_size_m > 0):
                raise CollisionGeometryError(f"{where}: box size must be positive")
            out.append(element)
    return out


def support_points_element(element: CollisionElement) -> np.ndarray:
    """Points (N, 3), element frame, whose convex hull holds a box or mesh; its corners/vertices."""
    if element.kind == "box":
        h = 0.5 * element.box_size_m
        return np.array([[sx * h[0], sy * h[1], sz * h[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    if element.kind == "mesh":
        return np.asarray(element.mesh().vertices, dtype=float)
    raise ValueError(f"a {element.kind} is given by its parameters, not by points")


def to_link(element: CollisionElement, points_element: np.ndarray) -> np.ndarray:
    return points_element @ element.R_link_element.T + element.p_link_element


def mesh_is_closed(element: CollisionElement) -> bool:
    """A mesh whose triangles, with coincident vertices merged, close a volume."""
    mesh = element.mesh()
    return bool(trimesh.Trimesh(mesh.vertices, mesh.faces, process=True).is_volume)


def element_volume_m3(element: CollisionElement) -> float:
    """The volume of the element (a mesh: trimesh's, meaningful when it is closed)."""
    if element.kind == "cylinder":
        return float(np.pi * element.radius_m**2 * element.length_m)
    if element.kind == "sphere":
        return float(4.0 / 3.0 * np.pi * element.radius_m**3)
    if element.kind == "box":
        return float(np.prod(element.box_size_m))
    mesh = element.mesh()
    return float(abs(trimesh.Trimesh(mesh.vertices, mesh.faces, process=True).volume))


@functools.cache
def _bvh(path: str, scale: tuple[float, float, float]) -> fcl.BVHModel:
    mesh = _load_mesh(path, scale)
    bvh = fcl.BVHModel()
    bvh.beginModel(len(mesh.vertices), len(mesh.faces))
    bvh.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int32))
    bvh.endModel()
    return bvh


CLUSTER_TRIANGLES = 32  # at most this many triangles per cluster of :func:`triangle_clusters`
BALL_RADIUS_M = 0.003  # a triangle larger than this is covered by the balls of its sub-triangles ...
BALLS_PER_TRIANGLE = 3  # ... doubled until the mesh has at most this many balls per triangle


class TriangleClusters(NamedTuple):
    """A mesh cut into small clusters of nearby triangles for the referee's exact culling
    (element frame). Each cluster's triangles are covered by balls (a triangle by the ball about
    its centroid that holds it, or, when that is wider than a ball radius (``BALL_RADIUS_M``,
    doubled until there are at most ``BALLS_PER_TRIANGLE`` balls per triangle), by those of
    its sub-triangles on a regular grid), in cluster order: cluster c holds balls
    ``start[c]:start[c + 1]``. Each cluster has its own BVH model, shared by every user, who
    places it in an fcl object of its own."""

    vertices: np.ndarray  # (V, 3) the mesh's distinct vertices
    centre: np.ndarray  # (B, 3) each ball's centre, cluster order
    radius_m: np.ndarray  # (B,)
    start: np.ndarray  # (C,) int, the first ball of each cluster
    cluster_centre: np.ndarray  # (C, 3) a ball holding each cluster's balls: its centre ...
    cluster_radius_m: np.ndarray  # (C,) ... and radius
    mesh_centre: np.ndarray  # (3,) a ball holding the whole mesh: its centre ...
    mesh_radius_m: float  # ... and radius
    models: tuple  # (C,) fcl.BVHModel of each cluster's triangles, element frame
    triangles: np.ndarray  # (F, 3, 3) every triangle's corners, element frame
    triangle_centre: np.ndarray  # (F, 3) a ball holding each triangle: its centroid ...
    triangle_radius_m: np.ndarray  # (F,) ... and its farthest corner's distance


def _split(centres: np.ndarray, index: np.ndarray, size: int) -> list[np.ndarray]:
    """Triangles ``index`` cut at the median of their centroids' widest axis until ≤ ``size``."""
    if len(index) <= size:
        return [index]
    pts = centres[index]
    axis = int(np.argmax(pts.max(axis=0) - pts.min(axis=0)))
    order = index[np.argsort(pts[:, axis], kind="stable")]
    half = len(order) // 2
    return _split(centres, order[:half], size) + _split(centres, order[half:], size)


def _sub_triangles(m: int) -> np.ndarray:
    """Barycentric coordinates (m², 3, 3) of the m² congruent sub-triangles of a triangle."""
    out = []
    for i in range(m):
        for j in range(m - i):
            out.append([(i, j), (i + 1, j), (i, j + 1)])
            if i + j < m - 1:
                out.append([(i + 1, j), (i + 1, j + 1), (i, j + 1)])
    ij = np.array(out, dtype=float) / m  # (m², 3, 2): weights of b and c
    return np.concatenate([1.0 - ij.sum(axis=2, keepdims=True), ij], axis=2)


def _covering_balls(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Balls (centres, radii, triangle index) that together hold each triangle of ``tri`` (F, 3, 3)."""
    centre = tri.mean(axis=1)
    radius = np.linalg.norm(tri - centre[:, None, :], axis=2).max(axis=1)
    ball_m = BALL_RADIUS_M
    while np.sum(np.maximum(1, np.ceil(radius / ball_m)) ** 2) > BALLS_PER_TRIANGLE * len(tri):
        ball_m *= 2.0
    m = np.maximum(1, np.ceil(radius / ball_m)).astype(int)
    centres, radii, owners = [], [], []
    for k in np.unique(m):
        index = np.flatnonzero(m == k)
        if k == 1:
            centres.append(centre[index])
            radii.append(radius[index])
            owners.append(index)
            continue
        sub = np.einsum("spv,fvx->fspx", _sub_triangles(int(k)), tri[index])  # (f, m², 3, 3)
        c = sub.mean(axis=2)
        centres.append(c.reshape(-1, 3))
        radii.append(np.linalg.norm(sub - c[:, :, None, :], axis=3).max(axis=2).reshape(-1))
        owners.append(np.repeat(index, sub.shape[1]))
    return np.concatenate(centres), np.concatenate(radii), np.concatenate(owners)


@functools.cache
def _triangle_clusters(path: str, scale: tuple[float, float, float]) -> TriangleClusters:
    mesh = _load_mesh(path, scale)
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int32)
    tri = vertices[faces]
    clusters = _split(tri.mean(axis=1), np.arange(len(faces)), CLUSTER_TRIANGLES)
    models = []
    for members in clusters:
        used, local = np.unique(faces[members], return_inverse=True)
        bvh = fcl.BVHModel()
        bvh.beginModel(len(used), len(members))
        bvh.addSubModel(vertices[used], local.reshape(-1, 3).astype(np.int32))
        bvh.endModel()
        models.append(bvh)
    cluster_of = np.empty(len(faces), dtype=np.int64)
    for c, members in enumerate(clusters):
        cluster_of[members] = c
    centre, radius, owner = _covering_balls(tri)
    order = np.argsort(cluster_of[owner], kind="stable")
    start = np.searchsorted(cluster_of[owner][order], np.arange(len(clusters)))
    corners = np.unique(vertices, axis=0)  # the upper bound reads each distinct vertex once
    centre, radius = centre[order], radius[order]
    ends = np.append(start[1:], len(centre))
    cluster_centre = np.array([centre[a:b].mean(axis=0) for a, b in zip(start, ends)])
    cluster_radius = np.array(
        [
            np.max(np.linalg.norm(centre[a:b] - cc, axis=1) + radius[a:b])
            for a, b, cc in zip(start, ends, cluster_centre)
        ]
    )
    mesh_centre = 0.5 * (corners.min(axis=0) + corners.max(axis=0))
    mesh_radius = float(np.max(np.linalg.norm(corners - mesh_centre, axis=1)))
    tri_centre = tri.mean(axis=1)
    tri_radius = np.linalg.norm(tri - tri_centre[:, None, :], axis=2).max(axis=1)
    return TriangleClusters(
        corners,
        centre,
        radius,
        start,
        cluster_centre,
        cluster_radius,
        mesh_centre,
        mesh_radius,
        tuple(models),
        np.ascontiguousarray(tri),
        tri_centre,
        tri_radius,
    )


def triangle_clusters(element: CollisionElement) -> TriangleClusters:
    """The mesh's :class:`TriangleClusters` (built once per mesh file and scale)."""
    return _triangle_clusters(str(element.mesh_path), element.scale)


def fcl_geometry(element: CollisionElement):
    """The python-fcl shape of the element, in the element frame (a mesh's BVH is built once)."""
    if element.kind == "cylinder":
        return fcl.Cylinder(element.radius_m, element.length_m)
    if element.kind == "sphere":
        return fcl.Sphere(element.radius_m)
    if element.kind == "box":
        return fcl.Box(*element.box_size_m)
    return _bvh(str(element.mesh_path), element.scale)
