"""Compiled kinematics of a serial chain of revolute joints: the fast path.

The reference kinematics is :meth:`robots.Robot.kinematics` (pinocchio). For
the integration loop, where a Python→C++ call per frame costs more than the
math, the same quantities are computed here in one compiled function from the
pinocchio model's joint placements and axes, read once at load time. A test
checks both against each other to 1e-12 on random states.

For joint j with world rotation R_j, origin o_j and unit axis z_j (all
revolute), and a point x carried by joint i:

    J_x[:, j]   = z_j × (x − o_j)                 for j in the support of i
    J̇_x θ̇      = Σ_j (ω_{p(j)} × z_j) × (x − o_j) θ̇_j + z_j × (ẋ − ȯ_j) θ̇_j
    J_ω[:, j]   = z_j,   J̇_ω θ̇ = Σ_j (ω_{p(j)} × z_j) θ̇_j

with ω_{p(j)} the angular velocity of joint j's parent.
"""

from __future__ import annotations

import math
import weakref
from typing import NamedTuple

import numpy as np

from robots._jit import njit
from robots.records import record_eq, record_hash, record_ne


class ChainArrays(NamedTuple):
    """A robot's chain as arrays for :func:`chain_kinematics`; compares and hashes by value."""

    parent: np.ndarray  # (n,) int, index of the parent joint, −1 for the base
    placement_R: np.ndarray  # (n, 3, 3) joint placement in its parent joint frame
    placement_p: np.ndarray  # (n, 3)
    axis: np.ndarray  # (n, 3) unit joint axis in the joint frame
    support: np.ndarray  # (n, n) bool, support[i, j]: joint j moves joint i
    point_joint: np.ndarray  # (P,) int, the joint carrying each segment end point
    point_offset: np.ndarray  # (P, 3) its position in that joint's frame
    tool_joint: int
    tool_R: np.ndarray  # (3, 3) tool frame in its joint's frame
    tool_p: np.ndarray  # (3,)
    grasp_axis_in_tool: np.ndarray  # (3,)

    def __eq__(self, other: object) -> bool:
        return record_eq(self, other)

    def __ne__(self, other: object) -> bool:
        return record_ne(self, other)

    def __hash__(self) -> int:
        return record_hash(self)


class ChainScratch(NamedTuple):
    """Work arrays of :func:`chain_kinematics`, per joint: world rotation, origin, axis, angular
    velocity, origin velocity, and the angular velocity of its parent; ``M`` (3, 3) too."""

    R: np.ndarray  # (n, 3, 3)
    o: np.ndarray  # (n, 3)
    z: np.ndarray  # (n, 3)
    w: np.ndarray  # (n, 3)
    odot: np.ndarray  # (n, 3)
    wpar: np.ndarray  # (n, 3)
    M: np.ndarray  # (3, 3)

    @classmethod
    def new(cls, n: int) -> ChainScratch:
        return cls(
            np.zeros((n, 3, 3)),
            np.zeros((n, 3)),
            np.zeros((n, 3)),
            np.zeros((n, 3)),
            np.zeros((n, 3)),
            np.zeros((n, 3)),
            np.zeros((3, 3)),
        )


class UnsupportedChain(ValueError):
    """The model has a joint the compiled path does not handle (it needs revolute joints)."""


_CHAINS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def robot_chain(robot) -> ChainArrays:
    """:func:`chain_arrays` of ``robot``, built once per robot object and shared: read, never written
    (a movement asks for it; docs/MEASUREMENTS.md § step-us-panda-referee)."""
    chain = _CHAINS.get(robot)
    if chain is None:
        chain = _CHAINS[robot] = chain_arrays(robot)
    return chain


def chain_arrays(robot) -> ChainArrays:
    """The robot's chain as new arrays; :class:`UnsupportedChain` where a joint is not revolute."""
    model = robot.model
    n = model.njoints - 1
    parent = np.zeros(n, dtype=np.int64)
    placement_R = np.zeros((n, 3, 3))
    placement_p = np.zeros((n, 3))
    axis = np.zeros((n, 3))
    for i in range(1, model.njoints):
        joint = model.joints[i]
        name = joint.shortname()
        if name in ("JointModelRX", "JointModelRY", "JointModelRZ"):
            axis[i - 1, "XYZ".index(name[-1])] = 1.0
        elif name == "JointModelRevoluteUnaligned":
            axis[i - 1] = joint.extract().axis
        else:
            raise UnsupportedChain(f"joint '{model.names[i]}' is a {name}; the compiled path needs revolute joints")
        parent[i - 1] = model.parents[i] - 1
        placement_R[i - 1] = model.jointPlacements[i].rotation
        placement_p[i - 1] = model.jointPlacements[i].translation
    support = np.zeros((n, n), dtype=np.bool_)
    for i in range(n):
        j = i
        while j >= 0:
            support[i, j] = True
            j = parent[j]
    pj, po = [], []
    for fid in robot._point_ids:
        frame = model.frames[fid]
        if frame.parentJoint == 0:  # the compiled loop would read joint -1, i.e. the last joint's frame
            raise UnsupportedChain(f"segment point '{frame.name}' is on a link that no joint moves")
        pj.append(frame.parentJoint - 1)
        po.append(frame.placement.translation)
    tool = model.frames[robot._tool_id]
    if tool.parentJoint == 0:
        raise UnsupportedChain("the tool frame is not moved by any joint")
    return ChainArrays(
        parent,
        placement_R,
        placement_p,
        axis,
        support,
        np.array(pj, dtype=np.int64),
        np.array(po, dtype=float).reshape(-1, 3),
        int(tool.parentJoint - 1),
        tool.placement.rotation.copy(),
        tool.placement.translation.copy(),
        robot.grasp_axis_in_tool.copy(),
    )


