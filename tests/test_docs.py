"""The repository's references to its own documents hold.

Every tracked text file is scanned (``git ls-files``: Python, Markdown, YAML, TOML, shell, the
Makefile). A failure names the file and line of each bad reference:

- a relative path to a Markdown file (``docs/SURVEY.md``, ``README.md``, a link target) must name a
  file that exists, relative to the repository root or to the referring file's folder;
- nothing may point outside the repository: not to the design-notes folder nor the notes file
  the project was started from, nor to the shared folder of the machine it was built on;
- a citation of a notebook (the section sign after ``docs/MEASUREMENTS.md``, the lab notebook, or
  ``docs/CI.md``, the notes on the test suite; or a link anchor into either) must name a section
  heading of the file it cites; a bare section sign and a hyphenated name (as after a first
  citation, "§ a, § b") must name a section of the file it stands in when that is a notebook, and
  of one of the two notebooks elsewhere;
- a citation of a section of docs/EQUATIONS.md (the section sign after its file name) must name one
  of its headings (the heading's words before its parenthesis, or the first words of them), and a
  link anchor into it must be a heading's anchor.

The patterns are assembled from pieces, so that this file's own text does not match them.
Further: the notebooks' sections follow their convention, a section name is in one notebook only,
and the kinematic table of docs/CORA.md is the one robots/cora/generate_urdf.py builds the URDF from.
"""

from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = {"MEASUREMENTS": ROOT / "docs/MEASUREMENTS.md", "CI": ROOT / "docs/CI.md"}  # by file stem
NOTEBOOK = NOTEBOOKS["MEASUREMENTS"]
EQUATIONS = ROOT / "docs/EQUATIONS.md"
TEXT_SUFFIXES = {".py", ".md", ".yaml", ".yml", ".toml", ".sh", ".cfg", ".txt"}
TEXT_NAMES = {"Makefile"}
MD = r"\.md"

# a relative path ending in .md: not part of a URL or an absolute path (no ':' '/' '~' before it)
MD_PATH = re.compile(r"(?<![\w./:~-])((?:\.\.?/)?(?:[\w.-]+/)*[\w.-]*\w" + MD + r")(?![\w-])")
# references that leave the repository
OUTSIDE = [
    (re.compile(r"(?<![\w-])" + "design" + "/"), "the design-notes folder is not part of the repository"),
    (re.compile(r"(?<![\w-])" + "NOTES" + MD), "the notes file is not part of the repository"),
    (re.compile("/work" + "/shared"), "a path outside the repository"),
]
SLUG = r"[a-z0-9]+(?:-[a-z0-9]+)*"
SECTION = "\u00a7"  # the section sign, spelled so that this file's text holds no citation
STEMS = "(" + "|".join(NOTEBOOKS) + ")"
# between a file name and its section sign: a link's closing bracket or a code quote, white space, and
# the comment signs of a comment that breaks the line
BETWEEN = r"[)\]`]?[\s#]*"
AFTER_NAME = BETWEEN + SECTION + r"\s*"
# a citation: a notebook's file name, the section sign and a section name
CITATION = re.compile(r"(?<![\w-])" + STEMS + MD + AFTER_NAME + "(" + SLUG + ")")
ANCHOR = re.compile(r"(?<![\w-])" + STEMS + MD + r"#([\w-]+)")
LOCAL_ANCHOR = re.compile(r"\]\(#([\w-]+)\)")  # [§ name](#name) inside a notebook
# a bare section sign and a name with a hyphen (a notebook's), not right after a file name
BARE = re.compile(SECTION + r"\s*([a-z0-9]+(?:-[a-z0-9]+)+)")
NAME_BEFORE = re.compile(r"[\w.-]" + MD + BETWEEN + "$")
EQ_CITATION = re.compile(r"(?<![\w-])EQUATIONS" + MD + AFTER_NAME + r"(?=([^" + SECTION + r"]{1,100}))")
EQ_ANCHOR = re.compile(r"(?<![\w-])EQUATIONS" + MD + r"#([\w-]+)")
HEADING = re.compile(r"^## (.*)$", re.MULTILINE)
FIELD = re.compile(r"^\*\*(Decision|Asked|Measured|When):\*\*", re.MULTILINE)
DATE = re.compile(r"\b20\d\d-\d\d-\d\d\b")
COMMIT = re.compile(r"`([0-9a-f]{7,40})`")


