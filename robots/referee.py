"""The collision referee: exact checks of the URDF collision geometry against obstacles.

This is the independent judge of whether a movement collided. It uses
python-fcl on the robot's own URDF collision geometry (cylinders, spheres and boxes as
fcl primitives, meshes as BVH models: robots/collision_geometry.py), not the forcelets'
capsule model, and the obstacles' exact shapes. It judges the collision elements of the
links that carry segments, one fcl object per element. A BVH model is a surface: in
contact its distance is 0 (fcl gives no penetration depth for meshes) and an obstacle
wholly inside a closed mesh is not seen, which a movement cannot reach without first
crossing the surface, where the referee is asked at every step.

Meshes are judged fast and exactly (docs/MEASUREMENTS.md § referee-exact-culling): a mesh's
distance to a convex obstacle is bounded from below, ball by ball of balls that cover its
triangles (robots/collision_geometry.py, :class:`TriangleClusters`), by the obstacle's distance
to the ball's centre less its radius (the distance to a convex set changes by at most the step),
and from above by the obstacle's distance to the nearest vertex. A pair whose lower bound exceeds 0 and
the nearest distance (or upper bound) found is not computed: it cannot touch and cannot be
the nearest. A pair that is computed is asked of fcl's collide on the whole mesh (cheap: it
stops at the first contact); apart, a large mesh's distance is the least over its clusters of
triangles, nearest bound first, while a cluster's bound is within the nearest found: the
nearest triangle is among them, so the answer is the whole mesh's.

:meth:`CollisionReferee.clears` answers a cheaper question, with no fcl call for a mesh: is the
robot certainly farther than a threshold? A triangle's distance is bounded from below in the
obstacle's frame (:func:`triangle_lower_bound`; a triangle it cannot clear is split), so that the
verdict can leave out the steps that cannot hold its minimum (docs/MEASUREMENTS.md
§ verdict-triangle-bounds). The clearance it reports is always fcl's.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import fcl
import numpy as np

from robots._jit import njit
from robots.chain import ChainScratch, UnsupportedChain, link_arrays, link_poses, robot_chain
from robots.collision_geometry import fcl_geometry, triangle_clusters
from robots.geometry import Box, Cylinder, Obstacle, Sphere, rotation_from_z
from robots.model import Robot

# margin on every bound comparison (m): above the rounding of the bounds and the tolerance of
# fcl's distances (GJK, ~1e-6 m), so that a pair or triangle is left out only when it is clearly
# beyond the nearest
CULL_MARGIN_M = 1e-5

# a mesh of more triangles than this has its distance computed from its clusters of triangles;
# a smaller one from its whole BVH (the Panda's and UR5's, 200 to 1,200 triangles, are as fast whole)
CLUSTERED_ABOVE_TRIANGLES = 2000

_SPHERE, _CYLINDER, _BOX = 0, 1, 2


@dataclass(frozen=True)
class ClearanceReport:
    """The nearest (segment, obstacle) pair for one configuration.

    ``clearance_m`` is the signed distance: positive apart, zero touching,
    negative the penetration depth (a mesh in contact: zero, fcl has no depth for it).
    ``link`` names the segment (its link, ``link_k`` for the link's k-th collision element).
    """

    clearance_m: float
    link: str
    obstacle_index: int
    in_collision: bool


def _fcl_shape(obstacle: Obstacle):
    if isinstance(obstacle, Cylinder):
        return fcl.Cylinder(obstacle.radius, obstacle.length), rotation_from_z(obstacle.axis)
    if isinstance(obstacle, Sphere):
        return fcl.Sphere(obstacle.radius), np.eye(3)
    if isinstance(obstacle, Box):
        return fcl.Box(*obstacle.size), obstacle.rotation
    raise TypeError(f"unsupported obstacle shape: {type(obstacle).__name__}")


def _shape_params(obstacle: Obstacle) -> tuple[int, np.ndarray]:
    """The obstacle's kind and its half extents (sphere: r; cylinder: r, half length; box: half edges)."""
    if isinstance(obstacle, Sphere):
        return _SPHERE, np.array([obstacle.radius])
    if isinstance(obstacle, Cylinder):
        return _CYLINDER, np.array([obstacle.radius, 0.5 * obstacle.length])
    return _BOX, 0.5 * np.asarray(obstacle.size, dtype=float)


@njit
def _outside_distance(x0, x1, x2, kind, params):
    """Distance of a point, in the obstacle's frame (centre at 0, axis z), to the solid obstacle: 0 inside."""
    if kind == _SPHERE:
        return max(math.sqrt(x0 * x0 + x1 * x1 + x2 * x2) - params[0], 0.0)
    if kind == _CYLINDER:
        dr = max(math.sqrt(x0 * x0 + x1 * x1) - params[0], 0.0)
        da = max(abs(x2) - params[1], 0.0)
        return math.sqrt(dr * dr + da * da)
    e0 = max(abs(x0) - params[0], 0.0)
    e1 = max(abs(x1) - params[1], 0.0)
    e2 = max(abs(x2) - params[2], 0.0)
    return math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)


