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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import fcl
import numpy as np

from robots._jit import njit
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
def element_poses_and_ball_bounds(link_R, link_p, element_link, R_link_element, p_link_element, ball_centre_link,
                                  ball_radius, elements, obs_R, obs_c, obs_kind, obs_params, R_out, p_out, bounds):
    """For every element k of ``elements``: its world pose ``R_out[k]``, ``p_out[k]`` (from its link's
    world pose) and, in ``bounds[k, j]``, the distance to obstacle j of the ball that holds it, less
    the ball's radius: a lower bound of the distance of whatever the ball holds; one pass, no allocation
    (docs/MEASUREMENTS.md § verdict-segment-restriction)."""
    for k in range(elements.shape[0]):
        i = elements[k]
        L = element_link[i]
        for r in range(3):
            for c in range(3):
                R_out[k, r, c] = link_R[L, r, 0] * R_link_element[i, 0, c] + link_R[L, r, 1] * R_link_element[i, 1, c] \
                    + link_R[L, r, 2] * R_link_element[i, 2, c]
            p_out[k, r] = link_R[L, r, 0] * p_link_element[i, 0] + link_R[L, r, 1] * p_link_element[i, 1] \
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
            bounds[k, j] = _outside_distance(Ro[0, 0] * d0 + Ro[1, 0] * d1 + Ro[2, 0] * d2,
                                             Ro[0, 1] * d0 + Ro[1, 1] * d1 + Ro[2, 1] * d2,
                                             Ro[0, 2] * d0 + Ro[1, 2] * d1 + Ro[2, 2] * d2,
                                             obs_kind[j], obs_params[j]) - ball_radius[i]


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


