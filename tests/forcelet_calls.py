"""What the forcelet tests share: each forcelet called directly (numba functions, callable with numpy
arrays and the NamedTuple gains) on a kinematic state from :meth:`robots.Robot.kinematics`, small vector
helpers, states along the flow θ̈ = F for finite differences in time, and an obstacle placed beside
CoRA's hand segment (tests/test_forcelets_obstacles.py, tests/test_forcelets_compose.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import forcelets
from forcelets.obstacles import ObstaclePairs, obstacle_avoidance
from forcelets.orientation import orientation
from forcelets.reaching import reaching
from robots.distance import closest_segment_obstacle, obstacle_arrays
from robots.geometry import Box, Cylinder, Sphere

H_T = 1e-6  # s, time step of the central differences along the flow (error ∝ H_T², checked to converge)

SEGMENT = 5  # the hand segment: at the default start, clear of the other segments sideways
S_ALONG = 0.8  # where along the hand segment the obstacle stands (far from the wrist segment)


def unit(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    return x / np.linalg.norm(x)


def perpendicular(a, hint=(0.3, -0.5, 0.8)) -> np.ndarray:
    """A unit vector perpendicular to a."""
    a = unit(a)
    h = np.asarray(hint, dtype=float)
    return unit(h - (h @ a) * a)


def rodrigues(axis, angle) -> np.ndarray:
    k = unit(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def call_reaching(kin, target, g):
    out = np.zeros(kin.q.shape[0])
    d, phi, speed, iota = reaching(kin.p_world_tool, kin.v_world_tool, kin.J_tool, kin.dJdq_tool,
                                   np.asarray(target, dtype=float), g, out, np.zeros(3))
    return out, (d, phi, speed, iota)


def call_orientation(kin, axis_obj, g, d=0.0, v_des=0.15, coupling_on=False):
    out = np.zeros(kin.q.shape[0])
    res = orientation(kin.axis_world_grasp, kin.omega_world_tool, kin.J_omega_tool, kin.dJdq_omega_tool,
                      np.asarray(axis_obj, dtype=float), d, v_des, coupling_on, g, out)
    return out, res


def flow_pair(q, dq, ddq, h=H_T):
    """States at t = ±h along the flow with θ̈ = ddq held constant: (q, θ̇) at −h and at +h."""
    return ((q - h * dq + 0.5 * h * h * ddq, dq - h * ddq),
            (q + h * dq + 0.5 * h * h * ddq, dq + h * ddq))


def call_obstacles(cora, kin, obstacle, g=forcelets.ObstacleGains()):
    n_seg = len(cora.segments)
    out = np.zeros(8)
    clearance = np.full(n_seg, np.inf)
    total = obstacle_avoidance(kin.points_world, kin.J_points, kin.dq, cora.segment_radii_m,
                               obstacle_arrays([obstacle]), g, out, clearance, ObstaclePairs.new(8, n_seg))
    return out, total, clearance


def obstacle_beside(cora, q, shape, delta):
    """An obstacle at clearance δ from the hand segment's axis point at S_ALONG, horizontally beside it
    (perpendicular to the segment, so that point is the closest one).

    Returns (obstacle, closest point q_S on the segment axis, its Jacobian J_q, d̂ toward the obstacle).
    Only the hand segment is within the forcelet's range (b_δ) of the obstacle: checked here.
    """
    kin = cora.kinematics(q, np.zeros(8))
    A, B = kin.points_world[2 * SEGMENT], kin.points_world[2 * SEGMENT + 1]
    side = unit(np.cross(B - A, [0, 0, 1]))
    r_s = cora.segments[SEGMENT].radius_m
    mid = (1 - S_ALONG) * A + S_ALONG * B
    if shape == "sphere":
        r = 0.04
        obs = Sphere(mid + (r_s + r + delta) * side, r)
    elif shape == "cylinder":  # vertical, its axis crossing the level of the segment's middle
        r = 0.03
        obs = Cylinder(mid + (r_s + r + delta) * side, (0, 0, 1), r, 0.2)
    else:  # a small cube facing the segment
        h = 0.01
        obs = Box(mid + (r_s + delta + h) * side, (2 * h, 2 * h, 2 * h), axis=side)
    # the closest point the forcelet uses: S_ALONG for the sphere and the cylinder; for the cube, whose
    # face is parallel to the segment, any point facing it is nearest, so take the one it finds
    s_q, ox, oy, oz = closest_segment_obstacle(A, B, obstacle_arrays([obs]), 0)
    if shape != "box":
        assert s_q == pytest.approx(S_ALONG, abs=1e-9)
    else:
        assert abs(s_q - S_ALONG) < 0.01 * math.sqrt(2) / np.linalg.norm(B - A) + 1e-6  # within the face
    mid = (1 - s_q) * A + s_q * B
    side = unit(np.array([ox, oy, oz]) - mid)
    J_q = (1 - s_q) * kin.J_points[2 * SEGMENT] + s_q * kin.J_points[2 * SEGMENT + 1]
    _, _, clearance = call_obstacles(cora, kin, obs)
    assert clearance[SEGMENT] == pytest.approx(delta, abs=1e-6)
    others = np.delete(clearance, SEGMENT)
    assert np.all(others > forcelets.ObstacleGains().b_delta + 0.005), others
    return obs, mid, J_q, side


def approaching_dq(J_q, d_hat, speed, psi, rng):
    """Joint rates moving the closest point at the given speed, at heading ψ to the obstacle."""
    t = perpendicular(d_hat, (0, 0, 1))
    u = speed * (math.cos(psi) * d_hat + math.sin(psi) * t)
    Jp = np.linalg.pinv(J_q)
    dq = Jp @ u + (np.eye(8) - Jp @ J_q) @ rng.normal(size=8) * 0.05
    return dq, u
