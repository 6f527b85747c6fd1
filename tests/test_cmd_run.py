"""``workbench run``: the verdict line, --json, trajectory files, exit codes, the malformed corpus."""

from __future__ import annotations

import importlib.util
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import forcelets
import scenes
from workbench import cli
from workbench.cmd_run import describe, verdict_dict

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = str(scenes.bundled_path("default"))


def _corpus_module():
    spec = importlib.util.spec_from_file_location("malformed_corpus", Path(__file__).parent / "malformed" / "corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


corpus = _corpus_module()


def malformed_cases(tmp_dir: Path) -> list[tuple[Path, str]]:
    """The malformed-scene corpus: (file, fragment of its error message); see tests/malformed/corpus.py."""
    return corpus.cases(tmp_dir)


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = cli.main(["run", *argv])
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------------------- the default scene


def test_run_prints_the_verdict_line(capsys):
    code, out, err = run(capsys, DEFAULT)
    assert code == 0, err
    line, rates = out.strip().split("\n")  # the verdict, then its rate figures (forcelets/rates.py)
    assert re.fullmatch(r"reached in \d+\.\d s \(min clearance -?\d+\.\d{3} m, min joint margin \d+\.\d\d rad, "
                        r"\d+ clamp events?\)", line), line
    assert re.fullmatch(r"rate figures \(25 ms steps, jerk at 1 kHz; (not judged|within the limits|over the limits)\): \w+ \d+\.\d\d × its limit, "
                        r"joint \d at \d+\.\d{3} s( · \w+ \d+\.\d\d × \(joint \d, \d+\.\d{3} s\)){2} · chatter \d+ steps?",
                        rates), rates
    assert err == ""


def test_run_json(capsys):
    code, out, _ = run(capsys, DEFAULT, "--json")
    assert code == 0
    assert out.count("\n") == 1
    result = json.loads(out)
    expected = scenes.simulate(scenes.load(DEFAULT)).verdict
    for key in ("outcome", "reached", "time_s", "min_clearance_m", "min_joint_margin_rad", "final_distance_m",
                "final_gamma_rad", "clamp_events"):
        assert key in result
    assert result["outcome"] == "reached" and result["reached"] is True
    assert result["time_s"] == expected.time_s and result["clamp_events"] == expected.clamp_events
    assert result["min_clearance_m"] == expected.min_clearance_m
    assert result["scene"] == "default" and result["robot"] == "cora"


def test_a_bundled_name_works_as_scene(capsys):
    code, out, _ = run(capsys, "default", "--json")
    assert code == 0 and json.loads(out)["scene"] == "default"


def test_json_has_no_infinities(capsys, tmp_path):
    """Without obstacles the clearance is infinite: it must come out as null, not Infinity."""
    scene = scenes.load(DEFAULT).with_changes(obstacles=(), duration_s=0.5)
    path = tmp_path / "free.yaml"
    scenes.save(scene, path)
    code, out, _ = run(capsys, str(path), "--json")
    assert code == 1  # 0.5 s is too short: timeout
    result = json.loads(out, parse_constant=lambda c: pytest.fail(f"{c} in the JSON"))
    assert result["outcome"] == "timeout" and result["min_clearance_m"] is None


def test_not_reached_exits_1_and_says_why(capsys, tmp_path):
    path = tmp_path / "short.yaml"
    scenes.save(scenes.load(DEFAULT).with_changes(duration_s=1.0), path)
    code, out, err = run(capsys, str(path))
    assert code == 1 and err == ""
    first, rates, why = out.strip().split("\n")
    assert rates.startswith("rate figures (")
    assert first.startswith("timeout at 1.0 s (final distance ")
    # the second line is the explanation the JSON carries, in words
    code, out_json, _ = run(capsys, str(path), "--json")
    assert why == f"why: {json.loads(out_json)['explanation']['text']}" and len(why) > len("why: ")


def test_trajectory_csv(capsys, tmp_path):
    path = tmp_path / "traj.csv"
    code, out, _ = run(capsys, DEFAULT, "--trajectory", str(path))
    assert code == 0
    traj = scenes.simulate(scenes.load(DEFAULT))
    columns = traj.columns()
    lines = path.read_text().splitlines()
    assert lines[0].split(",") == list(columns)
    assert lines[0].startswith("t,q1,q2,q3,q4,q5,q6,q7,q8,")
    assert len(lines) == len(traj) + 1
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape == (len(traj), len(columns))
    for k, name in enumerate(columns):
        assert np.array_equal(table[:, k], columns[name]), name  # exact (%.17g)
    assert np.array_equal(table[0, 1:9], scenes.load(DEFAULT).start)


def test_trajectory_npz(capsys, tmp_path):
    path = tmp_path / "traj.npz"
    code, _, _ = run(capsys, DEFAULT, "--json", "--trajectory", str(path))
    assert code == 0
    columns = scenes.simulate(scenes.load(DEFAULT)).columns()
    with np.load(path) as data:
        assert list(data.files) == list(columns)
        for name, values in columns.items():
            assert np.array_equal(data[name], values), name
    assert [p.name for p in tmp_path.iterdir()] == ["traj.npz"]  # no temporary left


def test_trajectory_needs_a_known_suffix(capsys, tmp_path):
    code, out, err = run(capsys, DEFAULT, "--trajectory", str(tmp_path / "traj.txt"))
    assert code == 2 and out == ""
    assert err.startswith("error: --trajectory: the file must end in .csv or .npz")


def test_trajectory_folder_missing_is_a_clean_error(capsys, tmp_path):
    code, _, err = run(capsys, DEFAULT, "--trajectory", str(tmp_path / "no" / "such" / "traj.csv"))
    assert code == 2 and err.startswith("error: --trajectory: cannot write") and "Traceback" not in err


def test_help_documents_the_exit_codes(capsys):
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    out = capsys.readouterr().out
    assert "exit status" in out and "0  the movement reached" in out and "2  bad input" in out


# ---------------------------------------------------------------------------- the verdict line


def test_describe_each_outcome():
    collision = forcelets.Verdict("collision", False, 4.2, 0, collision_link="hand_link", min_clearance_m=-0.001)
    assert describe(collision) == "collision at 4.2 s (hand_link)"
    reached = forcelets.Verdict("reached", True, 12.34, 1, min_clearance_m=0.021, min_joint_margin_rad=0.31)
    assert describe(reached) == "reached in 12.3 s (min clearance 0.021 m, min joint margin 0.31 rad, 1 clamp event)"
    free = forcelets.Verdict("stuck", False, 7.0, 2, min_joint_margin_rad=0.5, final_distance_m=0.05,
                             final_gamma_rad=0.2)
    assert describe(free) == ("stuck at 7.0 s (final distance 0.050 m, gamma 0.200 rad, no obstacles, "
                              "min joint margin 0.50 rad, 2 clamp events)")


def test_verdict_dict_maps_inf_and_nan_to_null():
    v = forcelets.Verdict("timeout", False, 60.0, 0)
    d = verdict_dict(v)
    assert d["min_clearance_m"] is None and d["min_joint_margin_rad"] is None and d["final_distance_m"] is None
    json.dumps(d, allow_nan=False)
    assert math.isinf(v.as_dict()["min_clearance_m"])  # the verdict itself is unchanged


# ---------------------------------------------------------------------------- bad scenes


def test_the_corpus_is_complete():
    cases = corpus.committed_cases()
    assert len(cases) >= 20
    listed = {path.name for path, _ in cases}
    on_disk = {p.name for p in (Path(__file__).parent / "malformed").iterdir()
               if p.suffix in (".yaml", ".yml", ".json") and p.name != "EXPECTED.yaml"}
    assert listed == on_disk, "every file in tests/malformed/ needs its expected message in EXPECTED.yaml"
    for path, fragment in cases:
        assert path.is_file() and fragment


@pytest.mark.parametrize("name", sorted(p.name for p, _ in corpus.committed_cases()) + [corpus.OVERSIZED_NAME])
def test_malformed_scene_exits_2_with_its_message(name, capsys, tmp_path):
    cases = dict((p.name, (p, f)) for p, f in malformed_cases(tmp_path))
    path, fragment = cases[name]
    code, out, err = run(capsys, str(path))
    assert code == 2
    assert out == ""
    assert err.startswith(f"error: {path}: ")
    assert fragment in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    with pytest.raises(scenes.SceneError) as info:  # the same message from the Python API
        scenes.load(path)
    assert fragment in str(info.value)


def test_the_oversized_file_is_big_and_otherwise_valid(tmp_path):
    path = corpus.write_oversized(tmp_path)
    assert path.stat().st_size > scenes.MAX_FILE_BYTES
    text = path.read_text()
    assert scenes.from_dict(__import__("yaml").safe_load(text)).robot == "cora"  # only its size is wrong


def test_missing_scene_file(capsys, tmp_path):
    code, out, err = run(capsys, str(tmp_path / "nope.yaml"))
    assert code == 2 and out == ""
    assert err == f"error: {tmp_path / 'nope.yaml'}: no such scene file\n"


def test_bad_scenes_exit_2_from_the_real_command(tmp_path):
    """The installed entry point, in a fresh process: no traceback on stderr."""
    bad = Path(__file__).parent / "malformed" / "negative_radius.yaml"
    for scene, fragment in ((bad, "obstacles[1].radius: must be a positive number, got -0.1"),
                            (tmp_path / "missing.yaml", "no such scene file")):
        proc = subprocess.run([sys.executable, "-m", "workbench.cli", "run", str(scene)], cwd=ROOT,
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2, proc.stderr
        assert proc.stdout == ""
        assert proc.stderr.startswith("error: ") and fragment in proc.stderr
        assert "Traceback" not in proc.stderr
