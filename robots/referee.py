"""The collision referee: exact checks of the URDF collision geometry against obstacles.

This is the independent judge of whether a movement collided. It uses
python-fcl on the robot's own URDF collision geometry (cylinders, spheres and boxes as
fcl primitives, meshes as BVH models: robots/collision_geometry.py), not the forcelets'
capsule model, and the obstacles' exact shapes. It judges the collision elements of the
links that carry segments, one fcl object per segment. A BVH model is a surface: in
contact its distance is 0 (fcl gives no penetration depth for meshes) and an obstacle
wholly inside a closed mesh is not seen, which a movement cannot reach without first
crossing the surface, where the referee is asked at every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from robots.collision_geometry import fcl_geometry
from robots.geometry import Box, Cylinder, Obstacle, Sphere, rotation_from_z
from robots.model import Robot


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


class CollisionReferee:
    """Exact clearance of a robot's collision geometry to a fixed set of obstacles.

    A mesh pair is computed only where it can matter: its capsule's distance to the obstacle,
    less the segment's slack, bounds the mesh's distance from below, so a mesh whose bound
    exceeds both 0 and the nearest exact distance found cannot touch and cannot be the nearest
    (the answer is the one without the shortcut; primitives are always computed).
    """

    def __init__(self, robot: Robot, obstacles: list[Obstacle] | tuple[Obstacle, ...]):
        self.robot = robot
        self.obstacles = tuple(obstacles)
        self._links = [fcl.CollisionObject(fcl_geometry(e), fcl.Transform()) for e in robot.collision_elements]
        self._is_cylinder = [e.kind == "cylinder" for e in robot.collision_elements]
        self._is_mesh = [e.kind == "mesh" for e in robot.collision_elements]
        self._slack = robot.segment_slack_m
        self._bounds = {}  # mesh segment k: its capsule as an fcl object (the lower bound)
        for k, cap in enumerate(robot.segments):
            if self._is_mesh[k]:
                length = float(np.linalg.norm(cap.b_link_m - cap.a_link_m))
                shape = fcl.Capsule(cap.radius_m, length) if length > 0 else fcl.Sphere(cap.radius_m)
                self._bounds[k] = fcl.CollisionObject(shape, fcl.Transform())
        self._obstacles = []
        for obstacle in self.obstacles:
            shape, rotation = _fcl_shape(obstacle)
            self._obstacles.append(fcl.CollisionObject(shape, fcl.Transform(rotation, obstacle.center)))
        self._distance_request = fcl.DistanceRequest(enable_signed_distance=True)
        self._collision_request = fcl.CollisionRequest()

    def _place_links(self, q) -> None:
        elements = self.robot.collision_elements
        for k, (obj, (R, p)) in enumerate(zip(self._links, self.robot.segment_link_poses(q))):
            e = elements[k]
            if self._is_cylinder[k]:  # placed by its axis, as fcl's cylinder is symmetric about it
                center = R @ e.p_link_element + p
                obj.setTransform(fcl.Transform(rotation_from_z(R @ e.R_link_element[:, 2]), center))
            else:
                obj.setTransform(fcl.Transform(R @ e.R_link_element, R @ e.p_link_element + p))
            if k in self._bounds:
                cap = self.robot.segments[k]
                a, b = R @ cap.a_link_m + p, R @ cap.b_link_m + p
                axis = b - a if np.linalg.norm(b - a) > 0 else np.array([0.0, 0.0, 1.0])
                self._bounds[k].setTransform(fcl.Transform(rotation_from_z(axis), 0.5 * (a + b)))

    def _exact(self, k: int, j: int) -> tuple[float, bool]:
        link_obj, obs_obj = self._links[k], self._obstacles[j]
        hit = fcl.collide(link_obj, obs_obj, self._collision_request, fcl.CollisionResult())
        dist = fcl.distance(link_obj, obs_obj, self._distance_request, fcl.DistanceResult())
        if self._is_mesh[k] and (hit or dist < 0.0):
            # a BVH in contact has no penetration depth in fcl (it returns -1 or noise): touching
            return 0.0, True
        return float(dist), bool(hit)

    def check(self, q, segments: list[int] | None = None) -> ClearanceReport:
        """Signed clearance of the robot at ``q``; ``segments`` restricts the links looked at."""
        if not self._obstacles:
            return ClearanceReport(float("inf"), "", -1, False)
        self._place_links(q)
        collided = False
        indices = range(len(self._links)) if segments is None else segments
        pairs = [(k, j) for k in indices for j in range(len(self._obstacles))]
        dist = {}
        deferred = []
        for k, j in pairs:
            if k in self._bounds:
                bound = fcl.distance(self._bounds[k], self._obstacles[j], self._distance_request,
                                     fcl.DistanceResult()) - self._slack[k]
                deferred.append((bound, k, j))
            else:
                dist[k, j], hit = self._exact(k, j)
                collided = collided or hit
        nearest = min(dist.values(), default=float("inf"))
        for bound, k, j in sorted(deferred):
            if bound > 0.0 and bound > nearest:
                break  # this mesh and every later one: apart, and farther than the nearest
            dist[k, j], hit = self._exact(k, j)
            collided = collided or hit
            nearest = min(nearest, dist[k, j])
        best = (float("inf"), "", -1)
        for k, j in pairs:  # the first nearest pair in the order looked at
            if (k, j) in dist and dist[k, j] < best[0]:
                best = (dist[k, j], self.robot.segments[k].name, j)
        clearance = best[0]
        if collided and clearance > 0.0:
            clearance = 0.0
        return ClearanceReport(clearance, best[1], best[2], collided or clearance <= 0.0)
