"""The two kinematics paths agree: robots.chain.CompiledKinematics against pinocchio's
Robot.kinematics state by state, and forcelets.integrate(path="compiled") against
path="reference" over whole movements."""

from __future__ import annotations

import numpy as np
import pytest

import forcelets
import robots
import scenes
from robots.chain import CompiledKinematics
from robots.geometry import Box, Cylinder, Sphere

FIELDS = list(robots.KinematicState._fields)


@pytest.fixture(scope="module")
def compiled(cora) -> CompiledKinematics:
    return CompiledKinematics(cora)


@pytest.fixture(scope="module")
def q_start() -> np.ndarray:
    return np.array(scenes.load_bundled("default").start)


# ------------------------------------------------------------------------------- state by state

def test_compiled_kinematics_equals_pinocchio_on_random_states(cora, compiled):
    rng = np.random.default_rng(2024)
    worst = dict.fromkeys(FIELDS, 0.0)
    for _ in range(50):
        q = rng.uniform(cora.lower_rad, cora.upper_rad)
        dq = rng.uniform(-2.0, 2.0, cora.n_joints)
        ref = cora.kinematics(q, dq)
        got = compiled(q, dq)
        for name in FIELDS:
            a, b = getattr(ref, name), getattr(got, name)
            assert a.shape == b.shape, name
            worst[name] = max(worst[name], float(np.max(np.abs(a - b))))
    bad = {k: v for k, v in worst.items() if not v <= 1e-12}
    assert not bad, f"fields differing by more than 1e-12: {bad}"
    # the comparison is not vacuous: every field carries non-trivial values
    st_ = compiled(rng.uniform(cora.lower_rad, cora.upper_rad), rng.uniform(-2, 2, cora.n_joints))
    for name in FIELDS:
        assert np.max(np.abs(getattr(st_, name))) > 1e-3, name


def test_compiled_kinematics_into_a_reused_state(cora, compiled):
    """Filling the same KinematicState again leaves nothing of the previous state behind."""
    rng = np.random.default_rng(5)
    out = cora.new_state()
    q1, dq1 = rng.uniform(cora.lower_rad, cora.upper_rad), rng.normal(size=8)
    q2, dq2 = rng.uniform(cora.lower_rad, cora.upper_rad), np.zeros(8)
    compiled(q1, dq1, out=out)
    compiled(q2, dq2, out=out)
    ref = cora.kinematics(q2, dq2)
    for name in FIELDS:
        np.testing.assert_allclose(getattr(out, name), getattr(ref, name), atol=1e-12, rtol=0, err_msg=name)
    assert np.all(out.dJdq_tool == 0.0) and np.all(out.v_world_tool == 0.0)


# ------------------------------------------------------------------------------- whole movements

TOOL_START = np.array([0.407, -0.204, 0.245])  # the default start's tool point, rounded


def _near_path(target, frac, offset, direction):
    """A point at ``offset`` m in ``direction`` from the straight line start → target, at ``frac`` of the way."""
    return np.round(TOOL_START + frac * (np.asarray(target) - TOOL_START) + offset * np.asarray(direction, float), 4)


T1 = (0.65, 0.1, 0.35)
T2 = (0.5, 0.2, 0.3)
# (name, task, switches, dq0, expected outcome); every obstacle here makes its forcelet act
SCENES = [
    ("sphere below the path", forcelets.Task(T1, obstacles=(Sphere(_near_path(T1, 0.3, 0.12, (0, 0, -1)), 0.04),)),
     forcelets.Switches(), None, "reached"),
    ("cylinder beside the path", forcelets.Task(
        T1, obstacles=(Cylinder(_near_path(T1, 0.3, 0.16, (0, -1, 0)), (0, 0, 1), 0.03, 0.1),)),
     forcelets.Switches(), None, "reached"),
    ("cylinder above the path", forcelets.Task(
        T1, obstacles=(Cylinder(_near_path(T1, 0.3, 0.12, (0, 0, 1)), (0, 0, 1), 0.03, 0.1),)),
     forcelets.Switches(), None, "reached"),
    ("box below the path", forcelets.Task(T1, obstacles=(Box(_near_path(T1, 0.3, 0.08, (0, 0, -1)), (0.06,) * 3),)),
     forcelets.Switches(), None, "reached"),
    ("box under the path", forcelets.Task(
        T2, obstacles=(Box(_near_path(T2, 0.5, 0.16, (0, 0, -1)), (0.06,) * 3),)),
     forcelets.Switches(), None, "reached"),
    # (the box across the path, a short encounter that collided, is no longer in the set: with the sub-stepped
    # obstacle forcelet it slides past the box, and a 1e-12 rad nudge of the start moves it by 0.3 rad: the
    # held evaluations' threshold is a switch, like the bounce the docstring below describes)
]
SCENES_FREE = [
    ("tilted object axis", forcelets.Task((0.55, -0.1, 0.25), target_axis=(1.0, 0.0, 0.6)),
     forcelets.Switches(), None, "reached"),
    ("joint 5 thrown at its limit, combined", forcelets.Task((0.6, -0.3, 0.2)),
     forcelets.Switches(), np.eye(8)[4] * 2.0, "reached"),
    # the clamp's stop at the limit is over the arm's jerk limit: reached, and judged over_limits
    ("joint 5 thrown at its limit, clip", forcelets.Task((0.6, -0.3, 0.2)),
     forcelets.Switches(joint_limits="clip", damping="permanent"), np.eye(8)[4] * 3.0, "over_limits"),
]


