"""Intermediate goals (forcelets/goals.py) and their planner (forcelets/planning/detour.py): the switching,
both loops alike, off changes nothing, determinism, the scene's switch and goals, the CLI flag."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import forcelets
import robots
import scenes
from forcelets.planning.detour import PlannerParams, candidate_sequences, plan_movement
from scenes.survey import design

ROOT = Path(__file__).resolve().parents[1]
START = np.array([-0.7939, -0.6584, 1.1148, 0.3635, 1.1516, -0.2372, 1.12, -0.3202])  # the default scene's
# a survey case the local dynamics alone fail (the arm too short on the obstacle's wrong side) and
# one intermediate goal rescues: docs/MEASUREMENTS.md § intermediate-goals-planner
TRAPPED = "s0-t26-o22"


@pytest.fixture(scope="module")
def cora():
    return robots.load("cora")


def _two_goal_task():
    goals = np.array([[0.45, 0.25, 0.35], [0.55, 0.05, 0.40]])
    return forcelets.Task((0.6, -0.1, 0.25), (0, 0, 1), (), goals)


def test_a_sequence_of_two_goals_reaches_both_in_order_then_the_target(cora):
    task = _two_goal_task()
    traj = forcelets.integrate(cora, task, START, duration_s=30.0)
    assert traj.verdict.outcome == "reached"
    assert len(traj.goal_switch_t) == 2
    t1, t2 = traj.goal_switch_t
    assert 0.0 < t1 < t2 < traj.verdict.time_s
    for goal, t in zip(task.intermediate_goals, traj.goal_switch_t):
        i = int(round(t / 0.025))
        assert np.linalg.norm(traj.p_tool[i] - goal) <= task.goal_switch_radius_m + 1e-12
        # before its switch the tool never came that close to the goal
        assert np.all(np.linalg.norm(traj.p_tool[:i] - goal, axis=1) > task.goal_switch_radius_m) or t == t2
    # d is to the current goal: it jumps at each switch
    i1 = int(round(t1 / 0.025))
    assert traj.d[i1 + 1] > traj.d[i1] + 0.05
    assert np.linalg.norm(traj.p_tool[-1] - task.target_position) <= 0.01


def test_not_reached_before_the_last_goal_is_done(cora):
    # the first goal is out of reach: the tool stops short of it and never turns to the target
    task = forcelets.Task((0.6, 0.0, 0.2), (0, 0, 1), (), [[2.0, 0.0, 0.3]])
    traj = forcelets.integrate(cora, task, START, duration_s=8.0)
    assert traj.verdict.outcome != "reached" and traj.goal_switch_t == ()
    # the verdict's final distance is to the target, not to the goal
    assert traj.verdict.final_distance_m == pytest.approx(np.linalg.norm(traj.p_tool[-1] - task.target_position))


TOOL_START = np.array([0.407, -0.204, 0.245])  # the default start's tool point, rounded
T1 = (0.65, 0.1, 0.35)
SWITCHING = [  # well-conditioned movements (checked) whose obstacle forcelet acts, each through a switch
    ("sphere below the path, a goal above it",
     forcelets.Task(T1, obstacles=(robots.Sphere(np.round(TOOL_START + 0.3 * (np.array(T1) - TOOL_START) - [0, 0, 0.12], 4), 0.04),),
                    intermediate_goals=[[0.5, -0.05, 0.42]])),
    ("cylinder beside the path, a goal beyond it",
     forcelets.Task(T1, obstacles=(robots.Cylinder(np.round(TOOL_START + 0.3 * (np.array(T1) - TOOL_START) - [0, 0.16, 0], 4),
                                                   (0, 0, 1), 0.03, 0.1),), intermediate_goals=[[0.5, 0.0, 0.40]])),
]


@pytest.mark.parametrize("name, task", SWITCHING, ids=[s[0] for s in SWITCHING])
def test_both_loops_agree_through_a_switch(cora, name, task):
    """The compiled and the reference loop give the same movement to 1e-9 rad, the switch included."""
    a = forcelets.integrate(cora, task, START, duration_s=20.0, path="compiled")
    assert a.verdict.outcome == "reached" and len(a.goal_switch_t) == 1 and a.mag_obstacles.max() > 0
    nudged = forcelets.integrate(cora, task, START + 1e-12, duration_s=20.0)
    assert len(nudged) == len(a) and np.max(np.abs(nudged.q - a.q)) < 1e-9, f"{name} is not well-conditioned"
    b = forcelets.integrate(cora, task, START, duration_s=20.0, path="reference")
    assert a.goal_switch_t == b.goal_switch_t and len(a) == len(b)
    assert np.max(np.abs(a.q - b.q)) <= 1e-9 and np.max(np.abs(a.dq - b.dq)) <= 1e-8
    np.testing.assert_allclose(a.scalars, b.scalars, atol=1e-7, rtol=1e-9)
    assert a.verdict.outcome == b.verdict.outcome and a.verdict.steps == b.verdict.steps


def test_no_goals_is_bit_identical_to_an_empty_sequence_and_leaves_the_task_alone(cora):
    obstacle = robots.Cylinder((0.5, -0.1, 0.15), (0, 0, 1), 0.04, 0.3)
    task = forcelets.Task((0.6, 0.0, 0.2), (0, 0, 1), [obstacle])
    target = task.target_position.copy()
    plain = forcelets.integrate(cora, task, START, duration_s=10.0)
    goals = forcelets.integrate(cora, task.with_goals(np.array([[0.5, 0.1, 0.4]])), START, duration_s=10.0)
    assert np.array_equal(task.target_position, target)  # the loop wrote a copy, never the Task's array
    again = forcelets.integrate(cora, task, START, duration_s=10.0)
    assert np.array_equal(plain.q, again.q) and plain.verdict == again.verdict
    assert not np.array_equal(plain.q, goals.q[: len(plain)]) or len(plain) != len(goals)


def test_switch_off_scene_ignores_its_goals_and_on_uses_them():
    scene = scenes.load_bundled("default").with_changes(intermediate_goals=((0.45, 0.2, 0.35),))
    off = scenes.simulate(scene)
    plain = scenes.simulate(scene.with_changes(intermediate_goals=()))
    assert np.array_equal(off.q, plain.q) and off.plan is None and off.goal_switch_t == ()
    on = scenes.simulate(scene.with_changes(switches=dataclasses.replace(scene.switches, intermediate_goals=True)))
    assert on.plan.source == "scene" and on.plan.rollouts == 1
    assert np.array_equal(on.goals, [[0.45, 0.2, 0.35]])


def test_scene_file_switch_and_goals_validate_and_round_trip():
    data = scenes.load_bundled("default").to_dict()
    assert "intermediate_goals" not in data and "intermediate_goals" not in data["forcelets"]
    data["forcelets"]["intermediate_goals"] = True
    data["intermediate_goals"] = [[0.4, 0.1, 0.3], [0.5, 0.0, 0.35]]
    scene = scenes.from_dict(data)
    assert scene.switches.intermediate_goals and scene.intermediate_goals[1] == (0.5, 0.0, 0.35)
    assert scenes.from_dict(scene.to_dict()) == scene
    bad = dict(data, intermediate_goals=[[0.4, 0.1]])
    with pytest.raises(scenes.SceneError, match=r"intermediate_goals\[0\]"):
        scenes.from_dict(bad)
    with pytest.raises(scenes.SceneError, match=r"intermediate_goals\[1\]\[2\]"):
        scenes.from_dict(dict(data, intermediate_goals=[[0.4, 0.1, 0.3], [0.4, 0.1, "up"]]))
    with pytest.raises(scenes.SceneError, match=r"forcelets.intermediate_goals"):
        scenes.from_dict(dict(data, forcelets={"intermediate_goals": "yes"}))


def test_planner_rescues_a_trapped_case_deterministically():
    scene = design.case(TRAPPED)
    off = scenes.simulate(scene)
    assert off.verdict.outcome != "reached"
    on_scene = scene.with_changes(switches=dataclasses.replace(scene.switches, intermediate_goals=True))
    a = scenes.simulate(on_scene)
    b = scenes.simulate(on_scene)
    assert a.verdict.outcome == "reached" and a.plan.source == "planner"
    assert a.goals.shape[0] >= 1 and len(a.goal_switch_t) == a.goals.shape[0]
    assert a.verdict.time_s <= scene.duration_s
    assert np.array_equal(a.goals, b.goals) and np.array_equal(a.q, b.q) and a.plan.rollouts == b.plan.rollouts
    assert a.plan.compute_s > 0.0


def test_planner_finds_a_detour_around_a_box():
    """A box in the trapped case's way (issue 27: the planner read Box.rotation as a method): the
    direct movement fails, a candidate around the box reaches."""
    scene = design.case(TRAPPED)
    box = robots.Box(scene.obstacles[0].center, (0.1, 0.1, 0.3))
    on_scene = scene.with_changes(obstacles=(box,), switches=dataclasses.replace(scene.switches, intermediate_goals=True))
    traj = scenes.simulate(on_scene)
    assert traj.plan.source == "planner" and traj.plan.rollouts >= 2 and traj.verdict.outcome == "reached"


def test_candidates_clear_a_tilted_box_by_its_corners():
    """The candidates above a tilted box sit above its highest corner by the planner's clearance."""
    from forcelets.planning.detour import candidate_catalogue

    box = robots.Box((0.5, 0.0, 0.2), (0.1, 0.2, 0.3), (0.0, 0.6, 0.8))
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    corners = box.center + (signs * (0.5 * box.size)) @ box.rotation.T
    catalogue = candidate_catalogue(np.array([0.3, -0.4, 0.2]), np.array([0.6, 0.4, 0.2]), box)
    params = PlannerParams()
    assert catalogue["up0"][0][2] == pytest.approx(corners[:, 2].max() + params.above_m[0])
    assert catalogue["up1"][0][2] == pytest.approx(corners[:, 2].max() + params.above_m[1])


