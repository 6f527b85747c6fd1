"""The suite runs on the versions it was tested with: uv.lock holds them, requirements.lock is the same pins
for pip, and the environment the suite runs in is the lock's (Makefile: ``make install``, ``make lock``)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import Marker
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parent.parent
EXTRAS = ("test", "baselines")  # the Makefile's EXTRAS


def _uv() -> str:
    for candidate in (Path(sys.executable).parent / "uv", shutil.which("uv")):
        if candidate and Path(candidate).exists():
            return str(candidate)
    pytest.skip("uv is not installed here (make install fell back to pip)")


def _requirements_pins() -> dict[str, str]:
    """name → version of every pin of requirements.lock whose marker holds here."""
    pins = {}
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9_.\-\[\]]+)==([^ ;\\]+)\s*(?:;\s*(.*?))?\s*\\?$", line)
        if not m:
            continue
        name, version, marker = m.groups()
        if marker and not Marker(marker).evaluate():
            continue
        pins[canonicalize_name(name.split("[")[0])] = version
    return pins


def test_the_lock_holds_what_pyproject_asks_for():
    """pyproject.toml changed without `make lock`: uv says so here rather than resolving anew in CI."""
    result = subprocess.run([_uv(), "lock", "--check", "--offline"], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, f"uv.lock is out of date with pyproject.toml (run `make lock`):\n{result.stderr}"


def test_requirements_lock_is_the_uv_lock_for_pip():
    cmd = [_uv(), "export", "--quiet", "--frozen", "--no-emit-project", *(f"--extra={e}" for e in EXTRAS)]
    exported = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    body = [line for line in exported.splitlines() if not line.startswith("#")]
    stored = [line for line in (ROOT / "requirements.lock").read_text().splitlines() if not line.startswith("#")]
    assert body == stored, "requirements.lock differs from uv.lock: run `make lock`"


def test_the_environment_is_the_locked_one():
    """Every package the lock pins for this machine is installed at its pinned version."""
    pins = _requirements_pins()
    lock = tomllib.loads((ROOT / "uv.lock").read_text())
    assert {canonicalize_name(p["name"]) for p in lock["package"]} >= set(pins), "requirements.lock pins more than uv.lock"
    wrong = {}
    for name, version in pins.items():
        try:
            have = metadata.version(name)
        except metadata.PackageNotFoundError:
            wrong[name] = (version, "missing")
            continue
        if have != version:
            wrong[name] = (version, have)
    assert not wrong, f"installed versions differ from the lock (pinned, installed): {wrong}; run `make install`"
    assert "hypothesis" in pins and "pytest" in pins  # the suite's own tools are pinned too