@njit
def _outside_mapped(x, M, t, kind, params):
    """:func:`_outside_distance` of point ``x`` mapped into the obstacle's frame by x ↦ M x + t."""
    return _outside_distance(M[0, 0] * x[0] + M[0, 1] * x[1] + M[0, 2] * x[2] + t[0],
                             M[1, 0] * x[0] + M[1, 1] * x[1] + M[1, 2] * x[2] + t[1],
                             M[2, 0] * x[0] + M[2, 1] * x[1] + M[2, 2] * x[2] + t[2], kind, params)


@njit
def mesh_bounds(vertices, centre, radius, start, cluster_centre, cluster_radius, M, t, kind, params, margin,
                lower_cluster):
    """Bounds of a mesh's distance to an obstacle (:class:`robots.collision_geometry.TriangleClusters`'
    arrays; points mapped into the obstacle's frame by x ↦ M x + t): returns (lower, upper).

    The upper bound is the nearest vertex's distance. ``lower_cluster`` (C,) receives each
    cluster's lower bound: the least over its balls of the centre's distance less the radius, or,
    for a cluster whose own ball is beyond the upper bound (+ ``margin``), that ball's.
    """
    upper = np.inf
    for v in range(vertices.shape[0]):
        upper = min(upper, _outside_mapped(vertices[v], M, t, kind, params))
    lower = np.inf
    n_clusters = start.shape[0]
    for c in range(n_clusters):
        best = _outside_mapped(cluster_centre[c], M, t, kind, params) - cluster_radius[c]
        if best <= upper + margin:
            end = start[c + 1] if c + 1 < n_clusters else centre.shape[0]
            best = np.inf
            for f in range(start[c], end):
                best = min(best, _outside_mapped(centre[f], M, t, kind, params) - radius[f])
        lower_cluster[c] = best
        lower = min(lower, best)
    return lower, upper


@njit(inline="always")
def _to_obstacle_frame(R_e, p_e, R_o, c_o, M, t):
    """The map of an element's frame into an obstacle's, x_o = M x + t = R_oᵀ (R_e x + p_e − c_o), into
    ``M`` (3, 3) and ``t`` (3,)."""
    for r in range(3):
        for c in range(3):
            M[r, c] = R_o[0, r] * R_e[0, c] + R_o[1, r] * R_e[1, c] + R_o[2, r] * R_e[2, c]
        t[r] = R_o[0, r] * (p_e[0] - c_o[0]) + R_o[1, r] * (p_e[1] - c_o[1]) + R_o[2, r] * (p_e[2] - c_o[2])


@njit(inline="always")
def _place_element(i, link_R, link_p, element_link, R_link_element, p_link_element, ball_centre_link, ball_radius,
                   obs_R, obs_c, obs_kind, obs_params, R_out, p_out, bounds):
    """Element i's world pose into ``R_out[i]``, ``p_out[i]`` (from its link's world pose) and, in
    ``bounds[j]``, the distance to obstacle j of the ball that holds it, less the ball's radius: a lower
    bound of the distance of whatever the ball holds (docs/MEASUREMENTS.md § verdict-segment-restriction)."""
    L = element_link[i]
    for r in range(3):
        for c in range(3):
            R_out[i, r, c] = link_R[L, r, 0] * R_link_element[i, 0, c] + link_R[L, r, 1] * R_link_element[i, 1, c] \
                + link_R[L, r, 2] * R_link_element[i, 2, c]
        p_out[i, r] = link_R[L, r, 0] * p_link_element[i, 0] + link_R[L, r, 1] * p_link_element[i, 1] \
            + link_R[L, r, 2] * p_link_element[i, 2] + link_p[L, r]
    b = ball_centre_link[i]
    x0 = link_R[L, 0, 0] * b[0] + link_R[L, 0, 1] * b[1] + link_R[L, 0, 2] * b[2] + link_p[L, 0]
    x1 = link_R[L, 1, 0] * b[0] + link_R[L, 1, 1] * b[1] + link_R[L, 1, 2] * b[2] + link_p[L, 1]
    x2 = link_R[L, 2, 0] * b[0] + link_R[L, 2, 1] * b[1] + link_R[L, 2, 2] * b[2] + link_p[L, 2]
    for j in range(obs_c.shape[0]):
        d0 = x0 - obs_c[j, 0]
        d1 = x1 - obs_c[j, 1]
        d2 = x2 - obs_c[j, 2]
        Ro = obs_R[j]
        bounds[j] = _outside_distance(Ro[0, 0] * d0 + Ro[1, 0] * d1 + Ro[2, 0] * d2,
                                      Ro[0, 1] * d0 + Ro[1, 1] * d1 + Ro[2, 1] * d2,
                                      Ro[0, 2] * d0 + Ro[1, 2] * d1 + Ro[2, 2] * d2,
                                      obs_kind[j], obs_params[j]) - ball_radius[i]


