"""The MotionBenchMaker benchmark's report (scenes/mbm/report.py) from a record built by hand, and
``workbench benchmark mbm`` end to end on the fixtures (two problems, threads for workers)."""

from __future__ import annotations

import json
import tarfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from scenes.mbm import fetch, report
from scenes.survey import run as survey_run
from workbench import cli

FIXTURES = Path(__file__).resolve().parent / "fixtures" / "mbm" / "problems"


def _problem(pid, outcome, time_s=0.0, sim_s=None, link="", **more):
    return {"id": pid, "outcome": outcome, "time_s": time_s, "sim_s": sim_s, "collision_link": link,
            "min_clearance_m": 0.01, "final_distance_m": 0.2, "clamp_events": 0, "steps": int(time_s / 0.025),
            "start_on_limit": [], "goal_on_limit": [], "goal_beyond_limit": [], "goal_in_contact": False, **more}


HAND_MADE = [
    _problem("box/0001", "reached", 10.0, 0.5),
    _problem("box/0002", "reached", 20.0, 1.5, goal_on_limit=[5]),
    _problem("box/0003", "collision", 4.0, 0.2, "panda_hand", start_on_limit=[2]),
    _problem("cage/0001", "excluded", reason="start in collision by our referee (panda_link6, clearance 0.0000 m)",
             start_on_limit=[2], goal_in_contact=True),
    _problem("cage/0002", "timeout", 60.0, 0.3, goal_beyond_limit=[4]),
    _problem("cage/0003", "error", error="RuntimeError: planted"),
]


@pytest.fixture(scope="module")
def record():
    return report.summarize(HAND_MADE, intermediate_goals=False, source={"given": "by hand"},
                            selection={"problems": 6}, elapsed_s=1.0, workers=1)


def test_the_figures_per_scenario_are_the_hand_made_cases(record):
    box, cage = record["by_scenario"]["box"], record["by_scenario"]["cage"]
    assert list(record["by_scenario"]) == ["box", "cage"]
    assert (box["problems"], box["excluded"], box["cases"], box["reached"]) == (3, 0, 3, 2)
    assert box["success_rate"] == pytest.approx(2 / 3)
    assert box["failures"] == {"collision": 1} and box["collision_links"] == {"panda_hand": 1}
    assert (box["median_time_s"], box["median_compute_s"]) == (15.0, 0.5)
    assert (cage["problems"], cage["excluded"], cage["cases"], cage["reached"], cage["success_rate"]) == (3, 1, 2, 0, 0)
    assert cage["failures"] == {"timeout": 1, "error": 1}
    assert (cage["median_time_s"], cage["median_compute_s"]) == (None, 0.3)
    # the whole: an excluded problem is in no denominator, an error is a failure
    assert (record["problems"], record["excluded"], record["cases"], record["reached"]) == (6, 1, 5, 2)
    assert record["failures"] == {"collision": 1, "timeout": 1, "error": 1}
    assert report.scenario_table(record)["all"]["median_compute_s"] == 0.4  # median of 0.5, 1.5, 0.2, 0.3
    assert report.headline(record) == "2/5 reached (40.0%); 1 collision, 1 timeout, 1 error; 1 excluded"


def test_what_our_panda_reads_differently_is_counted_and_named(record):
    d = record["differences"]
    assert (d["start_or_goal_on_limit"], d["start_on_limit"], d["goal_on_limit"]) == (3, 2, 1)
    assert d["goal_beyond_limit"] == ["cage/0002"] and d["goal_in_contact"] == ["cage/0001"]
    assert d["excluded"] == {"cage/0001": HAND_MADE[3]["reason"]}
    assert record["errors"] == [{"id": "cage/0003", "error": "RuntimeError: planted"}]


def test_the_written_record_reads_back_and_sums_up_alike(record, tmp_path):
    json_path = report.write_results(record, tmp_path / report.results_name(False))  # the figure: the command's test
    assert json_path.name == "mbm_panda.json"
    back = report.read_results(json_path)
    assert back == json.loads(json.dumps(record))
    assert report.scenario_table(back) == report.scenario_table(record)
    lines = json_path.read_text().splitlines()
    assert sum(line.startswith('  ["') for line in lines) == len(HAND_MADE)  # one problem a line


