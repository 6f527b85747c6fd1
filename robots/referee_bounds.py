"""The referee's compiled bounds: how far a robot's collision elements can be from obstacles, without fcl.

:class:`robots.referee.CollisionReferee` places the elements and bounds every (element, obstacle)
pair here in one compiled call per question, so that fcl is asked only of the pairs that can
matter. :func:`culling_pass` serves its checks: a ball around each element, then a mesh's balls of
triangles (:class:`robots.collision_geometry.TriangleClusters`), bound the distance from below
and a mesh's nearest vertex from above (docs/MEASUREMENTS.md § referee-exact-culling).
:func:`clears_pass` serves its ``clears``: every triangle's distance bounded from below in the
obstacle's frame (:func:`triangle_lower_bound`), a triangle that cannot be cleared split
(docs/MEASUREMENTS.md § verdict-triangle-bounds). The arrays come packed in NamedTuples
(:class:`ElementArrays`, :class:`MeshClusters`, :class:`MeshTriangles`, :class:`ObstacleFrames`,
:class:`CullScratch`), read by the compiled code field by field.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from robots._jit import njit

SPHERE, CYLINDER, BOX = 0, 1, 2  # an obstacle's kind in ObstacleFrames


class ElementArrays(NamedTuple):
    """A robot's E collision elements, where they sit on their links and a ball holding each."""

    link: np.ndarray  # (E,) int: the segment (and link) each belongs to
    R_link_element: np.ndarray  # (E, 3, 3)
    p_link_element: np.ndarray  # (E, 3) m
    ball_centre_link: np.ndarray  # (E, 3) m, centre of a ball holding the element, in its link's frame
    ball_radius_m: np.ndarray  # (E,)
    is_mesh: np.ndarray  # (E,) bool


class MeshClusters(NamedTuple):
    """Every mesh element's :class:`robots.collision_geometry.TriangleClusters`, concatenated (a
    primitive has none): element i's rows are ``*_start[i]:*_start[i + 1]``; element frame, m."""

    vertex_start: np.ndarray  # (E + 1,) int
    vertices: np.ndarray  # (V, 3)
    ball_start: np.ndarray  # (E + 1,) int
    ball_centre: np.ndarray  # (B, 3) the balls of triangles
    ball_radius_m: np.ndarray  # (B,)
    cluster_start: np.ndarray  # (E + 1,) int
    cluster_ball_start: np.ndarray  # (C,) int, each cluster's first ball, counted within its mesh
    cluster_centre: np.ndarray  # (C, 3)
    cluster_radius_m: np.ndarray  # (C,)


class MeshTriangles(NamedTuple):
    """Every mesh element's triangles, concatenated: element i's rows ``start[i]:start[i + 1]``;
    element frame, m."""

    start: np.ndarray  # (E + 1,) int
    triangles: np.ndarray  # (F, 3, 3)
    centre: np.ndarray  # (F, 3) a ball holding each triangle
    radius_m: np.ndarray  # (F,)


class ObstacleFrames(NamedTuple):
    """M obstacles: their frames (centre at ``p_world_obstacle``, axis z) and shapes in them."""

    R_world_obstacle: np.ndarray  # (M, 3, 3)
    p_world_obstacle: np.ndarray  # (M, 3) m
    kind: np.ndarray  # (M,) int: SPHERE, CYLINDER, BOX
    half_extents_m: np.ndarray  # (M, 3) sphere: r; cylinder: r, half length; box: half edges


class CullScratch(NamedTuple):
    """What a check writes (a referee's own): the links' world poses it reads, and the elements'
    world poses, the pairs' bounds and order that :func:`culling_pass` or :func:`clears_pass` write."""

    link_R: np.ndarray  # (L, 3, 3) each segment's link, world
    link_p: np.ndarray  # (L, 3) m
    element_R: np.ndarray  # (E, 3, 3) each element, world
    element_p: np.ndarray  # (E, 3) m
    coarse: np.ndarray  # (E × M,) the pairs' ball bounds, m
    lower_pair: np.ndarray  # (E, M) the pairs' lower bounds, m (+inf: not a candidate)
    lower_cluster: np.ndarray  # (C, M) the clusters' lower bounds, m
    candidates: np.ndarray  # (E × M,) int, flat pair indices (element × M + obstacle)

    @classmethod
    def new(cls, n_links: int, n_elements: int, n_clusters: int, n_obstacles: int) -> CullScratch:
        return cls(
            np.zeros((n_links, 3, 3)),
            np.zeros((n_links, 3)),
            np.zeros((n_elements, 3, 3)),
            np.zeros((n_elements, 3)),
            np.zeros(n_elements * n_obstacles),
            np.zeros((n_elements, n_obstacles)),
            np.zeros((n_clusters, n_obstacles)),
            np.zeros(n_elements * n_obstacles, dtype=np.int64),
        )


