"""The systematic survey: the case generator, its ids and geometry, the start postures, the runner."""

from __future__ import annotations

import json
import math
import re
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import yaml

import forcelets
import robots
import scenes
from scenes import survey
from scenes.survey import posture as survey_posture
from scenes.survey import starts as survey_starts
from workbench import cli

ID_RE = re.compile(r"^s[0-5]-t([0-9]|1[0-9]|2[0-7])-o([0-9]|1[0-9]|2[0-6])$")
KNOWN = set(forcelets.OUTCOMES)


# ---------------------------------------------------------------------------- counts and ids


def test_the_generator_yields_4536_cases_with_unique_stable_ids():
    all_cases = list(survey.cases())
    assert len(all_cases) == survey.N_CASES == 4536 == 6 * 28 * 27
    assert [c.index for c in all_cases] == list(range(4536))
    assert len({c.id for c in all_cases}) == 4536
    assert all(ID_RE.match(c.id) for c in all_cases)
    pairs = {}
    for c in all_cases:
        pairs.setdefault((c.start, c.target), []).append(c)
    assert len(pairs) == 6 * 28
    for group in pairs.values():
        assert len(group) == 27
        assert sorted(c.obstacle for c in group) == list(range(27))
        assert len({c.obstacle_center for c in group}) == 27
        assert sorted(c.ijk for c in group) == sorted((i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1)
                                                      for k in (-1, 0, 1))


def test_ids_and_indices_round_trip():
    for index in (0, 13, 26, 27, 755, 2483, 4535):
        rec = survey.case_record(index)
        assert survey.case_record(rec.id) == rec
        assert survey.parse_id(rec.id) == survey.parse_id(index) == (rec.start, rec.target, rec.obstacle)
        assert rec.index == (rec.start * 28 + rec.target) * 27 + rec.obstacle
    for bad in ("s6-t0-o0", "s0-t28-o0", "s0-t0-o27", "s0-t01-o0", "s0-t0", "S0-t0-o0", "", "s-1-t0-o0"):
        with pytest.raises(ValueError):
            survey.parse_id(bad)
    for bad in (-1, 4536):
        with pytest.raises(ValueError):
            survey.case_record(bad)


# pinned from the spec by hand (docs/SURVEY.md and the numbering in scenes/survey/design.py):
# start s: x = 0.30, y = (-0.4, 0, 0.4)[s // 2], z = (0.15, 0.35)[s % 2];
# target t = 14 ix + 2 iy + iz; obstacle o = 9 (i+1) + 3 (j+1) + (k+1).
# s3-t7: p0 = (0.3, 0, 0.35), g = (0.6, 0, 0.4), d = g - p0 = (0.3, 0, 0.05), so
# (L/2) e1 = d/12 = (0.025, 0, 0.0041667), (L/2) e3 = (-0.0041667, 0, 0.025), e2 = +y with
# L/2 = |d|/12 = 0.0253448, midpoint (0.45, 0, 0.375).
PINNED = [
    ("s0-t0-o13", 13, (0.3, -0.4, 0.15), (0.6, -0.6, 0.2), (0.45, -0.5, 0.175)),
    ("s2-t17-o13", (2 * 28 + 17) * 27 + 13, (0.3, 0.0, 0.15), (0.7, -0.4, 0.4), (0.5, -0.2, 0.275)),
    ("s3-t7-o26", 2483, (0.3, 0.0, 0.35), (0.6, 0.0, 0.4), (0.4708333, 0.0253448, 0.4041667)),
    ("s3-t7-o0", 2457, (0.3, 0.0, 0.35), (0.6, 0.0, 0.4), (0.4291667, -0.0253448, 0.3458333)),
    ("s3-t7-o21", 2478, (0.3, 0.0, 0.35), (0.6, 0.0, 0.4), (0.4791667, 0.0, 0.3541667)),
    ("s3-t7-o16", 2473, (0.3, 0.0, 0.35), (0.6, 0.0, 0.4), (0.45, 0.0253448, 0.375)),
    ("s5-t27-o13", 4535 - 13, (0.3, 0.4, 0.35), (0.7, 0.6, 0.4), (0.5, 0.5, 0.375)),
]


