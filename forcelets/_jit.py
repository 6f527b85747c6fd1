"""The hot path's compiler, shared with robots.chain (see robots/_jit.py)."""

from robots._jit import njit

__all__ = ["njit"]
