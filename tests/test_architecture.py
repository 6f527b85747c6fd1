"""docs/ARCHITECTURE.md's map names every module of the tree, and only modules that exist.

The map is the code block under "## Layout": a line that starts in the first column opens a top-level
package (``robots/``); a line whose entry column (the second) starts with ``name/`` opens a sub-package of
it, whose modules follow until the next entry. ``*.py`` words (``cmd_*.py`` is a pattern) name modules.
"""

from __future__ import annotations

import fnmatch
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MAP = ROOT / "docs/ARCHITECTURE.md"
MAPPED = ("robots", "forcelets", "scenes", "workbench", "scripts", "benchmarks")
MODULE_WORD = re.compile(r"[A-Za-z_*][\w*]*\.py\b")


def layout_block(text: str) -> list[str]:
    body = text.split("## Layout", 1)[1]
    return body.split("```", 2)[1].strip("\n").splitlines()


def mapped_patterns(lines: list[str]) -> set[str]:
    """Every module named in the map, as a path pattern relative to the repository ('scenes/survey/run.py')."""
    patterns: set[str] = set()
    top = sub = ""
    column = None
    for line in lines:
        if line and not line[0].isspace():
            top = line.split()[0].rstrip("/")
            column = len(line) - len(line[len(top) + 1:].lstrip())
            sub = ""
        if column is None:
            continue
        entry = line[column:] if len(line) > column else ""
        if entry and not entry[0].isspace():
            first = entry.split()[0]
            sub = first.rstrip("/") if first.endswith("/") else ""
        for word in MODULE_WORD.findall(line):
            patterns.add("/".join(p for p in (top, sub, word) if p))
    return patterns


def tree_modules() -> set[str]:
    return {str(p.relative_to(ROOT)) for top in MAPPED for p in (ROOT / top).rglob("*.py")
            if "__pycache__" not in p.parts and p.name != "__init__.py"}


def test_the_map_names_every_module():
    patterns = mapped_patterns(layout_block(MAP.read_text(encoding="utf-8")))
    missing = sorted(m for m in tree_modules() if not any(fnmatch.fnmatch(m, p) for p in patterns))
    assert not missing, f"docs/ARCHITECTURE.md's map (## Layout) lacks these modules: {missing}"


def test_the_map_names_no_module_that_is_gone():
    patterns = mapped_patterns(layout_block(MAP.read_text(encoding="utf-8")))
    modules = tree_modules()
    stale = sorted(p for p in patterns if not any(fnmatch.fnmatch(m, p) for m in modules))
    assert not stale, f"docs/ARCHITECTURE.md's map names modules that do not exist: {stale}"


def test_the_reader_of_the_map():
    lines = ["robots/       model.py       robots.load",
             "              cora/          generate_urdf.py",
             "              chain.py  geometry.py",
             "scenes/       survey/        run.py · report.py",
             "                             · design.py",
             "              io.py          cmd_*.py"]
    assert mapped_patterns(lines) == {"robots/model.py", "robots/cora/generate_urdf.py",
                                      "robots/chain.py", "robots/geometry.py", "scenes/survey/run.py",
                                      "scenes/survey/report.py", "scenes/survey/design.py", "scenes/io.py",
                                      "scenes/cmd_*.py"}