@pytest.mark.parametrize("cid, index, p0, g, centre", PINNED)
def test_pinned_ids(cid, index, p0, g, centre):
    rec = survey.case_record(cid)
    assert rec.index == index
    assert survey.case_record(index).id == cid
    np.testing.assert_allclose(rec.start_position, p0, atol=1e-12)
    np.testing.assert_allclose(rec.target_position, g, atol=1e-12)
    np.testing.assert_allclose(rec.obstacle_center, centre, atol=1e-7)


# ---------------------------------------------------------------------------- geometry


def _o(i, j, k):
    return 9 * (i + 1) + 3 * (j + 1) + (k + 1)


def test_grid_geometry_of_every_pair():
    for s in range(6):
        for t in range(28):
            p0 = np.array(survey.case_record(survey.case_id(s, t, 0)).start_position)
            g = np.array(survey.TARGETS[t])
            c = np.array([survey.case_record(survey.case_id(s, t, o)).obstacle_center for o in range(27)])
            d = g - p0
            half = np.linalg.norm(d) / 12.0  # L/2
            e1 = d / np.linalg.norm(d)
            np.testing.assert_allclose(c[_o(0, 0, 0)], 0.5 * (p0 + g), atol=1e-12)
            s1 = c[_o(1, 0, 0)] - c[_o(0, 0, 0)]
            s2 = c[_o(0, 1, 0)] - c[_o(0, 0, 0)]
            s3 = c[_o(0, 0, 1)] - c[_o(0, 0, 0)]
            for step in (s1, s2, s3):
                assert np.linalg.norm(step) == pytest.approx(half, rel=1e-9)
            np.testing.assert_allclose(s1 / half, e1, atol=1e-9)  # along g - p0
            assert abs(s3 @ e1) < 1e-12 and s3[2] > 0.0  # e3: z made orthogonal to e1, pointing up
            np.testing.assert_allclose(s3 / half, _unit(np.array([0, 0, 1.0]) - e1[2] * e1), atol=1e-9)
            assert abs(s2 @ e1) < 1e-12 and abs(s2 @ s3) < 1e-12
            np.testing.assert_allclose(s2 / half, np.cross(s3, s1) / half ** 2, atol=1e-9)  # e2 = e3 × e1
            for i in (-1, 0, 1):
                for j in (-1, 0, 1):
                    for k in (-1, 0, 1):
                        np.testing.assert_allclose(c[_o(i, j, k)], c[_o(0, 0, 0)] + i * s1 + j * s2 + k * s3,
                                                   atol=1e-12)


def _unit(v):
    return v / np.linalg.norm(v)


