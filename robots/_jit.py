"""The compiler for the hot path.

Every forcelet is written once, as plain Python over numpy arrays and floats
that numba can compile (``njit``). Setting ``ATTRACTOR_NO_JIT=1`` runs the
same functions interpreted (slow, but steppable in a debugger).

Compiled code is cached on disk. numba checks only the source file of the
function it loads, not the files of the functions it calls, so a change in
``forcelets/obstacles.py`` would leave a stale ``compose`` in the cache. The
cache therefore lives in a folder named by a hash of every source file of the
hot path (``robots/`` and ``forcelets/``): any edit starts a fresh cache.
``NUMBA_CACHE_DIR`` set by the user wins.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]
_HOT_PATH_PACKAGES = ("robots", "forcelets")


def _source_digest() -> str:
    h = hashlib.sha256()
    for package in _HOT_PATH_PACKAGES:
        for path in sorted((_ROOT / package).glob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    if not os.access(os.path.dirname(base) or "/", os.W_OK) and not os.path.isdir(base):
        base = tempfile.gettempdir()
    return os.path.join(base, "attractor-workbench", f"numba-{_source_digest()}")


if os.environ.get("ATTRACTOR_NO_JIT") == "1":  # pragma: no cover - debugging aid

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f

else:
    import numba
    from numba.core import config as _numba_config

    if not os.environ.get("NUMBA_CACHE_DIR"):
        _numba_config.CACHE_DIR = _cache_dir()

    def njit(*args, **kwargs):
        kwargs.setdefault("cache", True)
        kwargs.setdefault("nogil", True)
        return numba.njit(*args, **kwargs)
