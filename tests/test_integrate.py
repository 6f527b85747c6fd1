"""Whole movements: forcelets.integrate on tasks whose outcome is known, the verdict, and a property
test over random scenes (no NaN in the record, always a verdict)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import forcelets
import scenes
from forcelets.compose import SCALARS
from robots.geometry import Box, Cylinder, Sphere

ELBOW = 4  # joint 5, index 4 (range ±π/2)


@pytest.fixture(scope="module")
def q_start() -> np.ndarray:
    return np.array(scenes.load_bundled("default").start)


# Spread over x ∈ [0.45, 0.7], y ∈ [−0.5, 0.4], z ∈ [0.15, 0.45]: the corners of the box and a few inside.
TARGETS = [(0.45, -0.5, 0.15), (0.7, 0.4, 0.45), (0.45, 0.4, 0.15), (0.7, -0.5, 0.45),
           (0.55, 0.0, 0.3), (0.6, -0.3, 0.2), (0.5, 0.2, 0.4), (0.65, 0.1, 0.15)]


# ------------------------------------------------------------------------------- known outcomes

@pytest.mark.parametrize("target", TARGETS)
def test_free_reaching_converges_across_the_workspace(cora, q_start, target):
    traj = forcelets.integrate(cora, forcelets.Task(target_position=target), q_start)
    v = traj.verdict
    assert v.outcome == "reached", v
    crit = forcelets.Criteria()
    assert v.final_distance_m <= crit.reach_tol_m and v.final_gamma_rad <= crit.gamma_tol_rad
    np.testing.assert_allclose(traj.p_tool[-1], target, atol=crit.reach_tol_m)
    assert traj.speed[-1] <= crit.speed_tol_m_s
    assert v.clamp_events == 0 and v.min_joint_margin_rad > 0
    # the distance ends far below where it started, and the record is consistent with itself
    assert traj.d[0] > 0.1 and np.linalg.norm(traj.p_tool - np.asarray(target), axis=1) == pytest.approx(traj.d)
    assert v.time_s == pytest.approx(traj.t[-1]) and v.steps == len(traj) - 1


@pytest.mark.parametrize("axis", [(0.3, 0.0, 1.0), (0.0, -0.5, 1.0), (1.0, 0.0, 0.6)])
def test_orientation_aligns_a_tilted_object_axis(cora, q_start, axis):
    task = forcelets.Task(target_position=(0.55, -0.1, 0.25), target_axis=axis)
    traj = forcelets.integrate(cora, task, q_start)
    assert traj.verdict.outcome == "reached", traj.verdict
    assert traj.gamma[0] > 0.2  # it had to turn
    assert traj.gamma[-1] <= 0.05
    # γ from the final posture, computed here: the grasp axis against ±a_obj
    _, a_eef = cora.tool_pose(traj.q[-1])
    c = abs(a_eef @ np.asarray(axis) / np.linalg.norm(axis))
    assert math.acos(min(1.0, c)) == pytest.approx(traj.gamma[-1], abs=1e-9)


def test_orientation_off_leaves_the_axis_free(cora, q_start):
    task = forcelets.Task(target_position=(0.55, -0.1, 0.25), target_axis=(1.0, 0.0, 0.6))
    traj = forcelets.integrate(cora, task, q_start, switches=forcelets.Switches(orientation=False))
    assert traj.verdict.outcome == "reached"
    assert traj.gamma[-1] > 0.05 and np.all(traj.mag_orientation == 0.0)


def limit_run(cora, q_start, mode, speed=2.0, duration=8.0, **gains):
    dq0 = np.zeros(8)
    dq0[ELBOW] = speed  # toward the upper limit π/2, 0.42 rad away
    sw = forcelets.Switches(reaching=False, orientation=False, obstacles=False, joint_limits=mode)
    return forcelets.integrate(cora, forcelets.Task(target_position=(0.6, 0.0, 0.2)), q_start, switches=sw,
                               dq0=dq0, duration_s=duration, gains=forcelets.Gains().replace(**gains))


def test_a_start_past_the_velocity_limit_into_a_joint_limit_is_not_stopped_in_time(cora, q_start):
    """3 rad/s toward the elbow's limit is past its velocity limit (2.175 rad/s): the rate stage's jerk
    window (the movement's own 500 rad/s³, issue 28) lets the joint-limit forcelet's brake grow by about
    1.7 rad/s² a step only, too slowly for the 0.42 rad before the limit: the clamp acts (joint_limit).
    Stopping safely is bounded by the jerk the movement allows; a start within the limits is stopped
    (the test below)."""
    assert 3.0 > cora.rate_limits.velocity_rad_s[ELBOW]
    v = limit_run(cora, q_start, "combined", 3.0).verdict
    assert v.outcome == "joint_limit" and v.clamp_events >= 1
    with_arms_jerk = limit_run(cora, q_start, "combined", 3.0, jerk_smooth_rad_s3=0.0).verdict
    assert with_arms_jerk.clamp_events == 0  # at the arm's own jerk limit the brake is in time


@pytest.mark.parametrize("speed", [1.0, 2.0])
def test_combined_joint_limits_stop_an_approaching_joint_before_its_limit(cora, q_start, speed):
    traj = limit_run(cora, q_start, "combined", speed)
    v = traj.verdict
    assert v.clamp_events == 0 and v.outcome != "joint_limit"
    assert traj.margin_upper[:, ELBOW].min() > 0.05
    assert traj.q[:, ELBOW].max() < cora.upper_rad[ELBOW] - 0.05
    # it moved toward the limit, stopped, and does not come back to it
    top = int(np.argmax(traj.q[:, ELBOW]))
    assert traj.q[top, ELBOW] > q_start[ELBOW] + 0.2
    assert abs(traj.dq[-1, ELBOW]) < 0.05
    assert traj.mag_joint_limits[0] > 0  # the forcelet acts from the start (ν > δ) ...
    assert np.all(np.diff(traj.dq[:top + 1, ELBOW]) < 0)  # ... and the joint decelerates all the way up


def test_clip_mode_clamps_where_combined_does_not(cora, q_start):
    traj = limit_run(cora, q_start, "clip")
    v = traj.verdict
    assert v.clamp_events >= 1
    assert v.outcome != "joint_limit"  # in clip mode the clamp is the intended behaviour
    assert traj.q[:, ELBOW].max() == cora.upper_rad[ELBOW]
    assert traj.margin_upper[:, ELBOW].min() == 0.0 and v.min_joint_margin_rad == 0.0
    at_limit = np.flatnonzero(traj.q[:, ELBOW] == cora.upper_rad[ELBOW])
    assert traj.dq[at_limit[0], ELBOW] <= 0.0  # the velocity into the limit was zeroed
    assert np.all(traj.mag_joint_limits == 0.0)


def test_simple_joint_limits_let_a_fast_joint_hit_the_clamp(cora, q_start):
    """The simple forcelet does not depend on the speed: a fast approach reaches the clamp, and then
    the verdict is joint_limit (the clamp acting outside clip mode is a failure)."""
    traj = limit_run(cora, q_start, "simple", speed=3.0)
    assert traj.verdict.outcome == "joint_limit" and traj.verdict.clamp_events >= 1
    slow = limit_run(cora, q_start, "simple", speed=1.0)
    assert slow.verdict.clamp_events == 0 and slow.margin_upper[:, ELBOW].min() > 0


@pytest.mark.parametrize("joint, speed", [(4, 0.0), (4, 0.5), (2, 0.5)])
def test_a_start_on_a_joint_limit_is_not_flung_away(cora, q_start, joint, speed):
    """A start on a limit (scene files allow it), at rest or moving slowly into it, in the default
    combined mode: the forcelet should stop the approach (θ̇ → −c), not reverse it many times over.
    Moving into it, braking in one step would take 20 rad/s², beyond the arm's acceleration limit: the
    rate stage brakes at its window's end (the arm cannot do more) and the clamp stops the movement."""
    q = q_start.copy()
    q[joint] = cora.upper_rad[joint]
    dq0 = np.zeros(8)
    dq0[joint] = speed
    traj = forcelets.integrate(cora, forcelets.Task(target_position=(0.6, 0.0, 0.2)), q, dq0=dq0)
    assert abs(traj.dq[1, joint]) <= 1.0, f"one step sets the joint's speed to {traj.dq[1, joint]:.2f} rad/s"
    a_max = np.asarray(cora.rate_limits.acceleration_rad_s2)
    if speed == 0.0:
        assert traj.verdict.outcome == "reached", traj.verdict
        ddq = np.diff(traj.dq, axis=0) / 0.025
        assert np.all(np.abs(ddq) <= a_max * (1 + 1e-6))
    else:  # the first step brakes as hard as the window allows, and the clamp acts
        assert traj.verdict.outcome == "joint_limit", traj.verdict
        assert len(traj) == 2 and traj.verdict.clamp_events >= 1


def test_damping_state_weight_in_the_record(cora, q_start):
    """damping_weight = ι_st(γ) ι_st(d) along a whole movement, and mag_damping = α_damp w |θ̇|."""
    traj = forcelets.integrate(cora, forcelets.Task(target_position=(0.6, -0.3, 0.2), target_axis=(0.3, 0, 1)),
                               q_start)
    w = (1 - traj.iota_tr_d) * (1 - traj.iota_tr_gamma)
    np.testing.assert_allclose(traj.damping_weight, w, atol=1e-15)
    np.testing.assert_allclose(traj.mag_damping, forcelets.DampingGains().alpha_damp * w
                               * np.linalg.norm(traj.dq, axis=1), rtol=1e-9, atol=1e-15)
    assert w[0] == 0.0 and w[-1] == 1.0  # off while transporting, on once both goals stabilize
    off = forcelets.integrate(cora, forcelets.Task(target_position=(0.6, -0.3, 0.2)), q_start,
                              switches=forcelets.Switches(damping="off"))
    assert np.all(off.mag_damping == 0.0) and np.all(off.damping_weight == 0.0)


def test_euler_step_is_semi_implicit(cora, q_start):
    """Eq. 26 as documented: θ̇ ← θ̇ + Δt F, then θ ← θ + Δt θ̇ (the new θ̇)."""
    traj = forcelets.integrate(cora, forcelets.Task(target_position=(0.6, 0.0, 0.2)), q_start, duration_s=1.0)
    dt = 0.025
    np.testing.assert_allclose(traj.q[1:], traj.q[:-1] + dt * traj.dq[1:], atol=1e-14)


# ------------------------------------------------------------------------------- the verdict

@pytest.mark.parametrize("segment", [1, 3, 5])
def test_verdict_collision_at_start_names_the_link(cora, q_start, segment):
    pts = cora.segment_points(q_start)
    inside = 0.5 * (pts[2 * segment] + pts[2 * segment + 1])
    task = forcelets.Task(target_position=(0.6, 0.0, 0.2), obstacles=(Sphere(inside, 0.02),))
    traj = forcelets.integrate(cora, task, q_start)
    v = traj.verdict
    assert v.outcome == "collision" and not v.success
    assert v.time_s == 0.0 and len(traj) == 1 and v.steps == 0
    assert v.collision_link == cora.segments[segment].name
    assert v.min_clearance_m <= 0.0


def test_verdict_timeout_for_a_very_short_duration(cora, q_start):
    traj = forcelets.integrate(cora, forcelets.Task(target_position=(0.6, 0.0, 0.2)), q_start, duration_s=0.5)
    v = traj.verdict
    assert v.outcome == "timeout" and not v.reached
    assert v.time_s == pytest.approx(0.5) and len(traj) == 21
    assert v.final_distance_m > 0.1


def test_verdict_unreachable_target_is_a_failure(cora, q_start):
    far = np.asarray(cora.tool_pose(q_start)[0]) + np.array([2.0, 0.0, 0.0])
    traj = forcelets.integrate(cora, forcelets.Task(target_position=far), q_start, duration_s=20.0)
    v = traj.verdict
    assert v.outcome in forcelets.OUTCOMES and v.outcome != "reached" and not v.reached
    assert v.final_distance_m > 0.9  # the arm is ~1.2 m long: 2 m out is out of reach
    assert np.all(np.isfinite(traj.q))


def test_verdict_counts_clamp_events_in_clip_mode(cora, q_start):
    """Two joints driven into their limits: one clamp event per joint and step the clamp acts."""
    dq0 = np.zeros(8)
    dq0[ELBOW] = 3.0
    dq0[6] = -3.0  # joint 7 toward its lower limit −π/2 from 1.12 rad
    sw = forcelets.Switches(reaching=False, orientation=False, obstacles=False, damping="off", joint_limits="clip")
    traj = forcelets.integrate(cora, forcelets.Task(target_position=(0.6, 0.0, 0.2)), q_start, switches=sw,
                               dq0=dq0, duration_s=2.0)
    at_limit = (traj.q == cora.upper_rad) | (traj.q == cora.lower_rad)
    assert at_limit[:, ELBOW].any() and at_limit[:, 6].any()
    # each step the clamp acts, the joint ends on its limit; a joint at rest on its limit is not clamped again
    # (its velocity was zeroed), so the count is the number of arrivals
    arrivals = int(np.sum(at_limit[1:] & ~at_limit[:-1]))
    assert traj.verdict.clamp_events == arrivals >= 2
    assert traj.verdict.outcome != "joint_limit"


def test_verdict_outcomes_are_the_documented_ones():
    assert set(forcelets.OUTCOMES) == {
        "reached", "collision", "joint_limit", "timeout", "stuck", "cycle", "diverged", "over_limits"}


def test_bad_arguments_are_refused(cora, q_start):
    task = forcelets.Task(target_position=(0.6, 0.0, 0.2))
    with pytest.raises(ValueError):
        forcelets.integrate(cora, task, q_start, duration_s=0.0)
    with pytest.raises(ValueError):
        forcelets.integrate(cora, task, q_start[:7])
    with pytest.raises(ValueError):
        forcelets.integrate(cora, task, q_start, path="fast")
    with pytest.raises(ValueError):
        forcelets.Task(target_position=(0.6, 0.0, 0.2), target_axis=(0, 0, 0))


def test_tasks_compare_and_hash_by_value():
    """Equal targets, axes and obstacles (each built anew) make equal tasks of equal hash; any one
    number changed makes another task. (The generated dataclass == raised ValueError on the arrays.)"""
    def make(**changes):
        spec = {"target_position": [0.6, 0.0, 0.2], "target_axis": [0.0, 0.0, 2.0],
                "obstacles": [Sphere([0.5, 0.0, 0.3], 0.04), Box([0.4, 0.1, 0.1], [0.1, 0.1, 0.2])]}
        return forcelets.Task(**{**spec, **changes})

    a, b = make(), make()
    assert a == b and hash(a) == hash(b) and not (a != b)
    assert a == make(target_axis=[0.0, 0.0, 1.0])  # the axis is kept as a unit vector
    assert a != make(target_position=[0.6, 0.0, 0.2 + 1e-9])
    assert a != make(obstacles=[Sphere([0.5, 0.0, 0.3], 0.041), Box([0.4, 0.1, 0.1], [0.1, 0.1, 0.2])])
    assert a != make(obstacles=[Sphere([0.5, 0.0, 0.3], 0.04)])
    assert len({a, b, make(target_position=[0.5, 0.0, 0.2])}) == 2


# ------------------------------------------------------------------------------- property test

coords = st.floats(-1.0, 1.0, allow_nan=False)
vec3 = st.tuples(coords, coords, coords)
axis3 = st.tuples(st.floats(0.0, math.pi), st.floats(0.0, 2 * math.pi)).map(
    lambda a: (math.sin(a[0]) * math.cos(a[1]), math.sin(a[0]) * math.sin(a[1]), math.cos(a[0])))
obstacle = st.one_of(
    st.builds(lambda c, r: Sphere(np.array(c) * [0.8, 0.8, 0.5] + [0.2, 0, 0.3], r), vec3, st.floats(0.01, 0.15)),
    st.builds(lambda c, a, r, length: Cylinder(np.array(c) * [0.8, 0.8, 0.5] + [0.2, 0, 0.3], a, r, length),
              vec3, axis3, st.floats(0.01, 0.1), st.floats(0.05, 0.5)),
    st.builds(lambda c, s, a: Box(np.array(c) * [0.8, 0.8, 0.5] + [0.2, 0, 0.3], s, a),
              vec3, st.tuples(*[st.floats(0.02, 0.4)] * 3), axis3),
)
switches = st.builds(forcelets.Switches, reaching=st.booleans(), orientation=st.booleans(), coupling=st.booleans(),
                     obstacles=st.booleans(), damping=st.sampled_from(tuple(forcelets.DAMPING_MODES)),
                     joint_limits=st.sampled_from(tuple(forcelets.LIMIT_MODES)))


scene_args = dict(u=st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8),
                  dq0=st.lists(st.floats(-1.0, 1.0), min_size=8, max_size=8),
                  target=st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), st.floats(-0.5, 1.5)),
                  axis=axis3, obstacles=st.lists(obstacle, max_size=3), sw=switches)


