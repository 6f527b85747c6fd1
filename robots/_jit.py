"""The compiler for the hot path.

Every forcelet is written once, as plain Python over numpy arrays and floats
that numba can compile (``njit``). Setting ``ATTRACTOR_NO_JIT=1`` runs the
same functions interpreted (slow, but steppable in a debugger).

Compiled code is cached on disk. numba checks only the source file of the
function it loads, not the files of the functions it calls, so a change in
``robots/chain.py`` would leave a stale caller in the cache. Each package that
compiles therefore makes its own ``njit`` with :func:`compiler`, naming the
source folders its compiled code can reach: its own, and those of the packages
below it whose compiled functions it calls (``SOURCES`` here: robots' own,
which calls nothing above it). Its functions are cached in a folder named by a
hash of the code of every module in those folders (:func:`source_digest`: the
syntax tree without docstrings, so that comments, docstrings and blank lines
leave the cache as it is), so any edit of code there starts a fresh cache.
numba itself still recompiles the functions of an edited file that Python
calls directly (it stamps each by its file's bytes and names it by its line):
docs/MEASUREMENTS.md § numba-cache-key. ``NUMBA_CACHE_DIR`` set by the user wins.
"""

from __future__ import annotations

import ast
import hashlib
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

SOURCES: tuple[Path, ...] = (Path(__file__).resolve().parent,)
NO_JIT = os.environ.get("ATTRACTOR_NO_JIT") == "1"


def _is_docstring(node: ast.AST) -> bool:
    return isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)


def _code_of(source: bytes, path: str) -> bytes:
    """The module's code: its syntax tree with every bare string statement (docstrings) left out,
    dumped without line and column numbers; comments and blank lines are not in it."""
    try:
        tree = ast.parse(source, filename=path)
    except SyntaxError:  # numba cannot compile from it either; its bytes are its code
        return source
    for node in ast.walk(tree):
        for field in ("body", "orelse", "finalbody"):
            statements = getattr(node, field, None)
            if isinstance(statements, list):
                setattr(node, field, [s for s in statements if not _is_docstring(s)])
    return ast.dump(tree, include_attributes=False).encode()


_DIGESTS: dict[str, str] = {}  # hash of a module's bytes → hash of its code, in this process


def _code_digest(path: Path) -> str:
    """A hash of the code of the module at ``path`` (:func:`_code_of`), kept in a file named by a
    hash of its bytes: parsing every module costs ~0.1 s at each start, reading them a millisecond."""
    source = path.read_bytes()
    raw = hashlib.sha256(source).hexdigest()
    digest = _DIGESTS.get(raw)
    if digest is not None:
        return digest
    memo = os.path.join(_cache_base(), "code-digests", raw)
    try:
        with open(memo) as f:
            digest = f.read()
        if len(digest) == 64:
            _DIGESTS[raw] = digest
            return digest
    except OSError:
        pass
    digest = _DIGESTS[raw] = hashlib.sha256(_code_of(source, str(path))).hexdigest()
    try:
        os.makedirs(os.path.dirname(memo), exist_ok=True)
        temporary = f"{memo}.{os.getpid()}.tmp"
        with open(temporary, "w") as f:
            f.write(digest)
        os.replace(temporary, memo)
    except OSError:  # a read-only cache: parse again next time
        pass
    return digest


def source_digest(folders: Sequence[Path]) -> str:
    """A hash of the code of every ``*.py`` file in ``folders`` (its name and :func:`_code_digest`),
    in order: an edit of code changes it; one of comments, docstrings or blank lines does not."""
    h = hashlib.sha256()
    for folder in folders:
        h.update(str(Path(folder).name).encode())
        for path in sorted(Path(folder).glob("*.py")):
            h.update(path.name.encode())
            h.update(_code_digest(path).encode())
    return h.hexdigest()[:16]


def _cache_base() -> str:
    """The project's cache folder: $XDG_CACHE_HOME or ~/.cache, else the temporary folder."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if not os.access(os.path.dirname(base) or "/", os.W_OK) and not os.path.isdir(base):
        base = tempfile.gettempdir()
    return os.path.join(base, "attractor-workbench")


def cache_dir(folders: Sequence[Path]) -> str:
    """The numba cache folder of code compiled from ``folders``."""
    return os.path.join(_cache_base(), f"numba-{source_digest(folders)}")


def compiler(folders: Sequence[Path]):
    """An ``njit`` decorator (cached, nogil) whose cache folder is :func:`cache_dir` of ``folders``."""
    if NO_JIT:  # pragma: no cover - debugging aid

        def interpreted(*args, **kwargs):
            if args and callable(args[0]):
                return args[0]
            return lambda f: f

        return interpreted

    import numba
    from numba.core import config as numba_config

    folder = None if os.environ.get("NUMBA_CACHE_DIR") else cache_dir(folders)

    def decorate(function, signatures, options):
        if folder is None:
            return numba.njit(*signatures, **options)(function)
        # numba's cache locator reads the folder when the function is decorated
        saved = numba_config.CACHE_DIR
        numba_config.CACHE_DIR = folder
        try:
            return numba.njit(*signatures, **options)(function)
        finally:
            numba_config.CACHE_DIR = saved

    def njit(*args, **kwargs):
        kwargs.setdefault("cache", True)
        kwargs.setdefault("nogil", True)
        if args and callable(args[0]):
            return decorate(args[0], args[1:], kwargs)
        return lambda function: decorate(function, args, kwargs)

    return njit


_ENTRY_POINTS: dict = {}  # (function, the arguments' numba fingerprints) → its compiled code for them


def entry_point(function, *args):
    """``function`` (an ``njit`` dispatcher) compiled for the numba types of ``args`` (or loaded from
    the cache), as a callable that skips the dispatcher's type resolution at each call: for a
    NamedTuple of arrays that resolution costs more than the call (culling_pass: 13 µs against
    2.4). Call it with arguments of exactly those types only (the same dtypes, dimensions, layouts
    and flags; a float where a float was): it unboxes them as those, unchecked. Found by numba's
    own fingerprints of the arguments (what its dispatcher keys their types by), so that asking
    again costs ~10 µs, not the ~0.5 ms of resolving the types. Interpreted: ``function`` itself."""
    if NO_JIT or not hasattr(function, "typeof_pyval"):
        return function
    from numba._dispatcher import compute_fingerprint

    key = (function, *map(compute_fingerprint, args))
    compiled = _ENTRY_POINTS.get(key)
    if compiled is None:
        compiled = _ENTRY_POINTS[key] = function.compile(tuple(map(function.typeof_pyval, args)))
    return compiled


njit = compiler(SOURCES)
