"""The compiler for the hot path.

Every forcelet is written once, as plain Python over numpy arrays and floats
that numba can compile (``njit``). Setting ``ATTRACTOR_NO_JIT=1`` runs the
same functions interpreted (slow, but steppable in a debugger).
"""

from __future__ import annotations

import os

if os.environ.get("ATTRACTOR_NO_JIT") == "1":  # pragma: no cover - debugging aid

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f

else:
    import numba

    def njit(*args, **kwargs):
        kwargs.setdefault("cache", True)
        kwargs.setdefault("nogil", True)
        return numba.njit(*args, **kwargs)
