"""The paper's showcase experiments (Figs. 4-6) hold with the current dynamics, and the command writes them.

These tests judge the engine, not just the code around it: a change of the dynamics or of the
default gains that loses one of the paper's effects fails here, which is the point.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import robots
import scenes
from scenes import showcases
from scenes.showcases import coupling, damping, intermediate_goals, joint_limits
from workbench import cli


@pytest.fixture(scope="module")
def results() -> dict:
    return {}


def _run(results: dict, name: str) -> showcases.Result:
    if name not in results:
        results[name] = showcases.run(name)
    return results[name]


def _failed(result: showcases.Result) -> list:
    return [(c.name, c.measured) for c in result.claims if not c.holds]


def test_bundled_scenes_are_valid_starts():
    for name in showcases.names():
        scene = showcases.base_scene(name)
        assert scene.name == f"showcase-{name}"
        robot = scene.load_robot()
        q = np.array(scene.start)
        assert np.all(q > robot.lower_rad) and np.all(q < robot.upper_rad)
        assert robots.CollisionReferee(robot, list(scene.obstacles)).check(q).clearance_m > 0.03
        assert f"showcase-{name}" in scenes.bundled_names()


def test_damping_fig4(results):
    """State-dependent damping completes; permanent damping completes markedly later (paper: ~3x)."""
    r = _run(results, "damping")
    m = r.measured
    assert m["state_outcome"] == "reached"
    assert m["permanent_outcome"] == "reached"
    assert m["ratio"] >= damping.DAMPING_MIN_RATIO, r.summary()
    assert r.ok, _failed(r)


def test_coupling_fig5(results):
    """Coupling shortens the movement (paper: >20 %), and w_gamma drops while the arm evades."""
    r = _run(results, "coupling")
    m = r.measured
    assert m["coupled_outcome"] == "reached" and m["uncoupled_outcome"] == "reached"
    assert m["saving"] >= coupling.COUPLING_MIN_SAVING, r.summary()
    assert m["w_gamma_w_before"] >= coupling.W_HIGH
    assert m["w_gamma_w_min_evading"] <= coupling.W_LOW
    assert m["w_gamma_gamma_at_dip_rad"] > coupling.GAMMA_LEFT_RAD
    assert m["w_gamma_dip_s"] > m["w_gamma_obstacle_met_s"]
    assert r.ok, _failed(r)


def test_joint_limits_fig6(results):
    """clip: reached with a sharp drop at the limit; simple: cycles, fails; combined: reached, smooth,
    never at the limit."""
    r = _run(results, "joint-limits")
    m = r.measured
    assert m["joint"] == "elbow"
    # clip
    assert m["clip_outcome"] in ("reached", "over_limits")  # over_limits: the clamp's stop, past the acceleration limit
    assert m["clip_min_margin_rad"] == 0.0 and m["clip_clamp_events"] > 0
    assert abs(abs(m["clip_final_angle_rad"]) - np.pi / 2) < 1e-9
    assert m["clip_drop_rad_s"] >= joint_limits.SHARP_DROP_RAD_S
    # simple
    assert m["simple_outcome"] in ("cycle", "timeout")
    assert m["simple_excursions"] >= joint_limits.CYCLE_MIN_EXCURSIONS
    assert m["simple_min_margin_rad"] > 0.0  # it is the forcelet that pushes back, not the clamp
    # combined
    assert m["combined_outcome"] == "reached" and m["combined_clamp_events"] == 0
    assert m["combined_min_margin_rad"] > 0.0
    assert m["combined_largest_step_near_limit_rad_s"] <= joint_limits.SMOOTH_FRACTION * m["clip_drop_rad_s"]
    assert r.ok, _failed(r)


def test_intermediate_goals_one_fixed_goal_frees_the_trapped_arm(results):
    """The paper's dynamics alone are trapped; through the scene's one goal (its own, not the planner's)
    the target is reached cleanly, the tool passing the goal within the switch radius."""
    r = _run(results, "intermediate-goals")
    m = r.measured
    assert m["direct_outcome"] in intermediate_goals.TRAPPED
    assert r.runs["direct"].goals.shape[0] == 0 and r.runs["direct"].plan is None
    goal = r.runs["goal"]
    assert goal.plan.source == "scene" and goal.plan.rollouts == 1
    assert np.array_equal(goal.goals, np.array(showcases.base_scene("intermediate-goals").intermediate_goals))
    assert m["goal_outcome"] == "reached" and m["goals"] == 1
    assert m["goal_clamp_events"] == 0 and m["goal_min_joint_margin_rad"] > 0.0
    assert m["goal_min_clearance_m"] > 0.0
    assert m["goal_pass_m"] <= intermediate_goals.SWITCH_RADIUS_M
    assert 0.0 < m["goal_switch_s"] < m["goal_time_s"]
    # the planner's variant is the scene without its goal: the planner searches for itself
    assert r.runs["planner"].plan.source in ("planner", "none")
    assert r.ok, _failed(r)


def test_command_runs_the_intermediate_goals_showcase(tmp_path, capsys):
    assert cli.main(["showcase", "intermediate-goals", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("intermediate-goals: direct ") and "FAIL" not in printed
    data = json.loads((tmp_path / "intermediate-goals.json").read_text())
    assert data["all_claims_hold"] is True and set(data["variants"]) == {"direct", "goal", "planner"}
    assert data["variants"]["goal"]["switches"]["intermediate_goals"] is True
    assert "intermediate_goals" not in data["variants"]["direct"]["switches"]
    assert (tmp_path / "intermediate-goals.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_command_writes_png_and_json(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["showcase", "damping", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("damping: state ") and "permanent" in printed and "x)" in printed.splitlines()[0]
    png = (out / "damping.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    data = json.loads((out / "damping.json").read_text())
    assert data["showcase"] == "damping" and data["paper_figure"] == "Fig. 4"
    assert data["all_claims_hold"] is True
    assert set(data["variants"]) == {"state", "permanent"}
    assert data["variants"]["permanent"]["switches"]["damping"] == "permanent"
    assert data["variants"]["state"]["verdict"]["outcome"] == "reached"
    assert data["measured"]["ratio"] >= damping.DAMPING_MIN_RATIO
    assert {c["name"] for c in data["claims"]} >= {"state_reaches", "permanent_markedly_later"}
    assert all(c["holds"] for c in data["claims"])


def test_command_list_and_bad_input(tmp_path, capsys):
    assert cli.main(["showcase", "--list"]) == 0
    listed = capsys.readouterr().out
    for name in showcases.names():
        assert name in listed
    assert "intermediate-goals" in showcases.names()
    with pytest.raises(SystemExit) as exc:
        cli.main(["showcase", "--help"])
    assert exc.value.code == 0  # argparse may wrap the help at a hyphen
    assert "intermediate-goals" in re.sub(r"-\n\s*", "-", capsys.readouterr().out)
    assert cli.main(["showcase", "--out", str(tmp_path)]) == 2
    assert "error:" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: cora\n")
    assert cli.main(["showcase", "damping", "--scene", str(bad), "--out", str(tmp_path)]) == 2
    assert "error:" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        cli.main(["showcase", "no-such-showcase"])
    assert exc.value.code == 2


def test_command_exits_1_when_a_claim_fails(tmp_path, capsys):
    """Without the cylinder there is no conflict to resolve: permanent damping is not markedly slower."""
    free = showcases.base_scene("damping").with_changes(obstacles=[])
    path = scenes.save(free, tmp_path / "free.yaml")
    assert cli.main(["showcase", "damping", "--scene", str(path), "--out", str(tmp_path)]) == 1
    printed = capsys.readouterr().out
    assert "FAIL" in printed
    data = json.loads((tmp_path / "damping.json").read_text())
    assert data["all_claims_hold"] is False


@pytest.mark.parametrize("name", showcases.names())
def test_claims_survive_moving_the_obstacle(name):
    """Not at a knife edge: every claim still holds with the obstacle moved by ±3 and ±6 mm along x, y, z."""
    failed = [(shift, r.summary(), _failed(r)) for shift, r in showcases.robustness(name) if not r.ok]
    assert not failed


@pytest.mark.slow
def test_design_search_reproduces_the_stored_scenes():
    """scenes/_showcase_design.py draws the stored scenes from their seeds: the same target, object
    and switches, and a start as good as the stored one. The start is the best of eight local searches
    (L-BFGS-B, scipy's BLAS), and these tool points have two postures of equal cost (to 1e-6) that
    another CPU's rounding picks between (docs/CI.md § outcomes-across-machines): the drawn
    start puts the tool where the stored one does, at the same cost."""
    import numpy as np

    from scenes import _showcase_design as design
    from scenes.posture_search import posture_cost
    from scenes.scene import obstacle_to_dict

    robot = design._robot()
    for name, seed in (("damping", 2041), ("coupling", 675), ("joint-limits", 1141), ("intermediate-goals", 545)):
        drawn, stored = design.candidate(name, seed), showcases.base_scene(name)
        rng = np.random.default_rng(seed)
        tool_m = np.array([float(v) for v in design.KEYS[rng.integers(len(design.KEYS))].split(",")])
        q_drawn, q_stored = np.array(drawn.start), np.array(stored.start)
        assert np.abs(robot.tool_pose(q_drawn)[0] - robot.tool_pose(q_stored)[0]).max() < 1e-4, name
        assert posture_cost(q_drawn, robot, tool_m) == pytest.approx(posture_cost(q_stored, robot, tool_m), abs=1e-5)
        assert drawn.target_position == stored.target_position, name
        assert drawn.target_axis == stored.target_axis, name
        assert [obstacle_to_dict(o) for o in drawn.obstacles] == [obstacle_to_dict(o) for o in stored.obstacles]
        assert drawn.switches == stored.switches, name
        assert drawn.intermediate_goals == stored.intermediate_goals, name


FIGURES_IN_A_FRESH_PROCESS = """
import sys
import matplotlib
matplotlib.use("svg")  # a user's choice (a notebook's inline backend, say): the figures must leave it alone
from scenes import showcases, survey

rows = [{"id": i, "outcome": o, "time_s": 1.0, "reached": o == "reached", "clamp_events": 0, "min_clearance_m": 0.1,
         "collision_link": "hand_link" if o == "collision" else "", "start_in_collision": False}
        for i, o in (("s0-t0-o0", "reached"), ("s1-t5-o26", "collision"), ("s5-t27-o13", "timeout"))]
survey.write_figure(survey.summarize(rows), sys.argv[1] + "/survey.png")
showcases.write_figure(showcases.run("damping"), sys.argv[1] + "/damping.png")
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules)
"""


def test_writing_the_figures_leaves_matplotlibs_backend_alone(tmp_path):
    """The survey's and a showcase's figure are drawn on Figure objects: the backend a user chose stays,
    and pyplot (with its global state) is never imported."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", FIGURES_IN_A_FRESH_PROCESS, str(tmp_path)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["svg", "False"]
    for name in ("survey.png", "damping.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


STORED = Path(__file__).resolve().parent.parent / "docs" / "results" / "showcases.json"


@pytest.mark.parametrize("name", showcases.names())
def test_the_stored_figures_are_what_the_engine_gives_now(results, name):
    """docs/results/showcases.json (make results), which README.md's table quotes, agrees with a run
    now at the precision the README shows, and in its summary line and verdict on the claims."""
    stored = json.loads(STORED.read_text())["showcases"][name]
    fresh = _run(results, name)
    sc = showcases.get(name)
    assert sc.measured_text(stored["measured"]) == sc.measured_text(fresh.to_dict()["measured"])
    assert stored["summary"] == fresh.summary()
    assert stored["all_claims_hold"] is fresh.ok
    assert stored["claims"] == {c.name: c.holds for c in fresh.claims}