@njit
def _outside_distance(x0, x1, x2, kind, params):
    """Distance of a point, in the obstacle's frame (centre at 0, axis z), to the solid obstacle: 0 inside."""
    if kind == SPHERE:
        return max(math.sqrt(x0 * x0 + x1 * x1 + x2 * x2) - params[0], 0.0)
    if kind == CYLINDER:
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
    return _outside_distance(
        M[0, 0] * x[0] + M[0, 1] * x[1] + M[0, 2] * x[2] + t[0],
        M[1, 0] * x[0] + M[1, 1] * x[1] + M[1, 2] * x[2] + t[1],
        M[2, 0] * x[0] + M[2, 1] * x[1] + M[2, 2] * x[2] + t[2],
        kind,
        params,
    )


@njit
def mesh_bounds(
    vertices, centre, radius, start, cluster_centre, cluster_radius, M, t, kind, params, margin, lower_cluster
):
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
def _place_element(i, el, obs, link_R, link_p, R_out, p_out, bounds):
    """Element i's world pose into ``R_out[i]``, ``p_out[i]`` (from its link's world pose, ``link_R``,
    ``link_p``; ``el`` an :class:`ElementArrays`) and, in ``bounds[j]``, the distance to obstacle j
    (``obs`` an :class:`ObstacleFrames`) of the ball that holds it, less the ball's radius: a lower
    bound of the distance of whatever the ball holds (docs/MEASUREMENTS.md § verdict-segment-restriction)."""
    R_link_element, p_link_element, ball_radius = el.R_link_element, el.p_link_element, el.ball_radius_m
    obs_R, obs_c, obs_kind, obs_params = obs.R_world_obstacle, obs.p_world_obstacle, obs.kind, obs.half_extents_m
    L = el.link[i]
    for r in range(3):
        for c in range(3):
            R_out[i, r, c] = (
                link_R[L, r, 0] * R_link_element[i, 0, c]
                + link_R[L, r, 1] * R_link_element[i, 1, c]
                + link_R[L, r, 2] * R_link_element[i, 2, c]
            )
        p_out[i, r] = (
            link_R[L, r, 0] * p_link_element[i, 0]
            + link_R[L, r, 1] * p_link_element[i, 1]
            + link_R[L, r, 2] * p_link_element[i, 2]
            + link_p[L, r]
        )
    b = el.ball_centre_link[i]
    x0 = link_R[L, 0, 0] * b[0] + link_R[L, 0, 1] * b[1] + link_R[L, 0, 2] * b[2] + link_p[L, 0]
    x1 = link_R[L, 1, 0] * b[0] + link_R[L, 1, 1] * b[1] + link_R[L, 1, 2] * b[2] + link_p[L, 1]
    x2 = link_R[L, 2, 0] * b[0] + link_R[L, 2, 1] * b[1] + link_R[L, 2, 2] * b[2] + link_p[L, 2]
    for j in range(obs_c.shape[0]):
        d0 = x0 - obs_c[j, 0]
        d1 = x1 - obs_c[j, 1]
        d2 = x2 - obs_c[j, 2]
        Ro = obs_R[j]
        bounds[j] = (
            _outside_distance(
                Ro[0, 0] * d0 + Ro[1, 0] * d1 + Ro[2, 0] * d2,
                Ro[0, 1] * d0 + Ro[1, 1] * d1 + Ro[2, 1] * d2,
                Ro[0, 2] * d0 + Ro[1, 2] * d1 + Ro[2, 2] * d2,
                obs_kind[j],
                obs_params[j],
            )
            - ball_radius[i]
        )


