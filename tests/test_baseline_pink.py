"""The pink baseline (forcelets/planning/pink.py, scenes/planners.py): its verdicts are the engine's."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import forcelets
from scenes import survey
from scenes.planners import PLANNERS, pink_gains, simulate_with

pytest.importorskip("pink")
pytest.importorskip("daqp")

from forcelets.planning.pink import NATURAL, SPEED_MATCHED, PinkGains, collision_model  # noqa: E402

# a case whose direct line runs through the obstacle: without the barrier the arm hits it at once
CASE = "s0-t3-o5"
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def scene():
    return survey.case(CASE)


@pytest.fixture(scope="module")
def free_reach(scene):
    return simulate_with(scene.with_changes(obstacles=()), "pink")


def test_a_free_reach_succeeds_by_the_engines_criteria(scene, free_reach):
    v = free_reach.verdict
    crit = forcelets.Criteria()
    # the target's criteria met; pink's QP knows nothing of the arm's rate limits, which the engine's
    # verdict also judges (issue 28's over_limits): where it exceeds one, the verdict says so
    assert v.reached and v.outcome in ("reached", "over_limits")
    largest = max(v.velocity_ratio, v.acceleration_ratio, v.jerk_ratio)
    assert (v.outcome == "over_limits") == (largest > 1.0 + crit.rate_tolerance), (v.outcome, largest)
    assert np.linalg.norm(free_reach.p_tool[-1] - np.asarray(scene.target_position)) <= crit.reach_tol_m
    assert free_reach.d[-1] == pytest.approx(np.linalg.norm(free_reach.p_tool[-1] - scene.target_position))
    assert free_reach.gamma[-1] <= crit.gamma_tol_rad
    assert free_reach.speed[-1] <= crit.speed_tol_m_s
    assert v.clamp_events == 0
    # it ends at the first state that meets the criteria: the one before did not
    assert not (free_reach.d[-2] <= crit.reach_tol_m and free_reach.speed[-2] <= crit.speed_tol_m_s
                and free_reach.gamma[-2] <= crit.gamma_tol_rad)


def test_each_step_is_q_plus_v_dt_within_the_velocity_limit(scene, free_reach):
    dq = np.diff(free_reach.q, axis=0) / scene.dt_s
    np.testing.assert_allclose(dq, free_reach.dq[1:], atol=1e-9)
    limit = scene.load_robot().model.velocityLimit  # the natural set keeps the URDF's joint speeds
    assert NATURAL.velocity_limit_rad_s is None
    assert np.all(np.abs(free_reach.dq) <= limit + 1e-9)
    assert np.abs(free_reach.dq).max() > 0.5 * limit.min()  # it moved at speed


def test_without_the_barrier_the_referee_finds_a_collision_and_with_it_none(scene):
    bare = simulate_with(scene, "pink", PinkGains(barriers=False))
    assert bare.verdict.outcome == "collision" and bare.verdict.collision_link
    assert bare.verdict.min_clearance_m <= 0.0
    guarded = simulate_with(scene.with_changes(duration_s=1.5), "pink")
    assert guarded.verdict.outcome != "collision"
    assert guarded.verdict.min_clearance_m > 0.0
    assert len(guarded) > len(bare)  # it went on past the step where the bare one hit the obstacle


def test_the_geometry_model_pairs_every_moving_element_with_every_obstacle(scene):
    robot = scene.load_robot()
    geom = collision_model(robot, robot.model, scene.obstacles)
    moving = [g for g in geom.geometryObjects if not g.name.startswith("obstacle_")]
    assert 0 < len(moving) <= len(robot.collision_elements)
    assert len(geom.collisionPairs) == len(moving) * len(scene.obstacles)
    assert all(g.parentJoint > 0 for g in moving)


def test_planner_choice_and_gain_sets_are_checked(scene):
    assert PLANNERS == ("attractor", "pink", "ompl")
    with pytest.raises(ValueError, match="unknown planner 'rrt'"):
        simulate_with(scene, "rrt")
    with pytest.raises(ValueError, match="unknown pink gain set 'fast'"):
        pink_gains("fast")
    assert pink_gains("speed-matched") is SPEED_MATCHED and pink_gains(None) is NATURAL
    assert pink_gains({"barriers": False}) == NATURAL._replace(barriers=False)


def test_the_survey_runs_pink_cases_with_the_same_record(scene):
    rec = survey.simulate_case(CASE, planner="pink", pink_set=PinkGains(barriers=False))
    assert rec["outcome"] == "collision" and not rec["start_in_collision"]
    assert rec["steps"] > 0 and rec["path_m"] > 0 and rec["peak_speed_m_s"] > 0


def test_pink_is_imported_only_inside_functions():
    """The core works without the extra: no module-level import of pink, daqp or qpsolvers."""
    for path in (ROOT / "forcelets" / "planning" / "pink.py", ROOT / "scenes" / "planners.py",
                 ROOT / "scenes" / "survey" / "run.py"):
        tree = ast.parse(path.read_text())
        top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
        names = {a.name.split(".")[0] for n in top if isinstance(n, ast.Import) for a in n.names}
        names |= {(n.module or "").split(".")[0] for n in top if isinstance(n, ast.ImportFrom)}
        assert not names & {"pink", "daqp", "qpsolvers"}, path


@pytest.mark.parametrize("barriers", [True, False], ids=["free-reach", "bare-collision"])
def test_pink_is_judged_by_the_engines_public_judge(scene, free_reach, barriers):
    """Pink's states judged again in order by forcelets.stepper (compose, θ̈ from pink's velocity,
    the judge with the referee) go on to the last, which ends the movement with pink's outcome:
    the same judge as the engine's (tests/test_integrate.py holds the engine's movements to it)."""
    from test_integrate import replay_judged

    from forcelets.planning.pink import set_velocity
    from forcelets.trajectory import CONTINUE
    from forcelets.verdict import outcome

    traj = free_reach if barriers else simulate_with(scene, "pink", PinkGains(barriers=False))
    task = (scene.with_changes(obstacles=()) if barriers else scene).task()

    def pink_ddq(run, row, i):
        set_velocity(run, row, traj.dq[min(i + 1, len(traj) - 1)])

    statuses, run = replay_judged(scene.load_robot(), task, traj, int(round(scene.duration_s / scene.dt_s)),
                                  path="reference", set_ddq=pink_ddq)
    assert len(statuses) == len(traj) and set(statuses[:-1]) == {CONTINUE}
    # the judge's outcome from the statuses; over_limits is the verdict's, from the movement's rate figures
    by_status = "reached" if traj.verdict.outcome == "over_limits" else traj.verdict.outcome
    assert outcome(statuses[-1], run.counters, run.progress, run.crit, scene.dt_s) == by_status
    assert by_status == ("reached" if barriers else "collision")
    assert np.array_equal(run.record.scalars, traj.scalars)


def test_pink_moves_past_a_box_with_its_barrier(scene):
    """A box obstacle (issue 27: the geometry model read Box.rotation as a method): placed as the box
    is, and pink's movement past it judged."""
    import robots
    from robots.geometry import rotation_from_z

    box = robots.Box(scene.obstacles[0].center, (0.08, 0.1, 0.3), (0.0, 0.3, 1.0))
    boxed = scene.with_changes(obstacles=(box,), duration_s=1.0)
    robot = boxed.load_robot()
    geom = collision_model(robot, robot.model, boxed.obstacles)
    placed = geom.geometryObjects[geom.getGeometryId("obstacle_0")].placement
    np.testing.assert_allclose(placed.rotation, rotation_from_z(box.axis))
    np.testing.assert_allclose(placed.translation, box.center)
    traj = simulate_with(boxed, "pink")
    assert traj.verdict.outcome != "collision" and traj.verdict.min_clearance_m > 0.0
