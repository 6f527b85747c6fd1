"""A capsule that encloses a collision element: the segments the forcelets see.

For a box or a mesh (its vertices; a box's 8 corners), in the link frame:

1. candidate axes: the principal axes of inertia of the vertices' convex hull (a solid; the
   smallest capsule on 17 of the 21 bundled meshes, docs/MEASUREMENTS.md § capsule-fit-meshes),
   the principal axes of the vertices themselves (PCA), and the link frame's axes;
2. for each axis u, the radius is that of the smallest circle holding the vertices projected
   onto the plane normal to u (Welzl's algorithm on their 2-D convex hull); its centre places
   the axis line;
3. the half-lengths: a vertex at axial coordinate t and distance ρ from the line lies inside
   a capsule ending at t₁ when t − √(r² − ρ²) ≤ t₁ (the end cap counts), so
   t₁ = max(t − √(r² − ρ²)), t₀ = min(t + √(r² − ρ²)); when t₀ > t₁ the capsule is a sphere;
4. the candidate with the smallest capsule volume wins.

A sphere is a capsule of zero length; a cylinder keeps the rule it had (``enclosing``: its
axis, ``inscribed``: the axis shortened by r at each end). The capsule encloses every
vertex exactly up to rounding (the radius is padded by ``PAD_M``). A convex hull of the
vertices holds the geometry, and a capsule is convex, so enclosing the vertices encloses it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

from robots.collision_geometry import CollisionElement, support_points_element, to_link

PAD_M = 1e-12  # rounding margin added to every fitted radius


class CapsuleFit(NamedTuple):
    """A capsule in the link frame: axis from ``a_link_m`` to ``b_link_m``, radius ``radius_m``."""

    a_link_m: np.ndarray
    b_link_m: np.ndarray
    radius_m: float

    @property
    def volume_m3(self) -> float:
        length = float(np.linalg.norm(self.b_link_m - self.a_link_m))
        return math.pi * self.radius_m**2 * length + 4.0 / 3.0 * math.pi * self.radius_m**3


def _circle_two(a, b):
    c = 0.5 * (a + b)
    return c, float(np.linalg.norm(a - c))


def _circle_three(a, b, c):
    d = 2.0 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    if abs(d) < 1e-18:  # collinear: the widest pair
        pairs = [(a, b), (a, c), (b, c)]
        return max((_circle_two(p, q) for p, q in pairs), key=lambda cr: cr[1])
    a2, b2, c2 = a @ a, b @ b, c @ c
    ux = (a2 * (b[1] - c[1]) + b2 * (c[1] - a[1]) + c2 * (a[1] - b[1])) / d
    uy = (a2 * (c[0] - b[0]) + b2 * (a[0] - c[0]) + c2 * (b[0] - a[0])) / d
    centre = np.array([ux, uy])
    return centre, float(max(np.linalg.norm(p - centre) for p in (a, b, c)))


def smallest_circle(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius of the smallest circle holding 2-D ``points`` (Welzl, iterative)."""
    pts = np.asarray(points, dtype=float)
    if len(pts) >= 4:
        try:
            pts = pts[ConvexHull(pts).vertices]
        except QhullError:  # degenerate (collinear): every point matters
            pass
    pts = pts[np.random.default_rng(0).permutation(len(pts))]
    tol = 1e-14
    centre, r = pts[0].copy(), 0.0
    for i in range(1, len(pts)):
        if np.linalg.norm(pts[i] - centre) <= r + tol:
            continue
        centre, r = pts[i].copy(), 0.0
        for j in range(i):
            if np.linalg.norm(pts[j] - centre) <= r + tol:
                continue
            centre, r = _circle_two(pts[i], pts[j])
            for k in range(j):
                if np.linalg.norm(pts[k] - centre) <= r + tol:
                    continue
                centre, r = _circle_three(pts[i], pts[j], pts[k])
    # exact radius over all points (the tolerance above may have let one sit a hair outside)
    return centre, float(np.max(np.linalg.norm(np.asarray(points) - centre, axis=1)))