@njit
def culling_pass(link_R, link_p, element_link, R_link_element, p_link_element, ball_centre_link, ball_radius,
                 is_mesh, vertex_start, vertices, ball_start, centre, radius, cluster_start, cluster_ball_start,
                 cluster_centre, cluster_radius, elements, obs_R, obs_c, obs_kind, obs_params, margin, R_out, p_out,
                 coarse, lower_pair, lower_cluster, candidates):
    """The compiled part of a check, one call, no allocation but a sort's; returns (upper, count).

    For every element i of ``elements``: its world pose ``R_out[i]``, ``p_out[i]`` (from its link's,
    ``link_R``, ``link_p``), and for each obstacle j the distance of the ball that holds it less the
    ball's radius (``coarse``; docs/MEASUREMENTS.md § verdict-segment-restriction). Then, pairs nearest
    ball first, while a ball can hold the nearest pair (within ``margin`` of the upper bound, or in
    contact): a mesh's finer bounds (:func:`mesh_bounds`; its clusters' lower bounds into
    ``lower_cluster[cluster, j]``), a primitive's ball bound. ``lower_pair[i, j]`` receives each pair's
    lower bound (+inf: not a candidate); the upper bound of the nearest distance is the least nearest
    vertex of a mesh and the least distance of a primitive's centre (inside it). ``candidates`` receives
    the count candidate pairs' flat indices (i × obstacles + j), in the order of their lower bounds
    (ties: element, then obstacle). Mesh arrays are those of every element's TriangleClusters,
    concatenated: element i's rows ``*_start[i]:*_start[i + 1]``.
    """
    n_obs = obs_c.shape[0]
    n_pairs = elements.shape[0] * n_obs
    for k in range(elements.shape[0]):
        _place_element(elements[k], link_R, link_p, element_link, R_link_element, p_link_element, ball_centre_link,
                       ball_radius, obs_R, obs_c, obs_kind, obs_params, R_out, p_out, coarse[k * n_obs:(k + 1) * n_obs])
    lower_pair[:, :] = np.inf
    upper = np.inf
    M = np.empty((3, 3))
    t = np.empty(3)
    for f in np.argsort(coarse[:n_pairs], kind="mergesort"):
        bound = coarse[f]
        if bound > margin and bound > upper + margin:
            break  # this pair and every later one: apart, and farther than the nearest
        i = elements[f // n_obs]
        j = f % n_obs
        if not is_mesh[i]:
            lower_pair[i, j] = bound
            upper = min(upper, bound + ball_radius[i])  # the ball's centre is the primitive's
            continue
        _to_obstacle_frame(R_out[i], p_out[i], obs_R[j], obs_c[j], M, t)
        lower, above = mesh_bounds(vertices[vertex_start[i]:vertex_start[i + 1]],
                                   centre[ball_start[i]:ball_start[i + 1]], radius[ball_start[i]:ball_start[i + 1]],
                                   cluster_ball_start[cluster_start[i]:cluster_start[i + 1]],
                                   cluster_centre[cluster_start[i]:cluster_start[i + 1]],
                                   cluster_radius[cluster_start[i]:cluster_start[i + 1]], M, t, obs_kind[j],
                                   obs_params[j], margin, lower_cluster[cluster_start[i]:cluster_start[i + 1], j])
        lower_pair[i, j] = lower
        upper = min(upper, above)
    count = 0
    flat = lower_pair.ravel()
    for f in np.argsort(flat, kind="mergesort"):
        if flat[f] == np.inf:
            break
        candidates[count] = f
        count += 1
    return upper, count


@njit
def _origin_to_segment(a, b):
    """Distance from the origin to the segment ab (points of any dimension)."""
    ab2 = 0.0
    dot = 0.0
    for r in range(a.shape[0]):
        e = b[r] - a[r]
        ab2 += e * e
        dot -= a[r] * e
    u = min(max(dot / ab2, 0.0), 1.0) if ab2 > 0.0 else 0.0
    d2 = 0.0
    for r in range(a.shape[0]):
        x = a[r] + u * (b[r] - a[r])
        d2 += x * x
    return math.sqrt(d2)


@njit
def _origin_to_triangle(a, b, c):
    """Distance from the origin to the triangle abc, in 2 or 3 dimensions: its plane where the origin's
    projection falls inside (3-D; in 2-D: zero inside), else the nearest edge's."""
    if a.shape[0] == 3:
        e00, e01, e02 = b[0] - a[0], b[1] - a[1], b[2] - a[2]  # the edges from a
        e10, e11, e12 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
        n0, n1, n2 = e01 * e12 - e02 * e11, e02 * e10 - e00 * e12, e00 * e11 - e01 * e10
        nn = n0 * n0 + n1 * n1 + n2 * n2
        if nn > 0.0:
            h = -(n0 * a[0] + n1 * a[1] + n2 * a[2]) / nn  # origin = a + s e0 + t e1 + h n
            p0, p1, p2 = -a[0] - h * n0, -a[1] - h * n1, -a[2] - h * n2  # its projection, from a
            d00 = e00 * e00 + e01 * e01 + e02 * e02
            d01 = e00 * e10 + e01 * e11 + e02 * e12
            d11 = e10 * e10 + e11 * e11 + e12 * e12
            q0 = p0 * e00 + p1 * e01 + p2 * e02
            q1 = p0 * e10 + p1 * e11 + p2 * e12
            det = d00 * d11 - d01 * d01
            s = (d11 * q0 - d01 * q1) / det
            t = (d00 * q1 - d01 * q0) / det
            if s >= 0.0 and t >= 0.0 and s + t <= 1.0:
                return abs(h) * math.sqrt(nn)
    else:
        cross_ab = a[0] * b[1] - a[1] * b[0]
        cross_bc = b[0] * c[1] - b[1] * c[0]
        cross_ca = c[0] * a[1] - c[1] * a[0]
        if (cross_ab >= 0.0 and cross_bc >= 0.0 and cross_ca >= 0.0) or \
                (cross_ab <= 0.0 and cross_bc <= 0.0 and cross_ca <= 0.0):
            if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) != 0.0:
                return 0.0
    return min(_origin_to_segment(a, b), _origin_to_segment(b, c), _origin_to_segment(c, a))


