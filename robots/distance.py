"""Closest points between a link segment and an obstacle's core, compiled for the hot path.

An obstacle is reduced to a core and a radius: a cylinder to its axis segment
(the capsule around it, which contains the exact cylinder), a sphere to its
centre, a box to its volume (radius 0). :func:`obstacle_arrays` packs
:mod:`robots.geometry` shapes into the arrays these functions read
(:class:`ObstacleArrays`); the obstacle forcelet (forcelets/obstacles.py) asks
:func:`closest_segment_obstacle` for the pairs that :func:`clearance_lower_bound` (its broad
phase: bounding boxes) cannot rule out. The exact distances of the URDF
geometry are the referee's (robots/referee.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from robots._jit import njit
from robots.geometry import Box, Cylinder, Obstacle, Sphere

SHAPE_CAPSULE = 0  # cylinder (as the capsule around its axis) and sphere (a point core)
SHAPE_BOX = 1


class ObstacleArrays(NamedTuple):
    """M obstacles as arrays (world frame, m): what the compiled obstacle forcelet reads."""

    kind: np.ndarray  # (M,) int, SHAPE_CAPSULE or SHAPE_BOX
    p0: np.ndarray  # (M, 3) capsule core from p0 ...
    p1: np.ndarray  # (M, 3) ... to p1 (equal for a sphere)
    radius: np.ndarray  # (M,) capsule radius (0 for a box)
    center: np.ndarray  # (M, 3) every shape's centre
    R: np.ndarray  # (M, 3, 3) box rotation (identity otherwise)
    half: np.ndarray  # (M, 3) box half edge lengths (0 otherwise)
    velocity: np.ndarray  # (M, 3) m/s, each obstacle's velocity (0: at rest; forcelets/motion.py moves them)
    bound_half: np.ndarray  # (M, 3) m, half extents along the world axes about ``center`` of a box holding the core
    bound_work_m: np.ndarray  # (M,) work of the forcelet's broad phase: each obstacle's bound for the segment at hand


def obstacle_arrays(obstacles: tuple[Obstacle, ...] | list[Obstacle]) -> ObstacleArrays:
    """Pack :mod:`robots.geometry` shapes into :class:`ObstacleArrays`."""
    m = len(obstacles)
    kind = np.zeros(m, dtype=np.int64)
    p0 = np.zeros((m, 3))
    p1 = np.zeros((m, 3))
    radius = np.zeros(m)
    center = np.zeros((m, 3))
    R = np.tile(np.eye(3), (m, 1, 1))
    half = np.zeros((m, 3))
    bound_half = np.zeros((m, 3))
    for i, obs in enumerate(obstacles):
        center[i] = obs.center
        if isinstance(obs, Cylinder):
            p0[i], p1[i] = obs.segment
            radius[i] = obs.radius
        elif isinstance(obs, Sphere):
            p0[i] = p1[i] = obs.center
            radius[i] = obs.radius
        elif isinstance(obs, Box):
            kind[i] = SHAPE_BOX
            R[i] = obs.rotation
            half[i] = 0.5 * obs.size
        else:
            raise TypeError(f"unsupported obstacle shape: {type(obs).__name__}")
        # the world-axis box about the centre that holds the turned box, or the capsule's core; obstacles
        # move by translation, centre and core together, so it stays valid
        if kind[i] == SHAPE_BOX:
            bound_half[i] = np.abs(R[i]) @ half[i]
        else:
            bound_half[i] = np.maximum(np.abs(p0[i] - center[i]), np.abs(p1[i] - center[i]))
    return ObstacleArrays(kind, p0, p1, radius, center, R, half, np.zeros((m, 3)), bound_half, np.zeros(m))


@njit(inline="always")
def segment_segment_params(p0x, p0y, p0z, p1x, p1y, p1z, q0x, q0y, q0z, q1x, q1y, q1z):
    """(s, t) ∈ [0, 1]² of the closest points of segments p0p1 and q0q1 given by their coordinates
    (Ericson 5.1.9): :func:`closest_segment_segment` on scalars, for the hot path's loops, where an array
    argument costs a reference count each call (docs/MEASUREMENTS.md § step-reference-counts)."""
    d1x, d1y, d1z = p1x - p0x, p1y - p0y, p1z - p0z
    d2x, d2y, d2z = q1x - q0x, q1y - q0y, q1z - q0z
    rx, ry, rz = p0x - q0x, p0y - q0y, p0z - q0z
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    f = d2x * rx + d2y * ry + d2z * rz
    eps = 1e-18
    if a <= eps and e <= eps:
        return 0.0, 0.0
    if a <= eps:
        return 0.0, min(1.0, max(0.0, f / e))
    c = d1x * rx + d1y * ry + d1z * rz
    if e <= eps:
        return min(1.0, max(0.0, -c / a)), 0.0
    b = d1x * d2x + d1y * d2y + d1z * d2z
    denom = a * e - b * b
    s = min(1.0, max(0.0, (b * f - c * e) / denom)) if denom > 1e-18 else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = min(1.0, max(0.0, -c / a))
    elif t > 1.0:
        t = 1.0
        s = min(1.0, max(0.0, (b - c) / a))
    return s, t


@njit
def closest_segment_segment(p0, p1, q0, q1):
    """(s, t) ∈ [0, 1]² of the closest points of segments p0p1 and q0q1 (Ericson 5.1.9)."""
    return segment_segment_params(p0[0], p0[1], p0[2], p1[0], p1[1], p1[2], q0[0], q0[1], q0[2], q1[0], q1[1], q1[2])


@njit
def clamp_to_box(px, py, pz, center, R, half):
    """The point of an oriented box nearest to P (world frame)."""
    rx, ry, rz = px - center[0], py - center[1], pz - center[2]
    ox, oy, oz = center[0], center[1], center[2]
    for i in range(3):
        c = rx * R[0, i] + ry * R[1, i] + rz * R[2, i]
        c = min(half[i], max(-half[i], c))
        ox += c * R[0, i]
        oy += c * R[1, i]
        oz += c * R[2, i]
    return ox, oy, oz


@njit
def _box_dist2(s, a0, a1, a2, d0, d1, d2, h0, h1, h2) -> float:
    """Squared distance of the point a + s d (box frame) to the box [−h, h] (half edges h0, h1, h2)."""
    total = 0.0
    e = abs(a0 + s * d0) - h0
    if e > 0.0:
        total += e * e
    e = abs(a1 + s * d1) - h1
    if e > 0.0:
        total += e * e
    e = abs(a2 + s * d2) - h2
    if e > 0.0:
        total += e * e
    return total


@njit
def _knot(m, a0, a1, a2, d0, d1, d2, h0, h1, h2):
    """Knot ``m`` (0..7) of :func:`closest_segment_box`: 0 and 1, then where coordinate (m − 2) // 2
    crosses its face plane −h (m even) or +h (m odd) inside (0, 1); (False, 0) when it does not."""
    if m == 0:
        return True, 0.0
    if m == 1:
        return True, 1.0
    i = (m - 2) // 2
    sign = -1.0 if m % 2 == 0 else 1.0
    a = a0 if i == 0 else (a1 if i == 1 else a2)
    d = d0 if i == 0 else (d1 if i == 1 else d2)
    h = h0 if i == 0 else (h1 if i == 1 else h2)
    if abs(d) > 1e-15:
        s = (sign * h - a) / d
        if 0.0 < s < 1.0:
            return True, s
    return False, 0.0


@njit
def _piece_term(p, a, d, h):
    """(num, den) of coordinate a + s d on the piece whose midpoint puts it at p."""
    if p > h:
        return d * (a - h), d * d
    if p < -h:
        return d * (a + h), d * d
    return 0.0, 0.0


@njit
def closest_segment_box(a, b, center, R, half) -> float:
    """Parameter s ∈ [0, 1] of the point of segment ab nearest to an oriented box.

    In the box frame the squared distance Σ_i max(|a_i + s d_i| − h_i, 0)² is a
    convex piecewise quadratic of s whose pieces meet where a coordinate crosses
    a face plane (a_i + s d_i = ±h_i); each piece is minimised in closed form, so
    the result is exact (an iteration of alternating projections converged at
    rate cos² of the angle to a face and stopped centimetres short). Of equal
    minima the smallest s. Allocation-free (the hot path): the at most 8 knots are
    enumerated by :func:`_knot`, each piece is a knot and the next knot above it.
    """
    cx, cy, cz = a[0] - center[0], a[1] - center[1], a[2] - center[2]
    ex, ey, ez = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    a0 = cx * R[0, 0] + cy * R[1, 0] + cz * R[2, 0]
    a1 = cx * R[0, 1] + cy * R[1, 1] + cz * R[2, 1]
    a2 = cx * R[0, 2] + cy * R[1, 2] + cz * R[2, 2]
    d0 = ex * R[0, 0] + ey * R[1, 0] + ez * R[2, 0]
    d1 = ex * R[0, 1] + ey * R[1, 1] + ez * R[2, 1]
    d2 = ex * R[0, 2] + ey * R[1, 2] + ez * R[2, 2]
    h0, h1, h2 = half[0], half[1], half[2]  # numbers to the helpers: no array bound per call
    best_s = 0.0
    best = _box_dist2(0.0, a0, a1, a2, d0, d1, d2, h0, h1, h2)
    for m in range(8):
        ok, lo = _knot(m, a0, a1, a2, d0, d1, d2, h0, h1, h2)
        if not ok:
            continue
        f = _box_dist2(lo, a0, a1, a2, d0, d1, d2, h0, h1, h2)
        if f < best or (f == best and lo < best_s):
            best, best_s = f, lo
        hi = np.inf  # the next knot above lo: the piece [lo, hi]
        for k in range(8):
            ok_k, s_k = _knot(k, a0, a1, a2, d0, d1, d2, h0, h1, h2)
            if ok_k and lo < s_k < hi:
                hi = s_k
        if hi == np.inf:
            continue
        mid = 0.5 * (lo + hi)
        n0, w0 = _piece_term(a0 + mid * d0, a0, d0, h0)
        n1, w1 = _piece_term(a1 + mid * d1, a1, d1, h1)
        n2, w2 = _piece_term(a2 + mid * d2, a2, d2, h2)
        num = n0 + n1 + n2
        den = w0 + w1 + w2
        if den > 0.0:
            s = min(hi, max(lo, -num / den))
            f = _box_dist2(s, a0, a1, a2, d0, d1, d2, h0, h1, h2)
            if f < best or (f == best and s < best_s):
                best, best_s = f, s
    return best_s


@njit(inline="always")
def closest_segment_capsule(ax, ay, az, bx, by, bz, p0, p1, m):
    """(s on ab, ox, oy, oz) of the closest points of segment ab (coordinates) and the core p0[m]p1[m] of
    capsule ``m`` (``p0``, ``p1``: :class:`ObstacleArrays`' (M, 3) arrays, read by index)."""
    o0x, o0y, o0z = p0[m, 0], p0[m, 1], p0[m, 2]
    o1x, o1y, o1z = p1[m, 0], p1[m, 1], p1[m, 2]
    s, t = segment_segment_params(ax, ay, az, bx, by, bz, o0x, o0y, o0z, o1x, o1y, o1z)
    return s, o0x + t * (o1x - o0x), o0y + t * (o1y - o0y), o0z + t * (o1z - o0z)


@njit
def closest_segment_obstacle(a, b, obstacles, m):
    """Closest points of segment ab and the core of obstacle ``m`` of ``obstacles`` (:class:`ObstacleArrays`):
    (s on ab, ox, oy, oz).

    Capsule cores are segments p0p1 (a sphere's is a point); a box is its volume
    (:func:`closest_segment_box`).
    """
    if obstacles.kind[m] == SHAPE_CAPSULE:
        return closest_segment_capsule(a[0], a[1], a[2], b[0], b[1], b[2], obstacles.p0, obstacles.p1, m)
    center = obstacles.center[m]
    R = obstacles.R[m]
    half = obstacles.half[m]
    s = closest_segment_box(a, b, center, R, half)
    ox, oy, oz = clamp_to_box(
        a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2]), center, R, half
    )
    return s, ox, oy, oz