def _run(cora, q0, task, sw, dq0, path, duration=30.0):
    return forcelets.integrate(cora, task, q0, switches=sw, dq0=dq0, duration_s=duration, path=path)


def _obstacle_switches(traj) -> int:
    on = traj.mag_obstacles > 0
    return int(np.sum(on[1:] != on[:-1]))


def _assert_same_movement(a, b, what):
    assert len(a) == len(b), f"{what}: {len(a)} vs {len(b)} steps"
    va, vb = a.verdict, b.verdict
    assert (va.outcome, va.steps, va.clamp_events, va.collision_link) == \
        (vb.outcome, vb.steps, vb.clamp_events, vb.collision_link), what
    assert np.max(np.abs(a.q - b.q)) <= 1e-9, f"{what}: joint angles part by {np.max(np.abs(a.q - b.q)):.2e} rad"
    assert np.max(np.abs(a.dq - b.dq)) <= 1e-8, what
    np.testing.assert_allclose(a.p_tool, b.p_tool, atol=1e-9, rtol=0, err_msg=what)
    np.testing.assert_allclose(a.scalars, b.scalars, atol=1e-7, rtol=1e-9, err_msg=what)
    np.testing.assert_allclose(a.margin_upper, b.margin_upper, atol=1e-9, rtol=0, err_msg=what)
    np.testing.assert_array_equal(np.isinf(a.clearance), np.isinf(b.clearance))
    fin = np.isfinite(a.clearance)
    np.testing.assert_allclose(a.clearance[fin], b.clearance[fin], atol=1e-9, rtol=0, err_msg=what)
    assert va.min_clearance_m == pytest.approx(vb.min_clearance_m, abs=1e-8)


@pytest.mark.parametrize("name, task, sw, dq0, outcome", SCENES, ids=[s[0] for s in SCENES])
def test_compiled_and_reference_paths_agree_with_obstacles(cora, q_start, name, task, sw, dq0, outcome):
    """forcelets.integrate(path="compiled") and path="reference" give the same movement to 1e-9 rad.

    The scenes are chosen so that the obstacle forcelet acts (mag_obstacles > 0) on a well-conditioned
    movement: near the path, or a short encounter. Scenes where a segment slides along an obstacle
    (the bundled default scene is one) are deliberately not in this set: there the approach-speed
    weight w_m switches the forcelet fully on and off from one 25 ms step to the next (the bounce
    documented in forcelets/obstacles.py), and the movement depends on 1e-16 perturbations. The two
    paths' kinematics differ by ~1e-16 (floating-point order of operations), so on such scenes they
    part by up to 0.1 rad although both are right; no tolerance short of that would hold. That the
    set is well-conditioned is checked first: a 1e-12 rad change of the start moves the compiled
    trajectory by < 1e-9 rad.
    """
    a = _run(cora, q_start, task, sw, dq0, "compiled")
    assert a.mag_obstacles.max() > 0, f"{name}: the obstacle forcelet never acted"
    assert a.verdict.outcome == outcome, a.verdict
    nudged = _run(cora, q_start + 1e-12, task, sw, dq0, "compiled")
    n = min(len(a), len(nudged))
    spread = np.max(np.abs(a.q[:n] - nudged.q[:n]))
    assert len(nudged) == len(a) and spread < 1e-9, (
        f"{name} is no longer well-conditioned (a 1e-12 rad nudge of the start moves it by {spread:.1e} rad, "
        f"the obstacle forcelet switched on/off {_obstacle_switches(a)} times): pick a scene without bouncing")
    b = _run(cora, q_start, task, sw, dq0, "reference")
    _assert_same_movement(a, b, name)


@pytest.mark.parametrize("name, task, sw, dq0, outcome", SCENES_FREE, ids=[s[0] for s in SCENES_FREE])
def test_compiled_and_reference_paths_agree_without_obstacles(cora, q_start, name, task, sw, dq0, outcome):
    a = _run(cora, q_start, task, sw, dq0, "compiled")
    assert a.verdict.outcome == outcome, a.verdict
    b = _run(cora, q_start, task, sw, dq0, "reference")
    _assert_same_movement(a, b, name)
    if sw.joint_limits == "clip":
        assert a.verdict.clamp_events >= 1  # the clamp acted, on both paths alike


def test_a_segment_point_that_no_joint_moves_is_refused_by_the_compiled_chain():
    """Such a point would read joint -1 (the last joint's frame) in the compiled loop."""
    import dataclasses

    from robots.chain import UnsupportedChain, chain_arrays
    cora = robots.load("cora")
    world_fixed = dataclasses.replace(cora, _point_ids=(0,) + tuple(cora._point_ids[1:]))  # frame 0: the universe
    with pytest.raises(UnsupportedChain, match="no joint moves"):
        chain_arrays(world_fixed)
    chain_arrays(cora)  # the robot as loaded is accepted
