"""robots/segments.py: the vectorised segment–segment distance against a brute-force reference, and the
point–cylinder distance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robots.distance import closest_segment_segment
from robots.segments import point_cylinder_distance, segments_distance


def _point_segment(p, q0, q1) -> float:
    d = q1 - q0
    dd = float(d @ d)
    t = 0.0 if dd == 0.0 else min(1.0, max(0.0, float((p - q0) @ d) / dd))
    return float(np.linalg.norm(p - (q0 + t * d)))


def _brute_segments(a0, a1, b0, b1, n=401) -> float:
    """min over s of the exact point–segment distance of a0 + s (a1 − a0) to b0–b1 (convex in s): a grid,
    then a ternary search around its best point."""
    def dist(s):
        return _point_segment(a0 + s * (a1 - a0), b0, b1)

    grid = np.linspace(0.0, 1.0, n)
    i = int(np.argmin([dist(s) for s in grid]))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, n - 1)]
    for _ in range(100):
        m1, m2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        if dist(m1) < dist(m2):
            hi = m2
        else:
            lo = m1
    return min(dist(0.5 * (lo + hi)), dist(0.0), dist(1.0))


@settings(deadline=None, max_examples=25)
@given(seed=st.integers(0, 2**32 - 1))
def test_segments_distance_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    a0, a1, b0, b1 = rng.uniform(-1, 1, (4, 16, 3))
    b1[:4] = b0[:4] + 0.3 * (a1[:4] - a0[:4])  # parallel pairs
    b0[4], b1[4] = a0[4] + 0.25 * (a1[4] - a0[4]), a0[4] + 0.75 * (a1[4] - a0[4])  # collinear, overlapping: 0
    b1[5] = b0[5]  # b a point
    a1[6] = a0[6]  # a a point
    a1[7], b1[7] = a0[7], b0[7]  # both points
    d = segments_distance(a0, a1, b0, b1)
    assert d.shape == (16,)
    brute = np.array([_brute_segments(*(x[m] for x in (a0, a1, b0, b1))) for m in range(16)])
    np.testing.assert_allclose(d, brute, atol=1e-9)
    assert d[4] == pytest.approx(0.0, abs=1e-12)
    assert d[7] == pytest.approx(np.linalg.norm(a0[7] - b0[7]), abs=1e-15)
    for m in range(8, 16):  # the compiled closest points of the hot path give the same distance
        s, t = closest_segment_segment(a0[m], a1[m], b0[m], b1[m])
        compiled = np.linalg.norm(a0[m] + s * (a1[m] - a0[m]) - (b0[m] + t * (b1[m] - b0[m])))
        assert d[m] == pytest.approx(compiled, abs=1e-12)


def test_segments_distance_broadcasts_one_segment_against_many():
    rng = np.random.default_rng(3)
    a0, a1 = rng.uniform(-1, 1, (2, 3))
    b0, b1 = rng.uniform(-1, 1, (2, 40, 3))
    many = segments_distance(a0, a1, b0, b1)
    assert many.shape == (40,)
    for m in range(40):
        one = segments_distance(a0, a1, b0[m], b1[m])
        assert one.shape == ()
        assert float(one) == pytest.approx(many[m], abs=1e-15)
    # the two crossing diagonals of a unit square, 0.2 apart in z
    assert float(segments_distance([0, 0, 0], [1, 1, 0], [1, 0, 0.2], [0, 1, 0.2])) == pytest.approx(0.2, abs=1e-15)


def test_segments_distance_refuses_points_that_are_not_3_vectors():
    with pytest.raises(ValueError, match="3-vectors"):
        segments_distance(np.zeros(2), np.ones(2), np.zeros(2), np.ones(2))
    with pytest.raises(ValueError):
        segments_distance(np.zeros((4, 3)), np.ones((5, 3)), np.zeros(3), np.ones(3))


def test_point_cylinder_distance_inside_beside_and_off_the_rim():
    c = np.array([0.5, 0.0, 0.2])
    assert point_cylinder_distance(c, c, 0.04, 0.3) == pytest.approx(-0.04)  # the centre: the side is nearest
    assert point_cylinder_distance(c + [0.1, 0.0, 0.0], c, 0.04, 0.3) == pytest.approx(0.06)  # beside the side
    assert point_cylinder_distance(c + [0.0, 0.0, 0.25], c, 0.04, 0.3) == pytest.approx(0.10)  # above the top
    assert point_cylinder_distance(c + [0.07, 0.0, 0.19], c, 0.04, 0.3) == pytest.approx(math.hypot(0.03, 0.04))