@njit
def segment_clearance(a, b, seg_radius, obstacles, m) -> float:
    """The clearance (m) between the capsule of segment ab (radius ``seg_radius``) and obstacle ``m``'s
    surface: the distance of their closest points (:func:`closest_segment_obstacle`) less both radii
    (a box has none); negative where they overlap."""
    r_o = obstacles.radius[m] if obstacles.kind[m] == SHAPE_CAPSULE else 0.0
    s, ox, oy, oz = closest_segment_obstacle(a, b, obstacles, m)
    ex = ox - (a[0] + s * (b[0] - a[0]))
    ey = oy - (a[1] + s * (b[1] - a[1]))
    ez = oz - (a[2] + s * (b[2] - a[2]))
    return math.sqrt(ex * ex + ey * ey + ez * ez) - seg_radius - r_o


@njit
def clearance_lower_bound(a, b, obstacles, m) -> float:
    """A lower bound (m) on the distance from segment ab to obstacle ``m``'s surface, the core distance
    of :func:`closest_segment_obstacle` less the capsule radius; never above it (to rounding).

    The segment lies in the world-axis box of its end points, the obstacle's core in the box
    ``bound_half`` about its centre; the distance of two such boxes, √Σ gap_i², bounds that of what
    they hold: tight for boards and posts turned about z and for upright cans, where a bounding
    sphere is not. Allocation-free, a few ns. :func:`box_clearance_lower_bound` is a box's tighter one.
    """
    c = obstacles.center[m]
    h = obstacles.bound_half[m]
    total = 0.0
    for i in range(3):
        gap = max(min(a[i], b[i]) - c[i] - h[i], c[i] - h[i] - max(a[i], b[i]))
        if gap > 0.0:
            total += gap * gap
    return math.sqrt(total) - obstacles.radius[m]


@njit
def box_clearance_lower_bound(a, b, obstacles, m) -> float:
    """A lower bound (m) on the distance from segment ab to box ``m``: as :func:`clearance_lower_bound`
    in the box's own frame (the segment's end points turned into it, its half edges), so as tight for a
    box turned any way as for one along the world axes. Allocation-free, ~10 ns."""
    c = obstacles.center[m]
    R = obstacles.R[m]
    h = obstacles.half[m]
    cx, cy, cz = a[0] - c[0], a[1] - c[1], a[2] - c[2]
    ex, ey, ez = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    total = 0.0
    for i in range(3):
        pa = cx * R[0, i] + cy * R[1, i] + cz * R[2, i]
        pe = ex * R[0, i] + ey * R[1, i] + ez * R[2, i]
        gap = max(pa + min(pe, 0.0) - h[i], -h[i] - pa - max(pe, 0.0))
        if gap > 0.0:
            total += gap * gap
    return math.sqrt(total)
