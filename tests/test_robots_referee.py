"""The collision referee on the URDF's own geometry (robots/referee.py): it measures the meshes, not the
capsules; its culled check is the plain check on the whole geometry; it places the links as pinocchio
does, with or without the compiled chain; referees of one robot in threads answer as alone."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from arms import ARMS

import robots


def test_referee_measures_the_mesh_not_the_capsule(panda):
    """A sphere beside link4: the referee's clearance is the distance to the mesh (trimesh's own
    closest point), larger than the capsule's."""
    q = panda.start_posture_rad
    k = [s.name for s in panda.segments].index("panda_link4")
    R, p = panda.segment_link_poses(q)[k]
    element = panda.collision_elements[panda.element_segment.index(k)]
    mesh = element.mesh().copy()
    mesh.apply_transform(np.block([[R @ element.R_link_element, (R @ element.p_link_element + p)[:, None]],
                                   [np.zeros((1, 3)), np.ones((1, 1))]]))
    seg = panda.segments[k]
    a, b = R @ seg.a_link_m + p, R @ seg.b_link_m + p
    for gap in (0.01, 0.03):
        # a point 'gap + radius' out from the capsule's side, normal to its axis
        mid = 0.5 * (a + b)
        normal = np.cross(b - a, [0.0, 0.0, 1.0])
        normal /= np.linalg.norm(normal)
        centre = mid + normal * (seg.radius_m + gap + 0.02)
        report = robots.CollisionReferee(panda, [robots.Sphere(centre, 0.02)]).check(q, segments=[k])
        _, dist, _ = trimesh.proximity.closest_point(mesh, centre[None, :])
        assert report.clearance_m == pytest.approx(dist[0] - 0.02, abs=1e-6)
        assert report.clearance_m > gap  # the mesh lies inside its capsule
        assert report.link == "panda_link4" and not report.in_collision


def test_referee_mesh_in_contact(panda):
    q = panda.start_posture_rad
    k = [s.name for s in panda.segments].index("panda_link4")
    R, p = panda.segment_link_poses(q)[k]
    e = panda.collision_elements[panda.element_segment.index(k)]
    vertex = R @ (e.R_link_element @ e.mesh().vertices[0] + e.p_link_element) + p
    report = robots.CollisionReferee(panda, [robots.Sphere(vertex, 0.01)]).check(q)
    assert report.in_collision and report.clearance_m == 0.0


def test_referee_shortcut_gives_the_full_answer(arm, rng):
    """Skipping pairs and triangle clusters by their bounds changes no report."""
    obstacles = [robots.Sphere([0.4, 0.1, 0.4], 0.06), robots.Cylinder([0.3, -0.3, 0.3], [0, 0, 1], 0.04, 0.6)]
    pruned = robots.CollisionReferee(arm, obstacles)
    full = robots.CollisionReferee(arm, obstacles, cull=False)  # every pair computed on the whole geometry
    collisions = 0
    for q in rng.uniform(arm.lower_rad, arm.upper_rad, (60, arm.n_joints)):
        a, b = pruned.check(q), full.check(q)
        assert a == b
        collisions += a.in_collision
    assert 0 < collisions < 60


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_culled_referee_is_the_plain_check_near_the_arm(name, rng):
    """Obstacles of every shape placed within a few cm of the arm (many in contact, many just
    apart): the culled referee reports what the plain check on the whole geometry reports, the
    same contact decisions, links and clearances, also for a few segments only."""
    robot = robots.load(name)
    outcomes = {True: 0, False: 0}
    for trial in range(45):
        q = rng.uniform(robot.lower_rad, robot.upper_rad)
        points = robot.segment_points(q)
        centre = points[rng.integers(len(points))] + rng.normal(size=3) * 0.06
        obstacles = [(robots.Sphere(centre, 0.04), robots.Cylinder(centre, rng.normal(size=3), 0.03, 0.3),
                      robots.Box(centre, [0.08, 0.04, 0.2], rng.normal(size=3)))[trial % 3]]
        if trial % 5 == 0:
            obstacles.append(robots.Sphere(points[rng.integers(len(points))] + [0.0, 0.0, 0.1], 0.05))
        culled = robots.CollisionReferee(robot, obstacles)
        plain = robots.CollisionReferee(robot, obstacles, cull=False)
        a, b = culled.check(q), plain.check(q)
        assert a == b, (q, obstacles)
        outcomes[a.in_collision] += 1
        some = sorted(rng.choice(len(robot.segments), size=2, replace=False).tolist())
        assert culled.check(q, segments=some) == plain.check(q, segments=some)
    assert min(outcomes.values()) >= 8, outcomes  # both kinds of answer were tested


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_referee_link_poses_are_pinocchios(name, rng):
    """The referee places the segment links by the compiled chain (robots.chain.link_poses): the
    frame placements pinocchio computes, to 1e-12."""
    from robots.chain import ChainScratch, link_arrays, link_poses, robot_chain

    robot = robots.load(name)
    chain, links = robot_chain(robot), link_arrays(robot, robot._segment_link_ids)
    scratch = ChainScratch.new(robot.n_joints)
    R = np.zeros((len(robot.segments), 3, 3))
    p = np.zeros((len(robot.segments), 3))
    for q in rng.uniform(robot.lower_rad, robot.upper_rad, (20, robot.n_joints)):
        link_poses(chain.parent, chain.placement_R, chain.placement_p, chain.axis, links.joint, links.R_joint_link,
                   links.p_joint_link, q, scratch.R, scratch.o, scratch.M, R, p)
        expected = robot.segment_link_poses(q)
        np.testing.assert_allclose(R, [r for r, _ in expected], atol=1e-12)
        np.testing.assert_allclose(p, [t for _, t in expected], atol=1e-12)