def check_random_scene(cora, u, dq0, target, axis, obstacles, sw, duration):
    lo, hi = cora.lower_rad, cora.upper_rad
    q0 = lo + np.asarray(u) * (hi - lo)  # anywhere within the limits, the limits included
    task = forcelets.Task(target_position=target, target_axis=axis, obstacles=obstacles)
    traj = forcelets.integrate(cora, task, q0, switches=sw, duration_s=duration, dq0=dq0)
    v = traj.verdict
    event(v.outcome)
    assert v.outcome in forcelets.OUTCOMES
    for name in ("t", "q", "dq", "p_tool", "scalars", "margin_upper", "margin_lower", "clearance"):
        assert not np.isnan(getattr(traj, name)).any(), name
    assert np.all(np.isfinite(traj.q)) and np.all(np.isfinite(traj.scalars))
    assert len(traj) == v.steps + 1 <= int(round(duration / 0.025)) + 1
    assert traj.scalars.shape == (len(traj), len(SCALARS))
    assert np.all(traj.q >= lo) and np.all(traj.q <= hi)  # the clamp is the safety net of every mode
    assert v.reached == (v.outcome in ("reached", "over_limits"))  # over the rate limits: reached all the same
    if v.outcome == "collision":
        assert v.collision_link in {s.name for s in cora.segments}
    if v.outcome == "timeout":
        assert len(traj) == int(round(duration / 0.025)) + 1
    if v.clamp_events and sw.joint_limits != "clip":
        assert v.outcome in ("joint_limit", "collision", "diverged")
    if not obstacles:
        assert np.all(np.isinf(traj.clearance)) and v.outcome != "collision"


