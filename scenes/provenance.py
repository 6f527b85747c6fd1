"""Where a measurement came from: the date, the git commit of the code, the machine.

Every results file (the survey's report, the showcases' records) carries these, so that a figure
quoted from it (README.md's tables) says when and on what code it was measured.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

__all__ = ["git_commit", "machine", "utc_now"]

_ROOT = Path(__file__).resolve().parent.parent


def git_commit() -> dict:
    """``{"commit", "dirty", "modified"}`` of the checkout this package runs from (empty commit and
    ``dirty`` None outside a git checkout, e.g. an installed wheel)."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=_ROOT, capture_output=True, text=True,
                                timeout=10).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=_ROOT,
                                capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": "", "dirty": None, "modified": []}
    if not commit:
        return {"commit": "", "dirty": None, "modified": []}
    modified = [line[3:] for line in status.splitlines() if line.strip()]
    return {"commit": commit, "dirty": bool(modified), "modified": modified}


def machine() -> dict:
    return {"hostname": platform.node(), "platform": platform.platform(), "processor": platform.machine(),
            "cpu_count": os.cpu_count(), "python": sys.version.split()[0], "numpy": np.__version__}


def utc_now() -> str:
    """The current time, ISO 8601 in UTC to the second."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