@njit
def triangle_lower_bound(v, kind, params):
    """A lower bound of the distance from the triangle ``v`` (3, 3), in the obstacle's frame (centre at
    0, axis z), to the solid obstacle; exact for a sphere. A cylinder's distance is √(d_r² + d_a²)
    at the nearest point, and the least of a sum is at least the sum of the leasts: d_r, the radial
    gap, is at least the triangle's distance from the axis (its projection on the xy plane, from
    the origin) less the radius; d_a, the axial gap, is the gap of its z range to the cylinder's. A
    box likewise, the gaps of the triangle's range along each axis. Exact where the nearest point
    faces a side or a cap (a face), loose only toward a rim (an edge)."""
    if kind == _SPHERE:
        return max(_origin_to_triangle(v[0], v[1], v[2]) - params[0], 0.0)
    if kind == _CYLINDER:
        radial = max(_origin_to_triangle(v[0, :2], v[1, :2], v[2, :2]) - params[0], 0.0)
        axial = max(min(v[0, 2], v[1, 2], v[2, 2]) - params[1], -params[1] - max(v[0, 2], v[1, 2], v[2, 2]), 0.0)
        return math.sqrt(radial * radial + axial * axial)
    d2 = 0.0
    for r in range(3):
        gap = max(min(v[0, r], v[1, r], v[2, r]) - params[r], -params[r] - max(v[0, r], v[1, r], v[2, r]), 0.0)
        d2 += gap * gap
    return math.sqrt(d2)


SPLIT_DEPTH = 8  # mesh_clears splits a triangle it cannot clear into 4, down to 1/256 of its size ...
SPLIT_BUDGET = 4096  # ... and gives up (a check decides) after this many triangles and parts of triangles


@njit
def mesh_clears(triangles, centre, radius, R_e, p_e, R_o, c_o, kind, params, threshold):
    """True when every triangle of a mesh (element frame, at world pose ``R_e``, ``p_e``) is certainly
    farther than ``threshold`` from the obstacle at (``R_o``, ``c_o``): by its ball (``centre``,
    ``radius``), else by :func:`triangle_lower_bound`, else by those of its four halves-by-midpoints,
    down to ``SPLIT_DEPTH`` (toward a rim or an edge, a triangle's nearest radial and axial points lie
    apart; a smaller one's lie closer), within ``SPLIT_BUDGET`` bounds in all. No fcl call, no
    allocation but its work arrays (docs/MEASUREMENTS.md § verdict-triangle-bounds)."""
    M = np.empty((3, 3))
    t = np.empty(3)
    _to_obstacle_frame(R_e, p_e, R_o, c_o, M, t)
    size = 3 * SPLIT_DEPTH + 2  # depth first: at most 3 siblings wait at each level
    stack = np.empty((size, 3, 3))
    depth = np.empty(size, dtype=np.int64)
    v = np.empty((3, 3))
    budget = SPLIT_BUDGET
    for f in range(triangles.shape[0]):
        if _outside_mapped(centre[f], M, t, kind, params) - radius[f] > threshold:
            continue
        for k in range(3):
            x = triangles[f, k]
            for r in range(3):
                stack[0, k, r] = M[r, 0] * x[0] + M[r, 1] * x[1] + M[r, 2] * x[2] + t[r]
        depth[0] = 0
        top = 1
        while top > 0:
            top -= 1
            level = depth[top]
            for k in range(3):
                for r in range(3):
                    v[k, r] = stack[top, k, r]
            budget -= 1
            if triangle_lower_bound(v, kind, params) > threshold:
                continue
            if level == SPLIT_DEPTH or budget <= 0:
                return False
            # the four halves: a corner and its two edge midpoints (three), the midpoints (one)
            for k in range(4):
                for c in range(3):
                    for r in range(3):
                        if k == 3:
                            stack[top, c, r] = 0.5 * (v[c, r] + v[(c + 1) % 3, r])
                        elif c == k:
                            stack[top, c, r] = v[k, r]
                        else:
                            stack[top, c, r] = 0.5 * (v[k, r] + v[c, r])
                depth[top] = level + 1
                top += 1
    return True