# ------------------------------------------------------------------------------------------ scanning


def tracked_text_files() -> list[Path]:
    """The repository's tracked text files (every file under the root when git is not there)."""
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True,
                             timeout=30).stdout.decode()
        paths = [ROOT / p for p in out.split("\0") if p]
    except (OSError, subprocess.SubprocessError):
        skip = {".git", ".venv", "build", "__pycache__", ".pytest_cache", ".hypothesis", "survey-out"}
        paths = [p for p in ROOT.rglob("*") if not skip.intersection(p.relative_to(ROOT).parts)]
    return sorted(p for p in paths if p.is_file() and (p.suffix in TEXT_SUFFIXES or p.name in TEXT_NAMES))


def _line(text: str, pos: int) -> int:
    return text.count("\n", 0, pos) + 1


def missing_markdown_paths(path: Path, text: str, root: Path = ROOT) -> list[tuple[int, str]]:
    """(line, path) of every relative .md path in ``text`` that names no file."""
    bad = []
    for m in MD_PATH.finditer(text):
        ref = m.group(1)
        if not ((root / ref).is_file() or (path.parent / ref).is_file()):
            bad.append((_line(text, m.start(1)), ref))
    return bad


def outside_references(text: str) -> list[tuple[int, str]]:
    """(line, why) of every reference that leaves the repository."""
    return [(_line(text, m.start()), f"{m.group(0)!r}: {why}")
            for pattern, why in OUTSIDE for m in pattern.finditer(text)]


def notebook_sections(text: str) -> list[str]:
    return [h.strip() for h in HEADING.findall(text)]


def unknown_citations(path: Path, text: str, sections: dict[str, set[str]]) -> list[tuple[int, str]]:
    """(line, name) of every notebook citation or anchor in ``text`` that names no section of the
    notebook it cites. ``sections``: each notebook's section names, by file stem ("MEASUREMENTS", "CI").
    In a notebook, a bare "§ name" and a local anchor cite the notebook itself; elsewhere a bare one
    may name a section of any notebook."""
    own = path.name[: -len(".md")] if path.suffix == ".md" and path.name[: -len(".md")] in sections else None
    anywhere = set().union(*sections.values())
    found = [(m.start(2), m.group(2), sections.get(m.group(1), set()))
             for pattern in (CITATION, ANCHOR) for m in pattern.finditer(text)]
    found += [(m.start(1), m.group(1), sections[own] if own else anywhere) for m in BARE.finditer(text)
              if not NAME_BEFORE.search(text, max(0, m.start() - 120), m.start())]
    if own:
        found += [(m.start(1), m.group(1), sections[own]) for m in LOCAL_ANCHOR.finditer(text)]
    return sorted((_line(text, pos), name) for pos, name, names in found if name not in names)


def equation_headings(text: str) -> list[str]:
    """The '## ' headings of docs/EQUATIONS.md, each as its words before a parenthesis or a code name."""
    return [re.split(r" \(|, `", h.strip())[0] for h in HEADING.findall(text)]


def github_anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def unknown_equation_sections(text: str, headings: list[str], anchors: set[str]) -> list[tuple[int, str]]:
    """(line, words) of every citation of a docs/EQUATIONS.md section that names none of ``headings``
    (its words start with a heading, or its first words, up to a punctuation mark, start one), and
    of every anchor into it that is not one of ``anchors``."""
    titles = [h.lower() for h in headings]
    bad = []
    for m in EQ_CITATION.finditer(text):
        words = " ".join(m.group(1).replace("#", " ").split()).lower()
        head = re.split(r"[()\[\],.;:\"'`]", words)[0].strip()
        if not any(words.startswith(t) or (head and t.startswith(head)) for t in titles):
            bad.append((_line(text, m.start(1)), head or words[:40]))
    bad += [(_line(text, m.start(1)), m.group(1)) for m in EQ_ANCHOR.finditer(text) if m.group(1) not in anchors]
    return bad


