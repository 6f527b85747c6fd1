"""README.md's measured figures are what the results files give (scripts/readme.py), and the one
example output it quotes is what the engine prints now.

The results files themselves are held to the engine by tests/test_survey.py (a re-simulated sample
of the stored cases) and tests/test_showcases.py (the stored figures at the README's precision).
"""

from __future__ import annotations

import copy
import importlib.util
import re
from pathlib import Path

import pytest

from workbench import cli

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def readme_script():
    spec = importlib.util.spec_from_file_location("readme_script", ROOT / "scripts" / "readme.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_readme_is_what_the_results_files_give(readme_script):
    text = (ROOT / "README.md").read_text()
    assert readme_script.render(text) == text, "README.md is stale: run `make readme` (python -m scripts.readme)"


def test_every_block_is_filled_from_its_file(readme_script):
    """A changed results file changes the README: the blocks are not dead text."""
    text = (ROOT / "README.md").read_text()
    inputs = readme_script.load_inputs()
    changed = copy.deepcopy(inputs)
    changed["survey"]["reached"] -= 1
    changed["benchmarks"]["figures"]["step_us"] += 1.0
    changed["showcases"]["showcases"]["damping"]["measured"]["ratio"] += 1.0
    changed["survey-starts"]["starts"][0]["min_joint_margin_rad"] += 0.1
    changed["dask-scaling"]["runs"][-1]["wall_s"] += 1.0
    changed["baseline"]["stats"]["attractor"]["reached"] -= 1
    worst = min(changed["sweep"]["points"], key=lambda p: p["reached"])
    worst["reached"] -= 1
    measured = [rec for rec in changed["survey-robots"].values() if rec is not None]
    if measured:
        measured[0]["reached"] -= 1
    mbm = [rec for rec in changed["mbm"].values() if rec is not None]
    if mbm:
        row = mbm[0]["case_results"][0]
        row[1] = "stuck" if row[1] != "stuck" else "timeout"
    before = {m.group("name"): m.group("body") for m in readme_script.BLOCK.finditer(text)}
    after = {m.group("name"): m.group("body") for m in readme_script.BLOCK.finditer(readme_script.render(text, changed))}
    assert set(before) == set(after) == set(readme_script.RENDER)
    for name in readme_script.RENDER:
        if name == "survey-robots" and not measured:
            continue  # no docs/results/survey_NAME.json yet: the block says "not measured"
        if name == "mbm" and not mbm:
            continue  # no docs/results/mbm_panda*.json yet: the block says "not measured"
        assert before[name] != after[name], name


def test_a_missing_block_or_results_file_is_an_error(readme_script):
    text = (ROOT / "README.md").read_text()
    with pytest.raises(SystemExit, match="no generated block for survey"):
        readme_script.render(re.sub(r"<!-- BEGIN generated:survey .*?<!-- END generated:survey -->", "", text,
                                    flags=re.S))
    with pytest.raises(SystemExit, match="needs its results file"):
        readme_script.render(text, {**readme_script.load_inputs(), "showcases": None})


def test_the_quoted_run_of_the_default_scene_is_what_it_prints(capsys):
    text = (ROOT / "README.md").read_text()
    quoted = re.search(r"^workbench run default +# (.*)$((?:\n +# .*$)*)", text, re.M)
    assert quoted, "README.md quotes `workbench run default` and its output"
    lines = [quoted.group(1), *re.findall(r"^ +# (.*)$", quoted.group(2), re.M)]  # its lines, one comment each
    assert cli.main(["run", "default"]) == 0
    assert capsys.readouterr().out.strip().splitlines() == [line.strip() for line in lines]
