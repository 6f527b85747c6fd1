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
distance to a convex obstacle is bounded from below by its capsule's, and, triangle by
triangle, by the obstacle's distance to the triangle's centroid less the radius of the
triangle about it (the distance to a convex set changes by at most the step), and from above
by the obstacle's distance to the nearest vertex. A pair whose lower bound exceeds 0 and
the nearest distance (or upper bound) found is not computed: it cannot touch and cannot be
the nearest. A pair that is computed goes to fcl with only the triangles whose lower bound
is within the pair's upper bound: the nearest triangle and every triangle that touches the
obstacle are among them, so the answer is the whole mesh's.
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
def mesh_bounds(vertices, centre, radius, start, M, t, kind, params, lower_cluster):
    """Bounds of a mesh's distance to an obstacle (points mapped into the obstacle's frame by
    x ↦ M x + t): returns (lower, upper); ``lower_cluster`` (C,) receives each cluster's lower
    bound, the least over its triangles of the centroid's distance less the triangle's radius.
    The upper bound is the nearest vertex's distance."""
    upper = np.inf
    for v in range(vertices.shape[0]):
        p0, p1, p2 = vertices[v, 0], vertices[v, 1], vertices[v, 2]
        d = _outside_distance(M[0, 0] * p0 + M[0, 1] * p1 + M[0, 2] * p2 + t[0],
                              M[1, 0] * p0 + M[1, 1] * p1 + M[1, 2] * p2 + t[1],
                              M[2, 0] * p0 + M[2, 1] * p1 + M[2, 2] * p2 + t[2], kind, params)
        upper = min(upper, d)
    lower = np.inf
    n_clusters = start.shape[0]
    for c in range(n_clusters):
        end = start[c + 1] if c + 1 < n_clusters else centre.shape[0]
        best = np.inf
        for f in range(start[c], end):
            p0, p1, p2 = centre[f, 0], centre[f, 1], centre[f, 2]
            d = _outside_distance(M[0, 0] * p0 + M[0, 1] * p1 + M[0, 2] * p2 + t[0],
                                  M[1, 0] * p0 + M[1, 1] * p1 + M[1, 2] * p2 + t[1],
                                  M[2, 0] * p0 + M[2, 1] * p1 + M[2, 2] * p2 + t[2], kind, params) - radius[f]
            best = min(best, d)
        lower_cluster[c] = best
        lower = min(lower, best)
    return lower, upper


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
        self._slack = robot.segment_slack_m
        self._bounds = {}  # segment k with a mesh: its capsule as an fcl object (a lower bound)
        for k, cap in enumerate(robot.segments):
            if cull and any(self._is_mesh[i] for i, s in enumerate(self._segment) if s == k):
                length = float(np.linalg.norm(cap.b_link_m - cap.a_link_m))
                shape = fcl.Capsule(cap.radius_m, length) if length > 0 else fcl.Sphere(cap.radius_m)
                self._bounds[k] = fcl.CollisionObject(shape, fcl.Transform())
        self._obstacles = []
        self._obstacle_frames = []  # (rotation, centre, kind, half extents) for the triangle bounds
        for obstacle in self.obstacles:
            shape, rotation = _fcl_shape(obstacle)
            self._obstacles.append(fcl.CollisionObject(shape, fcl.Transform(rotation, obstacle.center)))
            self._obstacle_frames.append((rotation, np.asarray(obstacle.center, dtype=float), *_shape_params(obstacle)))
        self._distance_request = fcl.DistanceRequest(enable_signed_distance=True)
        self._collision_request = fcl.CollisionRequest()
        self._poses: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def _place(self, q, elements: list[int]) -> None:
        """Place the given elements (and their segments' capsule bounds) at ``q``."""
        poses = self.robot.segment_link_poses(q)
        self._poses = {}
        for i in elements:
            e = self.robot.collision_elements[i]
            R, p = poses[self._segment[i]]
            if self._is_cylinder[i]:  # placed by its axis, as fcl's cylinder is symmetric about it
                center = R @ e.p_link_element + p
                self._links[i].setTransform(fcl.Transform(rotation_from_z(R @ e.R_link_element[:, 2]), center))
            else:
                R_e, p_e = R @ e.R_link_element, R @ e.p_link_element + p
                self._links[i].setTransform(fcl.Transform(R_e, p_e))
                self._poses[i] = (R_e, p_e)
        for k in {self._segment[i] for i in elements} & self._bounds.keys():
            R, p = poses[k]
            cap = self.robot.segments[k]
            a, b = R @ cap.a_link_m + p, R @ cap.b_link_m + p
            axis = b - a if np.linalg.norm(b - a) > 0 else np.array([0.0, 0.0, 1.0])
            self._bounds[k].setTransform(fcl.Transform(rotation_from_z(axis), 0.5 * (a + b)))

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
        R_e, p_e = self._poses[i]
        R_o, c_o, kind, params = self._obstacle_frames[j]
        M = R_o.T @ R_e  # element frame → obstacle frame: x_o = R_o^T (R_e x + p_e − c_o)
        t = R_o.T @ (p_e - c_o)
        lower_cluster = np.empty(len(tc.start))
        lower, upper = mesh_bounds(tc.vertices, tc.centre, tc.radius_m, tc.start, M, t, kind, params, lower_cluster)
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
            elements = list(range(len(self._links)))
        else:
            wanted = set(segments)
            elements = [i for i, s in enumerate(self._segment) if s in wanted]
        self._place(q, elements)
        n_obs = len(self._obstacles)
        pairs = [(i, j) for i in elements for j in range(n_obs)]
        collided = False
        dist = {}
        meshes = []
        for i, j in pairs:
            if self.cull and self._is_mesh[i]:
                meshes.append((i, j))
            else:
                dist[i, j], hit = self._exact(i, j)
                collided = collided or hit
        upper = min(dist.values(), default=float("inf"))  # the nearest distance is at most this
        # capsule bounds (cheap), nearest first; then the triangle bounds of the pairs they leave
        by_capsule = sorted((fcl.distance(self._bounds[self._segment[i]], self._obstacles[j], self._distance_request,
                                          fcl.DistanceResult()) - self._slack[self._segment[i]], i, j)
                            for i, j in meshes)
        bounded = []
        for bound, i, j in by_capsule:
            if bound > CULL_MARGIN_M and bound > upper + CULL_MARGIN_M:
                break  # this mesh and every later one: apart, and farther than the nearest
            lower, above, lower_cluster = self._mesh_bounds(i, j)
            upper = min(upper, above)
            bounded.append((lower, i, j, lower_cluster))
        for lower, i, j, lower_cluster in sorted(bounded, key=lambda b: b[:3]):
            if lower > CULL_MARGIN_M and lower > upper + CULL_MARGIN_M:
                break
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
