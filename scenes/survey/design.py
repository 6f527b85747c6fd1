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

Those are CoRA's numbers (``robot="cora"``, the default). On any other robot (``robot="panda"``,
``"xarm7"``, ``"ur5"``) the same design is scaled (docs/SURVEY.md § the scaled design): every
position p maps to c_r + k (p − c_cora), about the shoulder point c (the base axis at the height
of the first horizontal joint axis), by k = reach_r / reach_cora (the farthest the tool point gets
from c within the joint limits); the obstacle's radius and length scale by k too. c_r and k are
data, the ``design`` block of the robot's starts file ``scenes/data/survey_starts_NAME.yaml``,
written by ``python -m scenes.survey --regenerate-starts --robot NAME`` (:mod:`scenes.survey.starts`).
Ids, indices and the numbering are the same on every robot.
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
DATA_DIR = Path(__file__).resolve().parent.parent / "data"
STARTS_PATH = DATA_DIR / "survey_starts.yaml"
DEFAULT_ROBOT = "cora"
# CoRA's shoulder point and reach (docs/CORA.md: the shoulder at 0.4205 m, 0.225 m to the shoulder
# pivot, 0.977 m from there to the tool point); scenes/survey/starts.py measures both again and a test
# checks that they agree.
CORA_SHOULDER_M = (0.0, 0.0, 0.4205)
CORA_REACH_M = 1.2022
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
    robot: str = DEFAULT_ROBOT  # whose scaled design the positions are


class Design(NamedTuple):
    """The survey's geometry on one robot: CoRA's design scaled about the shoulder point by ``scale``."""

    robot: str
    scale: float  # k = reach_m / CORA_REACH_M (1 on CoRA)
    shoulder_m: tuple[float, float, float]  # c, the base axis at the shoulder's height (world, m)
    reach_m: float  # the farthest the tool point gets from c within the joint limits
    forward_distance_m: float  # x0 of the starts, from the shoulder's axis
    start_positions: tuple[tuple[float, float, float], ...]  # the 6 tool points at the start (m)
    targets: tuple[tuple[float, float, float], ...]  # the 28 targets (m)
    target_x_m: tuple[float, ...]  # the target grid's values along each axis (the figure's labels)
    target_y_m: tuple[float, ...]
    target_z_m: tuple[float, ...]
    obstacle_radius_m: float
    obstacle_length_m: float
    table_z_m: float  # CoRA's table (z = 0) mapped: the starts keep the elbow and wrist above it
    starts_path: Path


def starts_path(robot: str = DEFAULT_ROBOT) -> Path:
    """The robot's starts file: scenes/data/survey_starts.yaml (CoRA), survey_starts_NAME.yaml (others)."""
    return STARTS_PATH if robot == DEFAULT_ROBOT else DATA_DIR / f"survey_starts_{robot}.yaml"


def scaled_point(p, shoulder_m, scale: float) -> tuple[float, float, float]:
    """CoRA's point ``p`` in the design of a robot with shoulder point ``shoulder_m`` and scale k."""
    c_cora, c = np.array(CORA_SHOULDER_M), np.asarray(shoulder_m, dtype=float)
    return tuple(float(v) for v in c + scale * (np.asarray(p, dtype=float) - c_cora))


