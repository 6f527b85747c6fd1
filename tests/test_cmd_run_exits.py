"""``workbench run`` on a valid scene ends with a verdict, never a traceback: exit 0 (reached) or 1 (not),
on every bundled scene (the engine, with intermediate goals, and pink) and on fuzzed ones; 2 is for a
scene it refuses, with its message (tests/test_cmd_run.py's malformed corpus)."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from test_robustness_scenes import PROPERTY, random_scenes

import forcelets
import scenes
from forcelets.planning import pink
from workbench import cli

ROOT = Path(__file__).resolve().parent.parent
PINK_SCENES = ("default", "showcase-intermediate-goals", "default-panda")


def _run(*argv: str) -> tuple[int, dict, str]:
    """``workbench run ARGV --json`` in this process: (exit code, the printed verdict, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(["run", *argv, "--json"])
    return code, json.loads(out.getvalue()) if out.getvalue().strip() else {}, err.getvalue()


def _check(code: int, verdict: dict, err: str) -> None:
    assert "Traceback" not in err, err
    assert code in (0, 1), (code, err)
    assert verdict["outcome"] in forcelets.OUTCOMES
    assert (code == 0) == (verdict["outcome"] == "reached")


@pytest.mark.parametrize("name", scenes.bundled_names())
@pytest.mark.parametrize("goals", ["--intermediate-goals", "--no-intermediate-goals"])
def test_every_bundled_scene_ends_with_a_verdict(name, goals):
    code, out, err = _run(name, goals)
    _check(code, out, err)


@pytest.mark.skipif(not pink.available(), reason="the optional extra 'baselines' is not installed")
@pytest.mark.parametrize("name", PINK_SCENES)
def test_bundled_scenes_with_pink_end_with_a_verdict(name):
    code, out, err = _run(name, "--planner", "pink")
    _check(code, out, err)


@settings(max_examples=15, **PROPERTY)
@given(scene=random_scenes())
def test_fuzzed_scenes_end_with_a_verdict(scene, tmp_path_factory):
    path = tmp_path_factory.mktemp("fuzzed") / "scene.yaml"
    scenes.save(scene, path)
    code, out, err = _run(str(path), "--intermediate-goals")
    _check(code, out, err)


def test_the_real_command_prints_no_traceback(tmp_path):
    """The installed entry point on a bundled scene with boxes planned around (the Panda's goals on)."""
    exe = Path(sys.executable).parent / "workbench"
    result = subprocess.run([str(exe), "run", "default-panda"], capture_output=True, text=True, timeout=300)
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode in (0, 1), result.stderr
