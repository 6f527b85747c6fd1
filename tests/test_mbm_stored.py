"""The stored MotionBenchMaker runs (docs/results/mbm_panda.json, mbm_panda_goals.json,
mbm_panda_route.json, and the open-loop baseline's mbm_panda_ompl.json, still and with the moving sphere
(``_moving``), and the route's with the sphere; README.md's tables) are whole, their figures are their per-problem lists', and the fixture problems among them
give their stored outcomes now (the project's rule for results held on another CPU: docs/CI.md
§ outcomes-across-machines)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest

from scenes.mbm import report
from scenes.mbm.problems import SCENARIOS
from scenes.mbm.run import simulate_problem

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = ROOT / "tests" / "fixtures" / "mbm" / "problems"
FIXTURE_IDS = ("bookshelf_small/0007", "bookshelf_thin/0001", "box/0001", "cage/0001", "table_pick/0031",
               "table_under_pick/0003")


RUNS = {"engine": (False, False, "attractor", None), "goals": (True, False, "attractor", None),
        "route": (True, True, "attractor", None), "route_moving": (True, True, "attractor", 0.1),
        "ompl": (False, False, "ompl", None), "ompl_moving": (False, False, "ompl", 0.1)}


@pytest.fixture(scope="module", params=list(RUNS), ids=list(RUNS))
def stored(request):
    goals, route, planner, speed = RUNS[request.param]
    path = ROOT / "docs" / "results" / report.results_name(goals, route, planner, speed is not None)
    if not path.exists() and request.param == "route_moving":
        pytest.skip(f"{path.name} is not stored yet (issue 29: the route's follower is being improved)")
    return (goals, route, planner, speed), report.read_results(path)


def test_a_stored_run_is_whole_and_its_figures_are_its_problems(stored):
    (goals, route, planner, speed), record = stored
    fields = record["case_fields"]
    ids = [row[fields.index("id")] for row in record["case_results"]]
    assert len(ids) == len(set(ids)) == record["problems"] == 700
    assert Counter(i.split("/")[0] for i in ids) == {s: 100 for s in SCENARIOS}
    assert record["switches"] == {"intermediate_goals": goals, **({"global_route": True} if route else {}),
                                  **({"planner": planner} if planner != "attractor" else {}),
                                  **({"moving_obstacle_m_s": speed} if speed is not None else {})}
    table = report.scenario_table(record)
    assert {s: table[s] for s in SCENARIOS} == record["by_scenario"]
    assert {k: table["all"][k] for k in ("cases", "reached", "excluded", "failures")} == \
        {k: record[k] for k in ("cases", "reached", "excluded", "failures")}
    assert record["source"]["sha256"] == record["source"]["expected_sha256"]
    assert record["git"]["commit"] and not record["git"]["dirty"] and record["elapsed_s"] > 0


def test_the_fixture_problems_give_their_stored_outcomes_now(stored):
    """Each failure class among the stored outcomes of the fixture problems: one of its problems gives
    it now, its time within 0.5 s (on the CPU a file was written on: every problem, to the step)."""
    (goals, route, planner, speed), record = stored
    fields = record["case_fields"]
    rows = {row[0]: dict(zip(fields, row)) for row in record["case_results"]}
    by_outcome: dict[str, list[str]] = {}
    for pid in FIXTURE_IDS if not goals or route else FIXTURE_IDS[3:5]:  # with goals a problem takes seconds
        by_outcome.setdefault(rows[pid]["outcome"], []).append(pid)
    for outcome, pids in by_outcome.items():
        now = [simulate_problem(pid, FIXTURES, goals, route, planner, speed) for pid in pids]
        assert any(n["outcome"] == outcome and abs(n["time_s"] - rows[n["id"]]["time_s"]) <= 0.5 for n in now), \
            (outcome, [(n["id"], n["outcome"], n["time_s"]) for n in now])