def test_the_readme_table_shows_each_scenario_of_each_run(record):
    text = report.readme_block({"engine": record, "goals": None})
    rows = {line.split(" | ")[0].lstrip("| "): line for line in text.splitlines() if line.startswith("| ")}
    assert "**2/3** (66.7 %) | 1 collision | 15.0 s, 0.50 s | not measured" in rows["box"]
    assert "**0/2** (0.0 %) | 1 timeout, 1 error | –, 0.30 s" in rows["cage"]
    assert "**2/5** (40.0 %)" in rows["all"] and "not measured" in rows["bookshelf_small"]
    assert "docs/results/mbm_panda.json" in text and "1 excluded" in text
    route = report.readme_block({"engine": None, "goals": None, "route": record})  # the third column group
    rows = {line.split(" | ")[0].lstrip("| "): line for line in route.splitlines() if line.startswith("| ")}
    assert "with the global route: reached" in route.splitlines()[0]
    assert rows["box"].count("not measured") == 2 and rows["box"].endswith("**2/3** (66.7 %) | 1 collision | 15.0 s, 0.50 s |")
    assert f"docs/results/{report.results_name(False, True)}" in route and "docs/results/mbm_panda.json" not in route


def test_the_global_route_has_its_own_results_name_and_switch(record):
    assert report.results_name(False) == "mbm_panda.json" and report.results_name(True) == "mbm_panda_goals.json"
    assert report.results_name(True, True) == report.results_name(False, True) == "mbm_panda_route.json"
    routed = report.summarize(HAND_MADE, intermediate_goals=False, source={"given": "by hand"},
                              selection={"problems": 6}, global_route=True)
    assert routed["switches"] == {"intermediate_goals": False, "global_route": True}
    assert "--global-route" in routed["regenerate"] and "mbm_panda_route.json" in routed["regenerate"]
    assert record["switches"] == {"intermediate_goals": False}  # off: as before


def test_the_open_loop_baseline_and_the_moving_sphere_have_their_own_results_names_and_switches():
    assert report.results_name(True, False, "ompl") == report.results_name(False, True, "ompl") == "mbm_panda_ompl.json"
    assert report.results_name(False, False, "ompl", moving=True) == "mbm_panda_ompl_moving.json"
    assert report.results_name(True, True, moving=True) == "mbm_panda_route_moving.json"
    rows = [_problem("box/0001", "reached", 2.0, 0.5, planning_ms=400.0, path_rad=3.0, max_jerk_rad_s3=900.0,
                     jerk_ratio=0.12),
            _problem("box/0002", "no_route", reason="no route within the validity-check budget")]
    ompl = report.summarize(rows, intermediate_goals=True, source={"given": "by hand"}, selection={"problems": 2},
                            planner="ompl", moving_obstacle_m_s=0.1)
    assert ompl["switches"] == {"intermediate_goals": False, "planner": "ompl", "moving_obstacle_m_s": 0.1}
    assert "--planner ompl --moving-obstacle 0.1" in ompl["regenerate"] and "mbm_panda_ompl_moving.json" in ompl["regenerate"]
    box = ompl["by_scenario"]["box"]
    assert box["failures"] == {"no_route": 1} and box["reached"] == 1
    assert (box["median_planning_ms"], box["median_path_rad"], box["median_jerk_ratio"]) == (400.0, 3.0, 0.12)


# ---------------------------------------------------------------------------- the command


@pytest.fixture
def threads(monkeypatch):
    """Workers as threads of this process (the spawned processes' start-up is not under test here)."""
    monkeypatch.setattr(survey_run, "ProcessPoolExecutor", lambda max_workers, mp_context: ThreadPoolExecutor(2))


def test_the_command_runs_two_fixture_problems_and_writes_its_report(threads, tmp_path, capsys):
    status = cli.main(["benchmark", "mbm", "--robot", "panda", "--problems", str(FIXTURES), "--limit", "2",
                       "--no-intermediate-goals", "--workers", "2", "--out", str(tmp_path), "--no-progress"])
    out = capsys.readouterr().out
    assert status == 0, out
    record = report.read_results(tmp_path / "mbm_panda.json")
    assert (tmp_path / "mbm_panda.png").stat().st_size > 10_000
    fields = record["case_fields"]
    rows = [dict(zip(fields, row)) for row in record["case_results"]]
    assert [r["id"] for r in rows] == ["bookshelf_small/0001", "bookshelf_small/0007"]
    assert all(r["outcome"] in ("reached", "collision", "timeout", "stuck", "cycle", "joint_limit", "diverged")
               for r in rows), rows  # a verdict, not an error
    assert all(r["steps"] > 0 and r["sim_s"] > 0 for r in rows)
    assert record["switches"] == {"intermediate_goals": False} and record["selection"]["limit"] == 2
    assert record["source"]["given"] == str(FIXTURES) and record["source"]["sha256"] is None
    assert report.headline(record) in out and "bookshelf_small" in out


