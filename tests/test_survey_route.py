"""The survey with the global route (docs/results/survey_global_route.json, ``workbench survey --global-route``;
issue 29's bar: no lower than with intermediate goals, docs/results/survey.json): the file is whole, it is not
below the survey with goals, and a few of its cases give their stored outcome now (the project's rule for
results held on another CPU: docs/CI.md § outcomes-across-machines)."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

from scenes.survey.run import simulate_case

RESULTS = Path(__file__).resolve().parent.parent / "docs" / "results"


@pytest.fixture(scope="module")
def stored():
    record = json.loads((RESULTS / "survey_global_route.json").read_text())
    fields = record["case_fields"]
    return record, {row[0]: dict(zip(fields, row)) for row in record["case_results"]}


def test_the_stored_survey_with_the_route_is_whole_and_not_below_the_one_with_goals(stored):
    record, rows = stored
    assert len(rows) == record["cases"] == 4536 and record["setup"]["switches"]["global_route"] is True
    assert sum(r["outcome"] == "reached" for r in rows.values()) == record["reached"]
    assert Counter(r["outcome"] for r in rows.values() if r["outcome"] != "reached") == record["failures"]
    goals = json.loads((RESULTS / "survey.json").read_text())
    assert record["reached"] >= goals["reached"], (record["reached"], goals["reached"])
    assert not record["git"]["dirty"]


def test_its_failures_and_a_reached_case_give_their_stored_outcome_now(stored):
    _, rows = stored
    failed = [k for k, r in rows.items() if r["outcome"] != "reached"][:2]
    for key in [*failed, "s2-t17-o13"]:
        now = simulate_case(key, global_route=True)
        assert now["outcome"] == rows[key]["outcome"] and abs(now["time_s"] - rows[key]["time_s"]) <= 0.5, \
            (key, now["outcome"], now["time_s"], rows[key]["outcome"], rows[key]["time_s"])
