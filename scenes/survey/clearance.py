"""The obstacle clearance row of the survey's posture programme (scenes/survey/posture.py), as the optimiser asks it.

The exact referee (python-fcl) is too slow to ask about all 756 obstacles of a start at every function
evaluation, so each clearance here asks it only about the obstacles a capsule lower bound puts within
``cap`` of the arm: the others cannot be nearer, so the value, min(cap, clearance), is exact and
continuous. CoRA's (:class:`CoraClearance`) asks the referee of its arm's links; any other robot's is the
capsule bound itself (:class:`CapsuleClearance`) or, where ``Arm.exact_clearance`` says so, the referee's
(:class:`ExactClearance`).
"""

from __future__ import annotations

import numpy as np

import robots
from robots.segments import segments_distance
from scenes.survey import design
from scenes.survey.posture import CHAIN, posture


def start_obstacles(p0: np.ndarray, d: design.Design | None = None) -> list[robots.Cylinder]:
    """The 27 obstacles of every target for the start at ``p0`` (28 · 27 = 756), target-major."""
    d = d if d is not None else design.survey_design()
    return [robots.Cylinder(c, design.TARGET_AXIS, d.obstacle_radius_m, d.obstacle_length_m)
            for g in d.targets for c in design.obstacle_centres(p0, np.array(g))]


def _referee_for(cache: dict, robot: robots.Robot, obstacles, key: tuple[int, ...]) -> robots.CollisionReferee:
    """The exact referee of ``obstacles[m] for m in key``, kept in ``cache`` (emptied past 512)."""
    referee = cache.get(key)
    if referee is None:
        if len(cache) > 512:
            cache.clear()
        referee = cache[key] = robots.CollisionReferee(robot, [obstacles[m] for m in key])
    return referee


class CoraClearance:
    """CoRA's: min(cap, exact clearance of the arm to the obstacles), cheaply: the exact referee is asked
    only about obstacles whose capsule distance to an arm segment (a lower bound) is below ``cap``
    (the others cannot be nearer than ``cap``, so the value is exact and continuous)."""

    ARM = (("upper_arm", ("upper_arm_roll_link",)), ("forearm", ("forearm_roll_link",)),
           ("hand", ("wrist_link", "hand_link")))

    def __init__(self, robot: robots.Robot, obstacles, cap: float):
        self.robot, self.obstacles, self.cap = robot, list(obstacles), cap
        centres = np.array([o.center for o in self.obstacles])
        half = np.array([0.5 * o.length * o.axis for o in self.obstacles])
        self.b0, self.b1 = centres - half, centres + half
        self.radius = np.array([o.radius for o in self.obstacles])
        seg_names = [s.link for s in robot.segments]
        chain = [name for name, *_ in CHAIN]
        self.arm = [chain.index(name) for name, _ in self.ARM]
        self.robot_segments = [seg_names.index(link) for _, links in self.ARM for link in links]
        self._referees: dict[tuple[int, ...], robots.CollisionReferee] = {}

    def __call__(self, q) -> float:
        seg = posture(self.robot, q)["segments"]
        near = np.zeros(len(self.obstacles), dtype=bool)
        for c in self.arm:
            near |= segments_distance(*seg[c], self.b0, self.b1) - CHAIN[c][3] - self.radius < self.cap
        key = tuple(np.flatnonzero(near).tolist())
        if not key:
            return self.cap
        referee = _referee_for(self._referees, self.robot, self.obstacles, key)
        return min(self.cap, referee.check(q, segments=self.robot_segments).clearance_m)


class CapsuleClearance:
    """The clearance of the robot's capsules to the obstacles, less how far each link's geometry can
    stick out of its capsule (0 where the capsules enclose it): a lower bound of the exact clearance,
    capped at ``cap``. The programme holds it above MIN_CLEARANCE_M, so the exact clearance is too
    (scenes/survey/starts.py ``describe`` records the exact referee's); the referee itself, on meshes, is
    too slow to ask at every function evaluation of the optimiser."""

    def __init__(self, robot: robots.Robot, obstacles, cap: float):
        self.robot, self.cap = robot, cap
        centres = np.array([o.center for o in obstacles])
        half = np.array([0.5 * o.length * o.axis for o in obstacles])
        n_seg, n_obs = len(robot.segments), len(centres)
        self.seg = np.repeat(np.arange(n_seg), n_obs)
        self.b0, self.b1 = np.tile(centres - half, (n_seg, 1)), np.tile(centres + half, (n_seg, 1))
        self.gap = np.tile(np.array([o.radius for o in obstacles]), n_seg) \
            + np.repeat(robot.segment_radii_m + robot.segment_slack_m, n_obs)

    def __call__(self, q) -> float:
        pts = self.robot.segment_points(q)
        a0, a1 = pts[0::2][self.seg], pts[1::2][self.seg]
        return min(self.cap, float((segments_distance(a0, a1, self.b0, self.b1) - self.gap).min()))


class ExactClearance(CapsuleClearance):
    """min(cap, the exact referee's clearance), the referee asked only about the obstacles that the
    capsule bound of :class:`CapsuleClearance` puts within ``cap`` (the others cannot be nearer).

    Where the referee reads contact, the capsule bound instead (≤ 0 there, being a lower bound): fcl gives
    a mesh in contact no penetration depth, so the exact clearance is 0 all through a contact, a flat
    violated constraint that SLSQP cannot leave (a seed in contact stayed there); the bound has a slope out
    of it. Where the exact clearance is positive the value is exactly it, so the feasible set is the exact
    referee's (docs/MEASUREMENTS.md § survey-panda-starts)."""

    def __init__(self, robot: robots.Robot, obstacles, cap: float):
        super().__init__(robot, obstacles, cap)
        self.obstacles = list(obstacles)
        self._referees: dict[tuple[int, ...], robots.CollisionReferee] = {}

    def __call__(self, q) -> float:
        pts = self.robot.segment_points(q)
        a0, a1 = pts[0::2][self.seg], pts[1::2][self.seg]
        bound = (segments_distance(a0, a1, self.b0, self.b1) - self.gap).reshape(len(self.robot.segments), -1)
        key = tuple(np.flatnonzero(bound.min(axis=0) < self.cap).tolist())
        if not key:
            return self.cap
        exact = min(self.cap, _referee_for(self._referees, self.robot, self.obstacles, key).check(q).clearance_m)
        return exact if exact > 0.0 else min(0.0, float(bound.min()))