@njit
def clears_pass(link_R, link_p, element_link, R_link_element, p_link_element, ball_centre_link, ball_radius,
                is_mesh, triangle_start, triangles, triangle_centre, triangle_radius, elements, obs_R, obs_c, obs_kind,
                obs_params, threshold, R_out, p_out, primitives):
    """The compiled part of :meth:`CollisionReferee.clears`: places the elements (as :func:`culling_pass`)
    and returns (False, 0) as soon as a mesh cannot be cleared of ``threshold`` (:func:`mesh_clears`),
    else (True, count): the count pairs left for fcl, primitives whose ball is within it, written as flat
    indices (element × obstacles + obstacle) into ``primitives``."""
    n_obs = obs_c.shape[0]
    count = 0
    bounds = np.empty(n_obs)
    for k in range(elements.shape[0]):
        i = elements[k]
        _place_element(i, link_R, link_p, element_link, R_link_element, p_link_element, ball_centre_link, ball_radius,
                       obs_R, obs_c, obs_kind, obs_params, R_out, p_out, bounds)
        for j in range(n_obs):
            bound = bounds[j]
            if bound > threshold:
                continue
            if not is_mesh[i]:
                primitives[count] = i * n_obs + j
                count += 1
                continue
            a, e = triangle_start[i], triangle_start[i + 1]
            if not mesh_clears(triangles[a:e], triangle_centre[a:e], triangle_radius[a:e], R_out[i], p_out[i],
                               obs_R[j], obs_c[j], obs_kind[j], obs_params[j], threshold):
                return False, 0
    return True, count


def _element_ball(element) -> tuple[np.ndarray, float]:
    """Centre (element frame) and radius of a ball that holds the element."""
    if element.kind == "mesh":
        tc = triangle_clusters(element)
        return tc.mesh_centre, tc.mesh_radius_m
    if element.kind == "sphere":
        return np.zeros(3), element.radius_m
    if element.kind == "cylinder":
        return np.zeros(3), math.hypot(element.radius_m, 0.5 * element.length_m)
    return np.zeros(3), 0.5 * float(np.linalg.norm(element.size_m))


@dataclass(frozen=True, eq=False)
class _RobotSide:
    """What a referee reads of its robot, built once per robot object (:func:`_robot_side`) and
    shared by its referees, which only read it; what they write (poses, fcl objects) is their own
    (docs/MEASUREMENTS.md § step-us-panda-referee)."""

    segment: tuple[int, ...]  # element → the segment (and link) it belongs to
    is_cylinder: tuple[bool, ...]
    is_mesh: tuple[bool, ...]
    clusters: dict  # mesh element → its TriangleClusters
    clustered: dict  # mesh element → its distance is computed cluster by cluster
    geometries: tuple  # each element's fcl geometry, element frame
    ball_centre_link: np.ndarray  # (E, 3) a ball holding each element: centre in its link's frame
    ball_radius: np.ndarray  # (E,)
    element_link: np.ndarray  # (E,) int, ``segment`` as an array (a segment's link is its element's)
    R_link_element: np.ndarray  # (E, 3, 3)
    p_link_element: np.ndarray  # (E, 3)
    all_elements: np.ndarray  # (E,) int
    is_mesh_array: np.ndarray  # (E,) bool
    # every mesh's TriangleClusters, concatenated (culling_pass): element i's rows *_start[i]:*_start[i + 1]
    vertex_start: np.ndarray  # (E + 1,) int
    vertices: np.ndarray  # (V, 3)
    ball_start: np.ndarray  # (E + 1,) int
    centre: np.ndarray  # (B, 3)
    radius: np.ndarray  # (B,)
    cluster_start: np.ndarray  # (E + 1,) int
    cluster_ball_start: np.ndarray  # (C,) int, each cluster's first ball, counted within its mesh
    cluster_centre: np.ndarray  # (C, 3)
    cluster_radius: np.ndarray  # (C,)
    triangle_start: np.ndarray  # (E + 1,) int
    triangles: np.ndarray  # (F, 3, 3) element frame
    triangle_centre: np.ndarray  # (F, 3)
    triangle_radius: np.ndarray  # (F,)
    chain: object  # robots.chain.ChainArrays, or None: the segment links' poses from pinocchio
    links: object  # robots.chain.LinkArrays of the segment links (with ``chain``)


