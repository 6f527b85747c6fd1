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
and from above by the obstacle's distance to the nearest vertex (both compiled:
robots/referee_bounds.py). A pair whose lower bound exceeds 0 and
the nearest distance (or upper bound) found is not computed: it cannot touch and cannot be
the nearest. A pair that is computed is asked of fcl's collide on the whole mesh (cheap: it
stops at the first contact); apart, a large mesh's distance is the least over its clusters of
triangles, nearest bound first, while a cluster's bound is within the nearest found: the
nearest triangle is among them, so the answer is the whole mesh's.

:meth:`CollisionReferee.clears` answers a cheaper question, with no fcl call for a mesh: is the
robot certainly farther than a threshold? A triangle's distance is bounded from below in the
obstacle's frame (:func:`robots.referee_bounds.triangle_lower_bound`; a triangle it cannot clear is split), so that the
verdict can leave out the steps that cannot hold its minimum (docs/MEASUREMENTS.md
§ verdict-triangle-bounds). The clearance it reports is always fcl's.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field

import fcl
import numpy as np

from robots._jit import entry_point
from robots.chain import (
    ChainArrays,
    ChainScratch,
    LinkArrays,
    UnsupportedChain,
    link_arrays,
    link_poses,
    robot_chain,
)
from robots.collision_geometry import fcl_geometry, triangle_clusters
from robots.geometry import Box, Cylinder, Obstacle, Sphere, rotation_from_z
from robots.model import Robot
from robots.referee_bounds import (
    BOX,
    CYLINDER,
    SPHERE,
    CullScratch,
    ElementArrays,
    MeshClusters,
    MeshTriangles,
    ObstacleFrames,
    clears_pass,
    culling_pass,
)

# margin on every bound comparison (m): above the rounding of the bounds and the tolerance of
# fcl's distances (GJK, ~1e-6 m), so that a pair or triangle is left out only when it is clearly
# beyond the nearest
CULL_MARGIN_M = 1e-5

# a mesh of more triangles than this has its distance computed from its clusters of triangles;
# a smaller one from its whole BVH (the Panda's and UR5's, 200 to 1,200 triangles, are as fast whole)
CLUSTERED_ABOVE_TRIANGLES = 2000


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
        return fcl.Cylinder(obstacle.radius, obstacle.length), obstacle.rotation
    if isinstance(obstacle, Sphere):
        return fcl.Sphere(obstacle.radius), np.eye(3)
    if isinstance(obstacle, Box):
        return fcl.Box(*obstacle.size), obstacle.rotation
    raise TypeError(f"unsupported obstacle shape: {type(obstacle).__name__}")


def _shape_params(obstacle: Obstacle) -> tuple[int, np.ndarray]:
    """The obstacle's kind and its half extents (sphere: r; cylinder: r, half length; box: half edges)."""
    if isinstance(obstacle, Sphere):
        return SPHERE, np.array([obstacle.radius])
    if isinstance(obstacle, Cylinder):
        return CYLINDER, np.array([obstacle.radius, 0.5 * obstacle.length])
    return BOX, 0.5 * np.asarray(obstacle.size, dtype=float)


def _element_ball(element) -> tuple[np.ndarray, float]:
    """Centre (element frame) and radius of a ball that holds the element."""
    if element.kind == "mesh":
        tc = triangle_clusters(element)
        return tc.mesh_centre, tc.mesh_radius_m
    if element.kind == "sphere":
        return np.zeros(3), element.radius_m
    if element.kind == "cylinder":
        return np.zeros(3), math.hypot(element.radius_m, 0.5 * element.length_m)
    return np.zeros(3), 0.5 * float(np.linalg.norm(element.box_size_m))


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
    all_elements: np.ndarray  # (E,) int
    element_arrays: ElementArrays  # the elements on their links (element_arrays.link: ``segment`` as an array)
    mesh_clusters: MeshClusters  # every mesh's TriangleClusters, concatenated (culling_pass)
    mesh_triangles: MeshTriangles  # every mesh's triangles, concatenated (clears_pass)
    chain: ChainArrays | None  # None: the segment links' poses from pinocchio
    links: LinkArrays | None  # the segment links (with ``chain``)
    # culling_pass and clears_pass compiled for the arguments a referee passes (robots._jit.entry_point),
    # found when first asked: a referee's own arrays (ObstacleFrames, CullScratch) are made by its
    # __init__, always of the same types, so one entry point serves every referee of the robot
    compiled: dict = field(default_factory=dict)