@njit
def culling_pass(el, mesh, elements, obs, margin, out):
    """The compiled part of a check, one call, no allocation but a sort's; returns (upper, count).

    ``el`` (:class:`ElementArrays`) and ``mesh`` (:class:`MeshClusters`): the robot's elements;
    ``elements``: the ones asked about; ``obs``: the obstacles (:class:`ObstacleFrames`); ``out``: a
    :class:`CullScratch` whose ``link_R``, ``link_p`` hold the links' world poses.
    For every element i of ``elements``: its world pose ``out.element_R[i]``, ``out.element_p[i]``, and
    for each obstacle j the distance of the ball that holds it less the ball's radius (``out.coarse``;
    docs/MEASUREMENTS.md § verdict-segment-restriction). Then, pairs nearest ball first, while a ball can
    hold the nearest pair (within ``margin`` of the upper bound, or in contact): a mesh's finer bounds
    (:func:`mesh_bounds`; its clusters' lower bounds into ``out.lower_cluster[cluster, j]``), a
    primitive's ball bound. ``out.lower_pair[i, j]`` receives each pair's lower bound (+inf: not a
    candidate); the upper bound of the nearest distance is the least nearest vertex of a mesh and the
    least distance of a primitive's centre (inside it). ``out.candidates`` receives the count candidate
    pairs' flat indices (i × obstacles + j), in the order of their lower bounds (ties: element, then
    obstacle).
    """
    R_out, p_out, coarse, lower_pair, lower_cluster = (
        out.element_R,
        out.element_p,
        out.coarse,
        out.lower_pair,
        out.lower_cluster,
    )
    obs_R, obs_c, obs_kind, obs_params = obs.R_world_obstacle, obs.p_world_obstacle, obs.kind, obs.half_extents_m
    cluster_start = mesh.cluster_start
    n_obs = obs_c.shape[0]
    n_pairs = elements.shape[0] * n_obs
    for k in range(elements.shape[0]):
        _place_element(elements[k], el, obs, out.link_R, out.link_p, R_out, p_out, coarse[k * n_obs : (k + 1) * n_obs])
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
        if not el.is_mesh[i]:
            lower_pair[i, j] = bound
            upper = min(upper, bound + el.ball_radius_m[i])  # the ball's centre is the primitive's
            continue
        _to_obstacle_frame(R_out[i], p_out[i], obs_R[j], obs_c[j], M, t)
        a, e = mesh.ball_start[i], mesh.ball_start[i + 1]
        c0, c1 = cluster_start[i], cluster_start[i + 1]
        lower, above = mesh_bounds(
            mesh.vertices[mesh.vertex_start[i] : mesh.vertex_start[i + 1]],
            mesh.ball_centre[a:e],
            mesh.ball_radius_m[a:e],
            mesh.cluster_ball_start[c0:c1],
            mesh.cluster_centre[c0:c1],
            mesh.cluster_radius_m[c0:c1],
            M,
            t,
            obs_kind[j],
            obs_params[j],
            margin,
            lower_cluster[c0:c1, j],
        )
        lower_pair[i, j] = lower
        upper = min(upper, above)
    count = 0
    flat = lower_pair.ravel()
    candidates = out.candidates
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
        if (cross_ab >= 0.0 and cross_bc >= 0.0 and cross_ca >= 0.0) or (
            cross_ab <= 0.0 and cross_bc <= 0.0 and cross_ca <= 0.0
        ):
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
    if kind == SPHERE:
        return max(_origin_to_triangle(v[0], v[1], v[2]) - params[0], 0.0)
    if kind == CYLINDER:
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
def clears_pass(el, tri, elements, obs, threshold, out):
    """The compiled part of :meth:`robots.referee.CollisionReferee.clears`: places the elements (as
    :func:`culling_pass`; ``tri`` the robot's :class:`MeshTriangles`) and returns (False, 0) as soon as a
    mesh cannot be cleared of ``threshold`` (:func:`mesh_clears`), else (True, count): the count pairs
    left for fcl, primitives whose ball is within it, written as flat indices (element × obstacles +
    obstacle) into ``out.candidates``."""
    R_out, p_out, primitives = out.element_R, out.element_p, out.candidates
    obs_R, obs_c, obs_kind, obs_params = obs.R_world_obstacle, obs.p_world_obstacle, obs.kind, obs.half_extents_m
    n_obs = obs_c.shape[0]
    count = 0
    bounds = np.empty(n_obs)
    for k in range(elements.shape[0]):
        i = elements[k]
        _place_element(i, el, obs, out.link_R, out.link_p, R_out, p_out, bounds)
        for j in range(n_obs):
            bound = bounds[j]
            if bound > threshold:
                continue
            if not el.is_mesh[i]:
                primitives[count] = i * n_obs + j
                count += 1
                continue
            a, e = tri.start[i], tri.start[i + 1]
            if not mesh_clears(
                tri.triangles[a:e],
                tri.centre[a:e],
                tri.radius_m[a:e],
                R_out[i],
                p_out[i],
                obs_R[j],
                obs_c[j],
                obs_kind[j],
                obs_params[j],
                threshold,
            ):
                return False, 0
    return True, count