_SIDES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _robot_side(robot: Robot) -> _RobotSide:
    side = _SIDES.get(robot)
    if side is not None:
        return side
    elements = robot.collision_elements
    segment = tuple(robot.element_segment) or tuple(range(len(elements)))
    balls = [_element_ball(e) for e in elements]
    try:
        chain, links = robot_chain(robot), link_arrays(robot, robot._segment_link_ids)
    except UnsupportedChain:
        chain = links = None
    clusters = {i: triangle_clusters(e) for i, e in enumerate(elements) if e.kind == "mesh"}
    meshes = [clusters.get(i) for i in range(len(elements))]

    def stacked(field: str, tail: tuple[int, ...] = (), dtype=float) -> tuple[np.ndarray, np.ndarray]:
        """The meshes' ``field`` arrays end to end (none for a primitive), and where each element's starts."""
        parts = [np.zeros((0, *tail), dtype=dtype) if tc is None else np.asarray(getattr(tc, field), dtype=dtype)
                 for tc in meshes]
        start = np.cumsum([0] + [len(part) for part in parts]).astype(np.int64)
        return start, np.ascontiguousarray(np.concatenate(parts) if parts else np.zeros((0, *tail), dtype=dtype))

    vertex_start, vertices = stacked("vertices", (3,))
    ball_start, centre = stacked("centre", (3,))
    _, radius = stacked("radius_m")
    cluster_start, cluster_centre = stacked("cluster_centre", (3,))
    _, cluster_radius = stacked("cluster_radius_m")
    _, cluster_ball_start = stacked("start", dtype=np.int64)
    triangle_start, triangles = stacked("triangles", (3, 3))
    _, triangle_centre = stacked("triangle_centre", (3,))
    _, triangle_radius = stacked("triangle_radius_m")
    side = _RobotSide(
        segment=segment,
        is_cylinder=tuple(e.kind == "cylinder" for e in elements),
        is_mesh=tuple(e.kind == "mesh" for e in elements),
        clusters=clusters,
        clustered={i: len(e.mesh().faces) > CLUSTERED_ABOVE_TRIANGLES for i, e in enumerate(elements)
                   if e.kind == "mesh"},
        geometries=tuple(fcl_geometry(e) for e in elements),
        ball_centre_link=np.array([e.R_link_element @ c + e.p_link_element for e, (c, _) in zip(elements, balls)],
                                  dtype=float).reshape(-1, 3),
        ball_radius=np.array([r for _, r in balls], dtype=float),
        element_link=np.array(segment, dtype=np.int64),
        R_link_element=np.array([e.R_link_element for e in elements], dtype=float).reshape(-1, 3, 3),
        p_link_element=np.array([e.p_link_element for e in elements], dtype=float).reshape(-1, 3),
        all_elements=np.arange(len(elements), dtype=np.int64),
        is_mesh_array=np.array([e.kind == "mesh" for e in elements], dtype=np.bool_),
        vertex_start=vertex_start, vertices=vertices, ball_start=ball_start, centre=centre, radius=radius,
        cluster_start=cluster_start, cluster_ball_start=cluster_ball_start, cluster_centre=cluster_centre,
        cluster_radius=cluster_radius, triangle_start=triangle_start, triangles=triangles,
        triangle_centre=triangle_centre, triangle_radius=triangle_radius,
        chain=chain,
        links=links,
    )
    _SIDES[robot] = side
    return side