def _report(problems: list[str]) -> str:
    return f"{len(problems)} bad reference(s):\n" + "\n".join(problems)


@pytest.fixture(scope="module")
def files() -> dict[Path, str]:
    texts = {p: p.read_text(encoding="utf-8", errors="replace") for p in tracked_text_files()}
    return texts


@pytest.fixture(scope="module")
def sections() -> dict[str, set[str]]:
    return {stem: set(notebook_sections(path.read_text(encoding="utf-8"))) for stem, path in NOTEBOOKS.items()}


# ------------------------------------------------------------------------------------------ the scan


def test_the_scan_sees_the_repository(files):
    names = {p.relative_to(ROOT).as_posix() for p in files}
    for expected in ("README.md", "Makefile", "pyproject.toml", "forcelets/obstacles.py", "docs/EQUATIONS.md",
                     "docs/MEASUREMENTS.md", "docs/CI.md", "scenes/bundled/default.yaml"):
        assert expected in names, expected


def test_every_markdown_path_names_a_file(files):
    problems = [f"{p.relative_to(ROOT)}:{line}: {ref} does not exist"
                for p, text in files.items() for line, ref in missing_markdown_paths(p, text)]
    assert not problems, _report(problems)


def test_nothing_refers_outside_the_repository(files):
    problems = [f"{p.relative_to(ROOT)}:{line}: {why}"
                for p, text in files.items() for line, why in outside_references(text)]
    assert not problems, _report(problems)


def test_every_cited_notebook_section_exists(files, sections):
    problems = [f"{p.relative_to(ROOT)}:{line}: the cited notebook has no section '{name}'"
                for p, text in files.items() for line, name in unknown_citations(p, text, sections)]
    assert not problems, _report(problems)


def test_every_cited_equations_section_exists(files):
    text = EQUATIONS.read_text(encoding="utf-8")
    headings = equation_headings(text)
    anchors = {github_anchor(h) for h in HEADING.findall(text)}
    problems = [f"{p.relative_to(ROOT)}:{line}: docs/EQUATIONS.md has no section '{words}'"
                for p, text in files.items() for line, words in unknown_equation_sections(text, headings, anchors)]
    assert not problems, _report(problems)


