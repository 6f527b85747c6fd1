"""The referee's compiled bounds (robots/referee_bounds.py): a triangle's lower bound never above its
distance, and CollisionReferee.clears only where its check reports the clearance beyond."""

from __future__ import annotations

import numpy as np
import pytest
from arms import ARMS

import robots


def test_triangle_lower_bound_is_below_the_distance_and_exact_for_a_sphere(rng):
    """robots.referee_bounds.triangle_lower_bound against the least distance over a fine grid of points of
    the triangle (at least the true least): never above it; for a sphere equal to it to the grid."""
    from robots.referee_bounds import BOX, CYLINDER, SPHERE, _outside_distance, triangle_lower_bound

    weights = np.array([(i, j, 60 - i - j) for i in range(61) for j in range(61 - i)], dtype=float) / 60
    shapes = ((SPHERE, np.array([0.04, 0.0, 0.0])), (CYLINDER, np.array([0.04, 0.15, 0.0])),
              (BOX, np.array([0.05, 0.03, 0.1])))
    exact_at_a_face = {kind: 0 for kind, _ in shapes}
    for trial in range(900):
        kind, params = shapes[trial % 3]
        v = rng.normal(size=3) * 0.12 + rng.normal(size=(3, 3)) * rng.uniform(0.005, 0.06)
        bound = triangle_lower_bound(v, kind, params)
        least = min(_outside_distance(p[0], p[1], p[2], kind, params) for p in weights @ v)
        assert bound <= least + 1e-12, (kind, v)
        if kind == SPHERE:
            assert bound == pytest.approx(least, abs=2e-3 * np.ptp(v, axis=0).max())
        exact_at_a_face[kind] += bool(least - bound < 1e-9)
    assert min(exact_at_a_face.values()) >= 100, exact_at_a_face  # not a bound that says 0


@pytest.mark.parametrize("name", ("cora", *ARMS))
def test_referee_clears_only_what_its_check_puts_beyond(name, rng):
    """CollisionReferee.clears(q, t): True only where check(q) reports a clearance above t (to fcl's
    tolerance; below 0, never: a ball bounds no penetration depth); and it does clear most
    configurations 2 mm short of their clearance, the meshes by their triangles alone."""
    robot = robots.load(name)
    cleared = asked = 0
    for trial in range(36):
        q = rng.uniform(robot.lower_rad, robot.upper_rad)
        points = robot.segment_points(q)
        centre = points[rng.integers(len(points))] + rng.normal(size=3) * 0.08
        obstacle = (robots.Sphere(centre, 0.04), robots.Cylinder(centre, rng.normal(size=3), 0.03, 0.3),
                    robots.Box(centre, [0.08, 0.04, 0.2], rng.normal(size=3)))[trial % 3]
        referee = robots.CollisionReferee(robot, [obstacle])
        report = referee.check(q)
        some = sorted(rng.choice(len(robot.segments), size=2, replace=False).tolist())
        for threshold in report.clearance_m + np.array([-0.01, -0.002, -1e-4, 1e-4, 0.002]):
            if referee.clears(q, threshold):
                assert report.clearance_m > threshold - 1e-5, (q, obstacle, threshold)
            if referee.clears(q, threshold, some):
                assert referee.check(q, segments=some).clearance_m > threshold - 1e-5, (q, obstacle, some)
        if report.clearance_m > 0.005:
            asked += 1
            cleared += referee.clears(q, report.clearance_m - 0.002)
    assert asked >= 8 and cleared >= 0.6 * asked, (cleared, asked)