class CollisionReferee:
    """Exact clearance of a robot's collision geometry to a fixed set of obstacles.

    ``cull=False`` computes every pair on the whole geometry (the plain check the culled one
    is tested against); the answers are the same. A referee is not to be shared between threads;
    referees of the same robot may run in threads of their own.
    """

    def __init__(self, robot: Robot, obstacles: list[Obstacle] | tuple[Obstacle, ...], cull: bool = True):
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.cull = cull
        side = self._side = _robot_side(robot)
        n_elements = len(side.segment)
        self._links: list = [None] * n_elements  # each element's fcl object, made when first placed
        self._cluster_objects: dict = {}  # (mesh element, cluster) → its fcl object, made when first asked
        n_links = len(robot.segments)
        self._link_R = np.zeros((n_links, 3, 3))  # each segment's link, world, at the configuration asked
        self._link_p = np.zeros((n_links, 3))
        self._chain_scratch = ChainScratch.new(robot.n_joints) if side.chain is not None else None
        self._R = np.zeros((n_elements, 3, 3))  # each element's world pose, at the configuration asked
        self._p = np.zeros((n_elements, 3))
        self._wanted = np.zeros(n_links, dtype=bool)  # the segments a check is restricted to
        self._selections: dict = {}  # segments asked → their elements
        self._obstacles = []
        self._obstacle_frames = []  # (rotation, centre, kind, half extents) for the triangle bounds
        for obstacle in self.obstacles:
            shape, rotation = _fcl_shape(obstacle)
            self._obstacles.append(fcl.CollisionObject(shape, fcl.Transform(rotation, obstacle.center)))
            self._obstacle_frames.append((rotation, np.asarray(obstacle.center, dtype=float), *_shape_params(obstacle)))
        self._obs_R = np.array([f[0] for f in self._obstacle_frames], dtype=float).reshape(-1, 3, 3)
        self._obs_c = np.array([f[1] for f in self._obstacle_frames], dtype=float).reshape(-1, 3)
        self._obs_kind = np.array([f[2] for f in self._obstacle_frames], dtype=np.int64)
        self._obs_params = np.zeros((len(self._obstacle_frames), 3))
        for j, f in enumerate(self._obstacle_frames):
            self._obs_params[j, :len(f[3])] = f[3]
        self._distance_request = fcl.DistanceRequest(enable_signed_distance=True)
        self._collision_request = fcl.CollisionRequest()
        n_obs = len(self._obstacles)
        # culling_pass's outputs: the pairs' ball bounds, lower bounds and order, the clusters' bounds
        self._coarse = np.zeros(n_elements * n_obs)
        self._lower_pair = np.zeros((n_elements, n_obs))
        self._candidates = np.zeros(n_elements * n_obs, dtype=np.int64)
        self._lower_cluster = np.zeros((len(side.cluster_centre), n_obs))

    def place_obstacles(self, centers_m) -> None:
        """Move the obstacles (rigidly, their orientation kept) to these centres ((M, 3) m, world): the
        referee of a scene whose obstacles move is asked at each step with their pose at that time."""
        centers = np.asarray(centers_m, dtype=float).reshape(len(self._obstacles), 3)
        for j, (obj, frame) in enumerate(zip(self._obstacles, self._obstacle_frames)):
            c = centers[j].copy()
            obj.setTransform(fcl.Transform(frame[0], c))
            self._obstacle_frames[j] = (frame[0], c, *frame[2:])
            self._obs_c[j] = c  # the compiled ball bounds read the centres from here

    def _place(self, q) -> None:
        """The world pose of every segment's link at ``q``; the elements' follow in :func:`culling_pass`.
        From the compiled chain (pinocchio's placements without its call per frame, tested against
        them), or from pinocchio where the chain is not compiled."""
        side = self._side
        if side.chain is not None:
            chain, links, scratch = side.chain, side.links, self._chain_scratch
            link_poses(chain.parent, chain.placement_R, chain.placement_p, chain.axis, links.joint,
                       links.R_joint_link, links.p_joint_link, np.asarray(q, dtype=float), scratch.R, scratch.o,
                       scratch.M, self._link_R, self._link_p)
            return
        for k, (R, p) in enumerate(self.robot.segment_link_poses(q)):
            self._link_R[k] = R
            self._link_p[k] = p

    def _put(self, i: int) -> None:
        """Place element i's fcl object at its pose (made on first use: most elements are never asked)."""
        R_e, p_e = self._R[i], self._p[i]
        if self._side.is_cylinder[i]:  # placed by its axis, as fcl's cylinder is symmetric about it
            transform = fcl.Transform(rotation_from_z(R_e[:, 2]), p_e)
        else:
            transform = fcl.Transform(R_e, p_e)
        if self._links[i] is None:
            self._links[i] = fcl.CollisionObject(self._side.geometries[i], transform)
        else:
            self._links[i].setTransform(transform)

    def _exact(self, i: int, j: int) -> tuple[float, bool]:
        link_obj, obs_obj = self._links[i], self._obstacles[j]
        is_mesh = self._side.is_mesh[i]
        hit = fcl.collide(link_obj, obs_obj, self._collision_request, fcl.CollisionResult())
        if is_mesh and hit:
            return 0.0, True  # a BVH in contact has no penetration depth in fcl: touching
        dist = fcl.distance(link_obj, obs_obj, self._distance_request, fcl.DistanceResult())
        if is_mesh and dist < 0.0:
            return 0.0, True  # fcl's distance reads a contact that its collide missed: touching
        return float(dist), bool(hit)

    def _exact_culled(self, i: int, j: int) -> tuple[float, bool]:
        """:meth:`_exact` of mesh i, its distance from the clusters that can hold the nearest triangle."""
        obs_obj = self._obstacles[j]
        if fcl.collide(self._links[i], obs_obj, self._collision_request, fcl.CollisionResult()):
            return 0.0, True  # touching (the whole mesh's collide: cheap, it stops at a contact)
        side = self._side
        lower_cluster = self._lower_cluster[side.cluster_start[i]:side.cluster_start[i + 1], j]
        models = side.clusters[i].models
        transform = self._links[i].getTransform()
        nearest = float("inf")
        for c in np.argsort(lower_cluster, kind="stable").tolist():
            if lower_cluster[c] > nearest + CULL_MARGIN_M:
                break  # this cluster and every later one: farther than the nearest triangle found
            obj = self._cluster_objects.get((i, c))
            if obj is None:
                obj = self._cluster_objects[i, c] = fcl.CollisionObject(models[c], transform)
            else:
                obj.setTransform(transform)
            dist = fcl.distance(obj, obs_obj, self._distance_request, fcl.DistanceResult())
            if dist < 0.0:
                return 0.0, True  # fcl's distance reads a contact that its collide missed: touching
            nearest = min(nearest, dist)
        return float(nearest), False

    def _elements(self, segments: list[int] | None) -> np.ndarray:
        """The elements of these segments (all: None), in element order; each selection made once."""
        side = self._side
        if segments is None:
            return side.all_elements
        key = tuple(segments)
        elements = self._selections.get(key)
        if elements is None:
            self._wanted[:] = False
            self._wanted[list(key)] = True
            elements = self._selections[key] = side.all_elements[self._wanted[side.element_link]]
        return elements

    def _cull(self, q, elements: np.ndarray) -> tuple[float, int]:
        """Place the robot at ``q`` and run :func:`culling_pass` on ``elements``: (upper bound, candidates)."""
        side = self._side
        self._place(q)
        return culling_pass(
            self._link_R, self._link_p, side.element_link, side.R_link_element, side.p_link_element,
            side.ball_centre_link, side.ball_radius, side.is_mesh_array, side.vertex_start, side.vertices,
            side.ball_start, side.centre, side.radius, side.cluster_start, side.cluster_ball_start,
            side.cluster_centre, side.cluster_radius, elements, self._obs_R, self._obs_c, self._obs_kind,
            self._obs_params, CULL_MARGIN_M, self._R, self._p, self._coarse, self._lower_pair, self._lower_cluster,
            self._candidates)

    def clears(self, q, threshold_m: float, segments: list[int] | None = None) -> bool:
        """True when the robot at ``q`` is certainly farther than ``threshold_m`` from every obstacle
        (so :meth:`check` would report a clearance above it, to fcl's tolerance): a mesh by its
        triangles' lower bounds (:func:`mesh_clears`), a primitive by fcl (cheap); False when that
        cannot be shown. The verdict asks it before a check (docs/MEASUREMENTS.md § verdict-triangle-bounds)."""
        if not self._obstacles:
            return True
        if not threshold_m >= 0.0:
            return False  # a penetration depth (a primitive's negative distance) is not bounded by a ball
        side = self._side
        self._place(q)
        cleared, count = clears_pass(
            self._link_R, self._link_p, side.element_link, side.R_link_element, side.p_link_element,
            side.ball_centre_link, side.ball_radius, side.is_mesh_array, side.triangle_start, side.triangles,
            side.triangle_centre, side.triangle_radius, self._elements(segments), self._obs_R, self._obs_c,
            self._obs_kind, self._obs_params, threshold_m, self._R, self._p, self._candidates)
        if not cleared:
            return False
        n_obs = len(self._obstacles)
        for f in self._candidates[:count].tolist():
            i, j = divmod(f, n_obs)
            self._put(i)
            if self._exact(i, j)[0] <= threshold_m:
                return False
        return True

    def check(self, q, segments: list[int] | None = None) -> ClearanceReport:
        """Signed clearance of the robot at ``q``; ``segments`` restricts the links looked at.

        Every element's ball bounds its distance (cheap); nearest first, while a ball can matter: a
        mesh's finer bounds (:func:`culling_pass`); then the exact distances of the pairs left, nearest
        lower bound first, while they can matter. ``cull=False``: every pair's exact distance.
        """
        if not self._obstacles:
            return ClearanceReport(float("inf"), "", -1, False)
        side = self._side
        elements = self._elements(segments)
        upper, count = self._cull(q, elements)
        n_obs = len(self._obstacles)
        collided = False
        dist = {}
        if not self.cull:
            for i in elements.tolist():
                self._put(i)
                for j in range(n_obs):
                    dist[i, j], hit = self._exact(i, j)
                    collided = collided or hit
        else:
            lower_pair = self._lower_pair.ravel()
            for f in self._candidates[:count].tolist():
                lower = lower_pair[f]
                if lower > CULL_MARGIN_M and lower > upper + CULL_MARGIN_M:
                    break  # this pair and every later one: apart, and farther than the nearest
                i, j = divmod(f, n_obs)
                self._put(i)
                if side.is_mesh[i] and side.clustered[i]:
                    dist[i, j], hit = self._exact_culled(i, j)
                else:  # a primitive, or a small mesh: its whole BVH is as fast
                    dist[i, j], hit = self._exact(i, j)
                collided = collided or hit
                upper = min(upper, dist[i, j])
        best = (float("inf"), -1, -1)
        for i, j in sorted(dist):  # the first nearest pair in element, then obstacle order
            if dist[i, j] < best[0]:
                best = (dist[i, j], i, j)
        clearance, i, j = best
        link = self.robot.segments[side.segment[i]].name if i >= 0 else ""
        if collided and clearance > 0.0:
            clearance = 0.0
        return ClearanceReport(clearance, link, j, collided or clearance <= 0.0)