def test_the_checks_catch_planted_references(tmp_path):
    """Each check flags a bad reference of its kind and passes the good one next to it."""
    md = ".md"
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / ("REAL" + md)).write_text("x")
    here = tmp_path / "a.py"
    text = ("see docs/REAL" + md + " and [x](docs/REAL" + md + "#top)\n"
            "see docs/MISSING" + md + "\nhttps://example.org/FAR" + md + " and /abs/FAR" + md + "\n")
    assert missing_markdown_paths(here, text, root=tmp_path) == [(2, "docs/MISSING" + md)]
    planted = "ok\n" + "design" + "/SURVEY" + md + "\nthe " + "NOTES" + md + "\n" + "/work" + "/shared/x\n"
    assert [line for line, _ in outside_references(planted)] == [2, 3, 4]
    assert outside_references("scenes/_showcase_design.py, designed, docs/SURVEY" + md) == []
    s = SECTION
    cite = ("(docs/MEASUREMENTS" + md + " " + s + " known-one) (docs/MEASUREMENTS" + md + "\n" + s + " not-there)\n"
            "[MEASUREMENTS" + md + " " + s + " known-one](MEASUREMENTS" + md + "#gone)\n"
            "(docs/CI" + md + " " + s + " known-one) (docs/CI" + md + " " + s + " ci-one, " + s + " known-one)\n"
            "# (docs/CI" + md + "\n# " + s + " lost-one) [CI" + md + " " + s + " ci-one](CI" + md + "#ci-one)\n"
            "(docs/SURVEY" + md + " " + s + " the-design) and " + s + " stray-one\n")
    notebooks = {"MEASUREMENTS": {"known-one"}, "CI": {"ci-one"}}
    assert unknown_citations(here, cite, notebooks) == [(2, "not-there"), (3, "gone"), (4, "known-one"),
                                                        (6, "lost-one"), (7, "stray-one")]
    in_ci = tmp_path / "docs" / ("CI" + md)
    assert unknown_citations(in_ci, "[" + s + " ci-one](#ci-one), " + s + " known-one, [x](#known-one)\n",
                             notebooks) == [(1, "known-one"), (1, "known-one")]
    headings = ["Reaching", "Moving obstacles and targets"]
    eq = ("docs/EQUATIONS" + md + " " + s + " Reaching (eq. 7) and docs/EQUATIONS" + md + "\n    " + s +
          " moving obstacles). docs/EQUATIONS" + md + " " + s + " Obstacles.\n[x](EQUATIONS" + md + "#reaching) "
          "[y](EQUATIONS" + md + "#gone)\n")
    assert unknown_equation_sections(eq, headings, {"reaching"}) == [(2, "obstacles"), (3, "gone")]
    assert github_anchor("Reaching (eq. 7–9), `forcelets/reaching.py`") == "reaching-eq-79-forceletsreachingpy"


# ------------------------------------------------------------------------------------------ the notebook


@pytest.mark.parametrize("stem", list(NOTEBOOKS))
def test_notebook_sections_follow_the_convention(stem):
    text = NOTEBOOKS[stem].read_text(encoding="utf-8")
    headings = notebook_sections(text)
    assert len(headings) >= (20 if stem == "MEASUREMENTS" else 1), headings
    assert [h for h in headings if not re.fullmatch(SLUG, h)] == [], "every '## ' heading is a slug"
    assert len(set(headings)) == len(headings), "section names are unique"
    bodies = re.split(r"^## .*$", text, flags=re.MULTILINE)[1:]
    for name, body in zip(headings, bodies):
        fields = FIELD.findall(body)
        assert fields[:1] == ["Decision"] and "When" in fields, f"§ {name}: needs **Decision:** … **When:**"
        when = body[body.index("**When:**"):]
        assert DATE.search(when) and COMMIT.search(when), f"§ {name}: **When:** needs a date and a commit"


def test_every_notebook_section_is_in_the_index():
    """The index by topic at the top of docs/MEASUREMENTS.md (above its first section) links every section."""
    text = NOTEBOOKS["MEASUREMENTS"].read_text(encoding="utf-8")
    first = re.search(r"^## ", text, flags=re.MULTILINE)
    index = text[:first.start()] if first else text
    linked = set(re.findall(r"\]\(#([a-z0-9-]+)\)", index))
    missing = [h for h in notebook_sections(text) if h not in linked]
    assert not missing, f"add these sections to the index at the top of docs/MEASUREMENTS.md: {missing}"


def test_a_section_name_is_in_one_notebook_only(sections):
    both = set.intersection(*sections.values())
    assert not both, f"sections in both notebooks (a citation must say which): {sorted(both)}"


