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
hash of every source file in those folders, so any edit there starts a fresh
cache. ``NUMBA_CACHE_DIR`` set by the user wins.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

SOURCES: tuple[Path, ...] = (Path(__file__).resolve().parent,)
NO_JIT = os.environ.get("ATTRACTOR_NO_JIT") == "1"


def source_digest(folders: Sequence[Path]) -> str:
    """A hash of every ``*.py`` file (name and content) in ``folders``, in order."""
    h = hashlib.sha256()
    for folder in folders:
        h.update(str(Path(folder).name).encode())
        for path in sorted(Path(folder).glob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_dir(folders: Sequence[Path]) -> str:
    """The numba cache folder of code compiled from ``folders``."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if not os.access(os.path.dirname(base) or "/", os.W_OK) and not os.path.isdir(base):
        base = tempfile.gettempdir()
    return os.path.join(base, "attractor-workbench", f"numba-{source_digest(folders)}")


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


njit = compiler(SOURCES)