def test_planner_leaves_a_movement_that_reaches_alone(cora):
    task = forcelets.Task((0.6, 0.0, 0.2), (0, 0, 1), [robots.Cylinder((0.5, -0.3, 0.15), (0, 0, 1), 0.04, 0.3)])
    plain = forcelets.integrate(cora, task, START)
    planned = plan_movement(cora, task, START)
    assert planned.plan.source == "direct" and planned.plan.rollouts == 1
    assert np.array_equal(plain.q, planned.q)


def test_candidates_sit_outside_the_obstacle_and_try_the_other_side_first():
    obstacle = robots.Cylinder((0.5, 0.0, 0.2), (0, 0, 1), 0.04, 0.3)
    p0, g = np.array([0.3, -0.4, 0.2]), np.array([0.6, 0.4, 0.2])
    e2 = np.cross([0, 0, 1], (g - p0) * [1, 1, 0] / np.linalg.norm((g - p0)[:2]))
    for p_end, first_sign in ((obstacle.center + 0.1 * e2, -1.0), (obstacle.center - 0.1 * e2, 1.0)):
        seqs = candidate_sequences(p0, g, obstacle, p_end, PlannerParams())
        for seq in seqs:
            for point in seq:
                radial = np.linalg.norm((point - obstacle.center)[:2])
                assert radial > obstacle.radius + 0.05 or point[2] > obstacle.center[2] + obstacle.length / 2 + 0.05
        sides = [s[0] for s in seqs if abs((s[0] - obstacle.center) @ e2) > 0.1]
        assert np.sign((sides[0] - obstacle.center) @ e2) == first_sign


