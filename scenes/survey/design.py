"""The survey's design (docs/SURVEY.md): its cases and their ids, from the starts, targets and obstacle grid.

The numbering is fixed here and kept:

- start ``s`` (0..5): the tool point at (x0, y, z) with x0 = :data:`FORWARD_DISTANCE_M`,
  y = START_Y_M[s // 2] ∈ (−0.4 right, 0.0 front, +0.4 left) and z = START_Z_M[s % 2] ∈
  (0.15, 0.35); its joint angles are data, ``scenes/data/survey_starts.yaml`` (how they were
  found: :mod:`scenes.survey.starts`, ``python -m scenes.survey --regenerate-starts``).
- target ``t`` (0..27): t = 14 ix + 2 iy + iz for x = (0.6, 0.7)[ix], y = (−0.6, −0.4, …, 0.6)[iy],
  z = (0.2, 0.4)[iz]; object axis vertical.
- obstacle ``o`` (0..26): o = 9 (i + 1) + 3 (j + 1) + (k + 1), i, j, k ∈ {−1, 0, 1}, centre
  c = (p0 + g)/2 + (L/2)(i e1 + j e2 + k e3), L = |g − p0|/6, e1 = unit(g − p0), e3 = ẑ made
  orthogonal to e1 (Gram–Schmidt), e2 = e3 × e1; o = 13 is the midpoint. A vertical cylinder,
  diameter 0.08 m, length 0.30 m.
- id ``"s{s}-t{t}-o{o}"`` (e.g. ``"s2-t17-o13"``), index (28 s + t) · 27 + o ∈ 0..4535.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from functools import cache, lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml

import robots
from scenes.scene import Scene

FORWARD_DISTANCE_M = 0.30  # why: scenes/survey/starts.py and the starts file
START_Y_M = (-0.4, 0.0, 0.4)
START_Z_M = (0.15, 0.35)
START_NAMES = ("right-low", "right-high", "front-low", "front-high", "left-low", "left-high")
TARGET_X_M = (0.6, 0.7)
TARGET_Y_M = (-0.6, -0.4, -0.2, 0.0, 0.2, 0.4, 0.6)
TARGET_Z_M = (0.2, 0.4)
TARGETS = tuple((x, y, z) for x in TARGET_X_M for y in TARGET_Y_M for z in TARGET_Z_M)
TARGET_AXIS = (0.0, 0.0, 1.0)
GRID = tuple((i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1))
OBSTACLE_RADIUS_M = 0.04
OBSTACLE_LENGTH_M = 0.30
DURATION_S = 60.0
DT_S = 0.025
N_STARTS, N_TARGETS, N_OBSTACLES = 6, len(TARGETS), len(GRID)
N_CASES = N_STARTS * N_TARGETS * N_OBSTACLES
STARTS_PATH = Path(__file__).resolve().parent.parent / "data" / "survey_starts.yaml"
PAPER = {"reached": 4423, "cases": 4536, "success_rate": 0.975}

_ID = re.compile(r"^s(\d)-t(\d{1,2})-o(\d{1,2})$")


class SurveyCase(NamedTuple):
    """One movement of the survey, without the robot: what :func:`case` turns into a Scene."""

    id: str
    index: int
    start: int  # s
    target: int  # t
    obstacle: int  # o
    ijk: tuple[int, int, int]  # the obstacle's grid position
    start_position: tuple[float, float, float]  # m, the tool point at the start
    target_position: tuple[float, float, float]  # m
    obstacle_center: tuple[float, float, float]  # m


# ---------------------------------------------------------------------------- geometry


def start_position(s: int, forward_distance_m: float = FORWARD_DISTANCE_M) -> np.ndarray:
    """The tool point of start ``s`` (m, world)."""
    return np.array([forward_distance_m, START_Y_M[s // 2], START_Z_M[s % 2]])


def grid_frame(p0, g) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(e1, e2, e3, L) of the obstacle grid of the pair (p0, g)."""
    p0, g = np.asarray(p0, dtype=float), np.asarray(g, dtype=float)
    d = g - p0
    dist = float(np.linalg.norm(d))
    e1 = d / dist
    z = np.array([0.0, 0.0, 1.0])
    e3 = z - (z @ e1) * e1
    e3 /= np.linalg.norm(e3)
    e2 = np.cross(e3, e1)
    return e1, e2, e3, dist / 6.0


