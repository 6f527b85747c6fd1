"""The developer guide's limits on the code, read from its syntax trees: no module in robots/ forcelets/
scenes/ workbench/ benchmarks/ scripts/ tests/ over 500 lines, no numba-compiled function over 16
parameters; and the numba cache's key (robots/_jit.py), which an edit of comments or docstrings leaves
as it is."""

from __future__ import annotations

import ast
import shutil
from pathlib import Path

import pytest

from robots import _jit

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("robots", "forcelets", "scenes", "workbench", "benchmarks", "scripts", "tests")
MAX_MODULE_LINES = 500
MAX_COMPILED_PARAMETERS = 16
COMPILERS = {"njit", "jit", "generated_jit", "vectorize", "guvectorize", "cfunc", "stencil"}


def _modules(packages: tuple[str, ...] = PACKAGES) -> list[Path]:
    return sorted(p for package in packages for p in (ROOT / package).rglob("*.py"))


def _is_compiler(decorator: ast.expr) -> bool:
    """``@njit``, ``@njit(...)``, ``@numba.njit``, ``@numba.jit(nopython=True)``, ... (any form)."""
    target = decorator.func if isinstance(decorator, ast.Call) else decorator
    name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
    return name in COMPILERS


def _parameters(function: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    a = function.args
    return len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None) + (a.kwarg is not None)


def compiled_functions(path: Path) -> list[tuple[str, int]]:
    """(name, parameter count) of every function in the module decorated by a numba compiler."""
    tree = ast.parse(path.read_text(), filename=str(path))
    return [(node.name, _parameters(node)) for node in ast.walk(tree)
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and any(map(_is_compiler, node.decorator_list))]


def test_the_walk_finds_compiled_functions_and_counts_their_parameters(tmp_path):
    """The reader itself: every form of the decorator is seen, every kind of parameter counted."""
    module = tmp_path / "m.py"
    module.write_text("import numba\nfrom robots._jit import njit\n\n"
                      "@njit\ndef a(x, y):\n    return x\n\n"
                      "@njit(inline='always')\ndef b(x, /, y, *args, z, **kw):\n    return x\n\n"
                      "@numba.jit(nopython=True)\ndef c(x):\n    return x\n\n"
                      "def d(x, y, z):\n    return x\n")
    assert compiled_functions(module) == [("a", 2), ("b", 5), ("c", 1)]
    assert len(compiled_functions(ROOT / "robots" / "referee_bounds.py")) >= 10


def test_no_compiled_function_takes_more_than_16_parameters():
    """Pack the arrays of a wider function into NamedTuples (robots/referee_bounds.py, forcelets/compose.py)."""
    wide = [f"{p.relative_to(ROOT)}: {name} takes {n}" for p in _modules() for name, n in compiled_functions(p)
            if n > MAX_COMPILED_PARAMETERS]
    assert not wide, wide


@pytest.mark.parametrize("package", PACKAGES)
def test_no_module_is_over_500_lines(package):
    """Split a longer module by concept (tests/test_forcelets_*.py are one file's parts, one per forcelet)."""
    modules = _modules((package,))
    assert modules, f"{package}/ has no modules: renamed?"
    lengths = {p: len(p.read_text().splitlines()) for p in modules}
    long = [f"{p.relative_to(ROOT)}: {n} lines" for p, n in lengths.items() if n > MAX_MODULE_LINES]
    assert not long, long


# --- the numba cache's key ------------------------------------------------------------------------

@pytest.fixture(autouse=True)
def _own_cache(tmp_path, monkeypatch):
    """The digests' memo files in a folder of the test's own, none in this process: each is computed."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(_jit, "_DIGESTS", {})


def _copy(tmp_path: Path, module: str) -> tuple[Path, Path]:
    folder = tmp_path / "package"
    folder.mkdir()
    target = folder / Path(module).name
    shutil.copy(ROOT / module, target)
    return folder, target


@pytest.mark.parametrize("module", ["robots/chain.py", "forcelets/obstacles.py"])
def test_the_cache_key_ignores_comments_docstrings_and_blank_lines(tmp_path, module):
    folder, path = _copy(tmp_path, module)
    before = _jit.source_digest([folder])
    text = path.read_text()
    lines = text.splitlines(keepends=True)
    first_def = next(k for k, line in enumerate(lines) if line.startswith("def "))
    body = next(k for k in range(first_def, len(lines)) if lines[k].rstrip().endswith(":")) + 1
    indent = lines[body][: len(lines[body]) - len(lines[body].lstrip())]
    edited = lines[:first_def] + ["# a new comment, shifting every line below\n", "\n"] + lines[first_def:body] \
        + [f'{indent}"""A new docstring."""\n', f"{indent}# and a comment\n"] + lines[body:]
    path.write_text("".join(edited).replace('"""', '"""Edited: ', 1))
    assert path.read_text() != text
    assert _jit.source_digest([folder]) == before


@pytest.mark.parametrize(("module", "old", "new"), [
    ("robots/chain.py", "o[i, r]", "o[i, r] * 1.0"),  # a semantic no-op still compiles to other code
    ("forcelets/obstacles.py", "def keep_off_tool_task(", "def keep_off_tool_task_renamed("),
    ("robots/referee_bounds.py", "SPLIT_DEPTH = 8", "SPLIT_DEPTH = 9"),
])
def test_the_cache_key_follows_every_edit_of_code(tmp_path, module, old, new):
    folder, path = _copy(tmp_path, module)
    before = _jit.source_digest([folder])
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    assert _jit.source_digest([folder]) != before
    path.write_text(text)  # back as it was: the key it had
    assert _jit.source_digest([folder]) == before


def test_the_cache_key_follows_a_new_module(tmp_path):
    folder, path = _copy(tmp_path, "robots/chain.py")
    before = _jit.source_digest([folder])
    (folder / "extra.py").write_text("X = 1\n")
    assert _jit.source_digest([folder]) != before


def test_the_cache_key_is_the_same_from_its_memo_files(tmp_path, monkeypatch):
    """Each module's code hash is kept in a file named by its bytes' hash; read back, it is the same."""
    folders = list(_jit.SOURCES)
    parsed = _jit.source_digest(folders)
    memos = list((tmp_path / "cache" / "attractor-workbench" / "code-digests").iterdir())
    assert len(memos) == len(list(folders[0].glob("*.py")))
    monkeypatch.setattr(_jit, "_code_of", None)  # not parsed again: read from the memo files
    monkeypatch.setattr(_jit, "_DIGESTS", {})
    assert _jit.source_digest(folders) == parsed