def test_survey_sample_off_gives_the_recorded_verdicts():
    """Off changes nothing: a survey sample gives the verdicts of docs/results/survey.json."""
    from scenes.survey.run import simulate_case

    stored = json.loads((ROOT / "docs" / "results" / "survey.json").read_text())
    fields = stored["case_fields"]
    recorded = {r[0]: dict(zip(fields, r)) for r in stored["case_results"]}
    for rec in design.select(sample=6, seed=15):
        out = simulate_case(rec)
        want = recorded[rec.id]
        assert [out[k] for k in fields[1:4]] == [want[k] for k in fields[1:4]], rec.id  # outcome, time, clamp
        assert out["chatter_steps"] == want["chatter_steps"], rec.id


def test_cli_run_flag_switches_goals_on_and_reports_the_planner(tmp_path, capsys):
    from workbench import cli

    path = tmp_path / "trapped.yaml"
    scenes.save(design.case(TRAPPED), path)
    assert cli.main(["run", str(path), "--json"]) == 1  # the local dynamics alone
    capsys.readouterr()
    assert cli.main(["run", str(path), "--json", "--intermediate-goals"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["outcome"] == "reached" and out["planner"]["source"] == "planner"
    assert len(out["intermediate_goals"]) == len(out["goal_switch_t"]) >= 1 and out["planner"]["compute_ms"] > 0


def test_survey_case_with_the_flag_reports_planner_compute():
    from scenes.survey.run import simulate_case

    off = simulate_case(TRAPPED)
    on = simulate_case(TRAPPED, intermediate_goals=True)
    assert off["outcome"] != "reached" and "planner_ms" not in off
    assert on["outcome"] == "reached" and on["planner_ms"] > 0 and on["goals"] >= 1


def test_workbench_goal_view_functions():
    from workbench import goals_view, plots

    scene = design.case(TRAPPED)
    on = scene.with_changes(switches=dataclasses.replace(scene.switches, intermediate_goals=True))
    traj = scenes.simulate(on)
    stage = goals_view.goal_stage_column(traj)
    k = int(round(traj.goal_switch_t[0] / 0.025))
    assert stage[k] == 0.0 and stage[k + 1] > 0.0 and stage[-1] == 1.0
    assert np.all(np.isnan(goals_view.goal_stage_column(scenes.simulate(scene))))
    assert any(s["label"].startswith("goal k/G") for s in plots.PLOTS[0].uplot_series())
    line = goals_view.verdict_line(traj)
    assert f"intermediate goals: **{len(traj.goals)}**" in line and "planner" in line and " ms " in line
    moved = goals_view.place_goal(scene, traj.goals, 0, (0.5, 0.1, 0.5))
    assert moved.switches.intermediate_goals and moved.intermediate_goals[0] == (0.5, 0.1, 0.5)
    with pytest.raises(IndexError):
        goals_view.place_goal(scene, traj.goals, 3, (0.5, 0.1, 0.5))
    # the user's goals: the planner leaves them alone
    user = scenes.simulate(moved)
    assert user.plan.source == "scene" and np.array_equal(user.goals[0], [0.5, 0.1, 0.5])
    assert np.array_equal(user.goals[1:], traj.goals[1:])


def test_workbench_draws_the_goals_and_a_drag_makes_them_the_users():
    from workbench.app import App

    scene = scenes.load_bundled("default")
    scene = scene.with_changes(intermediate_goals=((0.45, 0.2, 0.35),),
                               switches=dataclasses.replace(scene.switches, intermediate_goals=True))
    with App(scene, port=0, light=True, autoplay=False) as app:
        assert app.wait_results(1, 60)
        assert app.controls.switch_boxes["intermediate_goals"].value is True
        assert "intermediate goals: **1** (placed by hand" in app.controls.verdict_md.content
        assert len(app.goal_markers.gizmos) == 1
        assert np.allclose(app.goal_markers.gizmos[0].position, (0.45, 0.2, 0.35))
        assert np.nanmax(app.controls.plots["goal"].data[3]) == 1.0  # the switch's mark in the plot
        app._on_goal_drag(0, (0.5, 0.1, 0.4))
        assert app.wait_current(60)
        assert app.scene.intermediate_goals == ((0.5, 0.1, 0.4),)
        assert np.allclose(app.goal_markers.gizmos[0].position, (0.5, 0.1, 0.4))


def test_workbench_a_goal_added_by_hand_is_the_users_and_clearing_gives_the_planner_back():
    from workbench import goals_view
    from workbench.app import App

    scene = scenes.load_bundled("default")
    assert not scene.switches.intermediate_goals and not scene.intermediate_goals
    with App(scene, port=0, light=True, autoplay=False) as app:
        assert app.wait_results(1, 60)
        start_tool = app.shown.traj.p_tool[0].copy()
        app.add_goal()
        assert app.wait_current(60)
        expected = goals_view.new_goal_position(start_tool, scene.target_position)
        assert app.scene.switches.intermediate_goals and app.scene.intermediate_goals == (expected,)
        assert app.controls.switch_boxes["intermediate_goals"].value is True
        assert len(app.goal_markers.gizmos) == 1 and app.goal_markers.source == "scene"
        assert np.allclose(app.goal_markers.gizmos[0].position, expected)
        app.add_goal()  # a second one goes after the first
        assert app.wait_current(60)
        assert len(app.scene.intermediate_goals) == 2 and app.scene.intermediate_goals[0] == expected
        app.edit(goals_view.clear_goals)
        assert app.wait_current(60)
        assert app.scene.intermediate_goals == () and app.scene.switches.intermediate_goals
        assert app.shown.traj.plan.source != "scene"  # the planner's choice again