@njit
def _cross_into(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit
def _point_terms(joints, one_joint, x, z, o, odot, wpar, support, dq, J_out, dJdq_out):
    """Jacobians ``J_out`` (K, 3, n) and drifts ``dJdq_out`` (K, 3) of the K world points ``x`` (K, 3), point
    k carried by joint ``joints[k]`` (``one_joint`` ≥ 0: by that joint, every point); returns ẋ of the
    last. One call for all K points, their arrays read by index: an array a call binds costs the step its
    reference count, a call per point and views of its rows cost it K times (docs/MEASUREMENTS.md
    § step-reference-counts)."""
    n = dq.shape[0]
    vx = 0.0
    vy = 0.0
    vz = 0.0
    for k in range(x.shape[0]):
        i = one_joint if one_joint >= 0 else joints[k]
        x0, x1, x2 = x[k, 0], x[k, 1], x[k, 2]
        vx = 0.0
        vy = 0.0
        vz = 0.0
        for j in range(n):
            if support[i, j]:
                c0, c1, c2 = _cross_into(z[j, 0], z[j, 1], z[j, 2], x0 - o[j, 0], x1 - o[j, 1], x2 - o[j, 2])
                J_out[k, 0, j] = c0
                J_out[k, 1, j] = c1
                J_out[k, 2, j] = c2
                vx += c0 * dq[j]
                vy += c1 * dq[j]
                vz += c2 * dq[j]
            else:
                J_out[k, 0, j] = 0.0
                J_out[k, 1, j] = 0.0
                J_out[k, 2, j] = 0.0
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for j in range(n):
            if support[i, j] and dq[j] != 0.0:
                zd0, zd1, zd2 = _cross_into(wpar[j, 0], wpar[j, 1], wpar[j, 2], z[j, 0], z[j, 1], z[j, 2])
                t0, t1, t2 = _cross_into(zd0, zd1, zd2, x0 - o[j, 0], x1 - o[j, 1], x2 - o[j, 2])
                u0, u1, u2 = _cross_into(z[j, 0], z[j, 1], z[j, 2], vx - odot[j, 0], vy - odot[j, 1], vz - odot[j, 2])
                a0 += (t0 + u0) * dq[j]
                a1 += (t1 + u1) * dq[j]
                a2 += (t2 + u2) * dq[j]
        dJdq_out[k, 0] = a0
        dJdq_out[k, 1] = a1
        dJdq_out[k, 2] = a2
    return vx, vy, vz


@njit(inline="always")
def _place_joint(i, par, placement_R, placement_p, axis, q, R, o, M):
    """Joint i's world rotation ``R[i]`` and origin ``o[i]`` from its parent's (``par`` < 0: the base);
    ``M`` (3, 3) is scratch."""
    if par < 0:
        for r in range(3):
            for c in range(3):
                M[r, c] = placement_R[i, r, c]
    else:
        for r in range(3):
            for c in range(3):
                M[r, c] = (
                    R[par, r, 0] * placement_R[i, 0, c]
                    + R[par, r, 1] * placement_R[i, 1, c]
                    + R[par, r, 2] * placement_R[i, 2, c]
                )
    # origin: o_par + R_par · placement_p
    pl = placement_p[i]
    if par < 0:
        o[i, 0], o[i, 1], o[i, 2] = pl[0], pl[1], pl[2]
    else:
        oi0 = o[par, 0] + R[par, 0, 0] * pl[0] + R[par, 0, 1] * pl[1] + R[par, 0, 2] * pl[2]
        oi1 = o[par, 1] + R[par, 1, 0] * pl[0] + R[par, 1, 1] * pl[1] + R[par, 1, 2] * pl[2]
        oi2 = o[par, 2] + R[par, 2, 0] * pl[0] + R[par, 2, 1] * pl[1] + R[par, 2, 2] * pl[2]
        o[i, 0], o[i, 1], o[i, 2] = oi0, oi1, oi2
    # R_i = R_par · placement_R · Rot(axis, q_i)   (Rodrigues)
    ax0, ax1, ax2 = axis[i, 0], axis[i, 1], axis[i, 2]
    c = math.cos(q[i])
    s = math.sin(q[i])
    t = 1.0 - c
    k00 = c + ax0 * ax0 * t
    k01 = ax0 * ax1 * t - ax2 * s
    k02 = ax0 * ax2 * t + ax1 * s
    k10 = ax1 * ax0 * t + ax2 * s
    k11 = c + ax1 * ax1 * t
    k12 = ax1 * ax2 * t - ax0 * s
    k20 = ax2 * ax0 * t - ax1 * s
    k21 = ax2 * ax1 * t + ax0 * s
    k22 = c + ax2 * ax2 * t
    for r in range(3):
        m0, m1, m2 = M[r, 0], M[r, 1], M[r, 2]
        R[i, r, 0] = m0 * k00 + m1 * k10 + m2 * k20
        R[i, r, 1] = m0 * k01 + m1 * k11 + m2 * k21
        R[i, r, 2] = m0 * k02 + m1 * k12 + m2 * k22


@njit
def chain_kinematics(chain, kin, scratch):
    """Fill ``kin`` (a :class:`robots.KinematicState`) for its own (q, dq) from ``chain``
    (:class:`ChainArrays`); ``scratch``: :class:`ChainScratch`."""
    (
        parent,
        placement_R,
        placement_p,
        axis,
        support,
        point_joint,
        point_offset,
        tool_joint,
        tool_R,
        tool_p,
        grasp_axis_in_tool,
    ) = chain
    R, o, z, w, odot, wpar, M = scratch
    q = kin.q
    dq = kin.dq
    n = q.shape[0]
    for i in range(n):
        par = parent[i]
        if par < 0:
            op0, op1, op2 = 0.0, 0.0, 0.0
            wp0, wp1, wp2 = 0.0, 0.0, 0.0
            vp0, vp1, vp2 = 0.0, 0.0, 0.0
        else:
            op0, op1, op2 = o[par, 0], o[par, 1], o[par, 2]
            wp0, wp1, wp2 = w[par, 0], w[par, 1], w[par, 2]
            vp0, vp1, vp2 = odot[par, 0], odot[par, 1], odot[par, 2]
        _place_joint(i, par, placement_R, placement_p, axis, q, R, o, M)
        oi0, oi1, oi2 = o[i, 0], o[i, 1], o[i, 2]
        ax0, ax1, ax2 = axis[i, 0], axis[i, 1], axis[i, 2]
        Rf = R[i]
        z0 = Rf[0, 0] * ax0 + Rf[0, 1] * ax1 + Rf[0, 2] * ax2
        z1 = Rf[1, 0] * ax0 + Rf[1, 1] * ax1 + Rf[1, 2] * ax2
        z2 = Rf[2, 0] * ax0 + Rf[2, 1] * ax1 + Rf[2, 2] * ax2
        z[i, 0], z[i, 1], z[i, 2] = z0, z1, z2
        wpar[i, 0], wpar[i, 1], wpar[i, 2] = wp0, wp1, wp2
        c0, c1, c2 = _cross_into(wp0, wp1, wp2, oi0 - op0, oi1 - op1, oi2 - op2)
        odot[i, 0], odot[i, 1], odot[i, 2] = vp0 + c0, vp1 + c1, vp2 + c2
        w[i, 0], w[i, 1], w[i, 2] = wp0 + z0 * dq[i], wp1 + z1 * dq[i], wp2 + z2 * dq[i]

    # segment end points
    points = kin.points_world
    for k in range(point_joint.shape[0]):
        i = point_joint[k]
        for r in range(3):
            points[k, r] = (
                o[i, r]
                + R[i, r, 0] * point_offset[k, 0]
                + R[i, r, 1] * point_offset[k, 1]
                + R[i, r, 2] * point_offset[k, 2]
            )
    _point_terms(point_joint, -1, points, z, o, odot, wpar, support, dq, kin.J_points, kin.dJdq_points)

    # tool point, tool rotation, grasp axis
    i = tool_joint
    p_tool = kin.p_world_tool
    for r in range(3):
        p_tool[r] = o[i, r] + R[i, r, 0] * tool_p[0] + R[i, r, 1] * tool_p[1] + R[i, r, 2] * tool_p[2]
    vx, vy, vz = _point_terms(
        point_joint,
        i,
        p_tool.reshape((1, 3)),
        z,
        o,
        odot,
        wpar,
        support,
        dq,
        kin.J_tool.reshape((1, 3, n)),
        kin.dJdq_tool.reshape((1, 3)),
    )
    v_tool = kin.v_world_tool
    v_tool[0], v_tool[1], v_tool[2] = vx, vy, vz
    # grasp axis = R_i · tool_R · a_tool
    g0 = (
        tool_R[0, 0] * grasp_axis_in_tool[0]
        + tool_R[0, 1] * grasp_axis_in_tool[1]
        + tool_R[0, 2] * grasp_axis_in_tool[2]
    )
    g1 = (
        tool_R[1, 0] * grasp_axis_in_tool[0]
        + tool_R[1, 1] * grasp_axis_in_tool[1]
        + tool_R[1, 2] * grasp_axis_in_tool[2]
    )
    g2 = (
        tool_R[2, 0] * grasp_axis_in_tool[0]
        + tool_R[2, 1] * grasp_axis_in_tool[1]
        + tool_R[2, 2] * grasp_axis_in_tool[2]
    )
    for r in range(3):
        kin.axis_world_grasp[r] = R[i, r, 0] * g0 + R[i, r, 1] * g1 + R[i, r, 2] * g2
        kin.omega_world_tool[r] = w[i, r]
    J_omega = kin.J_omega_tool
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    for j in range(n):
        if support[i, j]:
            J_omega[0, j] = z[j, 0]
            J_omega[1, j] = z[j, 1]
            J_omega[2, j] = z[j, 2]
            zd0, zd1, zd2 = _cross_into(wpar[j, 0], wpar[j, 1], wpar[j, 2], z[j, 0], z[j, 1], z[j, 2])
            a0 += zd0 * dq[j]
            a1 += zd1 * dq[j]
            a2 += zd2 * dq[j]
        else:
            J_omega[0, j] = 0.0
            J_omega[1, j] = 0.0
            J_omega[2, j] = 0.0
    dJdq_omega = kin.dJdq_omega_tool
    dJdq_omega[0] = a0
    dJdq_omega[1] = a1
    dJdq_omega[2] = a2


class LinkArrays(NamedTuple):
    """Links placed on a chain, for :func:`link_poses`: each one's joint (−1: fixed to the base) and
    its frame in that joint's frame."""

    joint: np.ndarray  # (L,) int
    R_joint_link: np.ndarray  # (L, 3, 3)
    p_joint_link: np.ndarray  # (L, 3)


def link_arrays(robot, frame_ids) -> LinkArrays:
    """:class:`LinkArrays` of the robot's pinocchio frames ``frame_ids``."""
    frames = [robot.model.frames[fid] for fid in frame_ids]
    return LinkArrays(
        np.array([f.parentJoint - 1 for f in frames], dtype=np.int64),
        np.array([f.placement.rotation for f in frames], dtype=float).reshape(-1, 3, 3),
        np.array([f.placement.translation for f in frames], dtype=float).reshape(-1, 3),
    )


@njit
def link_poses(
    parent, placement_R, placement_p, axis, link_joint, R_joint_link, p_joint_link, q, R, o, M, R_out, p_out
):
    """World rotation ``R_out[k]`` and origin ``p_out[k]`` of each link k (a :class:`LinkArrays`' fields)
    at joint angles ``q``, from a chain's (:class:`ChainArrays`' first four fields): pinocchio's frame
    placements, oMf = oMi · placement, without a call per frame. ``R``, ``o``, ``M``: a
    :class:`ChainScratch`'s. Arrays, not the records: numba reads a record's type anew at each call."""
    for i in range(q.shape[0]):
        _place_joint(i, parent[i], placement_R, placement_p, axis, q, R, o, M)
    for k in range(link_joint.shape[0]):
        i = link_joint[k]
        Rl = R_joint_link[k]
        pl = p_joint_link[k]
        for r in range(3):
            if i < 0:
                for c in range(3):
                    R_out[k, r, c] = Rl[r, c]
                p_out[k, r] = pl[r]
            else:
                for c in range(3):
                    R_out[k, r, c] = R[i, r, 0] * Rl[0, c] + R[i, r, 1] * Rl[1, c] + R[i, r, 2] * Rl[2, c]
                p_out[k, r] = R[i, r, 0] * pl[0] + R[i, r, 1] * pl[1] + R[i, r, 2] * pl[2] + o[i, r]


class CompiledKinematics:
    """:meth:`Robot.kinematics` computed by :func:`chain_kinematics` (same results, faster)."""

    def __init__(self, robot):
        self.robot = robot
        self.arrays = chain_arrays(robot)
        self.scratch = ChainScratch.new(robot.n_joints)

    def __call__(self, q, dq, out=None):
        st = out if out is not None else self.robot.new_state()
        st.q[:] = q
        st.dq[:] = dq
        chain_kinematics(self.arrays, st, self.scratch)
        return st
