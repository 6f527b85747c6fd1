"""The hot path's compiler for forcelets (see robots/_jit.py).

Compiled forcelets code calls robots' compiled kinematics and geometry, so its
cache folder is named by the sources of both packages.
"""

from pathlib import Path

from robots._jit import SOURCES as ROBOTS_SOURCES
from robots._jit import compiler

SOURCES = (*ROBOTS_SOURCES, Path(__file__).resolve().parent)
njit = compiler(SOURCES)

__all__ = ["SOURCES", "njit"]