def test_referee_without_a_compiled_chain_places_the_links_by_pinocchio(rng):
    """A robot the compiled chain refuses (here a segment point on the base) is judged all the same:
    its referee places the links by pinocchio and reports what the compiled placement reports."""
    from robots.chain import UnsupportedChain, chain_arrays

    cora = robots.load("cora")
    base_point = dataclasses.replace(cora, _point_ids=(0,) + tuple(cora._point_ids[1:]))
    with pytest.raises(UnsupportedChain):
        chain_arrays(base_point)
    obstacles = [robots.Sphere([0.45, 0.0, 0.25], 0.05), robots.Cylinder([0.5, -0.2, 0.2], [0, 0, 1], 0.04, 0.3)]
    by_pinocchio = robots.CollisionReferee(base_point, obstacles)
    compiled = robots.CollisionReferee(cora, obstacles)
    assert by_pinocchio._side.chain is None and compiled._side.chain is not None
    for q in rng.uniform(cora.lower_rad, cora.upper_rad, (30, cora.n_joints)):
        a, b = by_pinocchio.check(q), compiled.check(q)
        assert (a.link, a.obstacle_index, a.in_collision) == (b.link, b.obstacle_index, b.in_collision)
        assert a.clearance_m == pytest.approx(b.clearance_m, abs=1e-9)


def test_referees_of_one_robot_in_threads_answer_as_alone():
    """Referees share their robot's geometry, not what they place: two of them (different obstacles)
    checking in two threads at once, switched every microsecond, answer what each does alone. The
    xArm7's large meshes are judged cluster by cluster, each cluster an fcl object of the referee."""
    import sys
    import threading

    arm = robots.load("xarm7")
    rng = np.random.default_rng(11)
    qs = rng.uniform(arm.lower_rad, arm.upper_rad, (40, arm.n_joints))
    points = arm.segment_points(qs[0])
    referees = [robots.CollisionReferee(arm, [robots.Sphere(points[k] + [0.0, 0.0, 0.06], 0.03)]) for k in (3, 9)]
    alone = [[r.check(q) for q in qs] for r in referees]
    assert any(referees[0]._side.clustered.values()) and len({rep.clearance_m for rep in alone[0] + alone[1]}) > 15
    together: list[list] = [[], []]

    def work(k):
        together[k] = [referees[k].check(q) for q in qs]

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        for _ in range(3):  # shared fcl objects (as before 2026-12-17) gave wrong answers in 3 of 5 such runs
            threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            assert together == alone
    finally:
        sys.setswitchinterval(interval)