def _is_shallow() -> bool:
    try:
        out = subprocess.run(["git", "rev-parse", "--is-shallow-repository"], cwd=ROOT, capture_output=True,
                             text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return True
    return out.returncode != 0 or out.stdout.strip() != "false"


def test_notebook_commits_exist():
    if _is_shallow():
        pytest.skip("no full git history here (a shallow clone or no git)")
    for path in NOTEBOOKS.values():
        hashes = sorted(set(COMMIT.findall(path.read_text(encoding="utf-8"))))
        assert len(hashes) >= (10 if path == NOTEBOOK else 1), hashes
        missing = [h for h in hashes if subprocess.run(["git", "cat-file", "-e", f"{h}^{{commit}}"], cwd=ROOT,
                                                        capture_output=True, timeout=30).returncode != 0]
        assert not missing, f"{path.relative_to(ROOT)} names commits this repository does not have: {missing}"


# ------------------------------------------------------------------------------------------ docs/CORA.md


def _number(s: str) -> float:
    s = s.strip().replace("−", "-")
    sign = -1.0 if s.startswith("-") else 1.0
    s = s.lstrip("+-±")
    if "π" in s:
        num, _, den = s.partition("/")
        return sign * math.pi / (float(den) if den else 1.0) * (float(num.replace("π", "")) if num != "π" else 1.0)
    return sign * float(s)


def _vector(cell: str) -> tuple[float, ...]:
    return tuple(_number(v) for v in cell.strip().split("rpy")[0].strip(" ,()").split(","))


def test_cora_kinematic_table_is_the_urdf_generators():
    from robots.cora import generate_urdf

    rows = [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in (ROOT / "docs/CORA.md").read_text(encoding="utf-8").splitlines()
            if re.match(r"^\| \d \| `", line)]
    assert len(rows) == len(generate_urdf.JOINTS)
    axes = {"+x": (1, 0, 0), "+y": (0, 1, 0), "+z": (0, 0, 1), "−x": (-1, 0, 0), "−y": (0, -1, 0), "−z": (0, 0, -1)}
    world = [0.0, 0.0, 0.0]
    for row, (name, parent, child, xyz, axis, lower, upper) in zip(rows, generate_urdf.JOINTS):
        number, joint, links, origin, axis_cell, point, limits = row
        assert joint == f"`{name}`" and links == f"{parent} → {child}", row
        assert _vector(origin) == pytest.approx(xyz, abs=1e-12), row
        assert axes[axis_cell] == tuple(axis), row
        world = [w + o for w, o in zip(world, xyz)]
        assert _vector(point) == pytest.approx(world, abs=1e-12), row
        assert limits.startswith("±") and _number(limits) == pytest.approx(upper) and lower == -upper, row
    tool = next(line for line in (ROOT / "docs/CORA.md").read_text(encoding="utf-8").splitlines()
                if line.startswith("| — | `tool_joint`"))
    cells = [c.strip() for c in tool.strip().strip("|").split("|")]
    assert _vector(cells[3]) == pytest.approx(generate_urdf.TOOL_OFFSET_M, abs=1e-12)
    assert _vector(cells[5]) == pytest.approx([w + o for w, o in zip(world, generate_urdf.TOOL_OFFSET_M)], abs=1e-12)


# a path into one of the repository's own folders, e.g. forcelets/obstacles.py; a NAME in it is a placeholder
TOP_FOLDERS = ("robots", "forcelets", "scenes", "workbench", "tests", "benchmarks", "scripts", "docs")
REPO_PATH = re.compile(r"(?<![\w./:~-])((?:" + "|".join(TOP_FOLDERS) + r")/(?:[\w.-]+/)*[\w-]+"
                       r"\.(?:py|ya?ml|json|urdf|png|sh))(?![\w-])")


def missing_repo_paths(text: str, root: Path = ROOT) -> list[tuple[int, str]]:
    """(line, path) of every path into the repository's own folders that names no file."""
    return [(_line(text, m.start(1)), m.group(1)) for m in REPO_PATH.finditer(text)
            if "NAME" not in m.group(1) and not (root / m.group(1)).exists()]


def test_every_source_path_names_a_file(files):
    problems = [f"{p.relative_to(ROOT)}:{line}: {ref} does not exist"
                for p, text in files.items() for line, ref in missing_repo_paths(text)]
    assert not problems, _report(problems)


def test_a_moved_source_path_is_found():
    text = "see forcelets/obstacles.py and\nscenes/" + "survey_starts.py (moved)"
    assert missing_repo_paths(text) == [(2, "scenes/" + "survey_starts.py")]