@settings(deadline=None, max_examples=50, suppress_health_check=[HealthCheck.too_slow])
@given(duration=st.floats(0.5, 15.0), **scene_args)
def test_random_scenes_never_give_nan_and_always_a_verdict(cora, u, dq0, target, axis, obstacles, sw, duration):
    check_random_scene(cora, u, dq0, target, axis, obstacles, sw, duration)


@pytest.mark.slow
@settings(deadline=None, max_examples=1000, suppress_health_check=[HealthCheck.too_slow])
@given(duration=st.floats(0.5, 60.0), **scene_args)
def test_random_scenes_never_give_nan_and_always_a_verdict_long(cora, u, dq0, target, axis, obstacles, sw, duration):
    check_random_scene(cora, u, dq0, target, axis, obstacles, sw, duration)


class _CountingReferee:
    """A referee that counts its checks and the segments looked at (the verdict's early stop is
    judged by their number)."""

    def __init__(self, referee):
        self._referee, self.robot, self.obstacles, self.checks = referee, referee.robot, referee.obstacles, 0
        self.segments_looked_at = 0
        self.cleared = 0  # steps the triangle bounds put beyond the nearest found: not checked

    def clears(self, q, threshold_m, segments=None):
        cleared = self._referee.clears(q, threshold_m, segments)
        self.cleared += cleared
        return cleared

    def check(self, q, segments=None):
        self.checks += 1
        self.segments_looked_at += len(self.robot.segments) if segments is None else len(segments)
        return self._referee.check(q, segments=segments)


