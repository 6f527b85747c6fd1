"""A failed movement explained (scenes/explain.py) and the forcelets taken apart (forcelets/breakdown.py).

Synthetic trajectories (no integration) hold each rule of the explanation; a survey case that
collides, the bundled failing scene and `workbench run --json` hold it on real movements.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import forcelets
import scenes
from forcelets.breakdown import FORCELETS, breakdown, previous_acceleration, target_at_row
from forcelets.compose import SCALARS, RecordRow, RobotArrays, Scratch, compose
from scenes.explain import TURNS, explain
from workbench import cli

COLLIDING_CASE = "s0-t4-o20"  # docs/results/survey.json: a collision of hand_link
JOINTS = tuple(f"j{i}" for i in range(1, 5))


def synthetic(outcome: str, mags: dict[str, np.ndarray], margin: np.ndarray | None = None, d_m: float = 0.03,
              dt: float = 0.025, clearance: np.ndarray | None = None) -> forcelets.Trajectory:
    """A trajectory of len(mags[...]) rows whose magnitudes are ``mags`` (the others zero)."""
    n_rows = len(next(iter(mags.values())))
    scalars = np.zeros((n_rows, len(SCALARS)))
    for name, column in mags.items():
        scalars[:, SCALARS.index(f"mag_{name}")] = column
    scalars[:, SCALARS.index("d")] = d_m
    margin = np.full((n_rows, 4), 1.0) if margin is None else margin
    clearance = np.full((n_rows, 2), np.inf) if clearance is None else clearance
    t = np.arange(n_rows) * dt
    verdict = forcelets.Verdict(outcome=outcome, reached=False, time_s=float(t[-1]), clamp_events=0,
                                final_distance_m=d_m, final_gamma_rad=0.0, steps=n_rows - 1)
    return forcelets.Trajectory(t, np.zeros((n_rows, 4)), np.zeros((n_rows, 4)), np.zeros((n_rows, 3)), scalars,
                                margin, margin.copy(), clearance, verdict, ("upper_arm", "hand"), JOINTS)


def test_stuck_names_the_two_forcelets_that_balance_and_the_joint():
    n = 400
    margin = np.full((n, 4), 1.0)
    margin[:, 2] = 0.05  # joint 3 sits near its limit
    traj = synthetic("stuck", {"reaching": np.full(n, 0.8), "joint_limits": np.full(n, 0.7),
                               "damping": np.full(n, 0.01)}, margin, d_m=0.018)
    e = explain(traj)
    assert e.outcome == "stuck" and e.forcelets == ("reaching", "joint_limits")
    assert e.text.startswith("stuck 1.8 cm short of the target")
    assert "reaching and the joint-limit forcelet on joint 3 (j3) balance" in e.text
    assert e.magnitudes == pytest.approx((0.8, 0.7))
    assert e.time_s == pytest.approx(traj.t[-1] - 5.0)  # where the analysed window begins


def test_a_cycle_of_alternating_forcelets_took_turns():
    n = 1200
    wave = np.sin(np.arange(n) * 0.5)  # the stronger of the two changes about every 6 rows
    clearance = np.column_stack([np.full(n, 0.2), np.full(n, 0.01)])  # the hand is the near segment
    traj = synthetic("cycle", {"reaching": 1.0 + 0.5 * wave, "obstacles": 1.0 - 0.5 * wave}, clearance=clearance)
    e = explain(traj)
    assert set(e.forcelets) == {"reaching", "obstacles"}
    assert "took turns" in e.text and "the obstacle forcelet at hand" in e.text
    changes = int(e.text.split("changed ")[1].split()[0])
    assert changes >= TURNS


def test_steady_forcelets_at_a_timeout_pull_against_each_other():
    n = 400
    traj = synthetic("timeout", {"reaching": np.full(n, 1.0), "orientation": np.full(n, 0.5)})
    e = explain(traj)
    assert "reaching and orientation pull against each other" in e.text
    assert "took turns" not in e.text


def test_a_weak_forcelet_is_not_named():
    n = 400
    traj = synthetic("stuck", {"reaching": np.full(n, 1.0), "damping": np.full(n, 0.05)})
    assert explain(traj).forcelets == ("reaching",)


def test_the_joint_at_its_limit_and_which_limit():
    n = 200
    margin = np.full((n, 4), 1.0)
    margin[-1, 1] = 0.0  # joint 2 at its limit in the last state
    traj = synthetic("joint_limit", {"reaching": np.full(n, 1.0), "joint_limits": np.full(n, 2.0)}, margin)
    traj.margin_upper[-1, 1] = 0.3  # the lower one it is
    e = explain(traj)
    assert e.joint == "j2" and e.time_s == traj.t[-1]
    assert "joint 2 (j2) reached its lower limit" in e.text
    assert e.forcelets[0] == "joint_limits"


def test_reached_is_said_as_it_is():
    traj = synthetic("reached", {"reaching": np.zeros(10)})
    traj.verdict = forcelets.Verdict("reached", True, 0.225, 0)
    e = explain(traj)
    assert e.text == "reached in 0.23 s" and e.forcelets == ()


@pytest.fixture(scope="module")
def colliding():
    from scenes import survey

    scene = survey.case(COLLIDING_CASE)
    return scene, scenes.simulate(scene)


def test_a_survey_collision_names_the_link_and_the_obstacle(colliding):
    scene, traj = colliding
    assert traj.verdict.outcome == "collision"
    e = explain(traj, scene)
    assert e.link == traj.verdict.collision_link == "hand_link"
    assert e.obstacle_index == 0 and "hand_link touched obstacle 1 (" in e.text
    assert e.time_s == traj.verdict.time_s and e.unit == "rad/s²"
    assert "the obstacle forcelet" in e.text or "reaching" in e.text


def test_the_breakdown_adds_up_to_the_step(colliding):
    """The forcelets' parts sum to compose's θ̈, and their norms are the recorded magnitudes."""
    scene, traj = colliding
    robot, task, gains, sw = scene.load_robot(), scene.task().arrays(), scene.gains(), scene.switches.codes()
    n = robot.n_joints
    acted = 0
    for k in np.linspace(0, len(traj) - 1, 25).round().astype(int):
        ddq_prev = previous_acceleration(traj.dq, int(k), scene.dt_s)  # the rate stage's jerk window about it
        b = breakdown(robot, task, gains, sw, traj.q[k], traj.dq[k], scene.dt_s, t_s=float(traj.t[k]),
                      ddq_prev=ddq_prev)
        kin = robot.kinematics(traj.q[k].copy(), traj.dq[k].copy())
        ddq = np.zeros(n)
        parts = np.zeros((len(FORCELETS), n))
        scratch = Scratch.new(n)
        if ddq_prev is not None:
            scratch.ddq_prev[:] = ddq_prev
        compose(kin, RobotArrays.of(robot), task, gains, sw, ddq, RecordRow.new(n, len(robot.segments)),
                scratch, scene.dt_s, parts, float(traj.t[k]))
        np.testing.assert_allclose(b.ddq, ddq, atol=1e-9)
        np.testing.assert_allclose(parts.sum(axis=0), ddq, atol=1e-12)  # compose's own shares
        # the obstacle forcelet taken apart by segment adds up to its share in one evaluation (no sub-steps;
        # the rate stage off, which may scale that share into the arm's window)
        one = breakdown(robot, task, gains.replace(substeps_obs=1.0, rate_share=0.0), sw, traj.q[k], traj.dq[k],
                        scene.dt_s, t_s=float(traj.t[k]))
        np.testing.assert_allclose(one.ddq_segment_obstacle.sum(axis=0), one.ddq_parts[FORCELETS.index("obstacles")],
                                   atol=1e-9)
        # the recorded magnitudes are the forcelets' own, before the rate stage scales them into the window
        own = breakdown(robot, task, gains.replace(rate_share=0.0), sw, traj.q[k], traj.dq[k], scene.dt_s,
                        t_s=float(traj.t[k]))
        for i, name in enumerate(FORCELETS):
            if name != "obstacles":  # recorded as Σ f_obs (m/s²)
                assert np.linalg.norm(own.ddq_parts[i]) == pytest.approx(getattr(traj, f"mag_{name}")[k], abs=1e-9)
        np.testing.assert_allclose(b.a_world_tool_parts, b.ddq_parts @ kin.J_tool.T)
        np.testing.assert_allclose(b.clearance_m, traj.clearance[k], atol=1e-12)
        acted += bool(np.any(b.a_world_segment_obstacle))
    assert acted  # the obstacle forcelet acted at some segment of some sampled state


def test_target_at_row_follows_the_goal_switches():
    goals = np.array([[0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])
    target = np.array([0.5, 0.0, 0.0])
    assert np.array_equal(target_at_row(goals, (1.0,), target, 0.025, 40), goals[0])  # the switch's own row
    assert np.array_equal(target_at_row(goals, (1.0,), target, 0.025, 41), goals[1])
    assert np.array_equal(target_at_row(goals, (1.0, 2.0), target, 0.025, 81), target)


def test_the_bundled_failing_scene_is_explained_in_run_json(capsys):
    """`workbench run --json` on the bundled failure: the joint-limit forcelet on a joint that ends near its
    limit (the shoulder pivot, joint 3, or the elbow, joint 5: both end within 0.2 rad of theirs)."""
    code = cli.main(["run", "failure-elbow-limit", "--json"])
    out, _ = capsys.readouterr()
    assert code == 1
    result = json.loads(out)
    e = result["explanation"]
    assert e["outcome"] == result["outcome"] != "reached"
    assert "joint_limits" in e["forcelets"]
    named = re.search(r"joint-limit forcelet on joint (\d+) \(", e["text"])
    assert named is not None, e["text"]
    traj = scenes.simulate(scenes.load_bundled("failure-elbow-limit"))
    j = int(named.group(1)) - 1
    assert j in (2, 4) and min(traj.margin_upper[-1][j], traj.margin_lower[-1][j]) < 0.2, (e["text"], j)
    assert e["time_s"] < result["time_s"]
