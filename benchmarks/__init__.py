"""Benchmarks: ``make bench`` (``python -m benchmarks``) writes benchmarks/results.json and prints a table."""

from __future__ import annotations

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def commit() -> str:
    """The checkout's short commit hash, for a results file ("unknown" outside git)."""
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def p90(values) -> float:
    """The 90th percentile of ``values`` (the value at rank ⌊0.9 (n − 1)⌋ of the sorted list)."""
    ordered = sorted(values)
    return ordered[int(0.9 * (len(ordered) - 1))]