def test_grid_frame_is_orthonormal():
    e1, e2, e3, L = survey.grid_frame([0.3, -0.4, 0.15], [0.7, 0.6, 0.4])
    E = np.array([e1, e2, e3])
    np.testing.assert_allclose(E @ E.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(E) == pytest.approx(1.0)
    assert L == pytest.approx(np.linalg.norm([0.4, 1.0, 0.25]) / 6)


def test_a_case_is_a_scene_with_the_survey_setup():
    rec = survey.case_record("s2-t17-o13")
    scene = survey.case("s2-t17-o13")
    assert isinstance(scene, scenes.Scene)
    assert scene.robot == "cora"
    assert scene.duration_s == 60.0 and scene.dt_s == 0.025
    assert scene.target_position == rec.target_position
    np.testing.assert_allclose(scene.target_axis, (0, 0, 1))
    assert scene.start == survey.start_configurations()[2]
    assert len(scene.obstacles) == 1
    (ob,) = scene.obstacles
    assert isinstance(ob, robots.Cylinder)
    np.testing.assert_allclose(ob.center, rec.obstacle_center)
    np.testing.assert_allclose(ob.axis, (0, 0, 1))
    assert ob.radius == pytest.approx(0.04) and ob.length == pytest.approx(0.30)
    assert dict(scene.gain_overrides) == {} and scene.switches == forcelets.Switches()
    assert survey.case(rec) == scene == survey.case(rec.index)
    with pytest.raises(ValueError):
        survey.case("s9-t0-o0")


# ---------------------------------------------------------------------------- selection


def test_sample_and_limit_are_deterministic():
    a = survey.select(sample=50, seed=7)
    b = survey.select(sample=50, seed=7)
    c = survey.select(sample=50, seed=8)
    assert [x.id for x in a] == [x.id for x in b]
    assert [x.id for x in a] != [x.id for x in c]
    assert len({x.id for x in a}) == 50
    assert [x.index for x in a] == sorted(x.index for x in a)
    # the sample is numpy's default_rng(seed).choice without replacement, sorted
    expected = np.sort(np.random.default_rng(7).choice(4536, size=50, replace=False))
    assert [x.index for x in a] == expected.tolist()
    assert [x.index for x in survey.select(limit=5)] == [0, 1, 2, 3, 4]
    assert len(survey.select()) == 4536
    with pytest.raises(ValueError):
        survey.select(limit=3, sample=3)


# ---------------------------------------------------------------------------- the starts


@pytest.fixture(scope="module")
def starts_file():
    return survey.starts_data()


def test_the_starts_file_records_how_it_was_found(starts_file):
    assert starts_file["forward_distance_m"] == survey.FORWARD_DISTANCE_M == survey_starts.FORWARD_DISTANCE_M
    assert "python -m scenes.survey --regenerate-starts" in starts_file["regenerate"]
    reason = starts_file["forward_distance_reason"]
    assert "|g - p0|/12" in reason and "exact referee" in reason and "Not chosen by any success rate" in reason
    table = {row["forward_distance_m"]: row for row in starts_file["tool_ball_contacts"]}
    assert table[survey.FORWARD_DISTANCE_M]["touching_cases"] == 0
    assert all(row["touching_cases"] > 0 for x, row in table.items() if x > survey.FORWARD_DISTANCE_M)
    assert "maximise" in starts_file["ik"]["objective"]
    assert [s["index"] for s in starts_file["starts"]] == list(range(6))
    assert [s["name"] for s in starts_file["starts"]] == list(survey.START_NAMES)


def test_the_forward_distance_reason_holds():
    """At the chosen 0.30 m no tool point (as a ball of the hand's radius) touches an obstacle
    at its start or its target; 5 cm further, some do (the reason in the starts file)."""
    chosen = survey_starts.tool_ball_contacts(survey.FORWARD_DISTANCE_M)
    assert chosen["touching_cases"] == 0 and chosen["min_ball_clearance_m"] > 0
    further = survey_starts.tool_ball_contacts(survey.FORWARD_DISTANCE_M + 0.05)
    assert further["touching_at_start"] > 0 and further["touching_at_target"] > 0


@pytest.mark.parametrize("s", range(6))
def test_a_stored_start_puts_the_tool_where_it_claims(cora, starts_file, s):
    rec = starts_file["starts"][s]
    q = np.array(rec["q_rad"])
    p, grasp = cora.tool_pose(q)
    np.testing.assert_allclose(rec["tool_position_m"], survey.start_position(s), atol=1e-9)
    assert np.linalg.norm(p - np.array(rec["tool_position_m"])) < 1e-3
    np.testing.assert_allclose(p, rec["achieved_tool_position_m"], atol=1e-6)
    assert math.degrees(math.acos(grasp[2])) == pytest.approx(rec["grasp_axis_tilt_deg"], abs=0.05)
    assert rec["grasp_axis_tilt_deg"] <= survey_posture.MAX_GRASP_TILT_DEG + 1e-6


@pytest.mark.parametrize("s", range(6))
def test_a_stored_start_keeps_its_stated_joint_margin(cora, starts_file, s):
    rec = starts_file["starts"][s]
    q = np.array(rec["q_rad"])
    assert cora.within_limits(q)
    margins = np.minimum(q - cora.lower_rad, cora.upper_rad - q)
    assert margins.min() >= rec["min_joint_margin_rad"] - 1e-6
    assert margins.min() == pytest.approx(rec["min_joint_margin_rad"], abs=1e-5)
    assert cora.joint_names[int(np.argmin(margins))] in rec["min_joint_margin_joints"]
    # A real margin, not a touch: 0.1 rad on the right and in front. The left starts keep less (0.076
    # and 0.022 rad): with the hand in front of the torso, CoRA's ±π/2 shoulder pivot and elbow are
    # folded almost fully there.
    assert rec["min_joint_margin_rad"] >= (0.02 if survey.START_NAMES[s].startswith("left") else 0.1)


@pytest.mark.parametrize("s", range(6))
def test_no_start_touches_any_of_its_obstacles(cora, starts_file, s):
    """The exact referee against the 27 obstacles of every one of the 28 targets."""
    rec = starts_file["starts"][s]
    q = np.array(rec["q_rad"])
    obstacles = [survey.obstacle(c) for t in range(28) for c in survey.obstacle_centres(survey.start_position(s),
                                                                                      survey.TARGETS[t])]
    assert len(obstacles) == 756
    report = robots.CollisionReferee(cora, obstacles).check(q)
    assert not report.in_collision
    assert report.clearance_m == pytest.approx(rec["min_clearance_m"], abs=1e-4)
    assert rec["min_clearance_m"] >= survey_posture.MIN_CLEARANCE_M - 1e-4
    assert min(rec["min_clearance_per_target_m"]) == pytest.approx(rec["min_clearance_m"], abs=1e-5)


@pytest.mark.parametrize("s", range(6))
def test_a_stored_start_record_is_what_the_code_says_of_its_posture(cora, starts_file, s):
    """Every number stored with a start is recomputed from its joint angles (scenes.survey.starts.describe)."""
    rec = dict(starts_file["starts"][s])
    fresh = survey_starts.describe(cora, rec["q_rad"], survey.start_position(s))
    for key, value in fresh.items():
        if key == "tool_position_error_m":
            assert rec[key] < 1e-6 and value < 1e-6
        elif isinstance(value, str) or key == "min_joint_margin_joints":
            assert rec[key] == value, key
        else:
            np.testing.assert_allclose(rec[key], value, atol=2e-4, err_msg=key)


def test_start_postures_are_human_like(cora, starts_file):
    for s, rec in enumerate(starts_file["starts"]):
        P = survey_posture.posture(cora, rec["q_rad"])
        assert P["upper_arm"][2] < -math.sin(math.radians(survey_posture.MIN_UPPER_ARM_DOWN_DEG)) + 1e-6
        assert P["forearm"][0] >= -1e-6  # the forearm does not point backward
        assert P["approach"][0] >= math.cos(math.radians(survey_posture.MAX_APPROACH_DEG)) - 1e-6
        assert P["points"]["forearm_link"][2] > 0.08 and P["points"]["wrist_link"][2] > 0.08  # above the table
        assert P["approach"] @ [1, 0, 0] == pytest.approx(math.cos(math.radians(rec["approach_off_forward_deg"])),
                                                          abs=1e-3)
        # The hand is in front of the torso, not behind it: the torso's front (cos θ₁, sin θ₁)
        # makes at most 90° with the direction from the trunk axis to the tool point.
        front = np.array([math.cos(rec["q_rad"][0]), math.sin(rec["q_rad"][0])])
        to_tool = P["tool"][:2] / np.linalg.norm(P["tool"][:2])
        assert front @ to_tool >= math.cos(math.radians(survey_posture.MAX_HAND_OFF_FRONT_DEG)) - 1e-6, s
        assert math.degrees(math.acos(front @ to_tool)) == pytest.approx(rec["hand_off_torso_front_deg"], abs=0.01)


@pytest.mark.slow
def test_the_inverse_kinematics_reproduces_a_feasible_start(cora, starts_file):
    """The solver, rerun with the stored seed and fewer restarts, finds a posture that meets every
    constraint (the hand in front of the torso included) and is no better than the stored optimum
    (the stored one is the best of more restarts from the same seed)."""
    s = 2  # front-low: 3 restarts from the stored seed already hold 2 feasible optima (about 7 s)
    rec = survey_starts.solve_start(survey.start_position(s), restarts=3, robot=cora)
    q = np.array(rec["q_rad"])
    assert rec["tool_position_error_m"] < 1e-6
    assert survey_posture.posture_constraints(cora, q).min() > -1e-6
    assert rec["hand_off_torso_front_deg"] <= survey_posture.MAX_HAND_OFF_FRONT_DEG + 1e-6
    assert rec["min_clearance_m"] >= survey_posture.MIN_CLEARANCE_M - 1e-4
    assert 0.0 < rec["min_joint_margin_rad"] <= starts_file["starts"][s]["min_joint_margin_rad"] + 1e-6


class _InProcess:
    """An executor that maps in this process (so that a patched solver is the one asked)."""

    def __init__(self, max_workers=None):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def map(self, fn, *iterables):
        return map(fn, *iterables)


# keys of a starts file's ik.constraints that say otherwise than its programme: the xArm7's file was written
# (a98ba69) before the writer said which bounds apply; it states CoRA's human-arm bounds, which ARMS drops for
# the xArm7 and its postures do not meet, and not the clearance its optimiser asked. Regenerated, they change.
STALE_CONSTRAINTS = {"xarm7": {"upper_arm_min_below_horizontal_deg", "forearm", "obstacle_clearance_in_optimiser"}}


@pytest.mark.parametrize("robot", ["cora", "panda", "xarm7", "ur5"])
def test_the_regeneration_writes_the_stored_starts_file_around_its_starts(robot, monkeypatch, tmp_path):
    """``python -m scenes.survey --regenerate-starts [--robot NAME]`` (scenes/survey/regenerate.py), its solver
    answering with the stored starts (solving them is ~12 min a robot; one start's solve is the slow test
    above): the file it writes is the stored one, to the character, but for its date (and the lines of
    STALE_CONSTRAINTS). So the header, the forward distance's table, the programme's constants and bounds,
    the design block and the solver's line are what the code says now."""
    from scenes.survey import __main__ as survey_main
    from scenes.survey import regenerate

    stored_path = survey.starts_path(robot)
    stored = survey.starts_data(robot)
    by_index = {rec["index"]: {k: v for k, v in rec.items() if k not in ("index", "name")} for rec in stored["starts"]}
    asked = []

    def stored_solve(args):
        asked.append(args[:3])
        return by_index[args[0]]

    monkeypatch.setattr(regenerate, "ProcessPoolExecutor", _InProcess)
    monkeypatch.setattr(regenerate, "_solve_indexed", stored_solve)
    monkeypatch.setattr(regenerate, "robot_design", lambda arm, name: survey.survey_design(name))  # measured: stored
    restarts = int(re.search(r"; (\d+) restarts", stored["ik"]["solver"]).group(1))
    out = tmp_path / "starts.yaml"
    argv = ["--regenerate-starts", "--robot", robot, "--out", str(out), "--restarts", str(restarts), "--workers", "1"]
    assert survey_main.main(argv) == 0
    assert asked == [(s, restarts, survey_starts.SEED) for s in range(survey.N_STARTS)]
    if robot not in STALE_CONSTRAINTS:
        date = re.compile(r"^generated: .*$", re.MULTILINE)
        assert date.sub("generated: -", out.read_text()) == date.sub("generated: -", stored_path.read_text())
        return
    written, kept = (yaml.safe_load(path.read_text()) for path in (out, stored_path))
    mine, theirs = written["ik"].pop("constraints"), kept["ik"].pop("constraints")
    assert {k for k in mine.keys() | theirs.keys() if mine.get(k) != theirs.get(k)} == STALE_CONSTRAINTS[robot]
    del written["generated"], kept["generated"]
    assert written == kept


# ---------------------------------------------------------------------------- the runner and the report


def test_simulate_case_reports_a_start_in_collision(monkeypatch):
    rec = survey.case_record("s2-t17-o13")
    scene = survey.case(rec)
    tool, _ = scene.load_robot().tool_pose(np.array(scene.start))
    blocked = scene.with_changes(obstacles=(survey.obstacle(tool),))
    monkeypatch.setattr(survey.design, "case", lambda key: blocked)
    r = survey.simulate_case(rec)
    assert r["outcome"] == "collision" and r["start_in_collision"] is True
    assert r["time_s"] == 0.0 and r["reached"] is False and r["collision_link"]
    assert r["id"] == rec.id


def test_a_percentage_below_one_never_reads_100():
    assert survey.percent(4435 / 4536) == "97.8"
    assert survey.percent(4534 / 4536) == "99.96" and survey.percent(4535 / 4536) == "99.98"
    assert survey.percent(1.0) == "100.0" and survey.percent(0.0) == "0.0"


def test_summary_counts_and_headline():
    ids = ["s0-t0-o0", "s0-t0-o13", "s1-t5-o26", "s5-t27-o13"]
    outcomes = ["reached", "collision", "reached", "timeout"]
    results = [{"id": i, "index": survey.case_record(i).index, "outcome": o, "time_s": 1.0, "reached": o == "reached",
                "clamp_events": 0, "min_clearance_m": 0.1, "collision_link": "hand_link" if o == "collision" else "",
                "start_in_collision": o == "collision"} for i, o in zip(ids, outcomes)]
    summary = survey.summarize(results, elapsed_s=1.5, workers=2)
    assert summary["cases"] == 4 and summary["reached"] == 2 and summary["success_rate"] == 0.5
    assert summary["outcomes"]["collision"] == 1 and summary["outcomes"]["timeout"] == 1
    assert summary["failures"] == {"collision": 1, "timeout": 1}
    assert summary["start_in_collision"] == 1
    assert summary["by_obstacle"]["o13"]["cases"] == 2 and summary["by_obstacle"]["o13"]["reached"] == 0
    assert summary["by_start"]["s0"]["success_rate"] == 0.5
    assert summary["by_target"]["t27"]["reached"] == 0
    assert summary["collision_links"] == {"hand_link": 1}
    assert survey.headline(summary) == "2/4 reached with all constraints met (50.0%)"
    assert [row[0] for row in summary["case_results"]] == ids
    json.dumps(summary, allow_nan=False)


def test_the_runner_on_a_thread_pool_matches_in_process_runs():
    picked = survey.select(sample=4, seed=11)
    with ThreadPoolExecutor(max_workers=2) as pool:
        got = survey.run_survey(picked, pool, chunk_size=3)
    assert [r["id"] for r in got] == [c.id for c in picked]
    direct = [survey.simulate_case(c) for c in picked]
    for a, b in zip(got, direct):
        assert a["outcome"] == b["outcome"] in KNOWN
        assert a["time_s"] == b["time_s"]
        assert a["clamp_events"] == b["clamp_events"]


def test_cli_survey_on_a_sample_of_50_writes_json_and_png(tmp_path, capsys):
    out = tmp_path / "run"
    assert cli.main(["survey", "--sample", "50", "--seed", "3", "--workers", "2", "--out", str(out),
                     "--no-progress"]) == 0
    text = capsys.readouterr().out
    m = re.search(r"^(\d+)/50 reached with all constraints met \((\d+\.\d)%\)$", text, re.M)
    assert m, text
    summary = json.loads((out / "survey.json").read_text())
    assert summary["cases"] == 50 and summary["reached"] == int(m.group(1))
    assert sum(summary["outcomes"].values()) == 50
    assert set(k for k, v in summary["outcomes"].items() if v) <= KNOWN
    rows = summary["case_results"]
    assert [r[0] for r in rows] == [c.id for c in survey.select(sample=50, seed=3)]
    for row in rows:
        assert row[1] in KNOWN and 0.0 <= row[2] <= 60.0
    assert summary["selection"] == {"kind": "sample", "n": 50, "seed": 3}
    for key in ("machine", "date", "git", "elapsed_s", "setup"):
        assert summary[key]
    assert summary["setup"]["gains"] == forcelets.Gains().flat()
    for name in summary["failures"]:
        assert name in text
    png = (out / "survey.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 50_000


@pytest.mark.parametrize("processes", [False, True], ids=["threads", "processes"])
def test_the_dask_path_gives_the_same_results(processes):
    distributed = pytest.importorskip("distributed")
    picked = survey.select(sample=6, seed=5)
    local = [survey.simulate_case(c) for c in picked]
    with distributed.LocalCluster(n_workers=1, processes=processes, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            got = survey.run_survey(picked, client.get_executor(), chunk_size=4)
    assert [r["id"] for r in got] == [c.id for c in picked]
    assert [r["outcome"] for r in got] == [r["outcome"] for r in local]
    assert [r["time_s"] for r in got] == [r["time_s"] for r in local]
    assert all(r["outcome"] in KNOWN for r in got)


# ---------------------------------------------------------------------------- the stored results (README.md)

RESULTS = Path(__file__).resolve().parent.parent / "docs" / "results" / "survey.json"


@pytest.fixture(scope="module")
def stored():
    return survey.read_results(RESULTS)


def test_the_stored_survey_is_whole_and_its_counts_are_its_cases(stored):
    """docs/results/survey.json (make results): every case once, in index order, and every count
    README.md quotes is what its per-case list gives."""
    rows = stored["case_results"]
    fields = stored["case_fields"]
    assert [r[fields.index("id")] for r in rows] == [c.id for c in survey.cases()]
    assert stored["cases"] == len(rows) == survey.N_CASES
    counts = survey.outcome_counts(stored)
    assert counts == {k: v for k, v in stored["outcomes"].items() if v}
    assert stored["reached"] == counts.get("reached", 0)
    assert stored["success_rate"] == pytest.approx(stored["reached"] / stored["cases"], abs=1e-15)
    outcome = fields.index("outcome")
    for s, rate in enumerate(stored["by_start"].values()):
        mine = [r for r in rows if survey.case_record(r[0]).start == s]
        assert rate["cases"] == len(mine) and rate["reached"] == sum(r[outcome] == "reached" for r in mine)
    assert stored["git"]["commit"] and stored["date"]
    assert set(counts) <= KNOWN | {survey.ERROR}


def test_a_sample_of_the_stored_cases_gives_the_same_outcome_now(stored):
    """Re-simulate a deterministic sample of the stored cases, every failure class among them: the
    engine gives the same outcome and time (the integration is deterministic: the same code on the
    same kind of CPU gives bit-identical trajectories)."""
    fields = stored["case_fields"]
    rows = {r[0]: dict(zip(fields, r)) for r in stored["case_results"]}
    rng = np.random.default_rng(2011)
    by_outcome: dict[str, list[str]] = {}
    for cid, row in rows.items():
        by_outcome.setdefault(row["outcome"], []).append(cid)
    picked = [cid for outcome, ids in sorted(by_outcome.items())
              for cid in rng.choice(ids, size=min(len(ids), 10 if outcome == "reached" else 3), replace=False)]
    assert len({rows[c]["outcome"] for c in picked}) == len(by_outcome) >= 2  # failures among them
    for cid in picked:
        now = survey.simulate_case(cid)
        assert (now["outcome"], now["time_s"], now["clamp_events"]) == \
            (rows[cid]["outcome"], rows[cid]["time_s"], rows[cid]["clamp_events"]), cid