@pytest.mark.parametrize("scene_ref", ["default", "default-panda", "s2-t17-o13", "s0-t3-o22", "s5-t20-o4"])
def test_verdict_min_clearance_is_the_exact_minimum_over_its_16_nearest_steps(scene_ref):
    import robots
    from forcelets.trajectory import REACHED
    from forcelets.verdict import verdict as judge_again
    from scenes.survey import design

    scene = scenes.load(scenes.bundled_path(scene_ref)) if scene_ref.startswith("default") else design.case(scene_ref)
    traj = scenes.simulate(scene)
    assert not traj.verdict.collision_link
    referee = _CountingReferee(robots.CollisionReferee(scene.load_robot(), list(scene.obstacles)))
    verdict = judge_again(traj, traj.verdict.outcome, REACHED, 0, "", referee, scene.dt_s)
    nearest_steps = np.argsort(traj.clearance.min(axis=1))[:16]
    exact_m = [referee._referee.check(traj.q[k]).clearance_m for k in nearest_steps]
    assert verdict.min_clearance_m == min(exact_m) == traj.verdict.min_clearance_m
    assert 1 <= referee.checks <= 16
    # after the first, a check looks only at the segments whose bound is within the nearest found
    assert referee.segments_looked_at < referee.checks * len(referee.robot.segments) or referee.checks == 1
    if scene_ref == "default":  # its nearest step's exact clearance is below every other step's bound
        assert referee.checks == 1
    if scene_ref == "default-panda":  # the meshes' triangle bounds spare some of the 16 checks (5 of them since
        # the sub-stepped obstacle forcelet: the hand passes the obstacle at a near-constant clearance, 8 before)
        assert referee.cleared >= 4 and referee.checks + referee.cleared <= 16, (referee.checks, referee.cleared)


