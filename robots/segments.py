"""Distances between segments, and of a point to a cylinder, in numpy: vectorised, off the hot path.

For design programmes and checks that ask many pairs at once (the survey's start postures:
scenes/survey/). The obstacle forcelet's closest points are compiled, one pair per call
(robots/distance.py, ``closest_segment_segment``); the two follow the same construction.
"""

from __future__ import annotations

import math

import numpy as np

PARALLEL_EPS = 1e-12  # m⁴, |d1|²|d2|² − (d1·d2)² at or below which the lines count as parallel
POINT_EPS = 1e-18  # m², |d|² at or below which a segment is its point


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", u, v)


def segments_distance(a0, a1, b0, b1) -> np.ndarray:
    """The distance (m) between segment a0–a1 and segment b0–b1, row by row.

    Each argument is a point (3,) or rows of points (..., 3); they broadcast against each other
    (one segment against M: ``segments_distance(p, q, B0, B1)``), and the result has their
    broadcast shape less the last axis (a 0-d array for four points). A segment of length zero is
    its point. The closest points are a0 + s (a1 − a0) and b0 + t (b1 − b0), s, t ∈ [0, 1]: s of
    the closest points of the two lines, clamped (0 for parallel lines), t for it; where t leaves
    [0, 1] it is clamped and s found again for it.
    """
    points = [np.asarray(x, dtype=float) for x in (a0, a1, b0, b1)]
    shape = np.broadcast_shapes(*(p.shape for p in points))
    if not shape or shape[-1] != 3:
        raise ValueError(
            f"segment end points must be 3-vectors (shape (..., 3)), got shapes {[p.shape for p in points]}"
        )
    a0, a1, b0, b1 = (np.broadcast_to(p, shape) for p in points)
    d1, d2, r = a1 - a0, b1 - b0, a0 - b0  # new arrays of the full shape: one arithmetic for every row
    a, e = _dot(d1, d1), _dot(d2, d2)
    f, c, b = _dot(d2, r), _dot(d1, r), _dot(d1, d2)
    den = a * e - b * b
    lines = den > PARALLEL_EPS
    s = np.where(lines, np.clip((b * f - c * e) / np.where(lines, den, 1.0), 0.0, 1.0), 0.0)
    a_is_segment, b_is_segment = a > POINT_EPS, e > POINT_EPS
    a_safe = np.where(a_is_segment, a, 1.0)
    t = (b * s + f) / np.where(b_is_segment, e, 1.0)
    s = np.where(t < 0.0, np.clip(-c / a_safe, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a_safe, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    # b0–b1 a point: t = 0 and s its projection on a0–a1 (a0–a1 a point as well: s = 0, since c = 0 then)
    s = np.where(b_is_segment, s, np.clip(-c / a_safe, 0.0, 1.0))
    t = np.where(b_is_segment, t, 0.0)
    return np.linalg.norm(a0 + s[..., None] * d1 - (b0 + t[..., None] * d2), axis=-1)


def point_cylinder_distance(p, center, radius: float, length: float) -> float:
    """Signed distance (m) from point ``p`` to the surface of a vertical cylinder (its axis along z
    through ``center``), negative inside."""
    r = math.hypot(p[0] - center[0], p[1] - center[1]) - radius
    h = abs(p[2] - center[2]) - 0.5 * length
    if r <= 0.0 and h <= 0.0:
        return max(r, h)
    return math.hypot(max(r, 0.0), max(h, 0.0))
