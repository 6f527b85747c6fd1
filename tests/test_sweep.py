"""Gain sweeps (scenes/sweep.py, ``workbench sweep``): the grid, resumption after a kill, the files."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor

import pytest

from scenes import survey, sweep
from scenes.survey import run as survey_run
from workbench import cli

ARGS = ["sweep", "--gain", "alpha_obs=5:40:2", "--gain", "kappa_up=0.2:1.0:2", "--limit", "2",
        "--chunk-size", "1", "--no-progress"]


def test_gain_axes_parse_and_the_grid_runs_the_last_axis_fastest():
    a = sweep.parse_gain_axis("alpha_obs=10:40:4")
    assert a == sweep.GainAxis("alpha_obs", 10.0, 40.0, 4) and a.values() == [10.0, 20.0, 30.0, 40.0]
    points = sweep.grid([sweep.parse_gain_axis("alpha_obs=1:2:2"), sweep.parse_gain_axis("v_des=0.1:0.3:3")])
    assert len(points) == 6
    assert points[:4] == [{"alpha_obs": 1.0, "v_des": 0.1}, {"alpha_obs": 1.0, "v_des": 0.2},
                          {"alpha_obs": 1.0, "v_des": 0.3}, {"alpha_obs": 2.0, "v_des": 0.1}]
    for bad, message in (("alpha=1:2:3", "unknown gain 'alpha'"), ("alpha_obs:1:2", "NAME=LO:HI:N"),
                         ("alpha_obs=1:2", "LO:HI:N"), ("alpha_obs=1:x:3", "must be numbers"),
                         ("alpha_obs=1:2:0", "at least 1"), ("alpha_obs=1:2:1", "only when LO = HI")):
        with pytest.raises(ValueError, match=message):
            sweep.parse_gain_axis(bad)
    with pytest.raises(ValueError, match="once"):
        sweep.grid([a, a])


@pytest.fixture
def quick(monkeypatch):
    """Short movements on a thread pool: a sweep's bookkeeping, not its figures, is under test."""
    monkeypatch.setattr(survey_run, "ProcessPoolExecutor", lambda max_workers, mp_context: ThreadPoolExecutor(2))
    full = survey.design.case
    monkeypatch.setattr(survey.design, "case", lambda key, robot=None: full(key, robot).with_changes(duration_s=2.0))


def test_a_killed_sweep_resumes_to_the_uninterrupted_result(tmp_path, monkeypatch, capsys, quick):
    whole = tmp_path / "whole"
    assert cli.main([*ARGS, "--out", str(whole)]) == 0
    expected = json.loads((whole / "sweep.json").read_text())
    assert [p["gains"] for p in expected["points"]] == [
        {"alpha_obs": 5.0, "kappa_up": 0.2}, {"alpha_obs": 5.0, "kappa_up": 1.0},
        {"alpha_obs": 40.0, "kappa_up": 0.2}, {"alpha_obs": 40.0, "kappa_up": 1.0}]
    assert all(p["cases"] == 2 and p["reached"] + sum(p["failures"].values()) == 2 for p in expected["points"])
    assert expected["defaults"] == {"alpha_obs": survey.case(0).gains().flat()["alpha_obs"],
                                    "kappa_up": survey.case(0).gains().flat()["kappa_up"]}
    assert (whole / "sweep.png").read_bytes()[:4] == b"\x89PNG"
    assert expected["command"].startswith("workbench sweep --gain alpha_obs=") and expected["selection"]["n"] == 2

    # killed while the third point runs: two points are kept, no sweep.json yet
    resumed = tmp_path / "resumed"
    calls = []
    real = sweep.run_survey

    def dies_on_the_third(*a, **k):
        calls.append(k["gains"])
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*a, **k)

    monkeypatch.setattr(sweep, "run_survey", dies_on_the_third)
    assert cli.main([*ARGS, "--out", str(resumed)]) == 130
    assert len(list((resumed / "points").glob("*.json"))) == 2 and not (resumed / "sweep.json").exists()

    calls.clear()
    monkeypatch.setattr(sweep, "run_survey", lambda *a, **k: calls.append(k["gains"]) or real(*a, **k))
    assert cli.main([*ARGS, "--out", str(resumed)]) == 0
    assert calls == [{"alpha_obs": 40.0, "kappa_up": 0.2}, {"alpha_obs": 40.0, "kappa_up": 1.0}]  # only the rest
    assert json.loads((resumed / "sweep.json").read_text()) == expected
    assert "2 of 4 points kept" in capsys.readouterr().out

    # other cases are other points: nothing is reused
    calls.clear()
    assert cli.main([*ARGS[:5], "--limit", "1", "--chunk-size", "1", "--no-progress", "--out", str(resumed)]) == 0
    assert len(calls) == 4


def test_cli_sweep_refuses_bad_gains(capsys):
    assert cli.main(["sweep", "--gain", "nope=1:2:2", "--limit", "1", "--out", "unused"]) == 2
    assert "unknown gain 'nope'" in capsys.readouterr().err


def test_a_sweep_on_a_dask_cluster_gives_the_local_result(tmp_path, quick):
    distributed = pytest.importorskip("distributed")
    axes = [sweep.parse_gain_axis("alpha_obs=5:40:2")]
    picked = survey.select(limit=2)
    local = sweep.run_sweep(axes, picked, tmp_path / "local", workers=2, chunk_size=1)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=2,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = sweep.run_sweep(axes, picked, tmp_path / "dask", executor=client.get_executor(), chunk_size=1)
    assert remote == local