def replay_judged(robot, task, traj, i_max: int, gains=forcelets.Gains(), switches=forcelets.Switches(),
                  path: str = "compiled", set_ddq=None):
    """Judge a trajectory's recorded states again, in order, by the public step's parts
    (forcelets.stepper: compose, then the judge with the referee): the statuses and the Run.
    ``set_ddq(run, row, i)``: θ̈ after compose (pink's), else compose's."""
    from forcelets.stepper import Stepper, new_run
    from forcelets.trajectory import CONTINUE

    run = new_run(robot, task, traj.q[0], traj.dq[0], gains, switches, forcelets.Criteria(), traj.t[1] - traj.t[0],
                  i_max, len(traj))
    stepper = Stepper(robot, task, run, path)
    statuses = []
    for i in range(len(traj)):
        run.kin.q[:] = traj.q[i]
        run.kin.dq[:] = traj.dq[i]
        row = stepper.row(i)
        stepper.compose(i, row)
        if set_ddq is not None:
            set_ddq(run, row, i)
        statuses.append(stepper.judge(i, row))
        if statuses[-1] != CONTINUE:
            break
    return statuses, run


@pytest.mark.parametrize("scene_ref", ["default", "s0-t3-o10"])
def test_a_movement_judged_again_state_by_state_gives_its_verdict(scene_ref):
    """The engine's movement is the public judge's: its states, judged again in order by
    forcelets.stepper, go on to the last, which ends it with the verdict's outcome (a collision: the
    referee asked by the stepper), with the same record."""
    from forcelets.trajectory import CONTINUE
    from forcelets.verdict import outcome
    from scenes.survey import design

    scene = scenes.load_bundled(scene_ref) if scene_ref == "default" else design.case(scene_ref)
    traj = scenes.simulate(scene)
    assert traj.verdict.clamp_events == 0  # the clamp acts in the Euler step, which a replay does not take
    statuses, run = replay_judged(scene.load_robot(), scene.task(), traj, int(round(scene.duration_s / scene.dt_s)),
                                  scene.gains(), scene.switches)
    assert len(statuses) == len(traj) and set(statuses[:-1]) == {CONTINUE}
    assert outcome(statuses[-1], run.counters, run.progress, run.crit, scene.dt_s) == traj.verdict.outcome
    assert np.array_equal(run.record.scalars, traj.scalars) and np.array_equal(run.record.clearance, traj.clearance)