class CollisionReferee:
    """Exact clearance of a robot's collision geometry to a fixed set of obstacles.

    ``cull=False`` computes every pair on the whole geometry (the plain check the culled one
    is tested against); the answers are the same.
    """

    def __init__(self, robot: Robot, obstacles: list[Obstacle] | tuple[Obstacle, ...], cull: bool = True):
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self.cull = cull
        elements = robot.collision_elements
        self._segment = list(robot.element_segment) or list(range(len(elements)))
        self._links = [fcl.CollisionObject(fcl_geometry(e), fcl.Transform()) for e in elements]
        self._is_cylinder = [e.kind == "cylinder" for e in elements]
        self._is_mesh = [e.kind == "mesh" for e in elements]
        self._clusters = {i: triangle_clusters(e) for i, e in enumerate(elements) if e.kind == "mesh" and cull}
        self._clustered = {i: len(e.mesh().faces) > CLUSTERED_ABOVE_TRIANGLES for i, e in enumerate(elements)
                           if e.kind == "mesh"}
        balls = [_element_ball(e) for e in elements]  # a ball holding each element: centre in its link's frame
        self._ball_centre_link = np.array([e.R_link_element @ c + e.p_link_element for e, (c, _) in zip(elements, balls)])
        self._ball_radius = np.array([r for _, r in balls])
        # the elements' placements in their links, and their links, as arrays for the compiled pass
        self._element_link = np.array(self._segment, dtype=np.int64)
        self._R_link_element = np.array([e.R_link_element for e in elements], dtype=float).reshape(-1, 3, 3)
        self._p_link_element = np.array([e.p_link_element for e in elements], dtype=float).reshape(-1, 3)
        self._all_elements = np.arange(len(elements), dtype=np.int64)
        n_links = len(robot.segments)
        self._link_R = np.zeros((n_links, 3, 3))  # each segment's link, world, at the configuration asked
        self._link_p = np.zeros((n_links, 3))
        self._R = np.zeros((len(elements), 3, 3))  # each element's world pose (rows: the elements asked)
        self._p = np.zeros((len(elements), 3))
        self._row = np.zeros(len(elements), dtype=np.int64)  # element i → its row in _R, _p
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
        """The world pose of every segment's link at ``q``; the elements' follow in :meth:`_ball_bounds`."""
        for k, (R, p) in enumerate(self.robot.segment_link_poses(q)):
            self._link_R[k] = R
            self._link_p[k] = p

    def _pose(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Element i's world pose (rotation, translation), as :meth:`_ball_bounds` computed it."""
        k = self._row[i]
        return self._R[k], self._p[k]

    def _put(self, i: int) -> None:
        """Place element i's fcl object at its pose."""
        R_e, p_e = self._pose(i)
        if self._is_cylinder[i]:  # placed by its axis, as fcl's cylinder is symmetric about it
            self._links[i].setTransform(fcl.Transform(rotation_from_z(R_e[:, 2]), p_e))
        else:
            self._links[i].setTransform(fcl.Transform(R_e, p_e))

    def _ball_bounds(self, elements: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The elements' world poses, and the lower bound of every (element, obstacle) pair: the
        distance of the ball that holds the element; returned as the pairs' bounds, nearest first
        (ties: element, then obstacle), and their flat indices (element row × obstacles + obstacle)."""
        bounds = np.empty((len(elements), len(self._obstacles)))
        element_poses_and_ball_bounds(self._link_R, self._link_p, self._element_link, self._R_link_element,
                                      self._p_link_element, self._ball_centre_link, self._ball_radius, elements,
                                      self._obs_R, self._obs_c, self._obs_kind, self._obs_params, self._R, self._p,
                                      bounds)
        self._row[elements] = np.arange(len(elements))
        flat = bounds.ravel()
        order = np.argsort(flat, kind="stable")
        return flat[order], order

    def _exact(self, i: int, j: int) -> tuple[float, bool]:
        link_obj, obs_obj = self._links[i], self._obstacles[j]
        hit = fcl.collide(link_obj, obs_obj, self._collision_request, fcl.CollisionResult())
        if self._is_mesh[i] and hit:
            return 0.0, True  # a BVH in contact has no penetration depth in fcl: touching
        dist = fcl.distance(link_obj, obs_obj, self._distance_request, fcl.DistanceResult())
        if self._is_mesh[i] and dist < 0.0:
            return 0.0, True  # fcl's distance reads a contact that its collide missed: touching
        return float(dist), bool(hit)

    def _mesh_bounds(self, i: int, j: int) -> tuple[float, float, np.ndarray]:
        """(lower bound, upper bound, lower bound of each triangle cluster) of mesh i to obstacle j."""
        tc = self._clusters[i]
        R_e, p_e = self._pose(i)
        R_o, c_o, kind, params = self._obstacle_frames[j]
        M = R_o.T @ R_e  # element frame → obstacle frame: x_o = R_o^T (R_e x + p_e − c_o)
        t = R_o.T @ (p_e - c_o)
        lower_cluster = np.empty(len(tc.start))
        lower, upper = mesh_bounds(tc.vertices, tc.centre, tc.radius_m, tc.start, tc.cluster_centre, tc.cluster_radius_m,
                                   M, t, kind, params, CULL_MARGIN_M, lower_cluster)
        return lower, upper, lower_cluster

    def _exact_culled(self, i: int, j: int, lower_cluster: np.ndarray) -> tuple[float, bool]:
        """:meth:`_exact` of mesh i, its distance from the clusters that can hold the nearest triangle."""
        obs_obj = self._obstacles[j]
        if fcl.collide(self._links[i], obs_obj, self._collision_request, fcl.CollisionResult()):
            return 0.0, True  # touching (the whole mesh's collide: cheap, it stops at a contact)
        objects = self._clusters[i].objects
        transform = self._links[i].getTransform()
        nearest = float("inf")
        for c in np.argsort(lower_cluster, kind="stable"):
            if lower_cluster[c] > nearest + CULL_MARGIN_M:
                break  # this cluster and every later one: farther than the nearest triangle found
            objects[c].setTransform(transform)
            dist = fcl.distance(objects[c], obs_obj, self._distance_request, fcl.DistanceResult())
            if dist < 0.0:
                return 0.0, True  # fcl's distance reads a contact that its collide missed: touching
            nearest = min(nearest, dist)
        return float(nearest), False

    def check(self, q, segments: list[int] | None = None) -> ClearanceReport:
        """Signed clearance of the robot at ``q``; ``segments`` restricts the links looked at."""
        if not self._obstacles:
            return ClearanceReport(float("inf"), "", -1, False)
        if segments is None:
            elements = self._all_elements
        else:
            wanted = set(segments)
            elements = np.array([i for i, s in enumerate(self._segment) if s in wanted], dtype=np.int64)
        self._place(q)
        n_obs = len(self._obstacles)
        coarse_sorted, flat = self._ball_bounds(elements)
        pairs = [(int(i), j) for i in elements for j in range(n_obs)]
        collided = False
        dist = {}
        if not self.cull:
            for i, j in pairs:
                self._put(i)
                dist[i, j], hit = self._exact(i, j)
                collided = collided or hit
        else:
            # every element's ball bounds its distance (cheap); nearest first, while a ball can matter:
            # a primitive's exact distance, a mesh's finer bounds; then the meshes' exact distances,
            # nearest bound first, while they can matter
            upper = float("inf")  # the nearest distance is at most this
            bounded = []
            for coarse, f in zip(coarse_sorted.tolist(), flat.tolist()):
                i, j = int(elements[f // n_obs]), f % n_obs
                if coarse > CULL_MARGIN_M and coarse > upper + CULL_MARGIN_M:
                    break  # this pair and every later one: apart, and farther than the nearest
                if self._is_mesh[i]:
                    lower, above, lower_cluster = self._mesh_bounds(i, j)
                    upper = min(upper, above)
                    bounded.append((lower, i, j, lower_cluster))
                else:
                    self._put(i)
                    dist[i, j], hit = self._exact(i, j)
                    collided = collided or hit
                    upper = min(upper, dist[i, j])
            for lower, i, j, lower_cluster in sorted(bounded, key=lambda b: b[:3]):
                if lower > CULL_MARGIN_M and lower > upper + CULL_MARGIN_M:
                    break
                self._put(i)
                if self._clustered[i]:
                    dist[i, j], hit = self._exact_culled(i, j, lower_cluster)
                else:  # a small mesh: its whole BVH is as fast
                    dist[i, j], hit = self._exact(i, j)
                collided = collided or hit
                upper = min(upper, dist[i, j])
        best = (float("inf"), "", -1)
        for i, j in pairs:  # the first nearest pair in the order looked at
            if (i, j) in dist and dist[i, j] < best[0]:
                best = (dist[i, j], self.robot.segments[self._segment[i]].name, j)
        clearance = best[0]
        if collided and clearance > 0.0:
            clearance = 0.0
        return ClearanceReport(clearance, best[1], best[2], collided or clearance <= 0.0)