def obstacle_centres(p0, g) -> np.ndarray:
    """The 27 obstacle centres (27, 3) of the pair (p0, g), in obstacle-number order."""
    p0, g = np.asarray(p0, dtype=float), np.asarray(g, dtype=float)
    e1, e2, e3, L = grid_frame(p0, g)
    mid = 0.5 * (p0 + g)
    return np.array([mid + 0.5 * L * (i * e1 + j * e2 + k * e3) for i, j, k in GRID])


def obstacle(center) -> robots.Cylinder:
    return robots.Cylinder(center, TARGET_AXIS, OBSTACLE_RADIUS_M, OBSTACLE_LENGTH_M)


# ---------------------------------------------------------------------------- ids and cases


def case_id(s: int, t: int, o: int) -> str:
    return f"s{s}-t{t}-o{o}"


def parse_id(key: str | int) -> tuple[int, int, int]:
    """(s, t, o) of a case id ("s2-t17-o13") or index (0..4535)."""
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        index = int(key)
        if not 0 <= index < N_CASES:
            raise ValueError(f"survey case index must be in 0..{N_CASES - 1}, got {index}")
        return index // (N_TARGETS * N_OBSTACLES), (index // N_OBSTACLES) % N_TARGETS, index % N_OBSTACLES
    m = _ID.match(str(key))
    if m is None:
        raise ValueError(f"not a survey case id: {key!r} (expected e.g. 's2-t17-o13')")
    s, t, o = (int(v) for v in m.groups())
    if not (s < N_STARTS and t < N_TARGETS and o < N_OBSTACLES) or str(key) != case_id(s, t, o):
        raise ValueError(f"not a survey case id: {key!r} (s 0..5, t 0..27, o 0..26, no leading zeros)")
    return s, t, o


@cache
def _centres(s: int, t: int) -> np.ndarray:
    return obstacle_centres(start_position(s), TARGETS[t])


def case_record(key: str | int) -> SurveyCase:
    """The lightweight record of a case, by id or index."""
    s, t, o = parse_id(key)
    c = _centres(s, t)[o]
    return SurveyCase(case_id(s, t, o), (s * N_TARGETS + t) * N_OBSTACLES + o, s, t, o, GRID[o],
                      tuple(float(v) for v in start_position(s)), TARGETS[t], tuple(float(v) for v in c))


def cases() -> Iterator[SurveyCase]:
    """All 4536 cases in index order."""
    for index in range(N_CASES):
        yield case_record(index)


def select(limit: int | None = None, sample: int | None = None, seed: int = 0) -> list[SurveyCase]:
    """All cases, the first ``limit`` (index order), or a random ``sample`` of them (numpy
    ``default_rng(seed)``, without replacement, returned in index order)."""
    if limit is not None and sample is not None:
        raise ValueError("give limit or sample, not both")
    if limit is not None:
        if limit < 0:
            raise ValueError(f"limit must be at least 0, got {limit}")
        return [case_record(i) for i in range(min(limit, N_CASES))]
    if sample is not None:
        if not 0 <= sample <= N_CASES:
            raise ValueError(f"sample must be in 0..{N_CASES}, got {sample}")
        chosen = np.random.default_rng(seed).choice(N_CASES, size=sample, replace=False)
        return [case_record(int(i)) for i in np.sort(chosen)]
    return list(cases())


@lru_cache(maxsize=1)
def starts_data() -> dict:
    """The starts file (scenes/data/survey_starts.yaml), parsed once per process."""
    return yaml.safe_load(STARTS_PATH.read_text())


def start_configurations() -> tuple[tuple[float, ...], ...]:
    """The six start postures (rad), in start order."""
    data = starts_data()
    return tuple(tuple(float(v) for v in rec["q_rad"]) for rec in sorted(data["starts"], key=lambda r: r["index"]))


def case(key: str | int | SurveyCase) -> Scene:
    """The full scene of a case (a :class:`scenes.Scene`: default gains and switches, 60 s, dt 0.025)."""
    rec = key if isinstance(key, SurveyCase) else case_record(key)
    return Scene(robot="cora", start=start_configurations()[rec.start], target_position=rec.target_position,
                 target_axis=TARGET_AXIS, obstacles=(obstacle(rec.obstacle_center),), duration_s=DURATION_S,
                 dt_s=DT_S, name=f"survey {rec.id}",
                 description=(f"Systematic survey case {rec.id} (index {rec.index}): start s{rec.start} "
                              f"({START_NAMES[rec.start]}), target t{rec.target}, obstacle o{rec.obstacle} "
                              f"at grid (i, j, k) = {rec.ijk}."))
