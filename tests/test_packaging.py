"""pyproject.toml's explicit package list and package data cover the tree: a non-editable install
(``pip install .``) gets every module and every data file the code reads."""

from __future__ import annotations

import fnmatch
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOP = ("robots", "forcelets", "scenes", "workbench")
DATA_SUFFIXES = {".yaml", ".yml", ".urdf", ".json", ".stl", ".dae", ".obj"}


def _setuptools() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_of_the_tree_is_listed():
    listed = set(_setuptools()["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for top in TOP for p in (ROOT / top).rglob("__init__.py")
             if "__pycache__" not in p.parts}
    assert found - listed == set(), "add these to [tool.setuptools] packages in pyproject.toml"
    assert listed - found == set(), "these listed packages do not exist"


def test_every_data_file_is_package_data():
    cfg = _setuptools()
    globs = cfg.get("package-data", {})
    packages = sorted(cfg["packages"], key=len, reverse=True)
    missing = []
    for top in TOP:
        for path in (ROOT / top).rglob("*"):
            if path.suffix.lower() not in DATA_SUFFIXES or "__pycache__" in path.parts:
                continue
            rel = path.relative_to(ROOT)
            owner = next(p for p in packages if rel.parts[:len(p.split("."))] == tuple(p.split(".")))
            inside = "/".join(rel.parts[len(owner.split(".")):])
            if not any(fnmatch.fnmatch(inside, g) for g in globs.get(owner, [])):
                missing.append(str(rel))
    assert not missing, "add these to [tool.setuptools.package-data] in pyproject.toml"