_SIDES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _robot_side(robot: Robot) -> _RobotSide:
    side = _SIDES.get(robot)
    if side is not None:
        return side
    elements = robot.collision_elements
    segment = tuple(robot.element_segment) or tuple(range(len(elements)))
    balls = [_element_ball(e) for e in elements]
    chain: ChainArrays | None
    links: LinkArrays | None
    try:
        chain, links = robot_chain(robot), link_arrays(robot, robot._segment_link_ids)
    except UnsupportedChain:
        chain = links = None
    clusters = {i: triangle_clusters(e) for i, e in enumerate(elements) if e.kind == "mesh"}
    meshes = [clusters.get(i) for i in range(len(elements))]

    def stacked(field: str, tail: tuple[int, ...] = (), dtype=float) -> tuple[np.ndarray, np.ndarray]:
        """The meshes' ``field`` arrays end to end (none for a primitive), and where each element's starts."""
        parts = [
            np.zeros((0, *tail), dtype=dtype) if tc is None else np.asarray(getattr(tc, field), dtype=dtype)
            for tc in meshes
        ]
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
    element_arrays = ElementArrays(
        link=np.array(segment, dtype=np.int64),
        R_link_element=np.array([e.R_link_element for e in elements], dtype=float).reshape(-1, 3, 3),
        p_link_element=np.array([e.p_link_element for e in elements], dtype=float).reshape(-1, 3),
        ball_centre_link=np.array(
            [e.R_link_element @ c + e.p_link_element for e, (c, _) in zip(elements, balls)], dtype=float
        ).reshape(-1, 3),
        ball_radius_m=np.array([r for _, r in balls], dtype=float),
        is_mesh=np.array([e.kind == "mesh" for e in elements], dtype=np.bool_),
    )
    side = _RobotSide(
        segment=segment,
        is_cylinder=tuple(e.kind == "cylinder" for e in elements),
        is_mesh=tuple(e.kind == "mesh" for e in elements),
        clusters=clusters,
        clustered={
            i: len(e.mesh().faces) > CLUSTERED_ABOVE_TRIANGLES for i, e in enumerate(elements) if e.kind == "mesh"
        },
        geometries=tuple(fcl_geometry(e) for e in elements),
        all_elements=np.arange(len(elements), dtype=np.int64),
        element_arrays=element_arrays,
        mesh_clusters=MeshClusters(
            vertex_start,
            vertices,
            ball_start,
            centre,
            radius,
            cluster_start,
            cluster_ball_start,
            cluster_centre,
            cluster_radius,
        ),
        mesh_triangles=MeshTriangles(triangle_start, triangles, triangle_centre, triangle_radius),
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
        self._chain_scratch = ChainScratch.new(robot.n_joints) if side.chain is not None else None
        self._wanted = np.zeros(n_links, dtype=bool)  # the segments a check is restricted to
        self._selections: dict = {}  # segments asked → their elements
        self._obstacles = []
        n_obs = len(self.obstacles)
        # the obstacles' frames and shapes, as the compiled bounds read them
        self._frames = ObstacleFrames(
            np.zeros((n_obs, 3, 3)), np.zeros((n_obs, 3)), np.zeros(n_obs, dtype=np.int64), np.zeros((n_obs, 3))
        )
        for j, obstacle in enumerate(self.obstacles):
            shape, rotation = _fcl_shape(obstacle)
            self._obstacles.append(fcl.CollisionObject(shape, fcl.Transform(rotation, obstacle.center)))
            kind, half_extents = _shape_params(obstacle)
            self._frames.R_world_obstacle[j] = rotation
            self._frames.p_world_obstacle[j] = obstacle.center
            self._frames.kind[j] = kind
            self._frames.half_extents_m[j, : len(half_extents)] = half_extents
        self._distance_request = fcl.DistanceRequest(enable_signed_distance=True)
        self._collision_request = fcl.CollisionRequest()
        # the links' and elements' world poses at the configuration asked, and the compiled passes' outputs
        self._scratch = CullScratch.new(n_links, n_elements, len(side.mesh_clusters.cluster_centre), n_obs)

    def place_obstacles(self, centers_m) -> None:
        """Move the obstacles (rigidly, their orientation kept) to these centres ((M, 3) m, world): the
        referee of a scene whose obstacles move is asked at each step with their pose at that time."""
        centers = np.asarray(centers_m, dtype=float).reshape(len(self._obstacles), 3)
        for j, obj in enumerate(self._obstacles):
            c = centers[j].copy()
            obj.setTransform(fcl.Transform(self._frames.R_world_obstacle[j], c))
            self._frames.p_world_obstacle[j] = c  # the compiled bounds read the centres from here

    def _place(self, q) -> None:
        """The world pose of every segment's link at ``q``; the elements' follow in :func:`culling_pass`.
        From the compiled chain (pinocchio's placements without its call per frame, tested against
        them), or from pinocchio where the chain is not compiled."""
        chain, links, scratch, out = self._side.chain, self._side.links, self._chain_scratch, self._scratch
        if chain is not None and links is not None and scratch is not None:
            link_poses(
                chain.parent,
                chain.placement_R,
                chain.placement_p,
                chain.axis,
                links.joint,
                links.R_joint_link,
                links.p_joint_link,
                np.asarray(q, dtype=float),
                scratch.R,
                scratch.o,
                scratch.M,
                out.link_R,
                out.link_p,
            )
            return
        for k, (R, p) in enumerate(self.robot.segment_link_poses(q)):
            out.link_R[k] = R
            out.link_p[k] = p

    def _put(self, i: int) -> None:
        """Place element i's fcl object at its pose (made on first use: most elements are never asked)."""
        R_e, p_e = self._scratch.element_R[i], self._scratch.element_p[i]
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
        cluster_start = side.mesh_clusters.cluster_start
        lower_cluster = self._scratch.lower_cluster[cluster_start[i] : cluster_start[i + 1], j]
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
            elements = self._selections[key] = side.all_elements[self._wanted[side.element_arrays.link]]
        return elements

    def _compiled(self, function: Callable, args: tuple) -> Callable:
        """``function`` compiled for ``args`` (:func:`robots._jit.entry_point`), once per robot."""
        compiled = self._side.compiled.get(function)
        if compiled is None:
            compiled = self._side.compiled[function] = entry_point(function, *args)
        return compiled

    def _cull(self, q, elements: np.ndarray) -> tuple[float, int]:
        """Place the robot at ``q`` and run :func:`culling_pass` on ``elements``: (upper bound, candidates)."""
        side = self._side
        self._place(q)
        args = (side.element_arrays, side.mesh_clusters, elements, self._frames, CULL_MARGIN_M, self._scratch)
        return self._compiled(culling_pass, args)(*args)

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
        args = (
            side.element_arrays,
            side.mesh_triangles,
            self._elements(segments),
            self._frames,
            float(threshold_m),
            self._scratch,
        )
        cleared, count = self._compiled(clears_pass, args)(*args)
        if not cleared:
            return False
        n_obs = len(self._obstacles)
        for f in self._scratch.candidates[:count].tolist():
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
            lower_pair = self._scratch.lower_pair.ravel()
            for f in self._scratch.candidates[:count].tolist():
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