def make_design(robot: str, shoulder_m, reach_m: float, path: Path | None = None) -> Design:
    """The scaled design of a robot with this shoulder point and reach (CoRA: exactly the constants)."""
    path = path if path is not None else starts_path(robot)
    if robot == DEFAULT_ROBOT:
        return Design(robot, 1.0, CORA_SHOULDER_M, CORA_REACH_M, FORWARD_DISTANCE_M,
                      tuple(tuple(float(v) for v in start_position(s)) for s in range(N_STARTS)), TARGETS,
                      TARGET_X_M, TARGET_Y_M, TARGET_Z_M, OBSTACLE_RADIUS_M, OBSTACLE_LENGTH_M, 0.0, path)
    k = float(reach_m) / CORA_REACH_M
    c = tuple(float(v) for v in shoulder_m)
    # the x and y values map about the base axis (c's x, y), z about the shoulder's height
    axis = lambda values, i: tuple(round(c[i] + k * (v - CORA_SHOULDER_M[i]), 6) for v in values)  # noqa: E731
    tx, ty, tz = axis(TARGET_X_M, 0), axis(TARGET_Y_M, 1), axis(TARGET_Z_M, 2)
    sx, sy, sz = axis((FORWARD_DISTANCE_M,), 0)[0], axis(START_Y_M, 1), axis(START_Z_M, 2)
    return Design(robot, k, c, float(reach_m), round(k * FORWARD_DISTANCE_M, 6),
                  tuple((sx, sy[s // 2], sz[s % 2]) for s in range(N_STARTS)),
                  tuple((x, y, z) for x in tx for y in ty for z in tz), tx, ty, tz,
                  round(k * OBSTACLE_RADIUS_M, 6), round(k * OBSTACLE_LENGTH_M, 6),
                  round(c[2] + k * (0.0 - CORA_SHOULDER_M[2]), 6), path)


@cache
def survey_design(robot: str = DEFAULT_ROBOT) -> Design:
    """The survey's geometry on ``robot`` (a bundled name); on a robot other than CoRA it is read from
    the ``design`` block of its starts file."""
    if robot == DEFAULT_ROBOT:
        return make_design(robot, CORA_SHOULDER_M, CORA_REACH_M)
    data = starts_data(robot)
    d = data.get("design")
    if not isinstance(d, dict) or "shoulder_m" not in d or "reach_m" not in d:
        raise ValueError(f"{starts_path(robot)}: no design block (shoulder_m, reach_m); regenerate it with "
                         f"python -m scenes.survey --regenerate-starts --robot {robot}")
    return make_design(robot, d["shoulder_m"], d["reach_m"])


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


def obstacle(center, robot: str = DEFAULT_ROBOT) -> robots.Cylinder:
    d = survey_design(robot)
    return robots.Cylinder(center, TARGET_AXIS, d.obstacle_radius_m, d.obstacle_length_m)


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
def _centres(s: int, t: int, robot: str = DEFAULT_ROBOT) -> np.ndarray:
    d = survey_design(robot)
    return obstacle_centres(d.start_positions[s], d.targets[t])


def case_record(key: str | int, robot: str = DEFAULT_ROBOT) -> SurveyCase:
    """The lightweight record of a case, by id or index, in ``robot``'s design."""
    s, t, o = parse_id(key)
    d = survey_design(robot)
    c = _centres(s, t, robot)[o]
    return SurveyCase(case_id(s, t, o), (s * N_TARGETS + t) * N_OBSTACLES + o, s, t, o, GRID[o],
                      d.start_positions[s], d.targets[t], tuple(float(v) for v in c), robot)


def cases(robot: str = DEFAULT_ROBOT) -> Iterator[SurveyCase]:
    """All 4536 cases in index order."""
    for index in range(N_CASES):
        yield case_record(index, robot)


def select(limit: int | None = None, sample: int | None = None, seed: int = 0,
           robot: str = DEFAULT_ROBOT) -> list[SurveyCase]:
    """All cases, the first ``limit`` (index order), or a random ``sample`` of them (numpy
    ``default_rng(seed)``, without replacement, returned in index order)."""
    if limit is not None and sample is not None:
        raise ValueError("give limit or sample, not both")
    if limit is not None:
        if limit < 0:
            raise ValueError(f"limit must be at least 0, got {limit}")
        return [case_record(i, robot) for i in range(min(limit, N_CASES))]
    if sample is not None:
        if not 0 <= sample <= N_CASES:
            raise ValueError(f"sample must be in 0..{N_CASES}, got {sample}")
        chosen = np.random.default_rng(seed).choice(N_CASES, size=sample, replace=False)
        return [case_record(int(i), robot) for i in np.sort(chosen)]
    return list(cases(robot))


@lru_cache(maxsize=8)
def starts_data(robot: str = DEFAULT_ROBOT) -> dict:
    """The robot's starts file (scenes/data/survey_starts.yaml for CoRA), parsed once per process."""
    path = starts_path(robot)
    if not path.is_file():
        raise ValueError(f"no survey starts for robot {robot!r} ({path} is missing); find them with "
                         f"python -m scenes.survey --regenerate-starts --robot {robot}")
    data = yaml.safe_load(path.read_text())
    if data.get("robot") != robot:
        raise ValueError(f"{path} holds the starts of robot {data.get('robot')!r}, not {robot!r}")
    return data


def start_configurations(robot: str = DEFAULT_ROBOT) -> tuple[tuple[float, ...], ...]:
    """The six start postures (rad), in start order."""
    data = starts_data(robot)
    return tuple(tuple(float(v) for v in rec["q_rad"]) for rec in sorted(data["starts"], key=lambda r: r["index"]))


def case(key: str | int | SurveyCase, robot: str | None = None) -> Scene:
    """The full scene of a case (a :class:`scenes.Scene`: the robot's default gains and switches, 60 s,
    dt 0.025). A :class:`SurveyCase` carries its robot; an id or index is on ``robot`` (default CoRA)."""
    rec = key if isinstance(key, SurveyCase) else case_record(key, robot or DEFAULT_ROBOT)
    return Scene(robot=rec.robot, start=start_configurations(rec.robot)[rec.start],
                 target_position=rec.target_position, target_axis=TARGET_AXIS,
                 obstacles=(obstacle(rec.obstacle_center, rec.robot),), duration_s=DURATION_S,
                 dt_s=DT_S, name=f"survey {rec.id}" if rec.robot == DEFAULT_ROBOT else f"survey {rec.robot} {rec.id}",
                 description=(f"Systematic survey case {rec.id} (index {rec.index}"
                              f"{'' if rec.robot == DEFAULT_ROBOT else ', ' + rec.robot + ' design'}): start s{rec.start} "
                              f"({START_NAMES[rec.start]}), target t{rec.target}, obstacle o{rec.obstacle} "
                              f"at grid (i, j, k) = {rec.ijk}."))