def _basis(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(u, e1)


def fit_points_along(points: np.ndarray, u: np.ndarray) -> CapsuleFit:
    """The smallest enclosing capsule of ``points`` (N, 3) whose axis is along unit ``u``."""
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    e1, e2 = _basis(u)
    planar = np.column_stack([points @ e1, points @ e2])
    centre2, r = smallest_circle(planar)
    r += PAD_M
    line_point = centre2[0] * e1 + centre2[1] * e2
    t = points @ u
    rho = np.linalg.norm(planar - centre2, axis=1)
    s = np.sqrt(np.maximum(r * r - rho * rho, 0.0))
    t1 = float(np.max(t - s))
    t0 = float(np.min(t + s))
    if t0 > t1:
        t0 = t1 = 0.5 * (t0 + t1)
    return CapsuleFit(line_point + t0 * u, line_point + t1 * u, float(r))


def candidate_axes(points: np.ndarray) -> list[np.ndarray]:
    """Hull inertia axes, vertex PCA axes, the frame's axes (see the module docstring)."""
    axes = []
    if len(points) >= 4:
        try:
            hull = trimesh.convex.convex_hull(points)
            if hull.volume > 0:
                axes += list(hull.principal_inertia_vectors)
        except (QhullError, ValueError):  # flat point sets have no solid hull
            pass
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    axes += [vt[k] for k in range(min(3, len(vt)))]
    axes += list(np.eye(3))
    return [a / np.linalg.norm(a) for a in axes if np.linalg.norm(a) > 0]


def fit_points(points: np.ndarray) -> CapsuleFit:
    """The smallest-volume enclosing capsule of ``points`` over the candidate axes."""
    points = np.asarray(points, dtype=float)
    if len(points) > 8:  # the hull's vertices decide (a capsule is convex)
        try:
            points = points[ConvexHull(points).vertices]
        except QhullError:  # flat or degenerate: keep them all
            pass
    fits = [fit_points_along(points, u) for u in candidate_axes(points)]
    return min(fits, key=lambda f: f.volume_m3)


def fit_element(element: CollisionElement, cylinder_fit: str = "enclosing") -> CapsuleFit:
    """The capsule of one collision element, link frame (see the module docstring)."""
    R, p = element.R_link_element, element.p_link_element
    if element.kind == "cylinder":
        half_axis = 0.5 * element.length_m
        if cylinder_fit == "inscribed":
            half_axis = max(0.0, half_axis - element.radius_m)
        half = half_axis * R[:, 2]
        return CapsuleFit(p - half, p + half, element.radius_m)
    if element.kind == "sphere":
        return CapsuleFit(p.copy(), p.copy(), element.radius_m)
    return fit_points(to_link(element, support_points_element(element)))


def enclosing_points_link(element: CollisionElement) -> np.ndarray:
    """Points (N, 3), link frame, whose convex hull holds the element: a box's corners, a mesh's
    vertices, a cylinder's circumscribed 64-gon prism, a sphere's circumscribed polyhedron (an
    icosphere scaled so that its faces lie at r from the centre, or beyond)."""
    if element.kind in ("box", "mesh"):
        return to_link(element, support_points_element(element))
    if element.kind == "cylinder":
        n = 64
        phi = np.arange(n) * (2.0 * np.pi / n)
        rho = element.radius_m / math.cos(math.pi / n)
        ring = np.column_stack([rho * np.cos(phi), rho * np.sin(phi)])
        pts = np.vstack(
            [np.column_stack([ring, np.full(n, z)]) for z in (-0.5 * element.length_m, 0.5 * element.length_m)]
        )
        return to_link(element, pts)
    ico = trimesh.creation.icosphere(subdivisions=2)
    inradius = float(np.min(np.einsum("ij,ij->i", ico.face_normals, ico.triangles[:, 0])))
    return to_link(element, np.asarray(ico.vertices) * (element.radius_m / inradius) * (1.0 + 1e-12))


def fit_merged(elements: list[CollisionElement] | tuple[CollisionElement, ...]) -> CapsuleFit:
    """One capsule around several elements of a link (a description's ``merged_links``): the
    fit of :func:`fit_points` on the points of :func:`enclosing_points_link` of all of them."""
    return fit_points(np.vstack([enclosing_points_link(e) for e in elements]))


def _distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    denom = float(ab @ ab)
    t = np.zeros(len(points)) if denom == 0.0 else np.clip((points - a) @ ab / denom, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def outside_m(points_link: np.ndarray, capsule: CapsuleFit) -> np.ndarray:
    """How far each point lies outside the capsule (≤ 0 inside)."""
    return _distance_to_segment(points_link, capsule.a_link_m, capsule.b_link_m) - capsule.radius_m


def slack_m(
    element: CollisionElement, capsule: CapsuleFit, cylinder_fit: str = "enclosing", fitted: bool = True
) -> float:
    """How far the element can stick out of ``capsule`` (0 when it is enclosed).

    A fitted capsule of a box, mesh or sphere encloses it (0); a fitted cylinder capsule
    encloses it, or (``inscribed``) lets its rims out by r(√2 − 1). For a capsule given in
    the description (``fitted=False``) it is measured: the largest excess of a vertex (box,
    mesh), of the sphere, or of the cylinder's rims (720 points each, plus the chord error).
    """
    if fitted:
        if element.kind == "cylinder":
            axis_len = float(np.linalg.norm(capsule.b_link_m - capsule.a_link_m))
            enclosed = axis_len >= element.length_m - 1e-12
            return 0.0 if enclosed else element.radius_m * (np.sqrt(2.0) - 1.0)
        return 0.0
    R, p = element.R_link_element, element.p_link_element
    if element.kind == "sphere":
        excess = outside_m(p[None, :], capsule)[0] + element.radius_m
        return float(max(0.0, excess))
    if element.kind == "cylinder":
        n = 720
        phi = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
        rim = []
        for z in (-0.5 * element.length_m, 0.5 * element.length_m):
            rim.append(np.column_stack([element.radius_m * np.cos(phi), element.radius_m * np.sin(phi), np.full(n, z)]))
        pts = np.vstack(rim) @ R.T + p
        chord = element.radius_m * (1.0 - math.cos(math.pi / n))
        return float(max(0.0, outside_m(pts, capsule).max() + chord))
    return float(max(0.0, outside_m(to_link(element, support_points_element(element)), capsule).max()))