def test_the_command_with_the_global_route_plans_and_follows_one(threads, tmp_path, capsys):
    status = cli.main(["benchmark", "mbm", "--robot", "panda", "--problems", str(FIXTURES), "--limit", "1",
                       "--global-route", "--workers", "1", "--out", str(tmp_path), "--no-progress"])
    out = capsys.readouterr().out
    assert status == 0, out
    assert "global route on" in out and not (tmp_path / "mbm_panda.json").exists()
    record = report.read_results(tmp_path / "mbm_panda_route.json")
    assert (tmp_path / "mbm_panda_route.png").stat().st_size > 10_000
    assert record["switches"]["global_route"] is True and "with the global route" in record["title"]
    (row,) = [dict(zip(record["case_fields"], r)) for r in record["case_results"]]
    assert row["id"] == "bookshelf_small/0001" and row["outcome"] != "error", row
    assert row["route"] == "found" and 0 < row["route_ms"] < 1000.0 * row["sim_s"], row  # planning within compute


def test_the_command_with_the_open_loop_baseline_and_the_sphere(threads, tmp_path, capsys):
    status = cli.main(["benchmark", "mbm", "--robot", "panda", "--problems", str(FIXTURES), "--scenario", "table_pick",
                       "--limit", "1", "--planner", "ompl", "--moving-obstacle", "0.1", "--workers", "1",
                       "--out", str(tmp_path), "--no-progress"])
    out = capsys.readouterr().out
    assert status == 0, out
    assert "open-loop baseline" in out and "0.1 m/s" in out
    record = report.read_results(tmp_path / "mbm_panda_ompl_moving.json")
    (row,) = [dict(zip(record["case_fields"], r)) for r in record["case_results"]]
    assert row["id"] == "table_pick/0001" and row["outcome"] not in ("error", "no_route"), row
    assert row["route"] == "found" and row["planning_ms"] >= row["route_ms"] > 0 and row["law_s"] > 0, row
    assert row["sphere_source"] == "route" and 0 < row["sphere_t_s"] < row["law_s"], row
    assert row["path_rad"] > 0 and row["max_jerk_rad_s3"] > 0 and row["jerk_ratio"] > 0, row


def test_the_requests_goal_configuration_seeds_the_route(monkeypatch):
    from scenes.mbm import run as mbm_run
    from scenes.mbm.problems import open_problems
    from scenes.mbm.treatment import goal_configuration

    seen = []

    def recorded(scene, **kwargs):
        seen.append((scene.switches.global_route, kwargs.get("goal_seeds_rad")))
        return survey_run.scene_result(scene, **kwargs)

    monkeypatch.setattr(mbm_run, "scene_result", recorded)
    pid = "table_pick/0001"
    problem = mbm_run.simulate_problem(pid, FIXTURES, False, global_route=True)
    assert problem["outcome"] != "error", problem
    (on, seeds), = seen
    q_goal = goal_configuration(open_problems(FIXTURES).read(pid)[1], tuple(f"panda_joint{j}" for j in range(1, 8)))
    assert on and len(seeds) == 1 and (seeds[0] == q_goal).all()


def test_an_archive_that_is_not_the_benchmarks_is_run_and_said_to_be_other(threads, tmp_path, capsys):
    archive = tmp_path / "problems.tar.bz2"
    with tarfile.open(archive, "w:bz2") as tar:
        tar.add(FIXTURES, arcname="problems")
    assert cli.main(["benchmark", "mbm", "--problems", str(archive), "--scenario", "cage", "--limit", "1",
                     "--no-intermediate-goals", "--out", str(tmp_path), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert f"not the benchmark's problems file (SHA-256 {fetch.sha256(archive)}, expected {fetch.PROBLEMS_SHA256})" in err
    record = report.read_results(tmp_path / "mbm_panda.json")
    assert record["source"]["sha256"] == fetch.sha256(archive) and record["case_results"][0][0] == "cage/0001"


@pytest.mark.parametrize("argv, says", [
    (["benchmark", "mbm", "--robot", "ur5"], "panda only, not 'ur5'"),
    (["benchmark", "bench"], "unknown benchmark 'bench'"),
    (["benchmark", "mbm", "--problems", "/nonexistent/problems.tar.bz2"], "no such file or directory"),
    (["benchmark", "mbm", "--problems", str(FIXTURES), "--scenario", "shelf"], "unknown scenario 'shelf'"),
    (["benchmark", "mbm", "--problems", str(FIXTURES), "--limit", "-1"], "--limit needs a number"),
    (["benchmark", "mbm", "--problems", str(FIXTURES), "--workers", "0"], "--workers needs a number"),
    (["benchmark", "mbm", "--problems", str(FIXTURES), "--moving-obstacle", "0"], "--moving-obstacle needs a positive"),
    (["benchmark", "mbm", "--problems", str(FIXTURES), "--planner", "ompl", "--global-route"], "takes no --global-route"),
])
def test_bad_input_is_one_line_and_exit_2(argv, says, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1 and "Traceback" not in err
