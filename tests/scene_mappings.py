"""The smallest valid scene mapping (CoRA at its zero start, one target), and copies of it with changes:
what the scene tests build scenes from."""

from __future__ import annotations

import copy

BASE = {
    "robot": "cora",
    "start": [0.0] * 8,
    "target": {"position": [0.6, 0.0, 0.2], "axis": [0, 0, 1]},
}


def scene_dict(**changes) -> dict:
    """A deep copy of BASE, with ``changes`` set at its top level."""
    data = copy.deepcopy(BASE)
    data.update(changes)
    return data
