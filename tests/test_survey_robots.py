"""The survey on the other bundled robots: the scaled design, the stored starts, the stored results.

CoRA's survey itself is tests/test_survey.py; here, that the scaled design is CoRA's mapped by a
similarity about the shoulder point (and exactly CoRA's on CoRA), that each robot's stored starts
are what their file claims, and that a handful of each robot's stored results is what the engine
gives now (docs/results/survey_NAME.json, the way tests/test_survey.py holds CoRA's).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import robots
from scenes import survey
from scenes.survey import clearance as survey_clearance
from scenes.survey import posture as survey_posture
from scenes.survey import starts as survey_starts
from workbench import cli

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ("panda", "xarm7", "ur5")
WITH_STARTS = tuple(r for r in ROBOTS if survey.starts_path(r).is_file())
# (robot, results file, intermediate goals): survey_NAME.json ran with the robot's default switches (None),
# survey_NAME_goals_off.json with its default intermediate goals off (scripts/readme.py)
WITH_RESULTS = tuple((r, ROOT / "docs" / "results" / f"survey_{r}{suffix}.json", goals)
                     for r in ROBOTS for suffix, goals in (("", None), ("_goals_off", False))
                     if (ROOT / "docs" / "results" / f"survey_{r}{suffix}.json").is_file())
RESULT_IDS = [path.stem for _, path, _ in WITH_RESULTS]


def test_every_robot_with_arm_data_is_bundled():
    assert set(survey_posture.ARMS) == {"cora", *ROBOTS}
    assert WITH_STARTS == ROBOTS  # every bundled robot's starts file is stored (scenes/data/survey_starts_NAME.yaml)


def test_cora_design_is_exactly_the_constants():
    d = survey.survey_design("cora")
    assert d.scale == 1.0 and d.targets == survey.TARGETS and d.table_z_m == 0.0
    assert d.start_positions == tuple(tuple(float(v) for v in survey.start_position(s)) for s in range(6))
    assert (d.obstacle_radius_m, d.obstacle_length_m) == (survey.OBSTACLE_RADIUS_M, survey.OBSTACLE_LENGTH_M)
    assert d.starts_path == survey.STARTS_PATH
    assert survey.case_record("s2-t17-o13").robot == "cora"


def test_the_shoulder_point_and_reach_of_cora_are_the_design_constants():
    cora = robots.load("cora")
    assert survey_starts.shoulder_point(cora) == pytest.approx(survey.CORA_SHOULDER_M, abs=1e-9)
    assert survey_starts.reach(cora, survey.CORA_SHOULDER_M, samples=300) == pytest.approx(survey.CORA_REACH_M, abs=2e-4)


@pytest.mark.parametrize("robot", WITH_STARTS)
def test_the_scaled_design_is_a_similarity_about_the_shoulder(robot):
    d = survey.survey_design(robot)
    data = survey.starts_data(robot)["design"]
    assert d.scale == pytest.approx(data["reach_m"] / survey.CORA_REACH_M) == pytest.approx(data["scale"])
    cora = survey.survey_design("cora")
    c_cora, c = np.array(survey.CORA_SHOULDER_M), np.array(d.shoulder_m)
    for mine, theirs in ((d.start_positions, cora.start_positions), (d.targets, cora.targets)):
        np.testing.assert_allclose(np.array(mine) - c, d.scale * (np.array(theirs) - c_cora), atol=2e-6)
    assert d.obstacle_radius_m == pytest.approx(d.scale * survey.OBSTACLE_RADIUS_M, abs=1e-6)
    assert d.obstacle_length_m == pytest.approx(d.scale * survey.OBSTACLE_LENGTH_M, abs=1e-6)
    for key in ("s0-t0-o0", "s2-t17-o13", "s5-t27-o26"):
        mine, theirs = survey.case_record(key, robot), survey.case_record(key)
        assert (mine.id, mine.index, mine.ijk, mine.robot) == (theirs.id, theirs.index, theirs.ijk, robot)
        np.testing.assert_allclose(np.array(mine.obstacle_center) - c,
                                   d.scale * (np.array(theirs.obstacle_center) - c_cora), atol=2e-6)
    scene = survey.case("s2-t17-o13", robot=robot)
    assert scene.robot == robot and scene.start == survey.start_configurations(robot)[2]
    assert survey.case(survey.case_record("s2-t17-o13", robot)) == scene


@pytest.mark.parametrize("robot", WITH_STARTS)
def test_a_stored_start_is_what_its_file_claims(robot):
    """Each start: the tool at its start point, within the limits, every posture row of the programme met
    (no self-contact among them), the margin and axes the file states; and the exact referee's clearance,
    for the target the file names as each start's nearest, is the file's (so no start is in collision)."""
    arm = robots.load(robot)
    data = survey.starts_data(robot)
    d = survey.survey_design(robot)
    rows = survey_posture.ArmPosture(arm, survey_posture.ARMS[robot], d)
    assert len(data["starts"]) == survey.N_STARTS
    for rec in data["starts"]:
        q = np.array(rec["q_rad"])
        assert arm.within_limits(q)
        assert rows.constraints(q).min() >= -1e-6 and rows.self_gaps(q).min() >= -1e-6
        np.testing.assert_allclose(arm.tool_pose(q)[0], d.start_positions[rec["index"]], atol=1e-6)
        margins = survey_posture.joint_margins(arm, q)
        assert margins.min() == pytest.approx(rec["min_joint_margin_rad"], abs=1e-6) and margins.min() > 0
        if survey_posture.ARMS[robot].approach_bound:  # the UR5's is dropped (scenes/survey/posture.py ARMS)
            assert rec["approach_off_forward_deg"] <= survey_posture.MAX_APPROACH_DEG + 1e-3
        arm_data = survey_posture.ARMS[robot]
        if arm_data.grasp_tilt_bound:  # the UR5's is dropped; the Panda's is on the grasp line (either sign)
            tilt = rec["grasp_axis_tilt_deg"]
            tilt = min(tilt, 180.0 - tilt) if arm_data.last_joint_half_turn_from_rad is not None else tilt
            assert tilt <= arm_data.max_grasp_tilt_deg + 1e-3
        assert rec["min_clearance_m"] >= survey_posture.MIN_CLEARANCE_M - 1e-5
        P = survey_posture.ArmPosture(arm, survey_posture.ARMS[robot], d).posture(q)  # the file's axes are the posture's
        assert rec["grasp_axis"] == pytest.approx(P["grasp"].tolist(), abs=1e-4)
    for rec in data["starts"]:
        t = int(rec["min_clearance_case"].split("-")[0][1:])
        obstacles = survey_clearance.start_obstacles(np.array(d.start_positions[rec["index"]]), d)[27 * t: 27 * (t + 1)]
        report = robots.CollisionReferee(arm, obstacles).check(np.array(rec["q_rad"]))
        assert report.clearance_m == pytest.approx(rec["min_clearance_m"], abs=1e-5) and report.clearance_m > 0.0
        assert rec["min_clearance_per_target_m"][t] == pytest.approx(rec["min_clearance_m"], abs=1e-5)


def test_a_robot_without_starts_is_a_clear_error(capsys, tmp_path):
    with pytest.raises(ValueError, match="no survey starts for robot 'nosuch'"):
        survey.select(limit=1, robot="nosuch")
    assert cli.main(["survey", "--robot", "nosuch", "--limit", "1", "--out", str(tmp_path)]) == 2
    assert "regenerate-starts --robot nosuch" in capsys.readouterr().err


@pytest.mark.skipif("panda" not in WITH_STARTS, reason="no Panda starts file")
def test_cli_survey_names_the_robot(tmp_path, capsys):
    assert cli.main(["survey", "--robot", "panda", "--limit", "2", "--workers", "1", "--no-progress",
                     "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Franka Panda: " in out and "/2 reached with all constraints met" in out
    summary = json.loads((tmp_path / "survey.json").read_text())
    assert summary["robot"] == "panda" and "Franka Panda" in summary["title"]
    assert summary["setup"]["starts_file"] == f"scenes/data/{survey.starts_path('panda').name}"
    assert summary["setup"]["design"]["scale"] == pytest.approx(survey.survey_design("panda").scale)
    assert (tmp_path / "survey.png").stat().st_size > 10_000
    # the results record says how to run it again: the robot's defaults need no flag, the switch off does
    assert summary["setup"]["switches"]["intermediate_goals"]  # the Panda's default
    assert "intermediate-goals" not in survey.results_record(summary)["regenerate"]
    off = json.loads(json.dumps(summary))
    del off["setup"]["switches"]["intermediate_goals"]  # as Switches.as_dict writes it off
    assert "--no-intermediate-goals" in survey.results_record(off)["regenerate"]
    off["robot"] = "ur5"  # a robot without the default: off is its own, no flag
    assert "intermediate-goals" not in survey.results_record(off)["regenerate"]


@pytest.mark.skipif("panda" not in WITH_STARTS, reason="no Panda starts file")
def test_a_survey_runs_on_one_robot():
    with pytest.raises(ValueError, match="one robot"):
        survey.run_survey([survey.case_record(0), survey.case_record(0, "panda")])


# ---------------------------------------------------------------------------- the stored results


@pytest.mark.parametrize(("robot", "path", "goals"), WITH_RESULTS, ids=RESULT_IDS)
def test_the_stored_results_count_their_cases(robot, path, goals):
    stored = survey.read_results(path)
    assert stored["robot"] == robot
    by_default = robots.load(robot).default_switches.get("intermediate_goals", False)
    # a record without "switches" ran before robots had defaults: with the engine's (goals off)
    assert stored.get("switches", {}).get("intermediate_goals", False) == (by_default if goals is None else goals)
    counts = survey.outcome_counts(stored)
    assert counts == {k: v for k, v in stored["outcomes"].items() if v}
    assert stored["reached"] == counts.get("reached", 0) == sum(s["reached"] for s in stored["by_start"].values())
    assert stored["cases"] == len(stored["case_results"])
    ids = [r[0] for r in stored["case_results"]]
    assert ids == sorted(ids, key=lambda i: survey.case_record(i).index) and len(set(ids)) == len(ids)


@pytest.mark.parametrize(("robot", "path", "goals"), WITH_RESULTS, ids=RESULT_IDS)
def test_a_few_stored_cases_give_the_same_outcome_now(robot, path, goals):
    """Stored cases simulated now (cheap: the referee on meshes is slow): two of the 200 fastest
    reached ones give their outcome, clamp events and time; each of up to two failure classes has,
    among six of its cases, one that gives its outcome now.

    The integration is deterministic on one machine, not across machines: another CPU's libm, SIMD
    and BLAS round differently, and a movement caught in a trap (timeout, cycle) can read otherwise
    there, or take a different time to come out of it (docs/CI.md § outcomes-across-machines).
    On the machine a file was written on, every case gives its record."""
    stored = survey.read_results(path)
    fields = stored["case_fields"]
    rows = {r[0]: dict(zip(fields, r)) for r in stored["case_results"]}
    by_outcome: dict[str, list[str]] = {}
    for cid, row in rows.items():
        by_outcome.setdefault(row["outcome"], []).append(cid)
    rng = np.random.default_rng(2011)
    failures = sorted((k for k in by_outcome if k != "reached"), key=lambda k: -len(by_outcome[k]))[:2]
    fastest = sorted(by_outcome.get("reached", []), key=lambda i: rows[i]["time_s"])[:200]
    for cid in rng.choice(fastest, size=2, replace=False):
        now = survey.simulate_case(str(cid), robot, intermediate_goals=goals)
        record = rows[cid]
        assert (now["outcome"], now["clamp_events"]) == (record["outcome"], record["clamp_events"]), (robot, cid)
        assert abs(now["time_s"] - record["time_s"]) <= 0.5, (robot, cid, now["time_s"], record["time_s"])
    for outcome in failures:
        tried = list(rng.permutation(sorted(by_outcome[outcome]))[:6])
        now = [survey.simulate_case(str(cid), robot, intermediate_goals=goals)["outcome"] for cid in tried]
        assert outcome in now, (robot, outcome, dict(zip(tried, now)))


# ---------------------------------------------------------------------------- the start programme's clearance


def test_the_exact_clearance_has_a_slope_out_of_a_contact():
    """The optimiser's exact clearance (Panda: a mesh referee) is the referee's where it is positive, and
    the capsule bound (negative, varying) where the referee reads contact, which is flat 0 for a mesh."""
    arm = robots.load("panda")
    q = np.array(arm.start_posture_rad)  # the hand points down
    p_tool = arm.tool_pose(q)[0]
    through = lambda dx: [robots.Cylinder(p_tool + np.array([dx, 0.0, 0.0]), (0.0, 0.0, 1.0), 0.03, 0.2)]  # noqa: E731
    for dx in (0.0, 0.05):
        assert robots.CollisionReferee(arm, through(dx)).check(q).clearance_m == 0.0  # flat: contact
    inside, less = (survey_clearance.ExactClearance(arm, through(dx), cap=0.04)(q) for dx in (0.0, 0.05))
    assert inside == pytest.approx(survey_clearance.CapsuleClearance(arm, through(0.0), cap=0.04)(q))
    assert inside < less < 0.0  # the slope: less deep, higher
    below = [robots.Cylinder(p_tool + np.array([0.0, 0.0, -0.09]), (0.0, 0.0, 1.0), 0.03, 0.1)]
    exact = robots.CollisionReferee(arm, below).check(q).clearance_m
    assert 0.0 < exact < 0.04 and survey_clearance.ExactClearance(arm, below, cap=0.04)(q) == pytest.approx(exact)
    assert survey_clearance.CapsuleClearance(arm, below, cap=0.04)(q) < exact  # not the bound: the referee's
